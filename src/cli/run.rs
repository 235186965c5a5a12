//! `forage run`: runs every (variant, run) of a scenario in parallel, gathers the results in
//! run order, and writes the outputs. Each finished run is kept in the unit store
//! (`OUT/units/`, see `units`) as soon as it is done, so that Ctrl-C loses no finished run and
//! `--resume` runs only the others; the store is removed once `summary.json` is written.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use forage::policy::BuiltinPolicy;
use forage::record::Recording;
use forage::rng::RunSeed;
use forage::sim::simulate_while;
use forage::summary::{self, Summary};
use forage::{Parallelism, RunResult, Scenario};

use super::interrupt::{self, Interrupted};
use super::record::Target;
use super::units::{self, Unit};
use super::{RunArgs, UsageError, guard, output, plot, record, shard, source, table, view};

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
    if let Some(spec) = &args.shard {
        let shard = shard::parse_shard(spec)?;
        let units = scenario.runs * scenario.variants.len() as u64;
        if shard.count as u64 > units {
            return Err(UsageError(format!("--shard {spec}: the job has only {units} runs to share out")).into());
        }
        let dir = args.out.clone().unwrap_or_else(|| {
            PathBuf::from("forage-out").join(format!("{}-shard-{}-of-{}", scenario.name, shard.index, shard.count))
        });
        return shard::run_shard(&scenario, shard, threads, &dir, args.quiet);
    }
    let target = args.record.as_deref().map(|text| record::parse_target(&scenario, text)).transpose()?;
    if !args.force {
        guard::check(&scenario, threads, args.max_output_gb, args.max_memory_gb)?;
    }
    let started = Instant::now();
    let pool = thread_pool(threads)?;
    output::prepare_dir(&out_dir)?;
    let store = units::store_dir(&out_dir);
    open_store(&store, &scenario, args.resume, args.quiet)?;
    let progress = progress_bar(scenario.runs * scenario.variants.len() as u64, &scenario.name, args.quiet);
    let record_every = args.record_every.unwrap_or(1);
    let ran = run_recorded(&scenario, &pool, &progress, target.map(|t| (t, record_every)), Some(&store));
    progress.finish_and_clear();
    let (results, recording) = ran?;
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
    let (summary, job_files) = write_job(&out_dir, &scenario, &results).map_err(|e| {
        if e.is::<Interrupted>() {
            anyhow::Error::new(Interrupted(format!(
                "interrupted while writing the outputs: all {} runs are finished and kept in {}; no summary.json \
                 was written; run the same command with --resume to write the outputs",
                units::job_units(&scenario).len(),
                store.display()
            )))
        } else {
            e
        }
    })?;
    written.extend(job_files);
    // The job is complete and marked by summary.json, so its units are no longer needed.
    units::clear(&store)?;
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
    // After Ctrl-C the job must not be marked finished, even though its files are complete.
    if interrupt::requested() {
        return Err(Interrupted(format!("interrupted before {} was written", output::SUMMARY_FILE)).into());
    }
    written.push(output::write_summary(dir, &summary)?);
    Ok((summary, written))
}

