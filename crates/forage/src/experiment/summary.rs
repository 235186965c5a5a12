//! Statistics over runs: the per-phase and whole-run figures of `summary.json`, each a mean
//! over the runs of a variant with its standard deviation (the paper's error bars), its
//! standard error and a 95 % confidence interval from Student's t.

use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;

use crate::experiment::recovery;
use crate::math::{self, powi};
use crate::model::dol;
use crate::model::measure::{RunResult, StepMeasures};
use crate::model::scenario::{MAX_TASKS, Scenario, Sweep, SweepValue};

/// A measure over runs: the mean, the sample standard deviation (n − 1 in the denominator;
/// 0 for a single run), the standard error of the mean (sd / √n), and the 95 % confidence
/// interval of the mean, mean ± t(0.975, n − 1) × se (`null` for fewer than two runs, where
/// it is not defined).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stat {
    /// The mean over runs.
    pub mean: f64,
    /// The sample standard deviation over runs (0 for a single run): the paper's error bars.
    pub sd: f64,
    /// The standard error of the mean, sd / √n.
    pub se: f64,
    /// The 95 % confidence interval of the mean, `[low, high]`; `None` (`null`) for fewer than
    /// two runs.
    pub ci95: Option<[f64; 2]>,
}

impl Stat {
    /// The statistics of `values` (all zero, with no interval, for none).
    pub fn of(values: impl IntoIterator<Item = f64>) -> Stat {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len();
        if n == 0 {
            return Stat { mean: 0.0, sd: 0.0, se: 0.0, ci95: None };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Stat::from_moments(mean, sd, n)
    }

    /// The statistics of `n` values with this mean and sample standard deviation.
    pub fn from_moments(mean: f64, sd: f64, n: usize) -> Stat {
        let se = if n > 0 { sd / (n as f64).sqrt() } else { 0.0 };
        let ci95 = (n > 1).then(|| {
            let half = t_975(n as u64 - 1) * se;
            [mean - half, mean + half]
        });
        Stat { mean, sd, se, ci95 }
    }

    /// Half the width of the 95 % interval (0 when it is not defined).
    pub fn ci95_half(&self) -> f64 {
        self.ci95.map_or(0.0, |[lo, hi]| (hi - lo) / 2.0)
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom (df ≥ 1): the factor of a
/// two-sided 95 % interval. Exact up to bisection for df ≤ 1000 (by the closed form of the t
/// distribution for whole df, Abramowitz & Stegun 26.7.3–4); above, the Cornish–Fisher
/// expansion around the normal quantile, whose error there is below 10⁻⁹.
pub fn t_975(df: u64) -> f64 {
    assert!(df >= 1, "a t quantile needs at least one degree of freedom");
    // The bisection costs about a million instructions and every `Stat` with n > 1 asks for
    // one (a figure's mean curve asks once per step and measure), so the quantile of each df up
    // to `T_CACHED` is computed once per process and kept: the same bits, since it is a pure
    // function of df (0 bits mean "not yet computed": no quantile is +0.0).
    let Some(slot) = T_975_CACHE.get(df as usize) else { return t_975_computed(df) };
    let cached = slot.load(Ordering::Relaxed);
    if cached != 0 {
        return f64::from_bits(cached);
    }
    let t = t_975_computed(df);
    slot.store(t.to_bits(), Ordering::Relaxed);
    t
}

/// The degrees of freedom whose quantiles `t_975` keeps once computed.
const T_CACHED: usize = 128;

static T_975_CACHE: [AtomicU64; T_CACHED] = [const { AtomicU64::new(0) }; T_CACHED];

/// `t_975` computed afresh.
fn t_975_computed(df: u64) -> f64 {
    if df > 1000 {
        let z = 1.959_963_984_540_054_f64;
        let v = df as f64;
        let g1 = (powi(z, 3) + z) / 4.0;
        let g2 = (5.0 * powi(z, 5) + 16.0 * powi(z, 3) + 3.0 * z) / 96.0;
        let g3 = (3.0 * powi(z, 7) + 19.0 * powi(z, 5) + 17.0 * powi(z, 3) - 15.0 * z) / 384.0;
        return z + g1 / v + g2 / (v * v) + g3 / (v * v * v);
    }
    // P(|T| < t) rises from 0 to 1 with t; find where it is 0.95.
    let (mut lo, mut hi) = (0.0f64, 1000.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_central_probability(mid, df) < 0.95 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// P(|T| < t) for Student's t with whole `df` (Abramowitz & Stegun 26.7.3 and 26.7.4).
fn t_central_probability(t: f64, df: u64) -> f64 {
    let theta = math::atan(t / (df as f64).sqrt());
    let (sin, cos) = math::sin_cos(theta);
    let c2 = cos * cos;
    if df % 2 == 1 {
        // (2/π)(θ + sin θ cos θ (1 + 2/3 cos²θ + … + (2·4…(df−3))/(3·5…(df−2)) cos^(df−3) θ))
        let mut term = 1.0;
        let mut sum = if df > 1 { 1.0 } else { 0.0 };
        let mut k = 2u64;
        while k + 1 < df {
            term *= k as f64 / (k + 1) as f64 * c2;
            sum += term;
            k += 2;
        }
        2.0 / std::f64::consts::PI * (theta + sin * cos * sum)
    } else {
        // sin θ (1 + 1/2 cos²θ + … + (1·3…(df−3))/(2·4…(df−2)) cos^(df−2) θ)
        let mut term = 1.0;
        let mut sum = 1.0;
        let mut k = 1u64;
        while k + 1 < df {
            term *= k as f64 / (k + 1) as f64 * c2;
            sum += term;
            k += 2;
        }
        sin * sum
    }
}

/// One phase of a variant's runs. Per-task values are one per task, in task order; `summary.json`
/// names them after their task (`foraged_<task>`, …), the first task's robot and puck fractions
/// first and the others' after `switches`, as the CSV columns are laid out.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseSummary {
    /// The task names, for the field names.
    pub tasks: Vec<String>,
    /// The phase covers the steps after `start`…
    pub start: u64,
    /// …up to and including `end`.
    pub end: u64,
    /// The true share of each task's pucks, averaged over the phase's steps.
    pub puck_fraction: Vec<Stat>,
    /// The share of robots on each task, averaged over the second half of the phase.
    pub robot_fraction: Vec<Stat>,
    /// The pucks of each task gripped within the phase.
    pub foraged: Vec<Stat>,
    /// The switches to each task within the phase.
    pub switches_to: Vec<Stat>,
    /// Switches to any task.
    pub switches: Stat,
    /// The error of the allocation over the phase's second half, the mean over tasks of
    /// |robot share − puck share|: taken at every step and averaged (`allocation_error`), and
    /// of the half's mean shares (`allocation_error_of_means`).
    pub allocation_error: Stat,
    /// The error of the allocation of the half's mean shares (see `allocation_error`): a rule
    /// that draws at random is worst by the other and best by this one.
    pub allocation_error_of_means: Stat,
    /// The division-of-labour indices of the phase (`model::dol`), from the robot-steps,
    /// decisions and switches within it: Gorelick et al.'s robots → tasks, tasks → robots and
    /// symmetric, and Gautrais et al.'s F.
    pub dol_robots_to_tasks: Stat,
    /// See `dol_robots_to_tasks`.
    pub dol_tasks_to_robots: Stat,
    /// See `dol_robots_to_tasks`.
    pub dol_symmetric: Stat,
    /// See `dol_robots_to_tasks`.
    pub specialisation_f: Stat,
}

impl Serialize for PhaseSummary {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let t = &self.tasks;
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("start", &self.start)?;
        map.serialize_entry("end", &self.end)?;
        map.serialize_entry(&format!("{}_puck_fraction", t[0]), &self.puck_fraction[0])?;
        map.serialize_entry(&format!("{}_robot_fraction", t[0]), &self.robot_fraction[0])?;
        for (name, stat) in t.iter().zip(&self.foraged) {
            map.serialize_entry(&format!("foraged_{name}"), stat)?;
        }
        for (name, stat) in t.iter().zip(&self.switches_to) {
            map.serialize_entry(&format!("switches_to_{name}"), stat)?;
        }
        map.serialize_entry("switches", &self.switches)?;
        for (name, stat) in t.iter().zip(&self.puck_fraction).skip(1) {
            map.serialize_entry(&format!("{name}_puck_fraction"), stat)?;
        }
        for (name, stat) in t.iter().zip(&self.robot_fraction).skip(1) {
            map.serialize_entry(&format!("{name}_robot_fraction"), stat)?;
        }
        map.serialize_entry("allocation_error", &self.allocation_error)?;
        map.serialize_entry("allocation_error_of_means", &self.allocation_error_of_means)?;
        map.serialize_entry("dol_robots_to_tasks", &self.dol_robots_to_tasks)?;
        map.serialize_entry("dol_tasks_to_robots", &self.dol_tasks_to_robots)?;
        map.serialize_entry("dol_symmetric", &self.dol_symmetric)?;
        map.serialize_entry("specialisation_f", &self.specialisation_f)?;
        map.end()
    }
}

/// A variant's whole runs, each value taken at the last step; per-task values as in
/// [`PhaseSummary`].
#[derive(Clone, Debug, PartialEq)]
pub struct TotalSummary {
    /// The task names, for the field names.
    pub tasks: Vec<String>,
    /// The pucks of each task gripped in the run.
    pub foraged: Vec<Stat>,
    /// The switches to each task in the run.
    pub switches_to: Vec<Stat>,
    /// Switches to any task.
    pub switches: Stat,
    /// Robot-steps spent wandering.
    pub wandering_steps: Stat,
    /// Moves shortened or refused by a collision.
    pub blocked: Stat,
    /// The run's energy (docs/model.md §6): move cost × moving steps + grip cost × grips +
    /// switch cost × switches.
    pub energy: Stat,
    /// Policy evaluations, one per observation.
    pub decisions: Stat,
    /// The division-of-labour indices of the whole run (`model::dol`): Gorelick et al.'s
    /// robots → tasks, tasks → robots and symmetric, and Gautrais et al.'s F.
    pub dol_robots_to_tasks: Stat,
    /// See `dol_robots_to_tasks`.
    pub dol_tasks_to_robots: Stat,
    /// See `dol_robots_to_tasks`.
    pub dol_symmetric: Stat,
    /// See `dol_robots_to_tasks`.
    pub specialisation_f: Stat,
}

impl Serialize for TotalSummary {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(None)?;
        for (name, stat) in self.tasks.iter().zip(&self.foraged) {
            map.serialize_entry(&format!("foraged_{name}"), stat)?;
        }
        for (name, stat) in self.tasks.iter().zip(&self.switches_to) {
            map.serialize_entry(&format!("switches_to_{name}"), stat)?;
        }
        map.serialize_entry("switches", &self.switches)?;
        map.serialize_entry("wandering_steps", &self.wandering_steps)?;
        map.serialize_entry("blocked", &self.blocked)?;
        map.serialize_entry("energy", &self.energy)?;
        map.serialize_entry("decisions", &self.decisions)?;
        map.serialize_entry("dol_robots_to_tasks", &self.dol_robots_to_tasks)?;
        map.serialize_entry("dol_tasks_to_robots", &self.dol_tasks_to_robots)?;
        map.serialize_entry("dol_symmetric", &self.dol_symmetric)?;
        map.serialize_entry("specialisation_f", &self.specialisation_f)?;
        map.end()
    }
}

/// One variant's figures over its runs: per phase, and over the whole run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantSummary {
    /// The variant's name.
    pub name: String,
    /// In a swept scenario: the variant this one was made from (itself, when no sweep applies
    /// to it); absent without sweeps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// In a swept scenario: the variant's value of the first sweep (absent when that sweep does
    /// not apply to it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep_value: Option<SweepValue>,
    /// For a swept variant of a grid (two sweeps or more): its value of every sweep that
    /// applies to it, by the sweep's key, in the order of the sweeps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep_values: Option<SweepValues>,
    /// The variant's own number of steps (its schedule may differ from the scenario's).
    pub steps: u64,
    /// Each phase of the variant's schedule, in order.
    pub phases: Vec<PhaseSummary>,
    /// The whole run.
    pub total: TotalSummary,
    /// Each of the variant's events, in order, and how the runs recovered from it; absent for a
    /// variant without events.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<EventSummary>,
}

/// One event of a variant over its runs (`experiment::recovery`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventSummary {
    /// The steps run before it.
    pub step: u64,
    /// `remove`, `fail`, `add` or `restore`.
    pub kind: &'static str,
    /// The allocation error over the 200 steps before it.
    pub allocation_error_before: Stat,
    /// The steps to recover, over the runs that recovered before the next event or the end.
    pub recovery_steps: Stat,
    /// The runs that did not.
    pub not_recovered: u64,
}

