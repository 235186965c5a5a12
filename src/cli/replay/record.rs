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
//!   task per 4 bits (low nibble first) in `ceil(history_length / 2)` bytes.

use std::f64::consts::TAU;
use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use forage::model::scenario::{MAX_TASKS, Rgb};
use forage::record::{Behaviour, Recording};
use forage::{Scenario, TaskIdx};

use forage::experiment::job::Unit;
use forage::model::measure;

use crate::cli::UsageError;
use crate::cli::output::{RECORDING_FILE, write_atomic};

pub const FORMAT: &str = "forage-recording";
pub const VERSION: u32 = 2;

/// Bytes per robot per frame, per puck event, and in a history event before its estimates.
pub const ROBOT_BYTES: usize = 6;
pub const PUCK_BYTES: usize = 13;
pub const HISTORY_HEAD_BYTES: usize = 10;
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
            "{flag} {text}: run {run_idx} is out of range; this job has {} runs, numbered {} to {}",
            scenario.runs,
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
        ir_angles_rad: (0..forage::world::sensor::N_IR).map(forage::world::sensor::ir_angle_rad).collect(),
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
    }
}

/// Bytes of one history event of a file with `n_tasks` tasks and histories of `history_length`.
pub fn history_width(n_tasks: usize, history_length: usize) -> usize {
    HISTORY_HEAD_BYTES + 2 * n_tasks + history_length.div_ceil(2)
}

/// A robot in a decoded frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotState {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
    pub task: TaskIdx,
    pub behaviour: Behaviour,
}

/// A puck event as decoded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PuckState {
    pub step: u64,
    pub puck_idx: usize,
    pub x_m: f64,
    pub y_m: f64,
    pub colour: TaskIdx,
    pub present: bool,
}

/// An observation as decoded.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryState {
    pub step: u64,
    pub robot_idx: usize,
    pub history: Vec<TaskIdx>,
    /// History1's estimate of each task's demand; `None` for an empty history.
    pub estimate: Option<Vec<f64>>,
}

/// The binary streams of a recording file, decoded and checked for size and codes. The GIF
/// draws frames and pucks only; the histories, thresholds and stimuli are decoded so that a
/// damaged file is refused whole, and read by the tests.
#[cfg_attr(not(test), allow(dead_code, reason = "the GIF has no robot panel"))]
pub struct Decoded {
    pub n_tasks: usize,
    /// `frames[frame_idx][robot_idx]`.
    pub frames: Vec<Vec<RobotState>>,
    pub pucks: Vec<PuckState>,
    pub histories: Vec<HistoryState>,
    /// The starting thresholds, `n_tasks` per robot.
    start_thresholds: Vec<f64>,
    /// The thresholds of every frame when they adapt, `n_tasks` per robot per frame.
    frame_thresholds: Option<Vec<f64>>,
    /// The stimuli of every frame, `n_tasks` per robot per frame, NaN for none yet.
    stimuli: Option<Vec<f64>>,
}

#[cfg_attr(not(test), allow(dead_code, reason = "the GIF has no robot panel"))]
impl Decoded {
    /// Robot `robot_idx`'s thresholds by task in frame `frame_idx`.
    pub fn thresholds(&self, frame_idx: usize, robot_idx: usize) -> &[f64] {
        let n_robots = self.start_thresholds.len() / self.n_tasks;
        let (values, idx) = match &self.frame_thresholds {
            Some(values) => (values, frame_idx * n_robots + robot_idx),
            None => (&self.start_thresholds, robot_idx),
        };
        &values[idx * self.n_tasks..(idx + 1) * self.n_tasks]
    }

    /// Robot `robot_idx`'s stimuli by task in frame `frame_idx`; `None` when the policy keeps
    /// none or the robot has not decided yet.
    pub fn stimuli(&self, frame_idx: usize, robot_idx: usize) -> Option<&[f64]> {
        let n_robots = self.start_thresholds.len() / self.n_tasks;
        let values = self.stimuli.as_ref()?;
        let a = (frame_idx * n_robots + robot_idx) * self.n_tasks;
        let stimuli = &values[a..a + self.n_tasks];
        (!stimuli[0].is_nan()).then_some(stimuli)
    }
}

/// Just enough of a file to know which format it is.
#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
}

