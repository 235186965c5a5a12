//! `forage run`: a whole job into its output folder (every unit kept in `OUT/units/` as it
//! finishes, the store removed once `summary.json` is written), or with `--shard I/N` one
//! cost-balanced slice of it into a shard folder for `forage merge`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};

use forage::Scenario;
use forage::experiment::job::{self, RecordUnit};
use forage::experiment::summary::Summary;

use crate::cli::args::RunArgs;
use crate::cli::job::interrupt::{self, Interrupted};
use crate::cli::job::shard::{self, ShardInfo};
use crate::cli::job::{self as runtime, guard, store};
use crate::cli::output::{self, table};
use crate::cli::replay::{record, view};
use crate::cli::{UsageError, count, source};

pub fn execute_run(args: &RunArgs) -> Result<()> {
    let mut scenario = source::load(&args.scenario)?;
    args.job.apply(&mut scenario)?;
    let mut default_out = PathBuf::from("forage-out").join(&scenario.name);
    if let Some(text) = &args.only {
        let unit = record::parse_unit(&scenario, "--only", text)?;
        let variant = output::safe_name(&scenario.variants[unit.variant_idx].name);
        default_out = PathBuf::from("forage-out").join(format!("{}-only-{variant}-{}", scenario.name, unit.run_idx));
        scenario = only(scenario, unit);
    }
    let threads = runtime::default_threads(args.job.threads);
    if !args.guards.force {
        guard::check(&scenario, threads, args.guards.max_output_gb, args.guards.max_memory_gb)?;
    }
    match &args.shard {
        Some(spec) => run_shard(args, &scenario, spec, threads),
        None => run_whole(args, &scenario, threads, default_out),
    }
}

/// The job of `unit` alone: its variant as a scenario of its own (swept variants keep the
/// values the sweep gave them), one run from `first_run` = the unit's run, so that the seed,
/// and with it every row, is the one it has in the whole job, and the resolved scenario.toml
/// repeats exactly this run.
fn only(mut scenario: Scenario, unit: job::Unit) -> Scenario {
    let mut variant = scenario.variants.swap_remove(unit.variant_idx);
    variant.sweep = None;
    scenario.variants = vec![variant];
    scenario.sweeps.clear();
    scenario.first_run = unit.run_idx;
    scenario.runs = 1;
    scenario
}

fn run_whole(args: &RunArgs, scenario: &Scenario, threads: usize, default_out: PathBuf) -> Result<()> {
    let out_dir = args.job.out.clone().unwrap_or(default_out);
    refuse_another_finished_job(&out_dir, scenario, args.guards.force)?;
    let record = args
        .record
        .as_deref()
        .map(|text| record::parse_target(scenario, text))
        .transpose()?
        .map(|unit| RecordUnit { unit, every: args.record_every.unwrap_or(1) });
    let units = job::units(scenario);
    announce_time(args, scenario, &units, threads)?;
    let started = Instant::now();
    let pool = runtime::thread_pool(threads)?;
    output::prepare_dir(&out_dir, args.guards.force)?;
    let store = store::store_dir(&out_dir);
    let resumed = runtime::open_store(&store, scenario, args.resume, args.job.quiet)?;
    if let (Some(done), false) = (resumed, args.job.quiet) {
        eprintln!(
            "resuming: {} of {} already finished in {}",
            done.min(units.len()),
            count(units.len() as u64, "run", "runs"),
            store.display()
        );
    }
    let progress = runtime::progress_bar(units.len() as u64, &scenario.name, args.job.quiet);
    let hint = "run the same command with --resume to run the others";
    let ran = runtime::run_units(scenario, &units, &store, &pool, &progress, record, hint, None);
    progress.finish_and_clear();
    let (results, recording) = ran?;
    let results = job::by_variant(scenario, results);
    // Every run is kept in the store until summary.json is written, so a failure from here on
    // (a full disk) loses none, and says so.
    let kept = || {
        format!(
            "the outputs were not written: all {} finished and kept in {}; fix the cause that follows \
             (a full disk: free some space) and run the same command with --resume to write them",
            count(units.len() as u64, "run is", "runs are"),
            store.display()
        )
    };
    // The recording goes first, so that summary.json stays the last file written.
    let mut written = Vec::new();
    let mut replay = None;
    if let (Some(record), Some(recording)) = (record, recording) {
        let file = record::encode(scenario, record.unit, &recording);
        written.push(record::write(&out_dir, &file).with_context(kept)?);
        if args.view {
            let path = view::write_html(&out_dir, &file).with_context(kept)?;
            written.push(path.clone());
            replay = Some(path);
        }
    }
    // On the job's pool, which draws the figures at once.
    let job_written = pool
        .install(|| output::write_job(&out_dir, scenario, &results, args.format, &written, &interrupt::keep_going))
        .with_context(kept)?;
    let Ok((summary, job_files)) = job_written else {
        return Err(Interrupted(format!(
            "interrupted while writing the outputs: all {} finished and kept in {}; no output was put in \
             place and no summary.json was written; run the same command with --resume to write them",
            count(units.len() as u64, "run is", "runs are"),
            store.display()
        ))
        .into());
    };
    written.extend(job_files);
    // The job is complete and marked by summary.json, so its units are no longer needed.
    store::clear(&store)?;
    if !args.job.quiet {
        print_report(scenario, &summary, &written, threads, started.elapsed().as_secs_f64(), args.interval);
    }
    if let (Some(path), false) = (replay, args.job.quiet) {
        println!("replay: {}", path.display());
    }
    Ok(())
}

