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
use forage::{RunResult, Scenario, simulate, simulate_with};

use super::record::Target;
use super::{RunArgs, UsageError, output, record, source, table, view};

pub fn execute_run(args: &RunArgs) -> Result<()> {
    let mut scenario = source::load(&args.scenario)?;
    if let Some(runs) = args.runs {
        scenario.runs = runs;
    }
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let out_dir = args.out.clone().unwrap_or_else(|| PathBuf::from("forage-out").join(&scenario.name));
    let threads = match args.threads {
        Some(t) => t as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let target = args.record.as_deref().map(|text| record::parse_target(&scenario, text)).transpose()?;
    output::prepare_dir(&out_dir)?;

    let started = Instant::now();
    let progress = progress_bar(&scenario, args.quiet);
    let record_every = args.record_every.unwrap_or(1);
    let (results, recording) = run_all(&scenario, threads, &progress, target.map(|t| (t, record_every)))?;
    progress.finish_and_clear();
    let summary = summary::summarise(&scenario, &results);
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
    written.extend(output::write_all(&out_dir, &scenario, &results, &summary)?);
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

fn progress_bar(scenario: &Scenario, quiet: bool) -> ProgressBar {
    let total = scenario.runs * scenario.variants.len() as u64;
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
    bar.set_message(scenario.name.clone());
    bar
}

/// Runs every (variant, run) pair on `threads` workers; results come back ordered by variant,
/// then run, whatever order the workers finish in. The run `record` names, if any, is
/// recorded (keeping a frame every so many steps) and its recording returned too.
fn run_all(
    scenario: &Scenario,
    threads: usize,
    progress: &ProgressBar,
    record: Option<(Target, u64)>,
) -> Result<(Vec<Vec<RunResult>>, Option<Recording>)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| UsageError(format!("cannot start {threads} worker threads: {e}")))?;
    let jobs: Vec<(usize, u64)> = (0..scenario.variants.len())
        .flat_map(|variant_idx| (0..scenario.runs).map(move |run_idx| (variant_idx, run_idx)))
        .collect();
    let flat: Vec<(RunResult, Option<Recording>)> = pool.install(|| {
        jobs.par_iter()
            .map(|&(variant_idx, run_idx)| {
                let variant = &scenario.variants[variant_idx];
                let policy = BuiltinPolicy::from_spec(variant.policy);
                let seed = RunSeed::for_run(scenario.seed, run_idx);
                let result = match record {
                    Some((target, every)) if target == (Target { variant_idx, run_idx }) => {
                        let mut recording = Recording::new(every, scenario.total_steps());
                        let result = simulate_with(scenario, variant, &policy, seed, |sim| recording.record(sim));
                        (result, Some(recording))
                    }
                    _ => (simulate(scenario, variant, &policy, seed), None),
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
    let mut by_variant: Vec<Vec<RunResult>> = Vec::with_capacity(scenario.variants.len());
    let mut flat = flat.into_iter();
    for _ in 0..scenario.variants.len() {
        by_variant.push(flat.by_ref().take(runs).collect());
    }
    Ok((by_variant, recording))
}

fn print_report(scenario: &Scenario, summary: &Summary, written: &[PathBuf], threads: usize, seconds: f64) {
    println!(
        "{}: {} variants × {} runs × {} steps, seed {} ({:.2} s on {threads} threads)\n",
        scenario.name,
        scenario.variants.len(),
        scenario.runs,
        scenario.total_steps(),
        scenario.seed,
        seconds
    );
    print!("{}", table::summary_table(scenario, summary));
    println!();
    for path in written {
        println!("wrote {}", path.display());
    }
}
