//! The recording file `recording.json`: a library `Recording` encoded compactly, and decoded
//! again for the GIF export. Version 1 files (two tasks) are upgraded to version 2 as they are
//! read, so `forage view` opens both.
//!
//! Small things (names, the task list, geometry, the starting thresholds, the per-step
//! measures) are plain JSON. The bulky streams are little-endian binary records in base64, so
//! that a fig3 run of 20 robots and 3000 steps stays near a megabyte and the browser decodes it
//! in milliseconds. A task is its index in `tasks` (0 to 7), stored in 3 bits:
//!
//! - `frames`: for each kept step, for each robot: x, y as i16 in units of
//!   `position_scale_m`, heading as u8 in units of 2π/256, and a state byte
//!   `task + 8 × behaviour` (behaviour codes as in `forage::record::Behaviour`);
//! - `threshold_data` (only when thresholds adapt): for each kept step, for each robot, its
//!   threshold for each task as u16 in units of 1/65535;
//! - `stimulus_data` (only when the policy keeps per-robot stimuli): for each kept step, for
//!   each robot, its stimulus for each task as u16 in units of `stimulus_scale` (65535: none
//!   yet);
//! - `pucks`: per event, step u32, puck u32, x i16, y i16, flags u8 (bits 0–2: colour, bit 3:
//!   present);
//! - `histories`: per observation, step u32, robot u32, length u16, History1's estimate of each
//!   task's demand as u16 in units of 1/10000 (65535: none), then the history oldest first, one
//!   task per 4 bits (low nibble first) in `ceil(history_length / 2)` bytes;
//! - `status_data` (only when the variant has robot events): per change of a robot's status,
//!   step u32, robot u32, status u8 (`forage::record::status_code`), with the events
//!   themselves as plain JSON in `events`. A file without events has neither field, so it is
//!   the file this format wrote before robots could change.

use std::f64::consts::TAU;
use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use forage::Scenario;
use forage::record::Recording;

use forage::experiment::job::Unit;
use forage::model::measure;

use super::base64::base64_encode;
use crate::cli::UsageError;
use crate::cli::output::{RECORDING_FILE, write_atomic};

pub const FORMAT: &str = "forage-recording";
pub const VERSION: u32 = 2;

/// Bytes per robot per frame, per puck event, and in a history event before its estimates.
pub const ROBOT_BYTES: usize = 6;
pub const PUCK_BYTES: usize = 13;
pub const HISTORY_HEAD_BYTES: usize = 10;
pub const STATUS_BYTES: usize = 9;
/// A task code's bits in a state byte or puck flags; the behaviour, or the present bit, is above.
pub const TASK_BITS: u32 = 3;
pub const TASK_MASK: u8 = (1 << TASK_BITS) - 1;
/// The u16 that stands for "none" (an empty history's estimate, a stimulus not set yet).
pub const NONE: u16 = u16::MAX;
/// Units of the binary thresholds (θ ∈ [0, 1]) and estimates.
pub const THRESHOLD_UNITS: f64 = 65535.0;
pub const ESTIMATE_UNITS: f64 = 10000.0;

/// A task as the file lists it: its name and its colour, `#rrggbb`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskEntry {
    pub name: String,
    pub colour: String,
}

#[derive(Debug, Serialize, Deserialize)]
pub struct RecordingFile {
    pub format: String,
    pub version: u32,
    pub scenario: String,
    pub variant: String,
    pub policy: String,
    pub run: u64,
    pub seed: u64,
    pub total_steps: u64,
    pub record_every: u64,
    pub robots: usize,
    pub pucks: usize,
    pub history_length: usize,
    pub arena_radius_m: f64,
    pub robot_radius_m: f64,
    pub camera_half_angle_rad: f64,
    pub camera_range_m: f64,
    pub ir_range_m: f64,
    /// The IR sensors' directions relative to the heading.
    pub ir_angles_rad: Vec<f64>,
    pub position_scale_m: f64,
    /// The tasks, in index order (2 to `MAX_TASKS`).
    pub tasks: Vec<TaskEntry>,
    /// (first step, last step, each task's share of the demand) of each phase.
    pub phases: Vec<(u64, u64, Vec<f64>)>,
    /// Each robot's threshold for each task after set-up: `thresholds[robot][task]`.
    pub thresholds: Vec<Vec<f64>>,
    pub measures: Measures,
    pub frame_steps: Vec<u64>,
    pub frames: String,
    /// The thresholds at every kept frame when they adapt; `None` when they are fixed.
    pub threshold_data: Option<String>,
    /// The value of one unit of `stimulus_data`.
    pub stimulus_scale: Option<f64>,
    /// The robots' stimuli at every kept frame when the policy keeps them; `None` otherwise.
    pub stimulus_data: Option<String>,
    pub puck_events: usize,
    pub puck_data: String,
    pub history_events: usize,
    pub history_data: String,
    /// The run's robot events with the robots each touched; absent without events.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub events: Option<Vec<EventEntry>>,
    /// The number of records in `status_data`; absent without events.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub status_changes: Option<usize>,
    /// Every change of a robot's status; absent without events.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub status_data: Option<String>,
}

