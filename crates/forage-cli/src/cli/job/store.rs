//! The unit store: a folder holding the finished runs ("units") of a job, one file per run, so
//! that an interrupted job can be resumed and a job can be split over machines and merged.
//!
//! A job is an ordered list of units `(variant_idx, run_idx)` (`forage::experiment::job`). A
//! store is a folder (by convention `OUT/units/`) with:
//! - `hash`: the 64-bit FNV-1a hash of the resolved scenario (`config::to_toml`), in hex;
//! - `scenario.toml`: that resolved scenario, for people and for `forage merge`;
//! - `<variant_idx>-<run_idx>.bin`: one finished run, written under a temporary name and
//!   renamed into place, so a file under its final name is always complete.
//!
//! A unit file is little-endian: the magic `FRGUNIT4`, the variant and run indices, the number
//! of steps, of robots, of task slots stored and of phases (u64 each), every step's measures,
//! every robot's tallies and every phase's indices in the order of the measure tables
//! (`forage::model::measure::{step_fields, robot_fields}` for that many slots, and
//! `phase_fields`; each value as wide as its kind: counts of robots 4 bytes, other counts and
//! reals' IEEE bits 8), and last the FNV-1a hash of all the bytes before it.
//! Reals are stored as bits, so a round trip is bit-exact. The slots stored are those up to the
//! last that holds a value other than zero bits (at least two), so a two-task run costs what it
//! did before there could be more tasks; the slots left out read back as zero, which is what
//! they held. A unit of an older format fails its magic and is simply run again.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use forage::experiment::job::Unit;
use forage::model::measure::{self, Field, PhaseIndices, RobotTally, StepMeasures};
use forage::model::scenario::MAX_TASKS;
use forage::{RunResult, Scenario, config};

use crate::cli::UsageError;
use crate::cli::output::write_atomic;

/// The store's folder name inside a job's output folder.
pub const UNITS_DIR: &str = "units";
pub const HASH_FILE: &str = "hash";
pub const SCENARIO_FILE: &str = "scenario.toml";
const MAGIC: &[u8; 8] = b"FRGUNIT4";

/// The task slots of the measures; they are named only for the field lists.
const SLOTS: [&str; MAX_TASKS] = ["t0", "t1", "t2", "t3", "t4", "t5", "t6", "t7"];

/// The field lists of `n_slots` task slots.
fn fields(n_slots: usize) -> (Vec<Field<StepMeasures>>, Vec<Field<RobotTally>>) {
    (measure::step_fields(&SLOTS[..n_slots]), measure::robot_fields(&SLOTS[..n_slots]))
}

/// The fewest task slots (at least two) that hold every value of `result` other than zero bits.
fn slots_used(result: &RunResult) -> usize {
    let (step_fields, robot_fields) = fields(MAX_TASKS);
    let step_last = result.steps.iter().flat_map(|m| step_fields.iter().filter(|f| f.read(m) != 0).map(Field::task));
    let robot_last = result.robots.iter().flat_map(|r| robot_fields.iter().filter(|f| f.read(r) != 0).map(Field::task));
    step_last.chain(robot_last).max().map_or(2, |t| (t + 1).max(2))
}
const UNIT_EXT: &str = "bin";

/// 64-bit FNV-1a.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// The hash that identifies a scenario's job: FNV-1a of its resolved text, 16 hex digits.
pub fn scenario_hash(scenario: &Scenario) -> String {
    format!("{:016x}", fnv1a64(config::to_toml(scenario).as_bytes()))
}

/// The store's folder for a job's output folder.
pub fn store_dir(out_dir: &Path) -> PathBuf {
    out_dir.join(UNITS_DIR)
}

/// Creates an empty store for `scenario` in `dir`, removing the units of any earlier job.
pub fn create(dir: &Path, scenario: &Scenario) -> Result<()> {
    clear(dir)?;
    fs::create_dir_all(dir).map_err(|e| UsageError(format!("cannot create the unit store {}: {e}", dir.display())))?;
    write_atomic(dir, SCENARIO_FILE, |w| Ok(std::io::Write::write_all(w, config::to_toml(scenario).as_bytes())?))?;
    // The hash goes last: a store with a hash file is complete and describes its scenario.
    write_atomic(dir, HASH_FILE, |w| {
        Ok(std::io::Write::write_all(w, format!("{}\n", scenario_hash(scenario)).as_bytes())?)
    })?;
    Ok(())
}

