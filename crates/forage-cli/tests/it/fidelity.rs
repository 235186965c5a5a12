//! The paper's core claims checked on fig3's reduced runs against what the decision logic
//! alone predicts (the non-spatial reference, docs/model.md §7.2): History2 switches less than History1, and
//! both track the changing demand and forage both colours in every phase.

use crate::runs::{self, builtin};

#[test]
fn fig3_history2_switches_less_and_both_track_the_demand() {
    let e = builtin("fig3");
    let (h1, h2, ratio) = (e.variant("History1").0, e.variant("History2").0, e.variant("Ratio").0);
    eprintln!(
        "fig3, {} runs: switches History1 {:.1} ± {:.1}, History2 {:.1} ± {:.1}, Ratio {:.1} ± {:.1}",
        runs::RUNS,
        h1.total.switches.mean,
        h1.total.switches.sd,
        h2.total.switches.mean,
        h2.total.switches.sd,
        ratio.total.switches.mean,
        ratio.total.switches.sd
    );
    assert!(
        h2.total.switches.mean < h1.total.switches.mean,
        "History2 must switch less than History1: {} vs {}",
        h2.total.switches.mean,
        h1.total.switches.mean
    );
    for name in ["History1", "History2"] {
        let (v, variant) = e.variant(name);
        // The summary has one entry per phase of the variant's schedule, in order.
        assert_eq!(v.phases.len(), variant.phases.len());
        for (phase, scheduled) in v.phases.iter().zip(&variant.phases) {
            let (red_pucks, red_robots) = (phase.puck_fraction[0].mean, phase.robot_fraction[0].mean);
            let (tracks, gap, bound) = runs::tracks_reference(variant, red_pucks, red_robots);
            eprintln!(
                "{name} at red pucks {red_pucks:.3}: red robots {red_robots:.3}, {gap:.3} from the prediction (bound {bound:.3})"
            );
            assert!(
                tracks,
                "{name} steps {}-{}: red robots {red_robots:.3} at red pucks {red_pucks:.3}, {gap:.3} from the \
                 non-spatial prediction (bound: its sd {bound:.3})",
                phase.start, phase.end
            );
            // Every phase forages both colours, and more of the colour most pucks have: the
            // robots' share follows the pucks', and the square law (fig14) skews the
            // foraged share further the same way. An even demand predicts no order.
            let (red, green) = (phase.foraged[0].mean, phase.foraged[1].mean);
            assert!(red > 0.0 && green > 0.0, "{name} steps {}-{}: red {red}, green {green}", phase.start, phase.end);
            let majority_foraged_more = if scheduled.red_fraction() > 0.5 {
                red > green
            } else if scheduled.red_fraction() < 0.5 {
                green > red
            } else {
                true
            };
            assert!(
                majority_foraged_more,
                "{name} steps {}-{}: red {red} vs green {green} foraged at red share {}",
                phase.start,
                phase.end,
                scheduled.red_fraction()
            );
        }
    }
}
