//! Statistics over runs: the per-phase and whole-run figures of `summary.json`, each a mean
//! and a standard deviation over the runs of a variant (the paper's error bars).

use serde::Serialize;

use crate::model::measure::{RunResult, StepMeasures};
use crate::model::scenario::{Scenario, Sweep, SweepValue, TaskIdx};

/// A mean and sample standard deviation (n − 1 in the denominator; 0 for a single run).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stat {
    pub mean: f64,
    pub sd: f64,
}

impl Stat {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Stat {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len();
        if n == 0 {
            return Stat { mean: 0.0, sd: 0.0 };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Stat { mean, sd }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseSummary {
    /// The phase covers the steps after `start` up to and including `end`.
    pub start: u64,
    pub end: u64,
    /// The true red share of pucks, averaged over the phase's steps.
    pub red_puck_fraction: Stat,
    /// The red share of robots, averaged over the second half of the phase.
    pub red_robot_fraction: Stat,
    pub foraged_red: Stat,
    pub foraged_green: Stat,
    pub switches_to_red: Stat,
    pub switches_to_green: Stat,
    /// Switches in both directions.
    pub switches: Stat,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TotalSummary {
    pub foraged_red: Stat,
    pub foraged_green: Stat,
    pub switches_to_red: Stat,
    pub switches_to_green: Stat,
    pub switches: Stat,
    pub wandering_steps: Stat,
    pub blocked: Stat,
    pub energy: Stat,
    pub decisions: Stat,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantSummary {
    pub name: String,
    /// For a swept variant: the variant it was made from, and its value of the swept key.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep_value: Option<SweepValue>,
    /// The variant's own number of steps (its schedule may differ from the scenario's).
    pub steps: u64,
    pub phases: Vec<PhaseSummary>,
    pub total: TotalSummary,
}

/// The content of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub seed: u64,
    pub runs: u64,
    pub steps: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<Sweep>,
    pub variants: Vec<VariantSummary>,
}

const RED: usize = TaskIdx::RED.0 as usize;
const GREEN: usize = TaskIdx::GREEN.0 as usize;

/// Summarises `results[variant_idx][run_idx]`.
/// Invariant: one result list per variant, each run holding steps 0..=total.
pub fn summarise(scenario: &Scenario, results: &[Vec<RunResult>]) -> Summary {
    assert_eq!(results.len(), scenario.variants.len(), "one result list per variant");
    let variants = scenario
        .variants
        .iter()
        .zip(results)
        .map(|(variant, runs)| {
            let n_robots = variant.world.robots as f64;
            let phases = variant
                .phase_bounds()
                .into_iter()
                .map(|(start, end)| {
                    let over_runs = |f: &dyn Fn(&[StepMeasures]) -> f64| Stat::of(runs.iter().map(|r| f(&r.steps)));
                    let delta = |f: fn(&StepMeasures) -> u64| {
                        over_runs(&|steps: &[StepMeasures]| {
                            (f(&steps[end as usize]) - f(&steps[start as usize])) as f64
                        })
                    };
                    let second_half = start + (end - start) / 2 + 1;
                    PhaseSummary {
                        start,
                        end,
                        red_puck_fraction: over_runs(&|steps| {
                            mean(&steps[start as usize + 1..=end as usize], |m| m.red_puck_fraction)
                        }),
                        red_robot_fraction: over_runs(&|steps| {
                            mean(&steps[second_half as usize..=end as usize], |m| f64::from(m.red_robots) / n_robots)
                        }),
                        foraged_red: delta(|m| m.foraged[RED]),
                        foraged_green: delta(|m| m.foraged[GREEN]),
                        switches_to_red: delta(|m| m.switches_to[RED]),
                        switches_to_green: delta(|m| m.switches_to[GREEN]),
                        switches: delta(|m| m.switches()),
                    }
                })
                .collect();
            let last = |f: &dyn Fn(&StepMeasures) -> f64| Stat::of(runs.iter().map(|r| f(r.last())));
            let energy = &variant.energy;
            VariantSummary {
                name: variant.name.clone(),
                base: variant.sweep.as_ref().map(|p| p.base.clone()),
                sweep_value: variant.sweep.as_ref().map(|p| p.value.clone()),
                steps: variant.total_steps(),
                phases,
                total: TotalSummary {
                    foraged_red: last(&|m| m.foraged[RED] as f64),
                    foraged_green: last(&|m| m.foraged[GREEN] as f64),
                    switches_to_red: last(&|m| m.switches_to[RED] as f64),
                    switches_to_green: last(&|m| m.switches_to[GREEN] as f64),
                    switches: last(&|m| m.switches() as f64),
                    wandering_steps: last(&|m| m.wandering_steps as f64),
                    blocked: last(&|m| m.blocked as f64),
                    energy: last(&|m| {
                        energy.move_cost * m.moving_steps as f64
                            + energy.grip_cost * m.foraged_total() as f64
                            + energy.switch_cost * m.switches() as f64
                    }),
                    decisions: last(&|m| m.decisions as f64),
                },
            }
        })
        .collect();
    Summary {
        scenario: scenario.name.clone(),
        seed: scenario.seed,
        runs: scenario.runs,
        steps: scenario.total_steps(),
        sweep: scenario.sweep.clone(),
        variants,
    }
}

fn mean(steps: &[StepMeasures], f: impl Fn(&StepMeasures) -> f64) -> f64 {
    if steps.is_empty() {
        return 0.0;
    }
    steps.iter().map(f).sum::<f64>() / steps.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stat_is_mean_and_sample_sd() {
        let s = Stat::of([2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        assert!((s.sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(Stat::of([3.0]), Stat { mean: 3.0, sd: 0.0 });
    }
}
