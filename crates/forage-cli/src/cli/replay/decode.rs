//! Reading a recording back: `recording.json` parsed and checked, a version 1 file (two tasks)
//! upgraded to version 2 as it is read, and the binary streams decoded into frames, puck events
//! and histories for the GIF and PNG export.

use std::f64::consts::TAU;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Deserialize;

use forage::TaskIdx;
use forage::model::scenario::{MAX_TASKS, Rgb};
use forage::record::{Behaviour, Status, status_of_code};

use super::base64::{base64_decode, base64_encode};
use super::record::{
    ESTIMATE_UNITS, FORMAT, HISTORY_HEAD_BYTES, NONE, PUCK_BYTES, ROBOT_BYTES, RecordingFile, STATUS_BYTES, TASK_BITS,
    TASK_MASK, THRESHOLD_UNITS, TaskEntry, VERSION, history_width,
};
use crate::cli::UsageError;
use crate::cli::output::RECORDING_FILE;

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

/// A change of a robot's status as decoded: robot `robot_idx` has `status` after step `step`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StatusState {
    pub step: u64,
    pub robot_idx: usize,
    pub status: Status,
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
    /// Every change of a robot's status, in step order (empty without events: every robot is
    /// active throughout).
    pub statuses: Vec<StatusState>,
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

/// `text` as one word of a shell command: as it is when it holds only letters, digits and
/// `._/-`, else in single quotes, so that a hint naming a path can be pasted.
fn shell_word(text: &str) -> String {
    if !text.is_empty() && text.chars().all(|c| c.is_ascii_alphanumeric() || "._/-".contains(c)) {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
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
            // The hint must name a scenario: `forage run --record --out DIR` alone would run
            // fig3 into DIR. A folder of a finished job names its own.
            let own = dir.join(crate::cli::output::SCENARIO_FILE);
            let (whose, scenario) = if own.is_file() {
                ("its own scenario", shell_word(&own.display().to_string()))
            } else {
                ("a scenario", "SCENARIO".to_string())
            };
            return Err(UsageError(format!(
                "{} has no {RECORDING_FILE}; record a run of {whose} with `forage run {scenario} --record --out {}`",
                dir.display(),
                shell_word(&dir.display().to_string())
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
        let statuses = match (&self.status_data, self.status_changes) {
            (None, None) => Vec::new(),
            (Some(text), Some(count)) => {
                let bytes = base64_decode(text)
                    .filter(|b| b.len() == count * STATUS_BYTES)
                    .ok_or_else(|| bad("status changes"))?;
                bytes
                    .chunks_exact(STATUS_BYTES)
                    .map(|c| {
                        Some(StatusState {
                            step: u64::from(u32::from_le_bytes([c[0], c[1], c[2], c[3]])),
                            robot_idx: Some(u32::from_le_bytes([c[4], c[5], c[6], c[7]]) as usize)
                                .filter(|&r| r < n_robots)?,
                            status: status_of_code(c[8])?,
                        })
                    })
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| bad("status changes"))?
            }
            _ => return Err(bad("status changes")),
        };
        if self.events.iter().flatten().any(|e| e.robots.iter().any(|&r| r >= n_robots)) {
            return Err(bad("events"));
        }
        Ok(Decoded {
            n_tasks,
            frames,
            pucks,
            histories,
            statuses,
            start_thresholds: self.thresholds.iter().flatten().copied().collect(),
            frame_thresholds,
            stimuli,
        })
    }
}

/// The two tasks of every version 1 recording, in the colours two-task scenarios have.
pub(super) fn v1_tasks() -> Vec<TaskEntry> {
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
