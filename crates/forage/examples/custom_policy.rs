//! A policy of your own, run on the built-in fig3 scenario beside History1.
//!
//! `Hysteresis` is History1 with a dead band: a robot leaves its task only when the estimated
//! demand for the other task beats its threshold by more than `margin`. Run it with
//! `cargo run --release --example custom_policy`.

use forage::experiment::builtin;
use forage::experiment::summary::Stat;
use forage::model::scenario::{TaskIdx, Weights};
use forage::policy::history::history_estimate;
use forage::policy::{BuiltinPolicy, Observation, Policy};
use forage::rng::{Rng, RunSeed};
use forage::simulate;

/// History1 with a dead band of `margin` around each threshold.
struct Hysteresis {
    margin: f64,
}

impl Policy for Hysteresis {
    // Nothing to remember beyond the puck history the simulator keeps for every robot.
    type Memory = ();

    fn memory(&self, _history_length: usize) {}

    fn decide(&self, _memory: &mut (), seen: &Observation<'_>, _rng: &mut Rng) -> TaskIdx {
        let Some(estimate) = history_estimate(seen.history, Weights::Uniform) else {
            return seen.task; // nothing seen yet
        };
        let red_demand = estimate[TaskIdx::RED.index()] - seen.thresholds[TaskIdx::RED.index()];
        match seen.task {
            TaskIdx::GREEN if red_demand > self.margin => TaskIdx::RED,
            TaskIdx::RED if red_demand < -self.margin => TaskIdx::GREEN,
            task => task,
        }
    }
}

fn main() {
    let scenario = builtin::load("fig3").expect("fig3 is built in").expect("fig3 parses");
    let runs = 5;
    // Any variant supplies the world, robot and history length; the policy is ours.
    let variant = &scenario.variants[0];
    let history1 = BuiltinPolicy::from_spec(variant.policy);
    let hysteresis = Hysteresis { margin: 0.1 };
    let seeds: Vec<RunSeed> = (0..runs).map(|run_idx| RunSeed::for_run(scenario.seed, run_idx)).collect();

    let switches = |results: Vec<forage::RunResult>| Stat::of(results.iter().map(|r| r.last().switches() as f64));
    let h1 = switches(seeds.iter().map(|&seed| simulate(&scenario, variant, &history1, seed)).collect());
    let hy = switches(seeds.iter().map(|&seed| simulate(&scenario, variant, &hysteresis, seed)).collect());
    println!("fig3, {runs} runs, task switches over 3000 steps:");
    println!("  History1               {:6.1} ± {:.1}", h1.mean, h1.sd);
    println!("  History1 + hysteresis  {:6.1} ± {:.1}", hy.mean, hy.sd);
}
