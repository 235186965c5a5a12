//! The unit store: one file per finished (variant, run) unit of a job, so that a job can be
//! split into shards on many machines and put back together bit for bit. A unit file holds a
//! `RunResult` as little-endian integers and f64 bit patterns, so reading it back gives exactly
//! the values that were computed.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use forage::{RobotTally, RunResult, Scenario, StepMeasures, config};

const MAGIC: &[u8; 8] = b"FORAGEU2";

/// A 64-bit FNV-1a hash of the fully resolved scenario text, in hex: two jobs with the same
/// hash run the same scenario.
pub fn scenario_hash(scenario: &Scenario) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in config::to_toml(scenario).bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

pub fn unit_path(dir: &Path, variant_idx: usize, run_idx: u64) -> PathBuf {
    dir.join(format!("unit-{variant_idx}-{run_idx}.bin"))
}

/// Writes unit (variant_idx, run_idx) of the job whose scenario hashes to `hash` into `dir`,
/// through a temporary file. The header names the job and the unit, so that a stale file left
/// by another job is recognised instead of merged.
pub fn save(dir: &Path, hash: &str, variant_idx: usize, run_idx: u64, result: &RunResult) -> Result<()> {
    let mut bytes = Vec::with_capacity(48 + result.steps.len() * 88 + result.robots.len() * 40);
    bytes.extend_from_slice(MAGIC);
    let mut put = |v: u64| bytes.extend_from_slice(&v.to_le_bytes());
    put(u64::from_str_radix(hash, 16).unwrap_or(0));
    put(variant_idx as u64);
    put(run_idx);
    put(result.steps.len() as u64);
    put(result.robots.len() as u64);
    for m in &result.steps {
        for v in [
            m.step,
            u64::from(m.red_robots),
            m.foraged[0],
            m.foraged[1],
            m.switches_to[0],
            m.switches_to[1],
            m.red_puck_fraction.to_bits(),
            m.wandering_steps,
            m.blocked,
            m.decisions,
            m.moving_steps,
        ] {
            put(v);
        }
    }
    for t in &result.robots {
        for v in [t.theta_red.to_bits(), t.foraged[0], t.foraged[1], t.switches_to[0], t.switches_to[1]] {
            put(v);
        }
    }
    let path = unit_path(dir, variant_idx, run_idx);
    let temp = dir.join(format!(".unit-{variant_idx}-{run_idx}.tmp"));
    let mut file = std::fs::File::create(&temp).with_context(|| format!("cannot create {}", temp.display()))?;
    file.write_all(&bytes)?;
    file.sync_all()?;
    std::fs::rename(&temp, &path).with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(())
}

/// Reads unit (variant_idx, run_idx) of the job `hash` from `dir`; `None` when it is not there.
/// A file of another job or unit, or one of the wrong size for `expect` = (steps, robots), is an
/// error that names the file.
pub fn load(
    dir: &Path,
    hash: &str,
    variant_idx: usize,
    run_idx: u64,
    expect: (usize, usize),
) -> Result<Option<RunResult>> {
    let path = unit_path(dir, variant_idx, run_idx);
    let bytes = match std::fs::read(&path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    if bytes.len() < 48 || &bytes[..8] != MAGIC || (bytes.len() - 8) % 8 != 0 {
        bail!("{} is not a forage unit file", path.display());
    }
    let mut words = bytes[8..].chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().unwrap_or([0; 8])));
    let mut next = || words.next().with_context(|| format!("{} is truncated", path.display()));
    let header = (next()?, next()?, next()?);
    if header != (u64::from_str_radix(hash, 16).unwrap_or(0), variant_idx as u64, run_idx) {
        bail!(
            "{} belongs to another job or unit (scenario hash {:016x}, unit {}-{}); remove it and rerun its shard",
            path.display(),
            header.0,
            header.1,
            header.2
        );
    }
    let (n_steps, n_robots) = (next()? as usize, next()? as usize);
    let expected_len = n_steps.checked_mul(11).and_then(|a| n_robots.checked_mul(5).and_then(|b| a.checked_add(b)));
    if (n_steps, n_robots) != expect || expected_len.and_then(|w| w.checked_mul(8)) != Some(bytes.len() - 48) {
        bail!(
            "{} holds {n_steps} steps and {n_robots} robots; the scenario needs {} and {}",
            path.display(),
            expect.0,
            expect.1
        );
    }
    let mut steps = Vec::with_capacity(n_steps);
    for _ in 0..n_steps {
        steps.push(StepMeasures {
            step: next()?,
            red_robots: next()? as u32,
            foraged: [next()?, next()?],
            switches_to: [next()?, next()?],
            red_puck_fraction: f64::from_bits(next()?),
            wandering_steps: next()?,
            blocked: next()?,
            decisions: next()?,
            moving_steps: next()?,
        });
    }
    let mut robots = Vec::with_capacity(n_robots);
    for _ in 0..n_robots {
        robots.push(RobotTally {
            theta_red: f64::from_bits(next()?),
            foraged: [next()?, next()?],
            switches_to: [next()?, next()?],
        });
    }
    Ok(Some(RunResult { steps, robots }))
}

/// Removes every unit file (and temporary) from `dir`, for a folder that starts a new job.
pub fn clear(dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if (name.starts_with("unit-") && name.ends_with(".bin"))
            || (name.starts_with(".unit-") && name.ends_with(".tmp"))
        {
            std::fs::remove_file(entry.path()).with_context(|| format!("cannot remove {}", entry.path().display()))?;
        }
    }
    Ok(())
}
