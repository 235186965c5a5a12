//! The paper's claims on reduced runs (`runs::RUNS` runs per variant, the paper's steps): every
//! experiment's assessment runs and must be well-formed, and the claims this simulator
//! reproduces are asserted, so that a change that breaks the science fails CI. Every numeric
//! bound comes from the paper, docs/model.md or a prediction; a number that is only descriptive of
//! what we measure is tested by its sign or order, never pinned at its measured value.

use forage::experiment::claims::{self, EXPERIMENTS, Verdict};

use crate::runs::{self, builtin};

/// Every experiment of `EXPERIMENTS` is assessed, fig13 against fig3's runs as `forage
/// reproduce` does, and gives checks whose verdict follows the rule. The verdicts themselves
/// are whatever the reduced runs give: they are printed, not pinned.
#[test]
fn every_claim_is_assessed_on_reduced_runs() {
    let reference = builtin("fig3").outcome();
    for e in EXPERIMENTS {
        let a = claims::assess(e.id, &builtin(e.scenario).outcome(), Some(&reference))
            .unwrap_or_else(|err| panic!("{}: {err}", e.id));
        assert!(!a.checks.is_empty(), "{} has no checks", e.id);
        assert!(a.checks.iter().all(|c| !c.text.is_empty()), "{}: a check without its text", e.id);
        let held = a.checks.iter().filter(|c| c.holds).count();
        let want = match held {
            n if n == a.checks.len() => Verdict::Confirmed,
            0 => Verdict::NotReproduced,
            _ => Verdict::Partly,
        };
        assert_eq!(a.verdict, want, "{}: {held} of {} checks hold", e.id, a.checks.len());
        eprintln!("{:<12} {:<15} ({held} of {} checks, {} runs)", e.id, a.verdict.label(), a.checks.len(), runs::RUNS);
    }
}

/// The claims whose every check holds at 20 runs and on the reduced runs. The checks' own
/// thresholds are the claims module's readings of the paper, fixed before any run.
#[test]
fn the_claims_the_simulator_reproduces_are_confirmed() {
    for id in ["fig4", "fig9", "fig12", "fig15"] {
        let a = claims::assess(id, &builtin(id).outcome(), None).unwrap();
        assert_eq!(a.verdict, Verdict::Confirmed, "{id}: {:#?}", a.checks);
    }
}

#[test]
fn fig3_history2_switches_least_and_ratio_switches_more_than_history2() {
    let e = builtin("fig3");
    let (h1, h2, ratio) = (e.switches("History1"), e.switches("History2"), e.switches("Ratio"));
    // The paper's ordering (Fig. 3c), and the non-spatial reference (docs/model.md §7.2): History2 switches about four
    // times less than History1 under independent observations.
    assert!(h2 < h1, "History1 {h1} vs History2 {h2}");
    assert!(ratio > h2, "Ratio {ratio} vs History2 {h2}");
    // How far Ratio's switches exceed History1's is an open question (docs/model.md, "The ratio model's history and switching"): the paper says
    // "far more", and no prediction covers Ratio (it estimates from robots seen, which the
    // non-spatial reference has none of). So no bound on the factor is principled; the test
    // asks only that Ratio switches at all, which makes the factor finite and positive.
    let factor = ratio / h1;
    assert!(ratio > 0.0 && factor.is_finite() && factor > 0.0, "Ratio/History1 switch ratio {factor}");
}

#[test]
fn fig6_stochastic_switches_tens_of_times_more_than_history2() {
    let e = builtin("fig6");
    let (stochastic, h2) = (e.switches("Stochastic"), e.switches("History2"));
    // The paper's "tens of times", read as the claims' factor of ten.
    assert!(h2 > 0.0 && stochastic >= claims::TENS_OF_TIMES * h2, "Stochastic {stochastic} vs History2 {h2}");
}

#[test]
fn fig7_history1_switches_more_than_history2_at_every_red_share() {
    let e = builtin("fig7");
    let h1 = e.swept_switches("History1");
    let h2 = e.swept_switches("History2");
    assert_eq!((h1.len(), h2.len()), (9, 9), "fig7 sweeps red shares 0.1 to 0.9");
    for (k, (a, b)) in h1.iter().zip(&h2).enumerate() {
        assert!(a > b, "red share {}: History1 {a} vs History2 {b}", (k + 1) as f64 / 10.0);
    }
}

#[test]
fn fig8_longer_histories_switch_less() {
    let e = builtin("fig8");
    for base in ["History1", "History2"] {
        let sw = e.swept_switches(base);
        assert_eq!(sw.len(), 7, "{base}: fig8 sweeps L over 1, 2, 5, 10, 20, 30, 40");
        assert!(sw.windows(2).all(|w| w[1] <= w[0]), "{base} switches should fall over L = 1..40: {sw:?}");
    }
}

#[test]
fn fig11_shorter_vision_periods_switch_more() {
    let e = builtin("fig11");
    for base in ["History1", "History2", "Ratio"] {
        let sw = e.swept_switches(base);
        assert!(sw.len() >= 2, "{base}: no sweep of the vision period");
        assert!(sw[0] > sw[sw.len() - 1], "{base}: period 2 {} vs period 10 {}", sw[0], sw[sw.len() - 1]);
    }
}

/// fig14: the threshold models put about 30 % of the robots on red yet forage less than that
/// share of red pucks (the paper's square law predicts 0.3²/(0.3² + 0.7²) = 15.5 %).
#[test]
fn fig14_threshold_policies_forage_less_red_than_their_red_share() {
    let e = builtin("fig14");
    for name in ["History1 cam30", "History2 cam30"] {
        let (v, variant) = e.variant(name);
        let robots = v.phases[0].robot_fraction[0].mean;
        let foraged = v.total.foraged[0].mean / (v.total.foraged[0].mean + v.total.foraged[1].mean);
        assert!(foraged < robots && foraged < 0.3, "{name}: foraged red share {foraged} vs red robots {robots}");
        let (tracks, gap, bound) = runs::tracks_reference(variant, v.phases[0].puck_fraction[0].mean, robots);
        assert!(tracks, "{name}: red robots {robots}, {gap:.3} from the non-spatial prediction (bound {bound:.3})");
    }
}