/// The content of `summary.json` ([`to_json`] writes it), made by [`summarise`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// The job's seed.
    pub seed: u64,
    /// Runs per variant.
    pub runs: u64,
    /// The first run's index (`first_run`), written only when it is not 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub first_run: u64,
    /// The length of the scenario's schedule (a variant's own is its `steps`).
    pub steps: u64,
    /// The first sweep, in a swept scenario.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<Sweep>,
    /// For a grid (two sweeps or more): every sweep, outermost first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweeps: Option<Vec<Sweep>>,
    /// Every variant, in job order.
    pub variants: Vec<VariantSummary>,
}

/// A variant's value of each sweep of a grid that applies to it: a JSON object from the
/// sweep's key to the value, in the order of the sweeps.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepValues(pub Vec<(String, SweepValue)>);

impl Serialize for SweepValues {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_map(self.0.iter().map(|(key, value)| (key, value)))
    }
}

/// Summarises `results[variant_idx][run_idx]`.
/// Invariant: one result list per variant, each run holding steps 0..=total.
pub fn summarise(scenario: &Scenario, results: &[Vec<RunResult>]) -> Summary {
    assert_eq!(results.len(), scenario.variants.len(), "one result list per variant");
    let grid = scenario.sweeps.len() > 1;
    let tasks: Vec<String> = scenario.tasks.iter().map(|t| t.name.clone()).collect();
    let n_tasks = tasks.len();
    let variants = scenario
        .variants
        .iter()
        .zip(results)
        .map(|(variant, runs)| {
            // Invariant: a run result holds every phase's indices.
            assert!(runs.iter().all(|r| r.phases.len() == variant.phases.len()), "a run without its phases");
            let phases = variant
                .phase_bounds()
                .into_iter()
                .enumerate()
                .map(|(phase_idx, (start, end))| {
                    let dol =
                        |f: fn(&dol::Indices) -> f64| Stat::of(runs.iter().map(|r| f(&r.phases[phase_idx].indices)));
                    let delta = |f: &dyn Fn(&StepMeasures) -> u64| {
                        Stat::of(runs.iter().map(|r| (f(&r.steps[end as usize]) - f(&r.steps[start as usize])) as f64))
                    };
                    let shares: Vec<PhaseShares> = runs
                        .iter()
                        .map(|r| phase_shares(&r.steps, variant.world.robots, n_tasks, start, end))
                        .collect();
                    let per_task = |f: &dyn Fn(&PhaseShares, usize) -> f64| -> Vec<Stat> {
                        (0..n_tasks).map(|t| Stat::of(shares.iter().map(|s| f(s, t)))).collect()
                    };
                    PhaseSummary {
                        tasks: tasks.clone(),
                        start,
                        end,
                        puck_fraction: per_task(&|s, t| s.puck[t]),
                        robot_fraction: per_task(&|s, t| s.robot[t]),
                        foraged: (0..n_tasks).map(|t| delta(&|m| m.foraged[t])).collect(),
                        switches_to: (0..n_tasks).map(|t| delta(&|m| m.switches_to[t])).collect(),
                        switches: delta(&|m| m.switches()),
                        allocation_error: Stat::of(shares.iter().map(|s| s.error_per_step)),
                        allocation_error_of_means: Stat::of(shares.iter().map(|s| s.error_of_means)),
                        dol_robots_to_tasks: dol(|i| i.robots_to_tasks),
                        dol_tasks_to_robots: dol(|i| i.tasks_to_robots),
                        dol_symmetric: dol(|i| i.symmetric),
                        specialisation_f: dol(|i| i.specialisation_f),
                    }
                })
                .collect();
            let last = |f: &dyn Fn(&StepMeasures) -> f64| Stat::of(runs.iter().map(|r| f(r.last())));
            let indices: Vec<dol::Indices> = runs.iter().map(|r| dol::of_run(&r.robots, n_tasks)).collect();
            let dol = |f: fn(&dol::Indices) -> f64| Stat::of(indices.iter().map(f));
            let total_steps = variant.total_steps();
            let events = variant
                .events
                .iter()
                .enumerate()
                .map(|(idx, event)| {
                    // Events of one step recover together, until the next step with an event.
                    let until =
                        variant.events[idx..].iter().map(|e| e.step).find(|&s| s > event.step).unwrap_or(total_steps);
                    let n_robots = variant.world.robots;
                    let recoveries: Vec<recovery::Recovery> = runs
                        .iter()
                        .map(|r| recovery::recovery(&r.steps, n_robots, n_tasks, event.step, until))
                        .collect();
                    EventSummary {
                        step: event.step,
                        kind: event.kind.key(),
                        allocation_error_before: Stat::of(recoveries.iter().map(|r| r.error_before)),
                        recovery_steps: Stat::of(recoveries.iter().filter_map(|r| r.recovery_steps.map(|d| d as f64))),
                        not_recovered: recoveries.iter().filter(|r| r.recovery_steps.is_none()).count() as u64,
                    }
                })
                .collect();
            let energy = &variant.energy;
            VariantSummary {
                name: variant.name.clone(),
                // In a swept scenario a variant that no sweep applies to is its own base.
                base: match &variant.sweep {
                    Some(point) => Some(point.base.clone()),
                    None => (!scenario.sweeps.is_empty()).then(|| variant.name.clone()),
                },
                sweep_value: variant.sweep.as_ref().and_then(|p| p.value_of(0)).cloned(),
                sweep_values: variant.sweep.as_ref().filter(|_| grid).map(|p| {
                    SweepValues(
                        p.coords.iter().map(|c| (scenario.sweeps[c.sweep].key.clone(), c.value.clone())).collect(),
                    )
                }),
                steps: variant.total_steps(),
                phases,
                total: TotalSummary {
                    tasks: tasks.clone(),
                    foraged: (0..n_tasks).map(|t| last(&|m| m.foraged[t] as f64)).collect(),
                    switches_to: (0..n_tasks).map(|t| last(&|m| m.switches_to[t] as f64)).collect(),
                    switches: last(&|m| m.switches() as f64),
                    wandering_steps: last(&|m| m.wandering_steps as f64),
                    blocked: last(&|m| m.blocked as f64),
                    energy: last(&|m| {
                        energy.move_cost * m.moving_steps as f64
                            + energy.grip_cost * m.foraged_total() as f64
                            + energy.switch_cost * m.switches() as f64
                    }),
                    decisions: last(&|m| m.decisions as f64),
                    dol_robots_to_tasks: dol(|i| i.robots_to_tasks),
                    dol_tasks_to_robots: dol(|i| i.tasks_to_robots),
                    dol_symmetric: dol(|i| i.symmetric),
                    specialisation_f: dol(|i| i.specialisation_f),
                },
                events,
            }
        })
        .collect();
    Summary {
        scenario: scenario.name.clone(),
        seed: scenario.seed,
        runs: scenario.runs,
        first_run: scenario.first_run,
        steps: scenario.total_steps(),
        sweep: scenario.sweeps.first().cloned(),
        sweeps: grid.then(|| scenario.sweeps.clone()),
        variants,
    }
}

