//! The paper's claims that our simulator confirms, asserted on reduced runs (fewer runs per
//! variant, the paper's steps), so that a change that breaks the science fails CI. The claim
//! it does not reproduce in the paper's form (Ratio ≫ History1) is pinned at what we measure.

use forage::experiment::claims::{self, Outcome, Verdict};
use forage::experiment::summary::{self, Summary, VariantSummary};
use forage::experiment::{builtin, job};
use forage::{RunResult, Scenario};

struct Experiment {
    scenario: Scenario,
    summary: Summary,
    results: Vec<Vec<RunResult>>,
}

impl Experiment {
    /// Built-in `name` with `runs` runs per variant.
    fn run(name: &str, runs: u64) -> Experiment {
        let mut scenario = builtin::load(name).unwrap().unwrap();
        scenario.runs = runs;
        let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
        let results = job::run_all(&scenario, &pool);
        let summary = summary::summarise(&scenario, &results);
        Experiment { scenario, summary, results }
    }

    fn outcome(&self) -> Outcome<'_> {
        Outcome { scenario: &self.scenario, summary: &self.summary, results: &self.results }
    }

    fn variant(&self, name: &str) -> &VariantSummary {
        self.summary.variants.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variant {name}"))
    }

    fn switches(&self, name: &str) -> f64 {
        self.variant(name).total.switches.mean
    }

    /// The swept variants of `base`, in sweep order, as their switch counts.
    fn swept_switches(&self, base: &str) -> Vec<f64> {
        self.summary
            .variants
            .iter()
            .filter(|v| v.base.as_deref() == Some(base))
            .map(|v| v.total.switches.mean)
            .collect()
    }
}

fn assert_decreasing(values: &[f64], what: &str) {
    assert!(values.windows(2).all(|w| w[1] <= w[0]), "{what} should fall: {values:?}");
}

#[test]
fn fig3_history1_switches_more_than_history2_and_ratio_is_about_twice_history1() {
    let e = Experiment::run("fig3", 4);
    let (h1, h2, ratio) = (e.switches("History1"), e.switches("History2"), e.switches("Ratio"));
    assert!(h1 > h2, "History1 {h1} vs History2 {h2}");
    // Not the paper's "Ratio ≫ History1": what this simulator measures (2.1× over 20 runs),
    // pinned so that a change to the model that moves it shows up here.
    let factor = ratio / h1;
    assert!((1.6..2.7).contains(&factor), "Ratio/History1 switch ratio {factor} moved from the measured 2.1");
}

#[test]
fn fig4_low_thresholds_specialise_in_red_and_ratio_robots_are_alike() {
    let e = Experiment::run("fig4", 4);
    let a = claims::assess("fig4", &e.outcome(), None).unwrap();
    assert_eq!(a.verdict, Verdict::Confirmed, "{:#?}", a.checks);
}

#[test]
fn fig6_stochastic_switches_at_least_ten_times_history2() {
    let e = Experiment::run("fig6", 3);
    let (stochastic, h2) = (e.switches("Stochastic"), e.switches("History2"));
    assert!(stochastic >= 10.0 * h2, "Stochastic {stochastic} vs History2 {h2}");
}

#[test]
fn fig7_history1_switches_more_than_history2_at_every_red_share() {
    let e = Experiment::run("fig7", 3);
    let h1 = e.swept_switches("History1");
    let h2 = e.swept_switches("History2");
    assert_eq!(h1.len(), 9);
    for (k, (a, b)) in h1.iter().zip(&h2).enumerate() {
        assert!(a > b, "red share {}: History1 {a} vs History2 {b}", (k + 1) as f64 / 10.0);
    }
}

#[test]
fn fig8_longer_histories_switch_less() {
    let e = Experiment::run("fig8", 3);
    assert_decreasing(&e.swept_switches("History1"), "History1 switches over L = 1..40");
    assert_decreasing(&e.swept_switches("History2"), "History2 switches over L = 1..40");
}

#[test]
fn fig9_history2_l10_switches_less_than_history1_l20() {
    let e = Experiment::run("fig9", 4);
    let a = claims::assess("fig9", &e.outcome(), None).unwrap();
    assert_eq!(a.verdict, Verdict::Confirmed, "{:#?}", a.checks);
}

#[test]
fn fig11_shorter_vision_periods_switch_more() {
    let e = Experiment::run("fig11", 3);
    for base in ["History1", "History2", "Ratio"] {
        let sw = e.swept_switches(base);
        assert!(sw[0] > sw[sw.len() - 1], "{base}: period 2 {} vs period 10 {}", sw[0], sw[sw.len() - 1]);
    }
}

#[test]
fn fig12_both_colours_foraged_and_thresholds_switch_less() {
    let e = Experiment::run("fig12", 4);
    let a = claims::assess("fig12", &e.outcome(), None).unwrap();
    assert_eq!(a.verdict, Verdict::Confirmed, "{:#?}", a.checks);
}

#[test]
fn fig14_threshold_policies_forage_less_red_than_their_red_share() {
    let e = Experiment::run("fig14", 3);
    for name in ["History1 cam30", "History2 cam30"] {
        let v = e.variant(name);
        let robots = v.phases[0].red_robot_fraction.mean;
        let foraged = v.total.foraged_red.mean / (v.total.foraged_red.mean + v.total.foraged_green.mean);
        assert!(foraged < robots && foraged < 0.3, "{name}: foraged red share {foraged} vs red robots {robots}");
        assert!((robots - 0.3).abs() < 0.05, "{name}: red robots {robots}");
    }
}

#[test]
fn fig15_history2_still_switches_least_with_pucks_as_obstacles() {
    let e = Experiment::run("fig15", 3);
    let a = claims::assess("fig15", &e.outcome(), None).unwrap();
    assert_eq!(a.verdict, Verdict::Confirmed, "{:#?}", a.checks);
}