impl RecordingFile {
    /// Reads `dir/recording.json`, upgrading a version 1 file; a missing, foreign or damaged
    /// file is a usage error.
    pub fn read(dir: &Path) -> Result<RecordingFile> {
        crate::cli::output::expect_folder(dir, "view")?;
        let path = dir.join(RECORDING_FILE);
        if !path.is_file() {
            return Err(UsageError(format!(
                "{} has no {RECORDING_FILE}; make one with `forage run --record --out {}`",
                dir.display(),
                dir.display()
            ))
            .into());
        }
        let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
        Ok(RecordingFile::parse(&text).map_err(|e| UsageError(format!("{}{e}", path.display())))?)
    }

    /// A recording file's text as this version; errors read after the file's name.
    pub fn parse(text: &str) -> Result<RecordingFile, String> {
        let not_ours = |e: serde_json::Error| format!(" is not a forage recording: {e}");
        let header: Header = serde_json::from_str(text).map_err(not_ours)?;
        if header.format != FORMAT || !(1..=VERSION).contains(&header.version) {
            return Err(format!(
                " is {} version {}; this forage reads {FORMAT} versions 1 and {VERSION}",
                header.format, header.version
            ));
        }
        let file: RecordingFile = if header.version == 1 {
            let value = serde_json::from_str(text).map_err(not_ours)?;
            upgrade_v1(value).map_err(|e| format!(" is a damaged version 1 recording: {e}"))?
        } else {
            serde_json::from_str(text).map_err(not_ours)?
        };
        file.check().map_err(|e| format!(": {}", e.0))?;
        Ok(file)
    }

    /// Checks the plain JSON parts the viewer relies on: 2 to `MAX_TASKS` tasks with colours,
    /// and a threshold per robot and task.
    fn check(&self) -> Result<(), UsageError> {
        let n_tasks = self.tasks.len();
        if !(2..=MAX_TASKS).contains(&n_tasks) {
            return Err(UsageError(format!("the recording has {n_tasks} tasks; a recording has 2 to {MAX_TASKS}")));
        }
        if let Some(task) = self.tasks.iter().find(|t| Rgb::parse(&t.colour).is_none()) {
            return Err(UsageError(format!(
                "task `{}` has the colour `{}`; a colour is written #rrggbb",
                task.name, task.colour
            )));
        }
        if self.thresholds.len() != self.robots || self.thresholds.iter().any(|t| t.len() != n_tasks) {
            return Err(UsageError(format!(
                "the recording's thresholds are not {} robots × {n_tasks} tasks",
                self.robots
            )));
        }
        if self.stimulus_data.is_some() && !self.stimulus_scale.is_some_and(|s| s.is_finite() && s > 0.0) {
            return Err(UsageError("the recording has stimuli but no stimulus_scale".into()));
        }
        Ok(())
    }

    /// The tasks' colours, in index order (checked when the file was read).
    pub fn task_colours(&self) -> Vec<Rgb> {
        self.tasks.iter().map(|t| Rgb::parse(&t.colour).unwrap_or(Rgb(0, 0, 0))).collect()
    }

