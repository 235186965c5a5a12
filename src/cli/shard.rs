//! Shards and merge: `forage run SCENARIO --shard I/N` runs the I-th of N deterministic,
//! cost-balanced slices of a job's (variant, run) units into a shard folder (a unit store plus
//! the resolved scenario and its hash), and `forage merge OUT SHARD_DIR...` checks the shards
//! and writes the usual outputs, byte-identical to running the whole job on one machine.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::{RunResult, Scenario, config, simulate};

use super::run::{progress_bar, thread_pool, write_job};
use super::units::{self, Unit};
use super::{UsageError, output};

/// Which slice of the job a shard runs: `index` of `count`, counting from 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Parses `I/N` with 1 ≤ I ≤ N.
pub fn parse_shard(text: &str) -> Result<Shard, UsageError> {
    let bad = || UsageError(format!("--shard expects I/N with 1 ≤ I ≤ N (e.g. 2/8), found `{text}`"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let index: usize = i.trim().parse().map_err(|_| bad())?;
    let count: usize = n.trim().parse().map_err(|_| bad())?;
    if index == 0 || count == 0 || index > count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

/// Every (variant, run) unit of the job, in output order.
pub fn job_units(scenario: &Scenario) -> Vec<(usize, u64)> {
    (0..scenario.variants.len()).flat_map(|v| (0..scenario.runs).map(move |r| (v, r))).collect()
}

/// The units of each of `count` shards. Units are dealt largest estimated cost first (robots ×
/// steps) to the least loaded shard, ties to the lower unit and the lower shard, so the split
/// is a pure function of the scenario and `count`.
pub fn assign(scenario: &Scenario, count: usize) -> Vec<Vec<(usize, u64)>> {
    let cost = |&(v, _): &(usize, u64)| {
        let variant = &scenario.variants[v];
        variant.world.robots as u128 * u128::from(variant.total_steps())
    };
    let mut units = job_units(scenario);
    // A stable sort keeps output order among equal costs.
    units.sort_by_key(|u| std::cmp::Reverse(cost(u)));
    let mut shards: Vec<Vec<(usize, u64)>> = vec![Vec::new(); count];
    let mut load = vec![0u128; count];
    for unit in units {
        let lightest = (0..count).min_by_key(|&s| (load[s], s)).unwrap_or(0);
        load[lightest] += cost(&unit);
        shards[lightest].push(unit);
    }
    for shard in &mut shards {
        shard.sort_unstable();
    }
    shards
}

/// What a shard folder says about itself.
#[derive(Debug, Serialize, Deserialize)]
struct ShardInfo {
    scenario: String,
    scenario_hash: String,
    index: usize,
    count: usize,
    units: Vec<(usize, u64)>,
    /// Where the task's log goes, when the scheduler said (`FORAGE_SHARD_LOG`).
    log: Option<String>,
}

const SHARD_FILE: &str = "shard.json";

/// Runs shard `shard` of `scenario` into `dir`.
pub fn run_shard(scenario: &Scenario, shard: Shard, threads: usize, dir: &Path, quiet: bool) -> Result<()> {
    let units = assign(scenario, shard.count).swap_remove(shard.index - 1);
    std::fs::create_dir_all(dir)
        .map_err(|e| UsageError(format!("cannot create shard folder {}: {e}", dir.display())))?;
    // A shard folder is a unit store made afresh: a folder reused for another job or split
    // keeps none of the old units.
    let hash = units::scenario_hash(scenario);
    units::create(dir, scenario)?;
    let info = ShardInfo {
        scenario: scenario.name.clone(),
        scenario_hash: hash.clone(),
        index: shard.index,
        count: shard.count,
        units: units.clone(),
        log: std::env::var("FORAGE_SHARD_LOG").ok(),
    };
    std::fs::write(dir.join(SHARD_FILE), serde_json::to_string_pretty(&info)? + "\n")?;
    let pool = thread_pool(threads)?;
    let progress = progress_bar(units.len() as u64, &format!("shard {}/{}", shard.index, shard.count), quiet);
    pool.install(|| {
        units.par_iter().try_for_each(|&(variant_idx, run_idx)| -> Result<()> {
            let variant = &scenario.variants[variant_idx];
            let policy = BuiltinPolicy::from_spec(variant.policy);
            let result = simulate(scenario, variant, &policy, RunSeed::for_run(scenario.seed, run_idx));
            units::save(dir, Unit { variant_idx, run_idx }, &result)?;
            progress.inc(1);
            Ok(())
        })
    })?;
    progress.finish_and_clear();
    if !quiet {
        println!(
            "shard {}/{} of {}: {} runs written to {}",
            shard.index,
            shard.count,
            scenario.name,
            units.len(),
            dir.display()
        );
    }
    Ok(())
}

/// Checks the shards and writes the job's outputs into `out`.
pub fn merge(out: &Path, shard_dirs: &[PathBuf], quiet: bool) -> Result<()> {
    if shard_dirs.is_empty() {
        return Err(UsageError("forage merge needs at least one shard folder".into()).into());
    }
    let mut infos = Vec::with_capacity(shard_dirs.len());
    for dir in shard_dirs {
        let path = dir.join(SHARD_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            UsageError(format!("{} is not a shard folder (cannot read {}: {e})", dir.display(), path.display()))
        })?;
        let info: ShardInfo = serde_json::from_str(&text)
            .map_err(|e| UsageError(format!("{}: not a shard description: {e}", path.display())))?;
        infos.push(info);
    }
    let first = &infos[0];
    for (dir, info) in shard_dirs.iter().zip(&infos) {
        let stored = units::stored_hash(dir);
        if info.scenario_hash != first.scenario_hash
            || info.count != first.count
            || stored.as_ref() != Some(&info.scenario_hash)
        {
            return Err(UsageError(format!(
                "{} belongs to another job (scenario {} hash {}, {} shards) than {} (scenario {} hash {}, {} shards)",
                dir.display(),
                info.scenario,
                info.scenario_hash,
                info.count,
                shard_dirs[0].display(),
                first.scenario,
                first.scenario_hash,
                first.count
            ))
            .into());
        }
    }
    let scenario_path = shard_dirs[0].join(output::SCENARIO_FILE);
    let text =
        std::fs::read_to_string(&scenario_path).with_context(|| format!("cannot read {}", scenario_path.display()))?;
    let scenario = config::parse(&text, &scenario_path.display().to_string())?;
    if units::scenario_hash(&scenario) != first.scenario_hash {
        return Err(UsageError(format!("{} does not match the hash in its shard.json", scenario_path.display())).into());
    }

    // Every unit must be in exactly one shard folder.
    let expected = assign(&scenario, first.count);
    let finished: Vec<Vec<Unit>> = shard_dirs.iter().map(|d| units::finished(d)).collect();
    let mut problems = Vec::new();
    let mut found: Vec<(usize, u64, &Path)> = Vec::new();
    for (v, r) in job_units(&scenario) {
        let unit = Unit { variant_idx: v, run_idx: r };
        let holders: Vec<&Path> = shard_dirs
            .iter()
            .zip(&infos)
            .zip(&finished)
            .filter(|((_, info), done)| done.contains(&unit) && info.units.contains(&(v, r)))
            .map(|((d, _), _)| d.as_path())
            .collect();
        let name = &scenario.variants[v].name;
        match holders.as_slice() {
            [one] => found.push((v, r, one)),
            [] => {
                let shard_idx = expected.iter().position(|s| s.contains(&(v, r))).unwrap_or(0);
                let owner = infos.iter().zip(shard_dirs).find(|(i, _)| i.index == shard_idx + 1);
                let where_ = match owner {
                    Some((info, dir)) => match &info.log {
                        Some(log) => {
                            format!("shard {}/{} ({}); see its log {log}", shard_idx + 1, first.count, dir.display())
                        }
                        None => format!("shard {}/{} ({})", shard_idx + 1, first.count, dir.display()),
                    },
                    None => match sibling_log(&infos, shard_idx + 1) {
                        Some(log) => format!(
                            "shard {}/{}, whose folder was not given; see its log {log}",
                            shard_idx + 1,
                            first.count
                        ),
                        None => format!("shard {}/{}, whose folder was not given", shard_idx + 1, first.count),
                    },
                };
                problems.push(format!("missing: variant \"{name}\" run {r}, from {where_}"));
            }
            many => problems.push(format!(
                "doubled: variant \"{name}\" run {r} is in {}",
                many.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(" and ")
            )),
        }
    }
    if !problems.is_empty() {
        let shown: Vec<&str> = problems.iter().take(20).map(|s| s.as_str()).collect();
        let more = problems.len().saturating_sub(shown.len());
        let tail = if more > 0 { format!("\n  … and {more} more") } else { String::new() };
        return Err(UsageError(format!(
            "cannot merge: {} of {} runs are not there exactly once:\n  {}{tail}",
            problems.len(),
            job_units(&scenario).len(),
            shown.join("\n  ")
        ))
        .into());
    }
    let mut results: Vec<Vec<RunResult>> = (0..scenario.variants.len()).map(|_| Vec::new()).collect();
    for (v, r, dir) in found {
        let variant = &scenario.variants[v];
        let expect = (variant.total_steps() as usize + 1, variant.world.robots);
        let result = units::load(dir, Unit { variant_idx: v, run_idx: r })
            .filter(|result| (result.steps.len(), result.robots.len()) == expect)
            .ok_or_else(|| {
                UsageError(format!(
                    "cannot merge: the file of variant \"{}\" run {r} in {} is damaged or of another size; rerun that shard",
                    variant.name,
                    dir.display()
                ))
            })?;
        results[v].push(result);
    }
    output::prepare_dir(out)?;
    let (_, written) = write_job(out, &scenario, &results)?;
    if !quiet {
        println!("merged {} shards of {} into {}", shard_dirs.len(), scenario.name, out.display());
        for path in written {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// The log of shard `index` when the scheduler names logs by shard (`…shard-3.log`) and
/// another shard's log is known: a failed task may have left no shard folder at all.
fn sibling_log(infos: &[ShardInfo], index: usize) -> Option<String> {
    infos.iter().find_map(|info| {
        let log = info.log.as_ref()?;
        let suffix = format!("shard-{}.log", info.index);
        log.strip_suffix(&suffix).map(|stem| format!("{stem}shard-{index}.log"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_specs() {
        assert_eq!(parse_shard("2/8").unwrap(), Shard { index: 2, count: 8 });
        for bad in ["0/4", "5/4", "1/0", "x/2", "3", "1/2/3", ""] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_cover_every_unit_once_and_balance() {
        let s = forage::builtin::load("fig8").unwrap().unwrap();
        for count in [1, 3, 4, 7] {
            let shards = assign(&s, count);
            let mut all: Vec<(usize, u64)> = shards.iter().flatten().copied().collect();
            all.sort_unstable();
            assert_eq!(all, job_units(&s));
            let sizes: Vec<usize> = shards.iter().map(|s| s.len()).collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
            assert_eq!(assign(&s, count), shards, "assignment must be deterministic");
        }
    }
}