/// An event as the file lists it: its step, its kind (`remove`, `fail`, `add`, `restore`) and
/// the robots it touched, ascending.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventEntry {
    pub step: u64,
    pub kind: String,
    pub robots: Vec<usize>,
}

/// The per-step measures, one column per field of the scenario's measure list
/// (`forage::model::measure::step_fields`) in its order, one entry per step from step 0.
#[derive(Debug, Default)]
pub struct Measures(pub Vec<(String, Vec<serde_json::Value>)>);

impl Measures {
    pub fn of(steps: &[forage::StepMeasures], tasks: &[&str]) -> Measures {
        Measures(
            measure::step_fields(tasks)
                .into_iter()
                .map(|f| {
                    let values = steps.iter().map(|m| f.kind.json(f.read(m))).collect();
                    (f.name, values)
                })
                .collect(),
        )
    }

    /// The column `name` as numbers; a recording without it is of another format.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, UsageError> {
        let (_, values) =
            self.0.iter().find(|(n, _)| n == name).ok_or_else(|| {
                UsageError(format!("the recording has no `{name}` measure (another format version?)"))
            })?;
        Ok(values.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
    }
}

impl Serialize for Measures {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, values) in &self.0 {
            map.serialize_entry(name, values)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Measures {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let map = std::collections::BTreeMap::<String, Vec<serde_json::Value>>::deserialize(deserializer)?;
        Ok(Measures(map.into_iter().collect()))
    }
}

/// Parses `--record`'s value: empty (the first variant's first run), `VARIANT` (its first
/// run) or `VARIANT:RUN` (runs count from 0).
pub fn parse_target(scenario: &Scenario, text: &str) -> Result<Unit, UsageError> {
    let unit = if text.is_empty() {
        Unit { variant_idx: 0, run_idx: scenario.first_run }
    } else {
        parse_unit(scenario, "--record", text)?
    };
    recordable(scenario, text, unit)
}

/// Parses a flag's `VARIANT` (its first run) or `VARIANT:RUN` (runs count from 0), a run of
/// this job: `--record`'s and `--only`'s value.
pub fn parse_unit(scenario: &Scenario, flag: &str, text: &str) -> Result<Unit, UsageError> {
    let find = |name: &str| scenario.variants.iter().position(|v| v.name == name);
    // A variant name may itself hold a colon; a whole-name match wins.
    let (variant_idx, run_idx) = match (find(text), text.rsplit_once(':')) {
        (Some(idx), _) => (idx, scenario.first_run),
        (None, Some((name, run))) => {
            let idx = find(name).ok_or_else(|| unknown_variant(scenario, flag, name))?;
            let run: u64 = run
                .trim()
                .parse()
                .map_err(|_| UsageError(format!("{flag} {text}: `{run}` is not a run number (runs count from 0)")))?;
            (idx, run)
        }
        (None, None) => return Err(unknown_variant(scenario, flag, text)),
    };
    let runs = scenario.first_run..scenario.first_run + scenario.runs;
    if !runs.contains(&run_idx) {
        return Err(UsageError(format!(
            "{flag} {text}: run {run_idx} is out of range; this job has {}, numbered {} to {}",
            crate::cli::count(scenario.runs, "run", "runs"),
            runs.start,
            runs.end - 1
        )));
    }
    Ok(Unit { variant_idx, run_idx })
}

/// `unit` if its run fits a recording's binary streams, or the limit it exceeds.
fn recordable(scenario: &Scenario, text: &str, unit: Unit) -> Result<Unit, UsageError> {
    let variant = &scenario.variants[unit.variant_idx];
    // The binary streams store steps and robot and puck indices as u32, history lengths as u16.
    let limits = [
        (variant.total_steps(), u64::from(u32::MAX), "steps"),
        (variant.world.robots as u64, u64::from(u32::MAX), "robots"),
        (variant.world.pucks as u64, u64::from(u32::MAX), "pucks"),
        (variant.history_length as u64, u64::from(u16::MAX), "history_length"),
    ];
    for (value, max, what) in limits {
        if value > max {
            return Err(UsageError(format!(
                "{}: variant `{}` has {what} = {value}, more than a recording holds (at most {max})",
                if text.is_empty() { String::from("--record") } else { format!("--record {text}") },
                variant.name
            )));
        }
    }
    Ok(unit)
}