    pub fn decode(&self) -> Result<Decoded, UsageError> {
        let bad = |what: &str| UsageError(format!("the recording's {what} are damaged"));
        let n_tasks = self.tasks.len();
        let n_robots = self.robots;
        let frame_bytes = base64_decode(&self.frames).ok_or_else(|| bad("frames"))?;
        if frame_bytes.len() != self.frame_steps.len() * n_robots * ROBOT_BYTES {
            return Err(bad("frames"));
        }
        let scale = self.position_scale_m;
        let frames = frame_bytes
            .chunks_exact((n_robots * ROBOT_BYTES).max(1))
            .map(|frame| {
                frame
                    .chunks_exact(ROBOT_BYTES)
                    .map(|r| {
                        let task = r[5] & TASK_MASK;
                        let behaviour = Behaviour::from_code(r[5] >> TASK_BITS).filter(|_| usize::from(task) < n_tasks);
                        Some(RobotState {
                            x_m: f64::from(i16::from_le_bytes([r[0], r[1]])) * scale,
                            y_m: f64::from(i16::from_le_bytes([r[2], r[3]])) * scale,
                            heading_rad: f64::from(r[4]) / 256.0 * TAU,
                            task: TaskIdx(task),
                            behaviour: behaviour?,
                        })
                    })
                    .collect::<Option<Vec<_>>>()
            })
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| bad("frames"))?;
        let puck_bytes = base64_decode(&self.puck_data).ok_or_else(|| bad("pucks"))?;
        if puck_bytes.len() != self.puck_events * PUCK_BYTES {
            return Err(bad("pucks"));
        }
        let pucks = puck_bytes
            .chunks_exact(PUCK_BYTES)
            .map(|p| PuckState {
                step: u64::from(u32::from_le_bytes([p[0], p[1], p[2], p[3]])),
                puck_idx: u32::from_le_bytes([p[4], p[5], p[6], p[7]]) as usize,
                x_m: f64::from(i16::from_le_bytes([p[8], p[9]])) * scale,
                y_m: f64::from(i16::from_le_bytes([p[10], p[11]])) * scale,
                colour: TaskIdx(p[12] & TASK_MASK),
                present: p[12] >> TASK_BITS & 1 == 1,
            })
            .collect::<Vec<_>>();
        if pucks.iter().any(|p| p.puck_idx >= self.pucks || p.colour.index() >= n_tasks) {
            return Err(bad("pucks"));
        }
        let u16s = |bytes: &[u8]| bytes.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect::<Vec<_>>();
        let history_bytes = base64_decode(&self.history_data).ok_or_else(|| bad("histories"))?;
        let width = history_width(n_tasks, self.history_length);
        if history_bytes.len() != self.history_events * width {
            return Err(bad("histories"));
        }
        let histories = history_bytes
            .chunks_exact(width)
            .map(|h| {
                let length = usize::from(u16::from_le_bytes([h[8], h[9]]));
                let estimates = u16s(&h[HISTORY_HEAD_BYTES..HISTORY_HEAD_BYTES + 2 * n_tasks]);
                let entries = &h[HISTORY_HEAD_BYTES + 2 * n_tasks..];
                let history: Vec<TaskIdx> = (0..length.min(self.history_length))
                    .map(|i| TaskIdx(entries[i / 2] >> (4 * (i % 2)) & 0xf))
                    .collect();
                HistoryState {
                    step: u64::from(u32::from_le_bytes([h[0], h[1], h[2], h[3]])),
                    robot_idx: u32::from_le_bytes([h[4], h[5], h[6], h[7]]) as usize,
                    estimate: (estimates[0] != NONE)
                        .then(|| estimates.iter().map(|&e| f64::from(e) / ESTIMATE_UNITS).collect()),
                    history: if length > self.history_length { Vec::new() } else { history },
                }
            })
            .collect::<Vec<_>>();
        let valid = |h: &HistoryState| h.robot_idx < n_robots && h.history.iter().all(|t| t.index() < n_tasks);
        if !histories.iter().all(valid) {
            return Err(bad("histories"));
        }
        let per_frame = self.frame_steps.len() * n_robots * n_tasks;
        let stream = |data: &Option<String>, what: &str| -> Result<Option<Vec<u16>>, UsageError> {
            data.as_ref()
                .map(|text| {
                    let bytes = base64_decode(text).filter(|b| b.len() == 2 * per_frame).ok_or_else(|| bad(what))?;
                    Ok(u16s(&bytes))
                })
                .transpose()
        };
        let frame_thresholds = stream(&self.threshold_data, "thresholds")?
            .map(|values| values.into_iter().map(|t| f64::from(t) / THRESHOLD_UNITS).collect());
        let stimulus_scale = self.stimulus_scale.unwrap_or(1.0);
        let stimuli = stream(&self.stimulus_data, "stimuli")?.map(|values| {
            values.into_iter().map(|s| if s == NONE { f64::NAN } else { f64::from(s) * stimulus_scale }).collect()
        });
        Ok(Decoded {
            n_tasks,
            frames,
            pucks,
            histories,
            start_thresholds: self.thresholds.iter().flatten().copied().collect(),
            frame_thresholds,
            stimuli,
        })
    }
}

/// The two tasks of every version 1 recording, in the colours two-task scenarios have.
fn v1_tasks() -> Vec<TaskEntry> {
    [("red", "#c83232"), ("green", "#28963c")]
        .iter()
        .map(|&(name, colour)| TaskEntry { name: name.into(), colour: colour.into() })
        .collect()
}

