//! `forage run`: runs every (variant, run) of a scenario in parallel, gathers the results in
//! run order, and writes the outputs.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use forage::policy::BuiltinPolicy;
use forage::record::Recording;
use forage::rng::RunSeed;
use forage::summary::{self, Summary};
use forage::{Parallelism, RunResult, Scenario, simulate_in, simulate_with_in};

use super::record::Target;
use super::{RunArgs, UsageError, output, plot, record, source, table, view};

pub fn execute_run(args: &RunArgs) -> Result<()> {
    let mut scenario = source::load(&args.scenario)?;
    if let Some(runs) = args.runs {
        scenario.runs = runs;
    }
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let out_dir = args.out.clone().unwrap_or_else(|| PathBuf::from("forage-out").join(&scenario.name));
    let threads = default_threads(args.threads);
    let target = args.record.as_deref().map(|text| record::parse_target(&scenario, text)).transpose()?;
    let started = Instant::now();
    let progress = progress_bar(scenario.runs * scenario.variants.len() as u64, &scenario.name, args.quiet);
    let pool = thread_pool(threads)?;
    output::prepare_dir(&out_dir)?;
    let record_every = args.record_every.unwrap_or(1);
    let (results, recording) = run_recorded(&scenario, &pool, &progress, target.map(|t| (t, record_every)));
    progress.finish_and_clear();
    // The recording goes first, so that summary.json stays the last file written.
    let mut written = Vec::new();
    let mut replay = None;
    if let (Some(target), Some(recording)) = (target, recording) {
        let file = record::encode(&scenario, target, &recording);
        written.push(record::write(&out_dir, &file)?);
        if args.view {
            replay = Some(view::write_html(&out_dir, &file)?);
        }
    }
    let (summary, job_files) = write_job(&out_dir, &scenario, &results)?;
    written.extend(job_files);
    let elapsed = started.elapsed();

    if !args.quiet {
        print_report(&scenario, &summary, &written, threads, elapsed.as_secs_f64());
    }
    if let Some(path) = replay {
        // The replay's path is what --view asked for, so it is printed even when quiet.
        println!("replay: {}", path.display());
    }
    Ok(())
}

/// Writes a finished job's data files, figures and (last) its summary; returns the summary and
/// the paths written.
pub fn write_job(
    dir: &std::path::Path,
    scenario: &Scenario,
    results: &[Vec<RunResult>],
) -> Result<(Summary, Vec<PathBuf>)> {
    let summary = summary::summarise(scenario, results);
    let mut written = output::write_data(dir, scenario, results)?;
    written.extend(plot::draw_all(dir, scenario, results, &summary)?);
    written.push(output::write_summary(dir, &summary)?);
    Ok((summary, written))
}

pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| UsageError(format!("cannot start {threads} worker threads: {e}")))?)
}

pub fn default_threads(requested: Option<u64>) -> usize {
    match requested {
        Some(t) => t as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

/// A progress bar over `total` runs on stderr, hidden when stderr is not a terminal.
pub fn progress_bar(total: u64, message: &str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    // Invariant: the template is a literal that indicatif accepts.
    let style =
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .expect("valid progress template")
            .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(message.to_string());
    bar
}

/// Runs every (variant, run) pair on the pool's workers; results come back ordered by
/// variant, then run, whatever order the workers finish in.
pub fn run_all(scenario: &Scenario, pool: &rayon::ThreadPool, progress: &ProgressBar) -> Vec<Vec<RunResult>> {
    run_recorded(scenario, pool, progress, None).0
}

/// As `run_all`; the run `record` names, if any, is also recorded (keeping a frame every so
/// many steps) and its recording returned.
fn run_recorded(
    scenario: &Scenario,
    pool: &rayon::ThreadPool,
    progress: &ProgressBar,
    record: Option<(Target, u64)>,
) -> (Vec<Vec<RunResult>>, Option<Recording>) {
    let jobs: Vec<(usize, u64)> = (0..scenario.variants.len())
        .flat_map(|variant_idx| (0..scenario.runs).map(move |run_idx| (variant_idx, run_idx)))
        .collect();
    let parallelism = step_parallelism(scenario, jobs.len(), pool);
    let flat: Vec<(RunResult, Option<Recording>)> = pool.install(|| {
        jobs.par_iter()
            .map(|&(variant_idx, run_idx)| {
                let variant = &scenario.variants[variant_idx];
                let policy = BuiltinPolicy::from_spec(variant.policy);
                let seed = RunSeed::for_run(scenario.seed, run_idx);
                let result = match record {
                    Some((target, every)) if target == (Target { variant_idx, run_idx }) => {
                        let mut recording = Recording::new(every, variant.total_steps());
                        let result = simulate_with_in(scenario, variant, &policy, seed, parallelism, |sim| {
                            recording.record(sim)
                        });
                        (result, Some(recording))
                    }
                    _ => (simulate_in(scenario, variant, &policy, seed, parallelism), None),
                };
                progress.inc(1);
                result
            })
            .collect()
    });
    let mut recording = None;
    let flat: Vec<RunResult> = flat
        .into_iter()
        .map(|(result, recorded)| {
            recording = recording.take().or(recorded);
            result
        })
        .collect();
    let runs = scenario.runs as usize;
    let mut flat = flat.into_iter();
    let by_variant = (0..scenario.variants.len()).map(|_| flat.by_ref().take(runs).collect()).collect();
    (by_variant, recording)
}

/// Swarms at least this large spread each step over the pool when there are fewer runs than
/// workers; smaller ones gain less from it than the synchronisation costs.
pub const IN_STEP_MIN_ROBOTS: usize = 20_000;

/// How each run's steps are spread: a job with fewer (variant, run) units than workers and a
/// large swarm uses the pool inside every step; any other job parallelises across runs only.
/// The outputs are the same either way.
pub fn step_parallelism<'p>(scenario: &Scenario, n_units: usize, pool: &'p rayon::ThreadPool) -> Parallelism<'p> {
    let robots = scenario.variants.iter().map(|v| v.world.robots).max().unwrap_or(0);
    if n_units < pool.current_num_threads() && robots >= IN_STEP_MIN_ROBOTS {
        Parallelism::Pool(pool)
    } else {
        Parallelism::Sequential
    }
}

fn print_report(scenario: &Scenario, summary: &Summary, written: &[PathBuf], threads: usize, seconds: f64) {
    println!(
        "{}: {} variants × {} runs × {} steps, seed {} ({:.2} s on {threads} threads)\n",
        scenario.name,
        scenario.variants.len(),
        scenario.runs,
        scenario.variants.iter().map(|v| v.total_steps()).max().unwrap_or(0),
        scenario.seed,
        seconds
    );
    print!("{}", table::summary_table(scenario, summary));
    println!();
    for path in written {
        println!("wrote {}", path.display());
    }
}