fn unknown_variant(scenario: &Scenario, flag: &str, name: &str) -> UsageError {
    let names: Vec<String> = scenario.variants.iter().map(|v| format!("`{}`", v.name)).collect();
    // `forage run --record fig3` reads `fig3` as the variant; say how to mean the scenario.
    let hint = if forage::experiment::builtin::load(name).is_some() || name.ends_with(".toml") {
        format!("; to name a run of scenario `{name}`, put the scenario before {flag}")
    } else {
        String::new()
    };
    UsageError(format!(
        "{flag}: no variant is named `{name}`; the variants are {} (give VARIANT or VARIANT:RUN){hint}",
        names.join(", ")
    ))
}

/// A value in `units` per 1 as a u16 below `NONE`.
fn fixed_point(value: f64, units: f64) -> u16 {
    (value * units).round().clamp(0.0, f64::from(NONE - 1)) as u16
}

/// A threshold, in [0, 1], in units of 1/65535 (every u16 is a threshold: none is missing).
fn threshold_code(theta: f64) -> u16 {
    (theta.clamp(0.0, 1.0) * THRESHOLD_UNITS).round() as u16
}

/// Encodes `recording` of run `target` of `scenario`.
pub fn encode(scenario: &Scenario, target: Unit, recording: &Recording) -> RecordingFile {
    let variant = &scenario.variants[target.variant_idx];
    let g = &recording.geometry;
    let n_tasks = recording.n_tasks;
    // i16 positions: the arena's radius maps to 32000 units, a resolution of 0.3 mm in fig3.
    let position_scale_m = g.arena_radius_m / 32000.0;
    let quantise = |v: f64| (v / position_scale_m).round().clamp(-32767.0, 32767.0) as i16;
    let n_robots = recording.thresholds.len();

    let mut frames = Vec::with_capacity(recording.frames.len() * n_robots * ROBOT_BYTES);
    for frame in &recording.frames {
        for pose in &frame.robots {
            frames.extend(quantise(pose.position.x).to_le_bytes());
            frames.extend(quantise(pose.position.y).to_le_bytes());
            frames.push(((pose.heading_rad.rem_euclid(TAU) / TAU * 256.0).round() as u32 % 256) as u8);
            frames.push(pose.task.0 | (pose.behaviour as u8) << TASK_BITS);
        }
    }
    // Thresholds adapt in every frame or in none; a frame without them holds the starting ones.
    let threshold_data = recording.frames.iter().any(|f| !f.thresholds.is_empty()).then(|| {
        let mut bytes = Vec::with_capacity(recording.frames.len() * n_robots * n_tasks * 2);
        for frame in &recording.frames {
            let thresholds = if frame.thresholds.is_empty() { &recording.thresholds } else { &frame.thresholds };
            for theta in thresholds {
                for &t in &theta[..n_tasks] {
                    bytes.extend(threshold_code(t).to_le_bytes());
                }
            }
        }
        base64_encode(&bytes)
    });
    // Stimuli are kept in units that put the largest recorded one at 65534.
    let largest_stimulus = recording
        .frames
        .iter()
        .flat_map(|f| f.stimuli.iter().flatten())
        .flat_map(|s| s[..n_tasks].iter().copied())
        .filter(|s| s.is_finite())
        .fold(None, |max: Option<f64>, s| Some(max.map_or(s, |m| m.max(s))));
    let stimulus_scale = largest_stimulus.map(|max| if max > 0.0 { max / f64::from(NONE - 1) } else { 1.0 });
    let stimulus_data = stimulus_scale.map(|scale| {
        let mut bytes = Vec::with_capacity(recording.frames.len() * n_robots * n_tasks * 2);
        for frame in &recording.frames {
            for robot_idx in 0..n_robots {
                match frame.stimuli.get(robot_idx).copied().flatten() {
                    Some(stimuli) => {
                        for &s in &stimuli[..n_tasks] {
                            bytes.extend(fixed_point(s, 1.0 / scale).to_le_bytes());
                        }
                    }
                    None => bytes.extend(std::iter::repeat_n(NONE.to_le_bytes(), n_tasks).flatten()),
                }
            }
        }
        base64_encode(&bytes)
    });
    let mut pucks = Vec::with_capacity(recording.puck_events.len() * PUCK_BYTES);
    for event in &recording.puck_events {
        pucks.extend((event.step as u32).to_le_bytes());
        pucks.extend((event.puck_idx as u32).to_le_bytes());
        pucks.extend(quantise(event.puck.position.x).to_le_bytes());
        pucks.extend(quantise(event.puck.position.y).to_le_bytes());
        pucks.push(event.puck.colour.0 & TASK_MASK | u8::from(event.puck.present) << TASK_BITS);
    }
    let entry_bytes = recording.history_length.div_ceil(2);
    let width = history_width(n_tasks, recording.history_length);
    let mut histories = Vec::with_capacity(recording.histories.len() * width);
    for event in &recording.histories {
        histories.extend((event.step as u32).to_le_bytes());
        histories.extend((event.robot_idx as u32).to_le_bytes());
        histories.extend((event.history.len() as u16).to_le_bytes());
        for task in 0..n_tasks {
            let estimate = event.estimate.map_or(NONE, |e| fixed_point(e[task], ESTIMATE_UNITS));
            histories.extend(estimate.to_le_bytes());
        }
        let mut entries = vec![0u8; entry_bytes];
        for (i, task) in event.history.iter().enumerate() {
            entries[i / 2] |= (task.0 & 0xf) << (4 * (i % 2));
        }
        histories.extend(entries);
    }
    let status_data = recording.has_events.then(|| {
        let mut bytes = Vec::with_capacity(recording.statuses.len() * STATUS_BYTES);
        for change in &recording.statuses {
            bytes.extend((change.step as u32).to_le_bytes());
            bytes.extend((change.robot_idx as u32).to_le_bytes());
            bytes.push(forage::record::status_code(change.status));
        }
        base64_encode(&bytes)
    });
    let events = recording.has_events.then(|| {
        recording
            .events
            .iter()
            .map(|e| EventEntry { step: e.step, kind: e.kind.key().into(), robots: e.robots.clone() })
            .collect()
    });
    RecordingFile {
        format: FORMAT.into(),
        version: VERSION,
        scenario: scenario.name.clone(),
        variant: variant.name.clone(),
        policy: variant.policy.key().into(),
        run: target.run_idx,
        seed: scenario.seed,
        total_steps: recording.total_steps,
        record_every: recording.every,
        robots: n_robots,
        pucks: recording.n_pucks,
        history_length: recording.history_length,
        arena_radius_m: g.arena_radius_m,
        robot_radius_m: g.robot_radius_m,
        camera_half_angle_rad: g.camera_half_angle_rad,
        camera_range_m: g.camera_range_m,
        ir_range_m: g.ir_range_m,
        ir_angles_rad: forage::record::ir_angles_rad().to_vec(),
        position_scale_m,
        tasks: scenario
            .tasks
            .iter()
            .map(|t| TaskEntry { name: t.name.clone(), colour: t.colour.to_string() })
            .collect(),
        phases: variant
            .phase_bounds()
            .into_iter()
            .zip(&variant.phases)
            .map(|((s, e), p)| (s, e, p.shares.clone()))
            .collect(),
        thresholds: recording.thresholds.iter().map(|t| t[..n_tasks].to_vec()).collect(),
        measures: Measures::of(&recording.measures, &scenario.task_names()),
        frame_steps: recording.frames.iter().map(|f| f.step).collect(),
        frames: base64_encode(&frames),
        threshold_data,
        stimulus_scale,
        stimulus_data,
        puck_events: recording.puck_events.len(),
        puck_data: base64_encode(&pucks),
        history_events: recording.histories.len(),
        history_data: base64_encode(&histories),
        events,
        status_changes: recording.has_events.then_some(recording.statuses.len()),
        status_data,
    }
}

/// Bytes of one history event of a file with `n_tasks` tasks and histories of `history_length`.
pub fn history_width(n_tasks: usize, history_length: usize) -> usize {
    HISTORY_HEAD_BYTES + 2 * n_tasks + history_length.div_ceil(2)
}

/// Writes `file` into `dir` atomically; returns its path.
pub fn write(dir: &Path, file: &RecordingFile) -> Result<std::path::PathBuf> {
    write_atomic(dir, RECORDING_FILE, |w| {
        serde_json::to_writer(&mut *w, file)?;
        Ok(std::io::Write::write_all(w, b"\n")?)
    })
}

#[cfg(test)]
#[path = "record_tests.rs"]
pub(crate) mod tests;