/// Makes `store` ready for the job: a new, empty store, or with `resume` the store of the
/// same scenario left by an interrupted job (a store of another scenario is refused).
fn open_store(store: &Path, scenario: &Scenario, resume: bool, quiet: bool) -> Result<()> {
    if !resume {
        return units::create(store, scenario);
    }
    let hash = units::scenario_hash(scenario);
    match units::stored_hash(store) {
        None => {
            if !quiet {
                eprintln!("nothing to resume in {} (no unit store); running every run", store.display());
            }
            units::create(store, scenario)
        }
        Some(stored) if stored == hash => {
            if !quiet {
                let total = units::job_units(scenario).len();
                let done = units::finished(store).len().min(total);
                eprintln!("resuming: {done} of {total} runs are already finished in {}", store.display());
            }
            Ok(())
        }
        Some(stored) => Err(UsageError(format!(
            "cannot resume: {} holds runs of another scenario (hash {stored}; this one is {hash}): the scenario \
             file, --runs or --seed changed since; run without --resume to start over, or compare with the \
             scenario it holds, {}",
            store.display(),
            store.join(units::SCENARIO_FILE).display()
        ))
        .into()),
    }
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
/// variant, then run, whatever order the workers finish in. Ctrl-C stops it with `Interrupted`.
pub fn run_all(scenario: &Scenario, pool: &rayon::ThreadPool, progress: &ProgressBar) -> Result<Vec<Vec<RunResult>>> {
    Ok(run_recorded(scenario, pool, progress, None, None)?.0)
}

/// As `run_all`; the run `record` names, if any, is also recorded (keeping a frame every so
/// many steps) and its recording returned. With a unit `store`, runs found there are loaded
/// instead of run, and every run finished is saved there at once.
fn run_recorded(
    scenario: &Scenario,
    pool: &rayon::ThreadPool,
    progress: &ProgressBar,
    record: Option<(Target, u64)>,
    store: Option<&Path>,
) -> Result<(Vec<Vec<RunResult>>, Option<Recording>)> {
    let jobs = units::job_units(scenario);
    let parallelism = step_parallelism(scenario, jobs.len(), pool);
    let keep_going = || !interrupt::requested();
    let flat: Vec<Option<(RunResult, Option<Recording>)>> = pool.install(|| {
        jobs.par_iter()
            .map(|&unit| -> Result<_> {
                if interrupt::requested() {
                    return Ok(None);
                }
                let Unit { variant_idx, run_idx } = unit;
                let variant = &scenario.variants[variant_idx];
                let policy = BuiltinPolicy::from_spec(variant.policy);
                let seed = RunSeed::for_run(scenario.seed, run_idx);
                let outcome = match record {
                    // The recorded run is always run again: its recording is not in the store.
                    Some((target, every)) if target == (Target { variant_idx, run_idx }) => {
                        let mut recording = Recording::new(every, variant.total_steps());
                        simulate_while(
                            scenario,
                            variant,
                            &policy,
                            seed,
                            parallelism,
                            |sim| recording.record(sim),
                            &keep_going,
                        )
                        .map(|result| (result, Some(recording)))
                    }
                    _ => match store.and_then(|dir| units::load(dir, unit)) {
                        Some(result) => Some((result, None)),
                        None => simulate_while(scenario, variant, &policy, seed, parallelism, |_| {}, &keep_going)
                            .map(|result| (result, None)),
                    },
                };
                if let (Some((result, _)), Some(dir)) = (&outcome, store) {
                    units::save(dir, unit, result)?;
                }
                if outcome.is_some() {
                    progress.inc(1);
                }
                Ok(outcome)
            })
            .collect::<Result<_>>()
    })?;
    let finished = flat.iter().filter(|o| o.is_some()).count();
    if finished < jobs.len() {
        let kept = match store {
            Some(dir) => format!(
                "are kept in {}; no summary.json was written; run the same command with --resume to run the other {}",
                dir.display(),
                jobs.len() - finished
            ),
            None => String::from("were finished; no output was written for it"),
        };
        return Err(Interrupted(format!(
            "interrupted: {finished} of {} runs of `{}` {kept}",
            jobs.len(),
            scenario.name
        ))
        .into());
    }
    let mut recording = None;
    let flat: Vec<RunResult> = flat
        .into_iter()
        .flatten()
        .map(|(result, recorded)| {
            recording = recording.take().or(recorded);
            result
        })
        .collect();
    let runs = scenario.runs as usize;
    let mut flat = flat.into_iter();
    let by_variant = (0..scenario.variants.len()).map(|_| flat.by_ref().take(runs).collect()).collect();
    Ok((by_variant, recording))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cancellable_loop_gives_the_library_result_or_nothing() {
        let scenario = forage::config::parse("[[phase]]\nsteps = 60\nred_fraction = 0.3\n", "t").unwrap();
        for variant in &scenario.variants {
            let policy = BuiltinPolicy::from_spec(variant.policy);
            let seed = RunSeed::for_run(scenario.seed, 3);
            let full = simulate_while(&scenario, variant, &policy, seed, Parallelism::Sequential, |_| {}, &|| true);
            assert_eq!(full, Some(forage::simulate(&scenario, variant, &policy, seed)));
            let calls = std::cell::Cell::new(0);
            let stopped = simulate_while(&scenario, variant, &policy, seed, Parallelism::Sequential, |_| {}, &|| {
                calls.set(calls.get() + 1);
                calls.get() < 10
            });
            assert_eq!(stopped, None);
        }
    }
}