/// A version 1 file (two tasks, a task in 1 bit, histories as red/green bits, θ_red only)
/// rewritten as version 2. The streams are re-encoded, the thresholds are θ_red and
/// 1 − θ_red, and measures the file lacks for green are derived from red's and the pucks.
fn upgrade_v1(mut value: serde_json::Value) -> Result<RecordingFile, String> {
    use serde_json::{Value, json};
    let obj = value.as_object_mut().ok_or("not an object")?;
    let field = |obj: &serde_json::Map<String, Value>, key: &str| -> Result<Value, String> {
        obj.get(key).cloned().ok_or_else(|| format!("it has no `{key}`"))
    };
    let number = |v: &Value| v.as_f64().ok_or("a number is expected");
    let stream = |obj: &serde_json::Map<String, Value>, key: &str| -> Result<Vec<u8>, String> {
        field(obj, key)?.as_str().and_then(base64_decode).ok_or_else(|| format!("its `{key}` is not base64"))
    };
    let count = |obj: &serde_json::Map<String, Value>, key: &str| -> Result<usize, String> {
        field(obj, key)?.as_u64().map(|n| n as usize).ok_or_else(|| format!("its `{key}` is not a count"))
    };

    obj.insert("version".into(), json!(2));
    obj.insert("tasks".into(), serde_json::to_value(v1_tasks()).map_err(|e| e.to_string())?);
    let phases = field(obj, "phases")?;
    let phases: Vec<(u64, u64, f64)> = serde_json::from_value(phases).map_err(|e| format!("its phases: {e}"))?;
    let phases: Vec<Value> = phases.into_iter().map(|(s, e, red)| json!([s, e, [red, 1.0 - red]])).collect();
    obj.insert("phases".into(), Value::Array(phases));
    let thresholds = field(obj, "thresholds_red")?;
    let thresholds = thresholds.as_array().ok_or("its `thresholds_red` is not an array")?;
    let thresholds: Vec<Value> =
        thresholds.iter().map(|t| number(t).map(|t| json!([t, 1.0 - t]))).collect::<Result<_, _>>()?;
    obj.insert("thresholds".into(), Value::Array(thresholds));
    obj.remove("thresholds_red");

    // A state byte `task + 2 × behaviour` becomes `task + 8 × behaviour`.
    let mut frames = stream(obj, "frames")?;
    if frames.len() % ROBOT_BYTES != 0 {
        return Err("its frames are damaged".into());
    }
    for robot in frames.chunks_exact_mut(ROBOT_BYTES) {
        robot[5] = robot[5] & 1 | (robot[5] >> 1) << TASK_BITS;
    }
    obj.insert("frames".into(), json!(base64_encode(&frames)));
    // Flags: colour in bit 0 and present in bit 1 become colour in bits 0–2 and present in bit 3.
    let mut pucks = stream(obj, "puck_data")?;
    if pucks.len() % PUCK_BYTES != 0 {
        return Err("its pucks are damaged".into());
    }
    for puck in pucks.chunks_exact_mut(PUCK_BYTES) {
        puck[12] = puck[12] & 1 | (puck[12] >> 1 & 1) << TASK_BITS;
    }
    obj.insert("puck_data".into(), json!(base64_encode(&pucks)));
    // A history of bits (1 = green) with the red estimate becomes one of nibbles with both.
    let history_length = count(obj, "history_length")?;
    let old_width = 12 + history_length.div_ceil(8);
    let old = stream(obj, "history_data")?;
    if old.len() % old_width != 0 {
        return Err("its histories are damaged".into());
    }
    let mut histories = Vec::with_capacity(old.len() / old_width * history_width(2, history_length));
    for h in old.chunks_exact(old_width) {
        histories.extend(&h[..10]);
        let red = u16::from_le_bytes([h[10], h[11]]);
        let green = if red == NONE { NONE } else { (ESTIMATE_UNITS as u16).saturating_sub(red) };
        histories.extend(red.to_le_bytes());
        histories.extend(green.to_le_bytes());
        let length = usize::from(u16::from_le_bytes([h[8], h[9]])).min(history_length);
        let mut entries = vec![0u8; history_length.div_ceil(2)];
        for i in 0..length {
            entries[i / 2] |= (h[12 + i / 8] >> (i % 8) & 1) << (4 * (i % 2));
        }
        histories.extend(entries);
    }
    obj.insert("history_data".into(), json!(base64_encode(&histories)));

    // Early version 1 files have red's robots and puck share only.
    let robots = count(obj, "robots")?;
    let total_steps = count(obj, "total_steps")?;
    let measures = obj.get_mut("measures").and_then(Value::as_object_mut).ok_or("it has no `measures`")?;
    if !measures.contains_key("green_robots") {
        let red = measures.get("red_robots").and_then(Value::as_array).ok_or("it has no `red_robots` measure")?;
        let green: Vec<Value> = red.iter().map(|r| json!(robots as u64 - r.as_u64().unwrap_or(0))).collect();
        measures.insert("green_robots".into(), Value::Array(green));
    }
    if !measures.contains_key("green_puck_fraction") {
        // The share among the pucks present after each step, from the puck events.
        let mut state: Vec<(bool, bool)> = Vec::new(); // (present, green)
        let mut green_share = Vec::with_capacity(total_steps + 1);
        let mut events = pucks.chunks_exact(PUCK_BYTES).peekable();
        for step in 0..=total_steps as u64 {
            while let Some(p) = events.next_if(|p| u64::from(u32::from_le_bytes([p[0], p[1], p[2], p[3]])) <= step) {
                let idx = u32::from_le_bytes([p[4], p[5], p[6], p[7]]) as usize;
                if state.len() <= idx {
                    state.resize(idx + 1, (false, false));
                }
                state[idx] = (p[12] >> TASK_BITS & 1 == 1, p[12] & 1 == 1);
            }
            let present = state.iter().filter(|p| p.0).count();
            let green = state.iter().filter(|p| p.0 && p.1).count();
            green_share.push(json!(if present == 0 { 0.0 } else { green as f64 / present as f64 }));
        }
        measures.insert("green_puck_fraction".into(), Value::Array(green_share));
    }
    serde_json::from_value(value).map_err(|e| e.to_string())
}

