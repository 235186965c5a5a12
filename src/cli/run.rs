//! `forage run`: runs every (variant, run) of a scenario in parallel, gathers the results in
//! run order, and writes the outputs.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::summary::{self, Summary};
use forage::{RunResult, Scenario, simulate};

use super::{RunArgs, UsageError, output, plot, source, table};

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
    let started = Instant::now();
    let progress = progress_bar(scenario.runs * scenario.variants.len() as u64, &scenario.name, args.quiet);
    let pool = thread_pool(threads)?;
    output::prepare_dir(&out_dir)?;
    let results = run_all(&scenario, &pool, &progress);
    progress.finish_and_clear();
    let (summary, written) = write_job(&out_dir, &scenario, &results)?;
    let elapsed = started.elapsed();

    if !args.quiet {
        print_report(&scenario, &summary, &written, threads, elapsed.as_secs_f64());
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
    let jobs: Vec<(usize, u64)> = (0..scenario.variants.len())
        .flat_map(|variant_idx| (0..scenario.runs).map(move |run_idx| (variant_idx, run_idx)))
        .collect();
    let flat: Vec<RunResult> = pool.install(|| {
        jobs.par_iter()
            .map(|&(variant_idx, run_idx)| {
                let variant = &scenario.variants[variant_idx];
                let policy = BuiltinPolicy::from_spec(variant.policy);
                let result = simulate(scenario, variant, &policy, RunSeed::for_run(scenario.seed, run_idx));
                progress.inc(1);
                result
            })
            .collect()
    });
    let runs = scenario.runs as usize;
    let mut flat = flat.into_iter();
    (0..scenario.variants.len()).map(|_| flat.by_ref().take(runs).collect()).collect()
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