/// The text of `summary.json`: `summary` as pretty-printed JSON (two-space indents, keys in
/// the order of the structures above, numbers in the shortest form that reads back to the same
/// bits) and a final line break. Every shell writes these bytes, so the CLI's file and Python's
/// `Result.summary_json` are the same.
pub fn to_json(summary: &Summary) -> String {
    // Invariant: a summary is plain data (strings, numbers, lists, maps with string keys), which
    // serde_json always writes; a non-finite number would be written as `null`, not fail.
    let mut text = serde_json::to_string_pretty(summary).expect("a summary serialises");
    text.push('\n');
    text
}

/// A run's shares of one phase, the steps after `start` up to `end`, as `summary.json` gives
/// them: each task's robot share averaged over the phase's second half (once it has settled),
/// its puck share averaged over the whole phase, and the allocation's error over the second
/// half, per step and of the half's means.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseShares {
    /// Each task's share of the robots, averaged over the phase's second half.
    pub robot: [f64; MAX_TASKS],
    /// Each task's share of the pucks, averaged over the whole phase.
    pub puck: [f64; MAX_TASKS],
    /// The mean over tasks of |robot share − puck share| at each step of the second half,
    /// averaged over those steps.
    pub error_per_step: f64,
    /// The same error of the second half's mean shares.
    pub error_of_means: f64,
}