/// `--shard I/N`: the slice's units into a shard folder, which is their unit store plus
/// `shard.json`. With `--resume`, a folder holding part of the same slice goes on.
fn run_shard(args: &RunArgs, scenario: &Scenario, spec: &str, threads: usize) -> Result<()> {
    let shard = shard::parse_shard(spec)?;
    let n_units = scenario.runs * scenario.variants.len() as u64;
    if shard.count as u64 > n_units {
        let n_units = count(n_units, "run", "runs");
        return Err(UsageError(format!("--shard {spec}: the job has only {n_units} to share out")).into());
    }
    let dir = args.job.out.clone().unwrap_or_else(|| {
        PathBuf::from("forage-out").join(format!("{}-shard-{}-of-{}", scenario.name, shard.index, shard.count))
    });
    let units = shard::assign(scenario, shard.count).swap_remove(shard.index - 1);
    refuse_another_finished_job(&dir, scenario, args.guards.force)?;
    announce_time(args, scenario, &units, threads)?;
    output::prepare_dir_owning(&dir, args.guards.force, &|name| store::owns(name) || name == shard::SHARD_FILE)?;
    let info = ShardInfo {
        scenario: scenario.name.clone(),
        scenario_hash: store::scenario_hash(scenario),
        index: shard.index,
        count: shard.count,
        units: units.iter().map(|u| (u.variant_idx, u.run_idx)).collect(),
        log: std::env::var("FORAGE_SHARD_LOG").ok(),
    };
    let resume = args.resume && same_slice(&dir, &info);
    // A shard folder is a unit store: one reused for another job or split keeps none of the
    // old units.
    runtime::open_store(&dir, scenario, resume, args.job.quiet)?;
    info.write(&dir)?;
    let pool = runtime::thread_pool(threads)?;
    let label = format!("shard {}/{}", shard.index, shard.count);
    let progress = runtime::progress_bar(units.len() as u64, &label, args.job.quiet);
    let hint = "run the same command with --resume to run the others";
    let ran = runtime::run_units(scenario, &units, &dir, &pool, &progress, None, hint, None);
    progress.finish_and_clear();
    ran?;
    if !args.job.quiet {
        println!(
            "{label} of {}: {} written to {}",
            scenario.name,
            count(units.len() as u64, "run", "runs"),
            dir.display()
        );
    }
    Ok(())
}

/// Refuses (unless `force`) to write into `dir` when it holds the finished job of another
/// scenario: preparing the folder would remove that job's outputs, and a folder is easily
/// named by mistake (a hint followed without its scenario runs fig3). The same scenario's
/// folder is its own, so rerunning it there replaces it as before. The scenario is told by
/// name, as the default folder `forage-out/<name>/` is.
pub(crate) fn refuse_another_finished_job(dir: &Path, scenario: &Scenario, force: bool) -> Result<(), UsageError> {
    let summary = dir.join(output::SUMMARY_FILE);
    let Ok(text) = std::fs::read_to_string(&summary) else { return Ok(()) };
    let finished: Option<String> = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("scenario").and_then(|n| n.as_str()).map(str::to_string));
    match finished {
        Some(name) if name != scenario.name && !force => Err(UsageError(format!(
            "{} holds the finished job of scenario `{name}` ({}); running `{}` there would replace its outputs. \
             Choose another --out, or pass --force to replace them",
            dir.display(),
            summary.display(),
            scenario.name
        ))),
        _ => Ok(()),
    }
}

/// The time guard and the estimate of a long job, as the arguments ask.
fn announce_time(args: &RunArgs, scenario: &Scenario, units: &[job::Unit], threads: usize) -> Result<()> {
    let what = format!("{} of `{}`", count(units.len() as u64, "run", "runs"), scenario.name);
    let (max_hours, announce) = (args.guards.max_hours_in_force(), args.guards.announces(args.job.quiet));
    if let Some(notice) = guard::time_notice(&[(scenario, units)], &scenario.name, &what, threads, max_hours, announce)?
    {
        eprintln!("{notice}");
    }
    Ok(())
}

/// Whether `dir` already describes the slice `info` of the same job (so `--resume` may keep
/// its units).
fn same_slice(dir: &Path, info: &ShardInfo) -> bool {
    ShardInfo::read(dir).is_ok_and(|old| {
        (old.scenario_hash.as_str(), old.index, old.count) == (info.scenario_hash.as_str(), info.index, info.count)
    })
}

fn print_report(
    scenario: &Scenario,
    summary: &Summary,
    written: &[PathBuf],
    threads: usize,
    seconds: f64,
    interval: table::Interval,
) {
    println!(
        "{}: {} × {} × {}, seed {} ({:.2} s on {})\n",
        scenario.name,
        count(scenario.variants.len() as u64, "variant", "variants"),
        count(scenario.runs, "run", "runs"),
        count(scenario.variants.iter().map(|v| v.total_steps()).max().unwrap_or(0), "step", "steps"),
        scenario.seed,
        seconds,
        count(threads as u64, "thread", "threads")
    );
    print!("{}", table::summary_table(scenario, summary, interval));
    println!();
    for path in written {
        println!("wrote {}", path.display());
    }
}