/// The hash a store was created with, if `dir` holds a store.
pub fn stored_hash(dir: &Path) -> Option<String> {
    fs::read_to_string(dir.join(HASH_FILE)).ok().map(|s| s.trim().to_string())
}

fn unit_name(unit: Unit) -> String {
    format!("{}-{}.{UNIT_EXT}", unit.variant_idx, unit.run_idx)
}

/// Writes a finished run into the store (temporary name, then rename). Unlike the outputs, a
/// unit is not synced to disk: it must survive the process (Ctrl-C, `kill -9`), and after a
/// power loss a torn unit fails its checksum and is run again, so a sync per run would only
/// slow every job down.
pub fn save(dir: &Path, unit: Unit, result: &RunResult) -> Result<()> {
    let name = unit_name(unit);
    let path = dir.join(&name);
    let temp = dir.join(format!(".{name}.tmp"));
    fs::write(&temp, encode(unit, result)).with_context(|| format!("cannot write {}", temp.display()))?;
    fs::rename(&temp, &path).with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(())
}

/// A finished run from the store; `None` when it is missing or not a complete, intact unit
/// of that index (the run is then simply run again).
pub fn load(dir: &Path, unit: Unit) -> Option<RunResult> {
    let bytes = fs::read(dir.join(unit_name(unit))).ok()?;
    let (found, result) = decode(&bytes)?;
    (found == unit).then_some(result)
}

/// The units whose files are in the store, sorted (by name only; `load` checks the content).
pub fn finished(dir: &Path) -> Vec<Unit> {
    let Ok(entries) = fs::read_dir(dir) else { return Vec::new() };
    let mut units: Vec<Unit> =
        entries.filter_map(|e| e.ok()).filter_map(|e| parse_unit_name(&e.file_name().to_string_lossy())).collect();
    units.sort();
    units
}

fn parse_unit_name(name: &str) -> Option<Unit> {
    let stem = name.strip_suffix(&format!(".{UNIT_EXT}"))?;
    let (variant, run) = stem.split_once('-')?;
    Some(Unit { variant_idx: variant.parse().ok()?, run_idx: run.parse().ok()? })
}

/// Whether a file named `name` in a store folder is the store's: a unit, its temporary file,
/// the hash or the scenario.
pub fn owns(name: &str) -> bool {
    parse_unit_name(name).is_some()
        || name == HASH_FILE
        || name == SCENARIO_FILE
        || (name.starts_with('.') && name.ends_with(".tmp"))
}

/// Removes a store: its unit files, temporary files, hash and scenario, then the folder if
/// that left it empty. Files the store does not own are left alone.
pub fn clear(dir: &Path) -> Result<()> {
    let Ok(entries) = fs::read_dir(dir) else { return Ok(()) };
    for entry in entries.filter_map(|e| e.ok()) {
        let name = entry.file_name().to_string_lossy().into_owned();
        if owns(&name) {
            fs::remove_file(entry.path()).with_context(|| format!("cannot remove {}", entry.path().display()))?;
        }
    }
    // A folder that still holds someone else's files stays.
    let _ = fs::remove_dir(dir);
    Ok(())
}