impl PhaseShares {
    /// The red (task 0) robot share.
    pub fn red_robot(&self) -> f64 {
        self.robot[0]
    }

    /// The red (task 0) puck share.
    pub fn red_puck(&self) -> f64 {
        self.puck[0]
    }
}

/// The [`PhaseShares`] of the phase (`start`, `end`] of a run with these `steps`, `n_robots`
/// and `n_tasks`. Robot shares are of the robots active at each step ([`robot_share`]), which
/// are `n_robots` throughout a run without events.
pub fn phase_shares(steps: &[StepMeasures], n_robots: usize, n_tasks: usize, start: u64, end: u64) -> PhaseShares {
    let second_half = &steps[(start + (end - start) / 2 + 1) as usize..=end as usize];
    let phase = &steps[start as usize + 1..=end as usize];
    let robot_share = |m: &StepMeasures, t: usize| robot_share(m, t, n_robots);
    let robot: [f64; MAX_TASKS] = std::array::from_fn(|t| mean(second_half, |m| robot_share(m, t)));
    let puck: [f64; MAX_TASKS] = std::array::from_fn(|t| mean(phase, |m| m.puck_share[t]));
    let error = |robot_share: &dyn Fn(usize) -> f64, puck_share: &dyn Fn(usize) -> f64| {
        (0..n_tasks).map(|t| (robot_share(t) - puck_share(t)).abs()).sum::<f64>() / n_tasks as f64
    };
    let error_per_step = mean(second_half, |m| error(&|t| robot_share(m, t), &|t| m.puck_share[t]));
    let half_puck: [f64; MAX_TASKS] = std::array::from_fn(|t| mean(second_half, |m| m.puck_share[t]));
    let error_of_means = error(&|t| robot[t], &|t| half_puck[t]);
    PhaseShares { robot, puck, error_per_step, error_of_means }
}

