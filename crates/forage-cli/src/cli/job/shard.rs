//! Shards: the deterministic, cost-balanced split of a job's units into N slices, and the
//! `shard.json` that describes a shard folder (a unit store of one slice, for `forage merge`).

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use forage::Scenario;
use forage::experiment::job::{self, Unit};

use crate::cli::UsageError;
use crate::cli::output::write_atomic;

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

/// The units of each of `count` shards. Units are dealt largest estimated cost first (robots ×
/// steps) to the least loaded shard, ties to the lower unit and the lower shard, so the split
/// is a pure function of the scenario and `count`.
pub fn assign(scenario: &Scenario, count: usize) -> Vec<Vec<Unit>> {
    let cost = |unit: &Unit| {
        let variant = &scenario.variants[unit.variant_idx];
        variant.world.robots as u128 * u128::from(variant.total_steps())
    };
    let mut units = job::units(scenario);
    // A stable sort keeps output order among equal costs.
    units.sort_by_key(|u| std::cmp::Reverse(cost(u)));
    let mut shards: Vec<Vec<Unit>> = vec![Vec::new(); count];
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
pub struct ShardInfo {
    pub scenario: String,
    pub scenario_hash: String,
    pub index: usize,
    pub count: usize,
    /// The slice's units as (variant, run) pairs.
    pub units: Vec<(usize, u64)>,
    /// Where the task's log goes, when the scheduler said (`FORAGE_SHARD_LOG`).
    pub log: Option<String>,
}

pub const SHARD_FILE: &str = "shard.json";

impl ShardInfo {
    /// Whether the slice holds `unit`.
    pub fn holds(&self, unit: Unit) -> bool {
        self.units.contains(&(unit.variant_idx, unit.run_idx))
    }

    /// Writes `dir/shard.json` (temporary name, then rename).
    pub fn write(&self, dir: &Path) -> Result<()> {
        write_atomic(dir, SHARD_FILE, |w| {
            serde_json::to_writer_pretty(&mut *w, self)?;
            Ok(std::io::Write::write_all(w, b"\n")?)
        })?;
        Ok(())
    }

    /// Reads `dir/shard.json`; a folder without one is not a shard folder.
    pub fn read(dir: &Path) -> Result<ShardInfo, UsageError> {
        let path = dir.join(SHARD_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            UsageError(format!("{} is not a shard folder (cannot read {}: {e})", dir.display(), path.display()))
        })?;
        serde_json::from_str(&text).map_err(|e| UsageError(format!("{}: not a shard description: {e}", path.display())))
    }
}

/// The log of shard `index` when the scheduler names logs by shard (`…shard-3.log`) and
/// another shard's log is known: a failed task may have left no shard folder at all.
pub fn sibling_log(infos: &[ShardInfo], index: usize) -> Option<String> {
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
        let s = forage::experiment::builtin::load("fig8").unwrap().unwrap();
        for count in [1, 3, 4, 7] {
            let shards = assign(&s, count);
            let mut all: Vec<Unit> = shards.iter().flatten().copied().collect();
            all.sort_unstable();
            assert_eq!(all, job::units(&s));
            let sizes: Vec<usize> = shards.iter().map(|s| s.len()).collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
            assert_eq!(assign(&s, count), shards, "assignment must be deterministic");
        }
    }
}
