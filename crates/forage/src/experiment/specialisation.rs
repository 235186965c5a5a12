//! Specialisation over time: how each robot's time splits between tasks within successive
//! windows of a run, which the per-step measures (counts of robots per task) cannot show. A
//! swarm can hold 30 % of its robots on red with every robot switching often, or with six
//! specialists that never leave red; the windows tell them apart. The run is the job's own run
//! (same scenario, variant and seed give the same steps), observed as it goes.

use crate::model::scenario::{MAX_TASKS, Scenario, Variant};
use crate::policy::BuiltinPolicy;
use crate::rng::RunSeed;
use crate::sim::{RunOptions, Sim, Status, StepObserver, run};

/// A robot counts as a specialist in a window when it spent at least this share of the
/// window's steps on one task.
pub const SPECIALIST_SHARE: f64 = 0.95;

/// One window of a run (the steps after `start` up to `end`), over its robots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Window {
    /// The window covers the steps after `start`…
    pub start: u64,
    /// …up to and including `end`.
    pub end: u64,
    /// The share of robots that spent at least `SPECIALIST_SHARE` of the window on one task.
    pub specialists: f64,
    /// The standard deviation over robots of each robot's share of the window spent on task 0
    /// (red): near 0 when every robot mixes tasks alike, near √(p(1 − p)) when each robot is a
    /// specialist.
    pub spread: f64,
    /// The mean over the window's robots of each one's share of its steps on task 0: without
    /// events, the swarm's mean share on task 0 over the window.
    pub red_share: f64,
    /// The share of the robots active at the window's end with some task's threshold at 0: a
    /// saturated specialist, which no estimate of that task can fall below.
    pub saturated: f64,
}

/// The windows of `window_steps` steps of run `seed` of `variant` (a last, shorter window takes
/// what is left). With events, `specialists`, `spread` and `red_share` are over the robots active
/// in at least one of the window's steps, each robot's shares of the steps it was active in (a
/// robot there for one step weighs as much as one there throughout), and `saturated` over the
/// robots active at its end; without events every robot is active at every step and the shares
/// are of the window's steps.
pub fn windows(scenario: &Scenario, variant: &Variant, seed: RunSeed, window_steps: u64) -> Vec<Window> {
    // Invariant: a window holds at least one step.
    assert!(window_steps >= 1, "a window of no steps");
    let policy = BuiltinPolicy::for_variant(variant);
    let n_slots = variant.robot_slots();
    let n_tasks = variant.n_tasks();
    let mut steps_on = vec![[0u32; MAX_TASKS]; n_slots];
    let mut active_steps = vec![0u32; n_slots];
    let mut out = Vec::new();
    let mut window_start = 0u64;
    let total = variant.total_steps();
    let mut observe = |sim: &Sim<'_, BuiltinPolicy>| {
        let step = sim.step_count();
        if step == 0 {
            return;
        }
        for ((counts, active), robot) in steps_on.iter_mut().zip(&mut active_steps).zip(sim.robots()) {
            if robot.status == Status::Active {
                counts[robot.task.index()] += 1;
                *active += 1;
            }
        }
        if step - window_start < window_steps && step < total {
            return;
        }
        let present: Vec<(&[u32; MAX_TASKS], f64)> =
            steps_on.iter().zip(&active_steps).filter(|(_, a)| **a > 0).map(|(c, a)| (c, f64::from(*a))).collect();
        let n_present = present.len().max(1) as f64;
        let red: Vec<f64> = present.iter().map(|(c, a)| f64::from(c[0]) / a).collect();
        let mean_red = red.iter().sum::<f64>() / n_present;
        let variance = red.iter().map(|r| (r - mean_red) * (r - mean_red)).sum::<f64>() / n_present;
        let specialists = present
            .iter()
            .filter(|(c, a)| c[..n_tasks].iter().any(|&on| f64::from(on) >= SPECIALIST_SHARE * a))
            .count();
        let thresholds = sim.thresholds();
        let active: Vec<usize> = (0..sim.n_robots()).filter(|&r| sim.robot(r).status == Status::Active).collect();
        let saturated = active.iter().filter(|&&r| thresholds[r][..n_tasks].contains(&0.0)).count();
        out.push(Window {
            start: window_start,
            end: step,
            specialists: specialists as f64 / n_present,
            spread: variance.sqrt(),
            red_share: mean_red,
            saturated: saturated as f64 / active.len().max(1) as f64,
        });
        steps_on.iter_mut().for_each(|c| *c = [0; MAX_TASKS]);
        active_steps.iter_mut().for_each(|a| *a = 0);
        window_start = step;
    };
    let observer: &mut StepObserver<'_, BuiltinPolicy> = &mut observe;
    let options = RunOptions { on_step: Some(observer), ..RunOptions::default() };
    // Invariant: a run nothing can stop finishes.
    run(scenario, variant, &policy, seed, options).expect("a run without keep_going finishes");
    out
}

