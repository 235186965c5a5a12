//! The paper's claims on reduced runs (`runs::RUNS` runs per variant, the paper's steps): every
//! experiment's assessment runs and must be well-formed, and the claims that a prediction (the
//! non-spatial reference of docs/model.md, or how often a robot decides) says the simulator must
//! reproduce are asserted, so that a change that breaks the science fails CI. Every numeric
//! bound comes from the paper, docs/model.md or a prediction; a number that is only descriptive of
//! what we measure is tested by its sign or order, never pinned at its measured value.

use forage::experiment::claims::{self, EXPERIMENTS, Finding};

use crate::runs::{self, builtin};

/// Every experiment of `EXPERIMENTS` is assessed, fig13 against fig3's runs as `forage
/// reproduce` does, and gives well-formed checks: a text, at least one comparison, every margin
/// and standard error a finite number, and the verdict the library's rule gives for those
/// checks. The verdicts themselves are whatever the reduced runs give: they are printed, not
/// pinned.
#[test]
fn every_claim_is_assessed_on_reduced_runs() {
    let reference = builtin("fig3").outcome();
    for e in EXPERIMENTS {
        let a = claims::assess(e.id, &builtin(e.scenario).outcome(), Some(&reference))
            .unwrap_or_else(|err| panic!("{}: {err}", e.id));
        assert!(!a.checks.is_empty(), "{} has no checks", e.id);
        for c in &a.checks {
            assert!(!c.text.is_empty(), "{}: a check without its text", e.id);
            assert!(!c.parts.is_empty(), "{}: `{}` compares nothing", e.id, c.text);
            for p in &c.parts {
                let m = p.margin;
                assert!(m.value.is_finite() && m.se.is_finite() && m.se >= 0.0, "{}: `{}`: {m:?}", e.id, p.what);
            }
            if c.parts.len() > 1 {
                assert!(c.parts.iter().all(|p| !p.what.is_empty()), "{}: `{}` has an unnamed comparison", e.id, c.text);
            }
        }
        assert_eq!(a.verdict, claims::verdict(&a.checks), "{}", e.id);
        let count = |f: Finding| a.checks.iter().filter(|c| c.finding() == f).count();
        eprintln!(
            "{:<12} {:<15} ({} hold, {} fail, {} inconclusive; {} runs)",
            e.id,
            a.verdict.label(),
            count(Finding::Holds),
            count(Finding::Fails),
            count(Finding::Inconclusive),
            runs::RUNS
        );
    }
}

/// The check of experiment `id` whose text starts with `start`.
fn check_of(id: &str, start: &str) -> claims::Check {
    let reference = builtin("fig3").outcome();
    let a = claims::assess(id, &builtin(id).outcome(), Some(&reference)).unwrap();
    a.checks.into_iter().find(|c| c.text.starts_with(start)).unwrap_or_else(|| panic!("{id}: no check `{start}…`"))
}

/// The checks a prediction decides, with the prediction. Where the predicted effect is many
/// times the noise of four runs the check must hold; where it is predicted but small (the last
/// steps of L, the extreme red shares, where every policy switches little) it must at least not
/// fail, which a change of the model that reverses the order would make it do.
///
/// - Switch orderings of History1 and History2: under independent observations (the
///   non-spatial reference, docs/model.md) History2 switches about four times less than
///   History1 at the same L, and a robot's switches per decision fall as L grows; fig3's 20
///   runs put History1's excess at 30 standard errors, so 4 runs put it above 10.
/// - The stochastic policy switches with probability 2p(1 − p) per decision (0.42 at p = 0.3),
///   History2 at a few thousandths: "tens of times" is a factor of about a hundred.
/// - A shorter vision period means more observations, and so more decisions, per step: from
///   period 10 to period 2, five times as many at the same rate of switches per decision.
#[test]
fn the_checks_a_prediction_decides_come_out_as_predicted() {
    let holds = |f: Finding| f == Finding::Holds;
    let does_not_fail = |f: Finding| f != Finding::Fails;
    // What a check's finding must be.
    type Want = dyn Fn(Finding) -> bool;
    let cases: [(&str, &str, &Want); 9] = [
        ("fig3", "History2 switches less than History1", &holds),
        ("fig6", "tens of times the switches", &holds),
        ("fig7", "History1 switches more than History2", &does_not_fail),
        ("fig8", "History1: fewer switches with longer L", &does_not_fail),
        ("fig8", "History2: fewer switches with longer L", &does_not_fail),
        ("fig11", "History1: more switches with more frequent sensing", &holds),
        ("fig11", "History2: more switches with more frequent sensing", &holds),
        ("fig11", "Ratio: more switches with more frequent sensing", &holds),
        ("fig15", "History2 switches least", &holds),
    ];
    for (id, start, want) in cases {
        let c = check_of(id, start);
        assert!(want(c.finding()), "{id}: {} is {:?} — {:?}", c.text, c.finding(), c.deciding());
    }
}

#[test]
fn fig3_history2_switches_least_and_ratio_switches_more_than_history2() {
    let e = builtin("fig3");
    let (h1, h2, ratio) = (e.switches("History1"), e.switches("History2"), e.switches("Ratio"));
    // The paper's ordering (Fig. 3c), and the non-spatial reference (docs/model.md §7.2): History2 switches about four
    // times less than History1 under independent observations.
    assert!(h2 < h1, "History1 {h1} vs History2 {h2}");
    // How far Ratio's switches exceed History1's is an open question (docs/model.md, "The ratio
    // model's history and switching"): the paper says "far more", and no prediction covers Ratio
    // (it estimates from robots seen, which the non-spatial reference has none of), so no bound
    // on the factor is principled. What is predicted is that Ratio, which switches whenever its
    // puck and robot estimates disagree, switches more than History2, whose estimate is a mean of
    // twenty.
    assert!(ratio > h2, "Ratio {ratio} vs History2 {h2}");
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