/// A unit's bytes (see the module documentation for the layout).
pub fn encode(unit: Unit, result: &RunResult) -> Vec<u8> {
    let n_slots = slots_used(result);
    let (step_fields, robot_fields) = fields(n_slots);
    let step_width = measure::record_width(&step_fields);
    let robot_width = measure::record_width(&robot_fields);
    let phase_fields = measure::phase_fields();
    let phase_width = measure::record_width(&phase_fields);
    let mut out = Vec::with_capacity(
        56 + result.steps.len() * step_width
            + result.robots.len() * robot_width
            + result.phases.len() * phase_width
            + 8,
    );
    out.extend_from_slice(MAGIC);
    let header = [
        unit.variant_idx as u64,
        unit.run_idx,
        result.steps.len() as u64,
        result.robots.len() as u64,
        n_slots as u64,
        result.phases.len() as u64,
    ];
    for v in header {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for m in &result.steps {
        put_record(&mut out, &step_fields, m);
    }
    for t in &result.robots {
        put_record(&mut out, &robot_fields, t);
    }
    for p in &result.phases {
        put_record(&mut out, &phase_fields, p);
    }
    let check = fnv1a64(&out);
    out.extend_from_slice(&check.to_le_bytes());
    out
}

fn put_record<T>(out: &mut Vec<u8>, fields: &[Field<T>], record: &T) {
    for field in fields {
        let raw = field.read(record);
        out.extend_from_slice(&raw.to_le_bytes()[..field.kind.width()]);
    }
}

/// Reads bytes written by `encode`; `None` unless they are complete and intact.
pub fn decode(bytes: &[u8]) -> Option<(Unit, RunResult)> {
    let body_len = bytes.len().checked_sub(8)?;
    let (body, check) = bytes.split_at(body_len);
    if fnv1a64(body) != u64::from_le_bytes(check.try_into().ok()?) {
        return None;
    }
    let mut r = Reader { bytes: body };
    if r.take(8)? != MAGIC {
        return None;
    }
    let unit = Unit { variant_idx: usize::try_from(r.u64()?).ok()?, run_idx: r.u64()? };
    let n_steps = usize::try_from(r.u64()?).ok()?;
    let n_robots = usize::try_from(r.u64()?).ok()?;
    let n_slots = usize::try_from(r.u64()?).ok().filter(|n| (2..=MAX_TASKS).contains(n))?;
    let n_phases = usize::try_from(r.u64()?).ok()?;
    // The counts must match the bytes there are, so a corrupt count cannot make a huge vector.
    let (step_fields, robot_fields) = fields(n_slots);
    let phase_fields = measure::phase_fields();
    let expected = n_steps
        .checked_mul(measure::record_width(&step_fields))?
        .checked_add(n_robots.checked_mul(measure::record_width(&robot_fields))?)?
        .checked_add(n_phases.checked_mul(measure::record_width(&phase_fields))?)?;
    if r.bytes.len() != expected {
        return None;
    }
    let steps: Vec<StepMeasures> = (0..n_steps).map(|_| r.record(&step_fields)).collect::<Option<_>>()?;
    let robots: Vec<RobotTally> = (0..n_robots).map(|_| r.record(&robot_fields)).collect::<Option<_>>()?;
    let phases: Vec<PhaseIndices> = (0..n_phases).map(|_| r.record(&phase_fields)).collect::<Option<_>>()?;
    if steps.is_empty() || phases.is_empty() {
        // Invariant of RunResult: it holds step 0 and every phase, of which there is one at least.
        return None;
    }
    Some((unit, RunResult { steps, robots, phases }))
}

struct Reader<'a> {
    bytes: &'a [u8],
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        if self.bytes.len() < n {
            return None;
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Some(head)
    }

    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    /// A value of `width` little-endian bytes.
    fn raw(&mut self, width: usize) -> Option<u64> {
        let mut bytes = [0u8; 8];
        bytes[..width].copy_from_slice(self.take(width)?);
        Some(u64::from_le_bytes(bytes))
    }

    fn record<T: Default>(&mut self, fields: &[Field<T>]) -> Option<T> {
        let mut record = T::default();
        for field in fields {
            field.write(&mut record, self.raw(field.kind.width())?);
        }
        Some(record)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> RunResult {
        let steps = (0..5)
            .map(|i| StepMeasures {
                step: i,
                task_robots: [7 + i as u32, 1, 0, 0, 0, 0, 0, 9],
                foraged: [i, 2 * i, 0, 0, 0, 0, 5, 0],
                switches_to: [3, u64::MAX, 0, 0, 1, 0, 0, 0],
                puck_share: [0.1 + i as f64 / 3.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, f64::MIN_POSITIVE],
                wandering_steps: 11,
                blocked: 12,
                decisions: 13,
                moving_steps: 14,
                active_robots: 15,
            })
            .collect();
        let robots = vec![
            RobotTally {
                theta: [0.123456789, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25],
                theta_end: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.75],
                foraged: [1, 2, 0, 0, 0, 0, 0, 3],
                switches_to: [3, 4, 0, 0, 0, 0, 5, 0],
                steps_on: [6, 7, 0, 0, 0, 0, 0, 1],
                decisions: 8,
                removed_at: 9,
                ..RobotTally::default()
            },
            RobotTally {
                theta: [f64::MIN_POSITIVE; 8],
                theta_end: [0.3; 8],
                foraged: [0; 8],
                switches_to: [0, 9, 0, 0, 0, 0, 0, 0],
                restored_at: 0,
                ..RobotTally::default()
            },
        ];
        let phases = vec![
            PhaseIndices { start: 0, end: 2, ..PhaseIndices::default() },
            PhaseIndices {
                start: 2,
                end: 4,
                indices: forage::experiment::dol::Indices {
                    robots_to_tasks: 0.1,
                    tasks_to_robots: f64::MIN_POSITIVE,
                    symmetric: 1.0 / 3.0,
                    specialisation_f: -0.25,
                },
            },
        ];
        RunResult { steps, robots, phases }
    }

    #[test]
    fn a_unit_round_trips_bit_for_bit() {
        let unit = Unit { variant_idx: 3, run_idx: 17 };
        let bytes = encode(unit, &sample());
        // The sample's thresholds fill every slot, so all eight are stored: a step is
        // 8 + 8 × (4 + 8 + 8 + 8) + 4 × 8 + 4 bytes, a robot 5 × 8 × 8 + 5 × 8, a phase 6 × 8.
        assert_eq!(bytes.len(), 8 + 48 + 5 * 268 + 2 * 360 + 2 * 48 + 8);
        let (back_unit, back) = decode(&bytes).unwrap();
        assert_eq!(back_unit, unit);
        assert_eq!(back, sample());
    }

    #[test]
    fn a_unit_stores_only_the_slots_in_use() {
        let unit = Unit { variant_idx: 0, run_idx: 1 };
        let check = |last_slot: usize, want_slots: usize| {
            // The sample with every slot from the third on emptied, then one value in `last_slot`.
            let mut result = sample();
            for m in &mut result.steps {
                m.task_robots[2..].fill(0);
                m.foraged[2..].fill(0);
                m.switches_to[2..].fill(0);
                m.puck_share[2..].fill(0.0);
            }
            for r in &mut result.robots {
                r.theta[2..].fill(0.0);
                r.theta_end[2..].fill(0.0);
                r.foraged[2..].fill(0);
                r.switches_to[2..].fill(0);
                r.steps_on[2..].fill(0);
            }
            result.steps[1].puck_share[last_slot] = 0.25;
            let bytes = encode(unit, &result);
            assert_eq!(
                bytes.len(),
                8 + 48 + 5 * (44 + 28 * want_slots) + 2 * (40 + 40 * want_slots) + 2 * 48 + 8,
                "slot {last_slot}"
            );
            assert_eq!(decode(&bytes).unwrap(), (unit, result), "slot {last_slot}");
        };
        check(0, 2);
        check(1, 2);
        check(2, 3);
        check(7, 8);
    }

    #[test]
    fn a_truncated_or_altered_unit_is_refused() {
        let bytes = encode(Unit { variant_idx: 0, run_idx: 0 }, &sample());
        for len in [0, 7, 8, 40, bytes.len() - 1] {
            assert!(decode(&bytes[..len]).is_none(), "length {len}");
        }
        let mut flipped = bytes.clone();
        flipped[50] ^= 1;
        assert!(decode(&flipped).is_none());
    }

    #[test]
    fn a_store_saves_lists_loads_and_clears() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join(UNITS_DIR);
        let scenario = config::parse("runs = 2\n", "t").unwrap();
        create(&dir, &scenario).unwrap();
        assert_eq!(stored_hash(&dir), Some(scenario_hash(&scenario)));
        let unit = Unit { variant_idx: 1, run_idx: 1 };
        save(&dir, unit, &sample()).unwrap();
        assert_eq!(finished(&dir), vec![unit]);
        assert_eq!(load(&dir, unit), Some(sample()));
        assert_eq!(load(&dir, Unit { variant_idx: 0, run_idx: 1 }), None);
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        clear(&dir).unwrap();
        assert_eq!(finished(&dir), vec![]);
        assert!(dir.join("notes.txt").exists(), "a file the store does not own is kept");
        assert_eq!(forage::experiment::job::units(&scenario).len(), 2 * scenario.variants.len());
    }
}
