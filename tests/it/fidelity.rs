//! The paper's claims that the core issue asks for, checked on fig3 with fewer runs.

use forage::experiment::summary::{self, Summary};
use forage::experiment::{builtin, job};

/// fig3 with `runs` runs per variant, summarised.
fn fig3(runs: u64) -> Summary {
    let mut scenario = builtin::load("fig3").unwrap().unwrap();
    scenario.runs = runs;
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    let results = job::run_all(&scenario, &pool);
    summary::summarise(&scenario, &results)
}

#[test]
fn fig3_history2_switches_less_and_both_track_the_demand() {
    let summary = fig3(6);
    let variant = |name: &str| summary.variants.iter().find(|v| v.name == name).unwrap();
    let (h1, h2, ratio) = (variant("History1"), variant("History2"), variant("Ratio"));
    eprintln!(
        "fig3, 6 runs: switches History1 {:.1} ± {:.1}, History2 {:.1} ± {:.1}, Ratio {:.1} ± {:.1}",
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
    for v in [h1, h2] {
        for phase in &v.phases {
            let gap = (phase.red_robot_fraction.mean - phase.red_puck_fraction.mean).abs();
            assert!(
                gap < 0.1,
                "{} steps {}-{}: red robots {:.3} vs red pucks {:.3}",
                v.name,
                phase.start,
                phase.end,
                phase.red_robot_fraction.mean,
                phase.red_puck_fraction.mean
            );
        }
        // All forage steadily: every phase forages both colours.
        for phase in &v.phases {
            assert!(phase.foraged_red.mean > 50.0 && phase.foraged_green.mean > 50.0, "{} forages too little", v.name);
        }
    }
}