pub use crate::model::measure::robot_share;

fn is_zero(value: &u64) -> bool {
    *value == 0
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
    use crate::model::measure::{self, RobotTally};

    /// The bytes of `summary.json` for a job of two identical runs of two steps, written out:
    /// two-space indents, the keys in their order (the first task's fractions first, the other
    /// task's after `switches`), counts and shares in serde_json's shortest form, `ci95` as a
    /// pair (null only for a single run), and a final line break.
    #[test]
    fn summary_json_is_written_byte_for_byte_as_always() {
        let text = "name = \"tiny\"\nruns = 2\nseed = 5\n[world]\nrobots = 4\npucks = 4\n\
                    [[phase]]\nsteps = 2\nred_fraction = 0.5\n[[variant]]\nname = \"F\"\npolicy = \"fixed\"\n";
        let scenario = crate::config::parse(text, "tiny").unwrap();
        let at = |step: u64, red_robots: u32, foraged: [u64; 2], to_red: u64| {
            let mut m = StepMeasures { step, wandering_steps: step, moving_steps: 2 * step, ..StepMeasures::default() };
            m.task_robots[..2].copy_from_slice(&[red_robots, 4 - red_robots]);
            m.foraged[..2].copy_from_slice(&foraged);
            m.switches_to[0] = to_red;
            m.puck_share[..2].copy_from_slice(&[0.5, 0.5]);
            m
        };
        // Two specialists, one on each task, one of which switched at one of its two decisions:
        // the indices of perfect specialists (1), and F = (1 + 0) / 2.
        let robot = |steps_on: [u64; 2], switches: u64| {
            let mut r = RobotTally { decisions: 2, ..RobotTally::default() };
            r.steps_on[..2].copy_from_slice(&steps_on);
            r.switches_to[0] = switches;
            r
        };
        let run = RunResult {
            steps: vec![at(0, 2, [0, 0], 0), at(1, 2, [1, 0], 0), at(2, 3, [2, 1], 1)],
            robots: vec![robot([2, 0], 0), robot([0, 2], 1)],
            phases: Vec::new(),
        };
        let run = RunResult {
            phases: vec![measure::PhaseIndices { start: 0, end: 2, indices: dol::of_run(&run.robots, 2) }],
            ..run
        };
        let summary = summarise(&scenario, &[vec![run.clone(), run]]);
        let stat = |indent: &str, value: &str| {
            format!(
                "{{\n{indent}  \"mean\": {value},\n{indent}  \"sd\": 0.0,\n{indent}  \"se\": 0.0,\n{indent}  \"ci95\": [\n{indent}    {value},\n{indent}    {value}\n{indent}  ]\n{indent}}}"
            )
        };
        let (p, t) = ("          ", "        ");
        let want = format!(
            "{{\n  \"scenario\": \"tiny\",\n  \"seed\": 5,\n  \"runs\": 2,\n  \"steps\": 2,\n  \"variants\": [\n    {{\n      \
             \"name\": \"F\",\n      \"steps\": 2,\n      \"phases\": [\n        {{\n          \"start\": 0,\n          \"end\": 2,\n          \
             \"red_puck_fraction\": {},\n          \"red_robot_fraction\": {},\n          \"foraged_red\": {},\n          \
             \"foraged_green\": {},\n          \"switches_to_red\": {},\n          \"switches_to_green\": {},\n          \
             \"switches\": {},\n          \"green_puck_fraction\": {},\n          \"green_robot_fraction\": {},\n          \
             \"allocation_error\": {},\n          \"allocation_error_of_means\": {},\n          \
             \"dol_robots_to_tasks\": {},\n          \"dol_tasks_to_robots\": {},\n          \"dol_symmetric\": {},\n          \
             \"specialisation_f\": {}\n        }}\n      ],\n      \"total\": {{\n        \
             \"foraged_red\": {},\n        \"foraged_green\": {},\n        \"switches_to_red\": {},\n        \
             \"switches_to_green\": {},\n        \"switches\": {},\n        \"wandering_steps\": {},\n        \
             \"blocked\": {},\n        \"energy\": {},\n        \"decisions\": {},\n        \
             \"dol_robots_to_tasks\": {},\n        \"dol_tasks_to_robots\": {},\n        \"dol_symmetric\": {},\n        \
             \"specialisation_f\": {}\n      }}\n    }}\n  ]\n}}\n",
            // Phase (0, 2]: the puck share is 0.5 throughout; the second half is step 2 alone,
            // with 3 of 4 robots on red, an error of 0.25 on each task.
            stat(p, "0.5"),
            stat(p, "0.75"),
            stat(p, "2.0"),
            stat(p, "1.0"),
            stat(p, "1.0"),
            stat(p, "0.0"),
            stat(p, "1.0"),
            stat(p, "0.5"),
            stat(p, "0.25"),
            stat(p, "0.25"),
            stat(p, "0.25"),
            // One phase: the run's indices.
            stat(p, "1.0"),
            stat(p, "1.0"),
            stat(p, "1.0"),
            stat(p, "0.5"),
            // The run: energy = 1 × 4 moving steps + 1 × 3 grips + 0 × 1 switch.
            stat(t, "2.0"),
            stat(t, "1.0"),
            stat(t, "1.0"),
            stat(t, "0.0"),
            stat(t, "1.0"),
            stat(t, "2.0"),
            stat(t, "0.0"),
            stat(t, "7.0"),
            stat(t, "0.0"),
            stat(t, "1.0"),
            stat(t, "1.0"),
            stat(t, "1.0"),
            stat(t, "0.5"),
        );
        assert_eq!(to_json(&summary), want);
    }

    #[test]
    fn stat_is_mean_and_sample_sd() {
        let s = Stat::of([2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        assert!((s.sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(Stat::of([3.0]), Stat { mean: 3.0, sd: 0.0, se: 0.0, ci95: None });
    }

    /// Published 0.975 quantiles of Student's t (to the printed digits), and the normal limit.
    #[test]
    fn t_quantiles_match_the_tables() {
        for (df, t) in [
            (1, 12.7062),
            (2, 4.3027),
            (3, 3.1824),
            (4, 2.7764),
            (5, 2.5706),
            (9, 2.2622),
            (10, 2.2281),
            (19, 2.0930),
            (20, 2.0860),
            (30, 2.0423),
            (60, 2.0003),
            (120, 1.9799),
            (1000, 1.9623),
            (1001, 1.9623),
            (1_000_000, 1.9600),
        ] {
            assert!((t_975(df) - t).abs() < 5e-5, "df {df}: {} vs {t}", t_975(df));
        }
    }

    #[test]
    fn the_kept_quantiles_are_the_computed_ones() {
        for df in [1, 2, 19, 127, 128, 129] {
            // Twice: the first call may compute and keep it, the second reads it back.
            assert_eq!(t_975(df).to_bits(), t_975_computed(df).to_bits(), "df {df}");
            assert_eq!(t_975(df).to_bits(), t_975_computed(df).to_bits(), "df {df}");
        }
    }

    #[test]
    fn the_interval_is_the_mean_plus_minus_t_times_the_standard_error() {
        let s = Stat::of([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.se - s.sd / 2.0).abs() < 1e-15);
        let [lo, hi] = s.ci95.unwrap();
        assert!((hi - lo - 2.0 * 3.182446 * s.se).abs() < 1e-5);
        assert!((s.ci95_half() - 3.182446 * s.se).abs() < 1e-5);
    }
}