/// The standard deviation over the robots active after each step of `at` of their threshold on
/// task 0 (red), in the order of `at`, of run `seed` of `variant` (observed as it goes; a step
/// beyond the run gives 0). An event at step S acts at the start of step S + 1, so the spread
/// after step S is the swarm's just before it. Thresholds that never adapt spread only as far as
/// the robots present differ; adaptive ones spread as robots specialise.
pub fn threshold_spread(scenario: &Scenario, variant: &Variant, seed: RunSeed, at: &[u64]) -> Vec<f64> {
    let policy = BuiltinPolicy::for_variant(variant);
    let mut out = vec![0.0; at.len()];
    let mut observe = |sim: &Sim<'_, BuiltinPolicy>| {
        let step = sim.step_count();
        for (slot, _) in at.iter().enumerate().filter(|(_, s)| **s == step) {
            let red: Vec<f64> = sim.robots().filter(|r| r.status == Status::Active).map(|r| r.thresholds[0]).collect();
            let n = red.len().max(1) as f64;
            let mean = red.iter().sum::<f64>() / n;
            out[slot] = (red.iter().map(|t| (t - mean) * (t - mean)).sum::<f64>() / n).sqrt();
        }
    };
    let observer: &mut StepObserver<'_, BuiltinPolicy> = &mut observe;
    let options = RunOptions { on_step: Some(observer), ..RunOptions::default() };
    // Invariant: a run nothing can stop finishes.
    run(scenario, variant, &policy, seed, options).expect("a run without keep_going finishes");
    out
}

/// The windows of every run of `variant` in `scenario`'s job (runs `first_run..first_run + runs`,
/// seeded as the job seeds them), each field averaged over the runs.
pub fn mean_windows(scenario: &Scenario, variant: &Variant, window_steps: u64) -> Vec<Window> {
    let runs: Vec<Vec<Window>> = (scenario.first_run..scenario.first_run + scenario.runs)
        .map(|run_idx| windows(scenario, variant, RunSeed::for_run(scenario.seed, run_idx), window_steps))
        .collect();
    mean_of(&runs)
}

/// The windows of several runs (each from `windows`, with the same window length), each field
/// averaged over the runs, in run order: what `mean_windows` returns for the job's runs, for a
/// caller that computes the runs' windows on its own threads.
pub fn mean_of(runs: &[Vec<Window>]) -> Vec<Window> {
    let n = runs.len() as f64;
    let Some(first) = runs.first() else { return Vec::new() };
    (0..first.len())
        .map(|w| {
            let mean = |f: fn(&Window) -> f64| runs.iter().map(|r| f(&r[w])).sum::<f64>() / n;
            Window {
                start: first[w].start,
                end: first[w].end,
                specialists: mean(|x| x.specialists),
                spread: mean(|x| x.spread),
                red_share: mean(|x| x.red_share),
                saturated: mean(|x| x.saturated),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;

    fn scenario(variant: &str) -> Scenario {
        // The fixed policy keeps no history: a length is refused for it.
        let history = if variant == "fixed" { "" } else { "history_length = 10\n" };
        let text = format!(
            "runs = 2\n[[phase]]\nsteps = 600\nred_fraction = 0.3\n[[variant]]\npolicy = \"{variant}\"\n{history}"
        );
        config::parse(&text, "test").unwrap()
    }

    /// A swarm that never switches is all specialists with the spread of its initial split
    /// (half red: sd 0.5), and the windows tile the run.
    #[test]
    fn a_fixed_swarm_is_all_specialists() {
        let s = scenario("fixed");
        let windows = windows(&s, &s.variants[0], RunSeed(1), 250);
        assert_eq!(windows.iter().map(|w| (w.start, w.end)).collect::<Vec<_>>(), [(0, 250), (250, 500), (500, 600)]);
        for w in &windows {
            assert_eq!(w.specialists, 1.0);
            assert!((w.spread - 0.5).abs() < 1e-12 && (w.red_share - 0.5).abs() < 1e-12, "{w:?}");
        }
    }

    /// The windows' mean red share is the job's red-robot share over the same steps.
    #[test]
    fn the_windows_agree_with_the_runs_measures() {
        let s = scenario("history1");
        let v = &s.variants[0];
        let seed = RunSeed::for_run(s.seed, 0);
        let result = crate::sim::simulate(&s, v, &BuiltinPolicy::for_variant(v), seed);
        let windows = windows(&s, v, seed, 200);
        for w in windows {
            let steps = &result.steps[w.start as usize + 1..=w.end as usize];
            let share = steps.iter().map(|m| f64::from(m.task_robots[0])).sum::<f64>() / (steps.len() as f64 * 20.0);
            assert!((share - w.red_share).abs() < 1e-12, "{w:?} vs {share}");
        }
    }
}
