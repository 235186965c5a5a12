//! `forage bench`: the throughput, scaling and memory figures of the guide's Performance
//! section, measured on this machine and printed as tables, without a bench harness.
//!
//! This is the only command whose output holds wall-clock figures; runs' outputs never do.

use std::time::Instant;

use anyhow::Result;

use forage::experiment::builtin;
use forage::experiment::job::{self, JobHooks};
use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::sim::Sim;

use crate::cli::args::BenchArgs;
use crate::cli::job::interrupt::{self, Interrupted};
use crate::cli::job::{default_threads, thread_pool};
use crate::cli::{UsageError, count};

/// The policies of the throughput table, by their scenario names.
const POLICIES: [&str; 5] = ["history1", "history2", "ratio", "stochastic", "fixed"];

/// Steps timed for a swarm of `robots` when `--steps` is not given: about four million
/// robot-steps, so that every size takes a second or two, at least 10 steps and at most 3000.
fn default_steps(robots: usize) -> u64 {
    (4_000_000 / robots.max(1) as u64).clamp(10, 3000)
}

/// Swarms this large also get the in-step parallel column.
const PARALLEL_MIN_ROBOTS: usize = 10_000;

pub fn execute_bench(args: &BenchArgs) -> Result<()> {
    let threads = default_threads(args.threads);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let profile = if cfg!(debug_assertions) { "debug" } else { "release" };
    let policies: Vec<&str> = match &args.policies {
        Some(names) => names.iter().map(String::as_str).collect(),
        None => POLICIES.to_vec(),
    };
    if let Some(bad) = policies.iter().find(|p| !POLICIES.contains(p)) {
        return Err(UsageError(format!("unknown policy `{bad}`, expected one of {}", POLICIES.join(", "))).into());
    }
    let pool = thread_pool(threads)?;
    println!(
        "forage bench: {}, {profile} build, {} for the parallel columns",
        count(cores as u64, "core", "cores"),
        count(threads as u64, "thread", "threads")
    );
    println!("(wall-clock figures on this machine, best of {})\n", args.repeat);

    println!("Per-step throughput of one run at the paper's densities (20 robots, 50 pucks per 315 m²), L = 20:\n");
    println!(
        "{:>9}  {:<10}  {:>5}  {:>17}  {:>13}  {:>17}  {:>7}",
        "robots",
        "policy",
        "steps",
        "robot-steps/s, 1T",
        "ns/robot-step",
        format!("robot-steps/s, {threads}T"),
        "speedup"
    );
    println!("{}", "-".repeat(9 + 10 + 5 + 17 + 13 + 17 + 7 + 12));
    for robots in args.sizes.iter().map(|&n| n as usize) {
        let steps = args.steps.unwrap_or_else(|| default_steps(robots));
        for &policy_name in &policies {
            let scenario = builtin::at_paper_density(robots, 2 * steps + 1, policy_name, 20);
            let variant = &scenario.variants[0];
            let policy = BuiltinPolicy::for_variant(variant);
            let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(1, 0));
            // One untimed step grows the scratch buffers and warms the caches.
            sim.step();
            let per_s = |seconds: f64| (robots as u64 * steps) as f64 / seconds;
            let mut sequential_s = f64::INFINITY;
            let mut parallel_s = f64::INFINITY;
            for _ in 0..args.repeat {
                let started = Instant::now();
                for _ in 0..steps {
                    stop_if_interrupted()?;
                    sim.step();
                }
                sequential_s = sequential_s.min(started.elapsed().as_secs_f64());
                if robots >= PARALLEL_MIN_ROBOTS && threads > 1 {
                    let started = Instant::now();
                    for _ in 0..steps {
                        stop_if_interrupted()?;
                        sim.step_parallel(&pool);
                    }
                    parallel_s = parallel_s.min(started.elapsed().as_secs_f64());
                }
            }
            let (parallel, speedup) = if parallel_s.is_finite() {
                (format!("{:.3e}", per_s(parallel_s)), format!("{:.2}×", sequential_s / parallel_s))
            } else {
                ("-".to_string(), "-".to_string())
            };
            println!(
                "{robots:>9}  {policy_name:<10}  {steps:>5}  {:>17.3e}  {:>13.0}  {parallel:>17}  {speedup:>7}",
                per_s(sequential_s),
                sequential_s * 1e9 / (robots as u64 * steps) as f64,
            );
        }
    }

    if !args.no_fig3 {
        let Some(Ok(fig3)) = builtin::load("fig3") else { unreachable!("fig3 is a built-in") };
        let robot_steps = fig3.variants.len() as u64 * fig3.runs * fig3.world.robots as u64 * 3000;
        println!(
            "\nWhole job: fig3 ({} variants × {} runs × 3000 steps, 20 robots), outputs not written:\n",
            fig3.variants.len(),
            fig3.runs
        );
        println!("{:>7}  {:>8}  {:>13}", "threads", "wall s", "robot-steps/s");
        println!("{}", "-".repeat(7 + 8 + 13 + 4));
        let mut thread_counts = vec![1];
        if threads > 1 {
            thread_counts.push(threads);
        }
        for t in thread_counts {
            let job_pool = thread_pool(t)?;
            let mut best_s = f64::INFINITY;
            for _ in 0..args.repeat {
                let started = Instant::now();
                let units = job::units(&fig3);
                let Ok(outcome) = job::run_units(&fig3, &units, &job_pool, None, &StopOnCtrlC);
                best_s = best_s.min(started.elapsed().as_secs_f64());
                if outcome.finished() < units.len() {
                    stop_if_interrupted()?;
                }
            }
            println!("{t:>7}  {best_s:>8.2}  {:>13.3e}", robot_steps as f64 / best_s);
        }
    }

    let memory_robots = args.memory_robots as usize;
    println!(
        "\nMemory of a run's state and scratch at {}, L = 20 (Sim::heap_bytes once every robot has observed):\n",
        count(args.memory_robots, "robot", "robots")
    );
    println!("{:<10}  {:>14}  {:>15}", "policy", "heap MB", "bytes per robot");
    println!("{}", "-".repeat(10 + 14 + 15 + 4));
    for &policy_name in &policies {
        stop_if_interrupted()?;
        let scenario = builtin::at_paper_density(memory_robots, 10, policy_name, 20);
        let variant = &scenario.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(1, 0));
        // A memory may grow at a robot's first observation (History2's estimates are laid out
        // once the number of tasks is seen), so the run goes on until every robot has observed,
        // or for MEMORY_MAX_STEPS.
        let mut observed = vec![false; memory_robots];
        for _ in 0..MEMORY_MAX_STEPS {
            sim.step();
            for &robot_idx in sim.observed() {
                observed[robot_idx as usize] = true;
            }
            if observed.iter().all(|&seen| seen) {
                break;
            }
        }
        let bytes = sim.heap_bytes() + std::mem::size_of_val(&sim);
        println!("{policy_name:<10}  {:>14.1}  {:>15.0}", bytes as f64 / 1e6, bytes as f64 / memory_robots as f64);
    }
    if let Some(peak) = peak_resident_kb() {
        println!("\npeak resident memory of this bench process (VmHWM): {:.1} MB", peak as f64 / 1e3);
    }
    Ok(())
}

/// The most steps the memory table runs before it measures.
const MEMORY_MAX_STEPS: usize = 200;

/// The process's peak resident set in kB, from /proc/self/status (Linux only).
fn peak_resident_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The job runner's hooks for a timed job: it keeps nothing, and Ctrl-C stops it within a step.
struct StopOnCtrlC;

impl JobHooks for StopOnCtrlC {
    type Error = std::convert::Infallible;

    fn keep_going(&self) -> bool {
        interrupt::keep_going()
    }
}

/// Ctrl-C ends a benchmark between two steps; it keeps nothing, so there is nothing to resume.
fn stop_if_interrupted() -> Result<()> {
    if interrupt::requested() {
        return Err(Interrupted("interrupted: the benchmark stopped; the tables above are complete".into()).into());
    }
    Ok(())
}
