//! Reduced runs of the built-in experiments, shared by the tests of the paper's claims: each
//! built-in runs once per test binary (the first test that needs it runs it, the others wait
//! for it), so that fig3's runs serve fig3's claim, fig13's reference and the fidelity checks.
//! Also the non-spatial reference (docs/model.md §7.2) that bounds are derived from.

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

use forage::experiment::claims::Outcome;
use forage::experiment::nonspatial::{self, NonSpatial, NonSpatialStats};
use forage::experiment::summary::{self, Summary, VariantSummary};
use forage::experiment::{builtin, job};
use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::{RunResult, Scenario, Variant};

/// Runs per variant: the paper's steps, a fifth of its 20 runs, so that every claim runs in CI.
pub const RUNS: u64 = 4;

/// A built-in run to the end with `RUNS` runs per variant.
pub struct Experiment {
    pub scenario: Scenario,
    pub summary: Summary,
    pub results: Vec<Vec<RunResult>>,
}

impl Experiment {
    fn run(name: &str) -> Experiment {
        let mut scenario = builtin::load(name).unwrap_or_else(|| panic!("no built-in {name}")).unwrap();
        scenario.runs = RUNS;
        let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
        let results = job::run_all(&scenario, &pool);
        let summary = summary::summarise(&scenario, &results);
        Experiment { scenario, summary, results }
    }

    pub fn outcome(&self) -> Outcome<'_> {
        Outcome { scenario: &self.scenario, summary: &self.summary, results: &self.results }
    }

    /// The summary and the scenario variant named `name`.
    pub fn variant(&self, name: &str) -> (&VariantSummary, &Variant) {
        let idx =
            self.summary.variants.iter().position(|v| v.name == name).unwrap_or_else(|| panic!("no variant {name}"));
        (&self.summary.variants[idx], &self.scenario.variants[idx])
    }

    pub fn switches(&self, name: &str) -> f64 {
        self.variant(name).0.total.switches.mean
    }

    /// The swept variants of `base`, in sweep order, as their switch counts.
    pub fn swept_switches(&self, base: &str) -> Vec<f64> {
        self.summary
            .variants
            .iter()
            .filter(|v| v.base.as_deref() == Some(base))
            .map(|v| v.total.switches.mean)
            .collect()
    }
}

/// Built-in `name` with `RUNS` runs per variant, run on first use.
pub fn builtin(name: &str) -> &'static Experiment {
    static CACHE: OnceLock<Mutex<HashMap<String, &'static OnceLock<Experiment>>>> = OnceLock::new();
    // One cell per built-in, so that tests wanting different built-ins run them in parallel
    // and only tests wanting the same one wait for each other.
    let cell: &'static OnceLock<Experiment> = {
        let mut cells = CACHE.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
        cells.entry(name.to_string()).or_insert_with(|| Box::leak(Box::new(OnceLock::new())))
    };
    cell.get_or_init(|| Experiment::run(name))
}

/// The non-spatial reference (docs/model.md §7.2) for `variant`'s decision logic at puck share
/// `red_fraction`: the same policy, history length, thresholds and swarm size, with every
/// observation an independent draw. Long enough (20,000 observations per robot) that its mean
/// is known to a few thousandths, as the library's own tests of it check.
pub fn reference(variant: &Variant, red_fraction: f64) -> NonSpatialStats {
    let settings = NonSpatial {
        n_robots: variant.world.robots,
        history_length: variant.history_length,
        thresholds: variant.thresholds,
        rule: variant.rule,
        shares: vec![red_fraction, 1.0 - red_fraction],
        warmup: 200,
        observations: 20_000,
    };
    nonspatial::run(&settings, &BuiltinPolicy::for_variant(variant), RunSeed(1))
}

/// Whether the arena's mean red-robot share `share` at puck share `red_fraction` is as close
/// to the non-spatial prediction as one swarm's share strays from it under the decision logic
/// alone (the prediction's sd, docs/model.md §7.2: about 0.054 at p = 0.3). That spread is one run's
/// snapshot noise; `share` is a mean over runs and steps, so without spatial effects it would
/// lie far closer, and a larger gap is an effect of the arena bigger than a run's own noise,
/// which the paper's "matches the puck ratio" excludes. Returns the gap and the bound.
pub fn tracks_reference(variant: &Variant, red_fraction: f64, share: f64) -> (bool, f64, f64) {
    let predicted = reference(variant, red_fraction);
    let gap = (share - predicted.red_share_mean()).abs();
    (gap < predicted.red_share_sd(), gap, predicted.red_share_sd())
}