const BASE64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding, as the browser's `atob` reads it.
pub fn base64_encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(BASE64[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The inverse of `base64_encode`; `None` for text that is not padded standard base64.
pub fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let text = text.as_bytes();
    if text.len() % 4 != 0 {
        return None;
    }
    let value = |c: u8| BASE64.iter().position(|&b| b == c).map(|v| v as u32);
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    for (chunk_idx, chunk) in text.chunks(4).enumerate() {
        let last = chunk_idx + 1 == text.len() / 4;
        let pad = chunk.iter().rev().take_while(|&&c| c == b'=').count();
        if pad > 2 || (pad > 0 && !last) {
            return None;
        }
        let mut n = 0;
        for &c in &chunk[..4 - pad] {
            n = n << 6 | value(c)?;
        }
        n <<= 6 * pad as u32;
        out.extend(&[(n >> 16) as u8, (n >> 8) as u8, n as u8][..3 - pad]);
    }
    Some(out)
}

/// Writes `file` into `dir` atomically; returns its path.
pub fn write(dir: &Path, file: &RecordingFile) -> Result<std::path::PathBuf> {
    write_atomic(dir, RECORDING_FILE, |w| {
        serde_json::to_writer(&mut *w, file)?;
        Ok(std::io::Write::write_all(w, b"\n")?)
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use forage::model::scenario::{Adapt, Rule, Stimulus, Task, ThresholdScheme};
    use forage::policy::BuiltinPolicy;
    use forage::rng::RunSeed;
    use forage::sim::{RunOptions, Sim, run};

    /// Task names and colours for N-task tests: the two-task scenario's red and green first.
    const TASKS: [(&str, Rgb); 8] = [
        ("red", Rgb(200, 50, 50)),
        ("green", Rgb(40, 150, 60)),
        ("blue", Rgb(40, 90, 200)),
        ("amber", Rgb(230, 160, 20)),
        ("violet", Rgb(140, 60, 170)),
        ("teal", Rgb(20, 150, 150)),
        ("grey", Rgb(110, 110, 110)),
        ("pink", Rgb(230, 110, 170)),
    ];

    /// Run 0 of a History1 scenario of `n_tasks` tasks with adaptive thresholds and the
    /// `deficit` stimulus, a frame kept every `every` steps. The scenario file cannot list tasks
    /// yet, so the two-task scenario's tasks, shares and rule are replaced.
    pub(crate) fn n_task_recording(n_tasks: usize, every: u64) -> (Scenario, Unit, Recording) {
        let text = "name = \"tasks\"\nruns = 1\n[world]\nrobots = 12\npucks = 40\n[[phase]]\nsteps = 40\n\
                    red_fraction = 0.5\n[[phase]]\nsteps = 35\nred_fraction = 0.5\n[[variant]]\nname = \"History1\"\n\
                    policy = \"history1\"\nhistory_length = 7\n[variant.robot]\nvision_period_steps = 2\n";
        let mut s = forage::config::parse(text, "test").unwrap();
        s.tasks = TASKS[..n_tasks].iter().map(|&(name, colour)| Task { name: name.into(), colour }).collect();
        // Phase k puts half the demand on task k and spreads the rest evenly.
        let shares = |phase: usize| -> Vec<f64> {
            (0..n_tasks).map(|t| if t == phase { 0.5 } else { 0.5 / (n_tasks - 1) as f64 }).collect()
        };
        for phases in std::iter::once(&mut s.phases).chain(s.variants.iter_mut().map(|v| &mut v.phases)) {
            for (idx, phase) in phases.iter_mut().enumerate() {
                phase.shares = shares(idx);
            }
        }
        s.variants[0].thresholds = ThresholdScheme::Random;
        s.variants[0].rule = Rule {
            adapt: Some(Adapt { learn: 0.05, forget: 0.01 }),
            stimulus: Stimulus::Deficit { gain: 0.1, max: 2.0 },
            ..Rule::default()
        };
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut recording = Recording::new(every, variant.total_steps());
        let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| recording.record(sim);
        run(&s, variant, &policy, RunSeed(7), RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() });
        (s, Unit { variant_idx: 0, run_idx: 0 }, recording)
    }

    /// A 5-task recording decodes to what was encoded: the task list, every robot's task,
    /// behaviour, thresholds and stimuli at every frame, the pucks' colours and the histories,
    /// within the quantisation of each field.
    #[test]
    fn a_five_task_recording_round_trips() {
        let (s, unit, recording) = n_task_recording(5, 3);
        let text = serde_json::to_string(&encode(&s, unit, &recording)).unwrap();
        let file = RecordingFile::parse(&text).unwrap();
        assert_eq!(file.version, VERSION);
        let names: Vec<&str> = file.tasks.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["red", "green", "blue", "amber", "violet"]);
        assert_eq!(file.tasks[2].colour, "#285ac8");
        assert_eq!(file.task_colours(), s.tasks.iter().map(|t| t.colour).collect::<Vec<_>>());
        assert_eq!(file.phases[1].2, [0.125, 0.5, 0.125, 0.125, 0.125]);
        // The starting thresholds are plain JSON numbers (serde_json reads them back to within
        // a unit of the last place; the browser's JSON.parse exactly).
        for (got, want) in file.thresholds.iter().zip(&recording.thresholds) {
            assert_eq!(got.len(), 5);
            assert!(got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-15), "{got:?} against {want:?}");
        }
        for name in names {
            for column in ["_robots", "_puck_fraction"] {
                assert_eq!(file.measures.column(&format!("{name}{column}")).unwrap().len(), 76);
            }
        }

        let decoded = file.decode().unwrap();
        let scale = file.stimulus_scale.unwrap();
        let (mut stimuli_seen, mut high_tasks) = (0, 0);
        for (f, frame) in recording.frames.iter().enumerate() {
            for (r, pose) in frame.robots.iter().enumerate() {
                let got = decoded.frames[f][r];
                assert_eq!((got.task, got.behaviour), (pose.task, pose.behaviour), "frame {f}, robot {r}");
                assert!((got.x_m - pose.position.x).abs() <= file.position_scale_m);
                high_tasks += usize::from(pose.task.index() >= 2);
                let thresholds = decoded.thresholds(f, r);
                for (got, want) in thresholds.iter().zip(&frame.thresholds[r][..5]) {
                    assert!(
                        (got - want).abs() <= 0.5 / THRESHOLD_UNITS + 1e-12,
                        "frame {f}, robot {r}: {thresholds:?} against {:?}",
                        frame.thresholds[r]
                    );
                }
                match (decoded.stimuli(f, r), frame.stimuli.get(r).copied().flatten()) {
                    (None, None) => {}
                    (Some(got), Some(want)) => {
                        stimuli_seen += 1;
                        for (got, want) in got.iter().zip(&want[..5]) {
                            assert!((got - want).abs() <= scale / 2.0 + 1e-12, "frame {f}, robot {r}");
                        }
                    }
                    (got, want) => panic!("frame {f}, robot {r}: stimuli {got:?}, recorded {want:?}"),
                }
            }
        }
        assert!(stimuli_seen > 0 && high_tasks > 0);
        let last = recording.frames.len() - 1;
        assert_ne!(decoded.thresholds(last, 0), decoded.thresholds(0, 0), "the thresholds adapted");
        assert_eq!(decoded.pucks.len(), recording.puck_events.len());
        for (got, want) in decoded.pucks.iter().zip(&recording.puck_events) {
            assert_eq!(
                (got.step, got.puck_idx, got.colour, got.present),
                (want.step, want.puck_idx, want.puck.colour, want.puck.present)
            );
        }
        assert!(decoded.pucks.iter().any(|p| p.colour == TaskIdx(4)));
        assert_eq!(decoded.histories.len(), recording.histories.len());
        for (got, want) in decoded.histories.iter().zip(&recording.histories) {
            assert_eq!((got.step, got.robot_idx, &got.history), (want.step, want.robot_idx, &want.history));
            match (&got.estimate, want.estimate) {
                (None, None) => {}
                (Some(got), Some(want)) => {
                    assert_eq!(got.len(), 5);
                    assert!(got.iter().zip(&want).all(|(g, w)| (g - w).abs() <= 0.5 / ESTIMATE_UNITS + 1e-12));
                }
                (got, want) => panic!("estimate {got:?}, recorded {want:?}"),
            }
        }
        assert!(decoded.histories.iter().any(|h| h.history.iter().any(|t| t.index() >= 2)));
    }

    /// A recording with fixed thresholds and no stimuli has neither stream; a damaged task
    /// list, threshold table or stream is refused.
    #[test]
    fn optional_streams_and_damage() {
        let (s, unit, mut recording) = n_task_recording(3, 10);
        for frame in &mut recording.frames {
            frame.thresholds.clear();
            frame.stimuli.clear();
        }
        let file = encode(&s, unit, &recording);
        assert_eq!((&file.threshold_data, file.stimulus_scale, &file.stimulus_data), (&None, None, &None));
        let text = serde_json::to_string(&file).unwrap();
        assert!(text.contains("\"threshold_data\":null"));
        let decoded = RecordingFile::parse(&text).unwrap().decode().unwrap();
        assert!(decoded.thresholds(5, 2).iter().zip(&recording.thresholds[2]).all(|(g, w)| (g - w).abs() < 1e-15));
        assert_eq!(decoded.stimuli(5, 2), None);

        let damaged = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
            edit(&mut value);
            let text = value.to_string();
            RecordingFile::parse(&text).and_then(|f| f.decode().map(|_| ()).map_err(|e| e.0)).unwrap_err()
        };
        assert!(damaged(&|v| v["tasks"][2]["colour"] = "blue".into()).contains("#rrggbb"));
        assert!(damaged(&|v| v["tasks"] = serde_json::json!([v["tasks"][0]])).contains("2 to 8"));
        assert!(damaged(&|v| v["thresholds"][0] = serde_json::json!([0.5])).contains("thresholds"));
        assert!(damaged(&|v| v["threshold_data"] = "AAAA".into()).contains("thresholds are damaged"));
        assert!(damaged(&|v| v["stimulus_data"] = "AAAA".into()).contains("stimulus_scale"));
        assert!(damaged(&|v| v["version"] = 3.into()).contains("versions 1 and 2"));
        // A task code beyond the task list is damage, not a colour: the third task's pucks
        // (a quarter of the demand) and robots are left without their task.
        let error = damaged(&|v| {
            v["tasks"] = serde_json::json!([v["tasks"][0], v["tasks"][1]]);
            let two: Vec<Vec<f64>> = recording.thresholds.iter().map(|t| t[..2].to_vec()).collect();
            v["thresholds"] = serde_json::json!(two);
        });
        assert!(error.contains("damaged"), "{error}");
    }

    /// A version 1 file (written by forage before it had N tasks) is read as version 2: two
    /// tasks in their colours, θ_green = 1 − θ_red, and the same robots, pucks and histories,
    /// checked against the file's own bits; the measures early files lack are derived.
    #[test]
    fn version_1_files_are_upgraded() {
        let text = include_str!("../../../tests/data/recording-v1.json");
        let raw: serde_json::Value = serde_json::from_str(text).unwrap();
        assert_eq!(raw["version"], 1);
        let file = RecordingFile::parse(text).unwrap();
        assert_eq!((file.version, file.tasks.clone()), (2, v1_tasks()));
        assert_eq!(file.task_colours(), [Rgb(200, 50, 50), Rgb(40, 150, 60)]);
        for (theta, red) in file.thresholds.iter().zip(raw["thresholds_red"].as_array().unwrap()) {
            assert_eq!(theta, &[red.as_f64().unwrap(), 1.0 - red.as_f64().unwrap()]);
        }
        assert_eq!(file.phases[1], (15, 30, vec![0.8, 1.0 - 0.8]));
        let decoded = file.decode().unwrap();
        let frames = base64_decode(raw["frames"].as_str().unwrap()).unwrap();
        for (f, robots) in decoded.frames.iter().enumerate() {
            for (r, robot) in robots.iter().enumerate() {
                let state = frames[(f * file.robots + r) * ROBOT_BYTES + 5];
                assert_eq!((robot.task.0, robot.behaviour as u8), (state & 1, state >> 1));
            }
        }
        let pucks = base64_decode(raw["puck_data"].as_str().unwrap()).unwrap();
        for (puck, old) in decoded.pucks.iter().zip(pucks.chunks_exact(PUCK_BYTES)) {
            assert_eq!((puck.colour.0, puck.present), (old[12] & 1, old[12] & 2 != 0));
        }
        let old = base64_decode(raw["history_data"].as_str().unwrap()).unwrap();
        let old_width = 12 + file.history_length.div_ceil(8);
        assert_eq!(decoded.histories.len(), old.len() / old_width);
        for (h, old) in decoded.histories.iter().zip(old.chunks_exact(old_width)) {
            let bits: Vec<u8> = (0..h.history.len()).map(|i| old[12 + i / 8] >> (i % 8) & 1).collect();
            assert_eq!(h.history.iter().map(|t| t.0).collect::<Vec<_>>(), bits);
            let red = u16::from_le_bytes([old[10], old[11]]);
            let want = (red != NONE).then(|| vec![f64::from(red) / 1e4, f64::from(10000 - red) / 1e4]);
            assert_eq!(h.estimate, want);
        }
        assert!(
            decoded.histories.iter().any(|h| h.history.contains(&TaskIdx::RED) && h.history.contains(&TaskIdx::GREEN))
        );
        assert_eq!(decoded.thresholds(3, 5), file.thresholds[5]);
        assert_eq!(decoded.stimuli(3, 5), None);

        // The first version 1 files have neither green measure.
        let mut early = raw.clone();
        let measures = early["measures"].as_object_mut().unwrap();
        measures.remove("green_robots");
        measures.remove("green_puck_fraction");
        let upgraded = RecordingFile::parse(&early.to_string()).unwrap();
        for name in ["green_robots", "green_puck_fraction"] {
            let got = upgraded.measures.column(name).unwrap();
            let want = file.measures.column(name).unwrap();
            assert_eq!(got.len(), want.len());
            assert!(got.iter().zip(&want).all(|(g, w)| (g - w).abs() < 1e-12), "{name}: {got:?} against {want:?}");
        }
    }

    #[test]
    fn base64_round_trips() {
        for len in 0..20 {
            let bytes: Vec<u8> = (0..len).map(|i| (i * 37 + 11) as u8).collect();
            let text = base64_encode(&bytes);
            assert_eq!(base64_decode(&text), Some(bytes), "length {len}");
        }
        assert_eq!(base64_encode(b"Man"), "TWFu");
        assert_eq!(base64_encode(b"Ma"), "TWE=");
        assert_eq!(base64_encode(b"M"), "TQ==");
        assert_eq!(base64_decode("TQ="), None);
        assert_eq!(base64_decode("T=Q="), None);
        assert_eq!(base64_decode("T*Q="), None);
    }
}
