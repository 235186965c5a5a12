//! Runs that several jobs of one command share. A run is a pure function of its variant's
//! parameters and its seed, so when experiments of `forage reproduce` hold the same variant
//! (fig4 and fig5 are fig3's runs, fig6 and fig9 hold fig3's History1, …) a later one takes
//! the runs an earlier one made instead of running them again. Results are kept only while a
//! later job still wants them.

use std::collections::hash_map::Entry;
use std::collections::{BTreeSet, HashMap};

use forage::experiment::job::{self, Unit};
use forage::{RunResult, Scenario};

/// What makes two runs the same run: the variant's parameters (its name, sweep label and the
/// record of which keys it overrode left out, since they change no result) and the run's seed.
/// Debug formatting writes every float so that it reads back exactly, so equal keys mean equal
/// parameters.
fn run_key(scenario: &Scenario, unit: Unit) -> String {
    let mut variant = scenario.variants[unit.variant_idx].clone();
    variant.name.clear();
    variant.overridden.clear();
    variant.sweep = None;
    format!("{variant:?} seed {}", unit.seed(scenario).0)
}

/// The distinct runs of a job.
fn job_keys(scenario: &Scenario) -> BTreeSet<String> {
    job::units(scenario).into_iter().map(|unit| run_key(scenario, unit)).collect()
}

pub struct SharedRuns {
    /// For each run an earlier job makes, how many later jobs still want it.
    wanted: HashMap<String, usize>,
    /// The wanted runs made so far.
    kept: HashMap<String, RunResult>,
}

impl SharedRuns {
    /// Plans the sharing between `jobs`, to be run in this order.
    pub fn plan<'s>(jobs: impl IntoIterator<Item = &'s Scenario>) -> SharedRuns {
        let mut made = BTreeSet::new();
        let mut wanted = HashMap::new();
        for scenario in jobs {
            for key in job_keys(scenario) {
                if made.contains(&key) {
                    *wanted.entry(key).or_insert(0) += 1;
                } else {
                    made.insert(key);
                }
            }
        }
        SharedRuns { wanted, kept: HashMap::new() }
    }

    /// The result of `unit` of `scenario`, if an earlier job made the same run.
    pub fn get(&self, scenario: &Scenario, unit: Unit) -> Option<RunResult> {
        self.kept.get(&run_key(scenario, unit)).cloned()
    }

    /// Takes the results of a finished job, by variant then run (as `job::by_variant` gives
    /// them): keeps those a later job wants, and lets go of those this job was the last to want.
    pub fn finished(&mut self, scenario: &Scenario, results: &[Vec<RunResult>]) {
        let mut seen = BTreeSet::new();
        for unit in job::units(scenario) {
            let key = run_key(scenario, unit);
            if !seen.insert(key.clone()) {
                continue;
            }
            let Some(left) = self.wanted.get_mut(&key) else { continue };
            match self.kept.entry(key) {
                // This job took the run: one fewer job wants it, and the last lets it go.
                Entry::Occupied(kept) => {
                    *left -= 1;
                    if *left == 0 {
                        self.wanted.remove(kept.key());
                        kept.remove();
                    }
                }
                // This job made the run, which later jobs want.
                Entry::Vacant(slot) => {
                    let run_offset = (unit.run_idx - scenario.first_run) as usize;
                    slot.insert(results[unit.variant_idx][run_offset].clone());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forage::experiment::builtin;

    /// fig3 and fig4 are the same runs: fig4 takes all of fig3's, and nothing is kept after it.
    /// A run of another variant or another seed is not taken.
    #[test]
    fn a_later_job_takes_the_runs_an_earlier_one_made() {
        let mut fig3 = builtin::load("fig3").unwrap().unwrap();
        fig3.runs = 2;
        let mut fig4 = builtin::load("fig4").unwrap().unwrap();
        fig4.runs = 2;
        let mut reseeded = fig4.clone();
        reseeded.seed = 2;
        let mut shared = SharedRuns::plan([&fig3, &fig4, &reseeded]);
        let units = job::units(&fig4);
        assert!(units.iter().all(|&u| shared.get(&fig4, u).is_none()), "nothing is made yet");
        let results: Vec<Vec<RunResult>> = (0..fig3.variants.len())
            .map(|v| {
                (0..2)
                    .map(|r| RunResult {
                        steps: vec![Default::default(); v + 1],
                        robots: vec![Default::default(); r],
                        phases: Vec::new(),
                    })
                    .collect()
            })
            .collect();
        shared.finished(&fig3, &results);
        for &unit in &units {
            let got = shared.get(&fig4, unit).expect("fig4 holds fig3's runs");
            let want = &results[unit.variant_idx][unit.run_idx as usize];
            assert_eq!((got.steps.len(), got.robots.len()), (want.steps.len(), want.robots.len()));
            assert!(shared.get(&reseeded, unit).is_none(), "another seed is another run");
        }
        shared.finished(&fig4, &results);
        assert!(shared.kept.is_empty() && shared.wanted.is_empty(), "fig4 was the last to want them");
    }
}
