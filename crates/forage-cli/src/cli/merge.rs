//! `forage merge OUT SHARD_DIR...`: checks that shard folders (`forage run --shard`) hold
//! every unit of one job exactly once, and writes the usual outputs from them, byte-identical
//! to running the whole job on one machine.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use forage::experiment::job::{self, Unit};
use forage::{RunResult, config};

use crate::cli::job::interrupt::{self, Interrupted};
use crate::cli::job::shard::{self, ShardInfo, assign};
use crate::cli::job::store;
use crate::cli::{UsageError, count, output};

/// Checks the shards and writes the job's outputs into `out`.
pub fn merge(out: &Path, shard_dirs: &[PathBuf], quiet: bool, force: bool, format: output::Formats) -> Result<()> {
    if shard_dirs.is_empty() {
        return Err(UsageError("forage merge needs at least one shard folder".into()).into());
    }
    let infos: Vec<ShardInfo> = shard_dirs.iter().map(|dir| ShardInfo::read(dir)).collect::<Result<_, _>>()?;
    let first = &infos[0];
    for (dir, info) in shard_dirs.iter().zip(&infos) {
        let stored = store::stored_hash(dir);
        if info.scenario_hash != first.scenario_hash
            || info.count != first.count
            || stored.as_ref() != Some(&info.scenario_hash)
        {
            return Err(UsageError(format!(
                "{} belongs to another job (scenario {} hash {}, {}) than {} (scenario {} hash {}, {})",
                dir.display(),
                info.scenario,
                info.scenario_hash,
                count(info.count as u64, "shard", "shards"),
                shard_dirs[0].display(),
                first.scenario,
                first.scenario_hash,
                count(first.count as u64, "shard", "shards")
            ))
            .into());
        }
    }
    let scenario_path = shard_dirs[0].join(output::SCENARIO_FILE);
    let text =
        std::fs::read_to_string(&scenario_path).with_context(|| format!("cannot read {}", scenario_path.display()))?;
    let scenario = config::parse(&text, &scenario_path.display().to_string())?;
    if store::scenario_hash(&scenario) != first.scenario_hash {
        return Err(UsageError(format!("{} does not match the hash in its shard.json", scenario_path.display())).into());
    }

    // Every unit must be in exactly one shard folder.
    let expected = assign(&scenario, first.count);
    let finished: Vec<Vec<Unit>> = shard_dirs.iter().map(|d| store::finished(d)).collect();
    let mut problems = Vec::new();
    let mut found: Vec<(Unit, &Path)> = Vec::new();
    for unit in job::units(&scenario) {
        let (v, r) = (unit.variant_idx, unit.run_idx);
        let holders: Vec<&Path> = shard_dirs
            .iter()
            .zip(&infos)
            .zip(&finished)
            .filter(|((_, info), done)| done.contains(&unit) && info.holds(unit))
            .map(|((d, _), _)| d.as_path())
            .collect();
        let name = &scenario.variants[v].name;
        match holders.as_slice() {
            [one] => found.push((unit, *one)),
            [] => {
                let shard_idx = expected.iter().position(|s| s.contains(&unit)).unwrap_or(0);
                let owner = infos.iter().zip(shard_dirs).find(|(i, _)| i.index == shard_idx + 1);
                let where_ = match owner {
                    Some((info, dir)) => match &info.log {
                        Some(log) => {
                            format!("shard {}/{} ({}); see its log {log}", shard_idx + 1, first.count, dir.display())
                        }
                        None => format!("shard {}/{} ({})", shard_idx + 1, first.count, dir.display()),
                    },
                    None => match shard::sibling_log(&infos, shard_idx + 1) {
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
            "cannot merge: {} of {} {} not there exactly once:\n  {}{tail}",
            problems.len(),
            count(job::units(&scenario).len() as u64, "run", "runs"),
            if problems.len() == 1 { "is" } else { "are" },
            shown.join("\n  ")
        ))
        .into());
    }
    let mut results: Vec<Vec<RunResult>> = (0..scenario.variants.len()).map(|_| Vec::new()).collect();
    for (unit, dir) in found {
        let (v, r) = (unit.variant_idx, unit.run_idx);
        let variant = &scenario.variants[v];
        let expect = (variant.total_steps() as usize + 1, variant.robot_slots(), variant.phases.len());
        let result = store::load(dir, unit)
            .filter(|result| (result.steps.len(), result.robots.len(), result.phases.len()) == expect)
            .ok_or_else(|| {
                UsageError(format!(
                    "cannot merge: the file of variant \"{}\" run {r} in {} is damaged, of another size or written by another version of forage; rerun that shard",
                    variant.name,
                    dir.display()
                ))
            })?;
        results[v].push(result);
    }
    crate::cli::run::refuse_another_finished_job(out, &scenario, force)?;
    output::prepare_dir(out, force)?;
    let Ok((_, written)) = output::write_job(out, &scenario, &results, format, &[], &interrupt::keep_going)? else {
        return Err(Interrupted(format!(
            "interrupted while writing the merged outputs; no summary.json was written in {}; the shard folders \
             are untouched: run the same command again",
            out.display()
        ))
        .into());
    };
    if !quiet {
        println!(
            "merged {} of {} into {}",
            count(shard_dirs.len() as u64, "shard", "shards"),
            scenario.name,
            out.display()
        );
        for path in written {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
