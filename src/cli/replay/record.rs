//! The recording file `recording.json`: a library `Recording` encoded compactly, and decoded
//! again for the GIF export.
//!
//! Small things (names, geometry, thresholds, the per-step measures) are plain JSON. The three
//! bulky streams are little-endian binary records in base64, so that a fig3 run of 20 robots
//! and 3000 steps stays well below a megabyte and the browser decodes it in milliseconds:
//!
//! - `frames`: for each kept step, for each robot: x, y as i16 in units of
//!   `position_scale_m`, heading as u8 in units of 2π/256, and a state byte
//!   `task + 2 × behaviour` (behaviour codes as in `forage::record::Behaviour`);
//! - `pucks`: per event, step u32, puck u32, x i16, y i16, flags u8 (bit 0: green,
//!   bit 1: present);
//! - `histories`: per observation, step u32, robot u32, length u16, History1's red estimate
//!   u16 in units of 1/10000 (65535: none), then the history oldest first, one bit per entry
//!   (1 = green) in `ceil(history_length / 8)` bytes.

use std::f64::consts::TAU;
use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use forage::record::{Behaviour, Recording};
use forage::{Scenario, TaskIdx};

use forage::experiment::job::Unit;
use forage::model::measure;

use crate::cli::UsageError;
use crate::cli::output::{RECORDING_FILE, write_atomic};

pub const FORMAT: &str = "forage-recording";
pub const VERSION: u32 = 1;

/// Bytes per robot per frame, per puck event, and in a history event before its bits.
pub const ROBOT_BYTES: usize = 6;
pub const PUCK_BYTES: usize = 13;
pub const HISTORY_HEAD_BYTES: usize = 12;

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
    /// (first step, last step, red fraction) of each phase.
    pub phases: Vec<(u64, u64, f64)>,
    pub thresholds_red: Vec<f64>,
    pub measures: Measures,
    pub frame_steps: Vec<u64>,
    pub frames: String,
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

/// Encodes `recording` of run `target` of `scenario`.
pub fn encode(scenario: &Scenario, target: Unit, recording: &Recording) -> RecordingFile {
    let variant = &scenario.variants[target.variant_idx];
    let g = &recording.geometry;
    // i16 positions: the arena's radius maps to 32000 units, a resolution of 0.3 mm in fig3.
    let position_scale_m = g.arena_radius_m / 32000.0;
    let quantise = |v: f64| (v / position_scale_m).round().clamp(-32767.0, 32767.0) as i16;
    let n_robots = recording.thresholds_red.len();

    let mut frames = Vec::with_capacity(recording.frames.len() * n_robots * ROBOT_BYTES);
    for frame in &recording.frames {
        for pose in &frame.robots {
            frames.extend(quantise(pose.position.x).to_le_bytes());
            frames.extend(quantise(pose.position.y).to_le_bytes());
            frames.push(((pose.heading_rad.rem_euclid(TAU) / TAU * 256.0).round() as u32 % 256) as u8);
            frames.push(pose.task.0 + 2 * pose.behaviour as u8);
        }
    }
    let mut pucks = Vec::with_capacity(recording.puck_events.len() * PUCK_BYTES);
    for event in &recording.puck_events {
        pucks.extend((event.step as u32).to_le_bytes());
        pucks.extend((event.puck_idx as u32).to_le_bytes());
        pucks.extend(quantise(event.puck.position.x).to_le_bytes());
        pucks.extend(quantise(event.puck.position.y).to_le_bytes());
        pucks.push(event.puck.colour.0 & 1 | u8::from(event.puck.present) << 1);
    }
    let bits_bytes = recording.history_length.div_ceil(8);
    let mut histories = Vec::with_capacity(recording.histories.len() * (HISTORY_HEAD_BYTES + bits_bytes));
    for event in &recording.histories {
        histories.extend((event.step as u32).to_le_bytes());
        histories.extend((event.robot_idx as u32).to_le_bytes());
        histories.extend((event.history.len() as u16).to_le_bytes());
        let estimate = event.red_estimate.map_or(u16::MAX, |e| (e * 10000.0).round() as u16);
        histories.extend(estimate.to_le_bytes());
        let mut bits = vec![0u8; bits_bytes];
        for (i, colour) in event.history.iter().enumerate() {
            if *colour != TaskIdx::RED {
                bits[i / 8] |= 1 << (i % 8);
            }
        }
        histories.extend(bits);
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
        phases: variant
            .phase_bounds()
            .into_iter()
            .zip(&variant.phases)
            .map(|((start, end), p)| (start, end, p.red_fraction()))
            .collect(),
        thresholds_red: recording.thresholds_red.clone(),
        measures: Measures::of(&recording.measures, &scenario.task_names()),
        frame_steps: recording.frames.iter().map(|f| f.step).collect(),
        frames: base64_encode(&frames),
        puck_events: recording.puck_events.len(),
        puck_data: base64_encode(&pucks),
        history_events: recording.histories.len(),
        history_data: base64_encode(&histories),
    }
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

/// The binary streams of a recording file, decoded and checked for size.
pub struct Decoded {
    /// `frames[frame_idx][robot_idx]`.
    pub frames: Vec<Vec<RobotState>>,
    pub pucks: Vec<PuckState>,
}

impl RecordingFile {
    /// Reads `dir/recording.json`; a missing or foreign file is a usage error.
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
        let file: RecordingFile = serde_json::from_str(&text)
            .map_err(|e| UsageError(format!("{} is not a forage recording: {e}", path.display())))?;
        if file.format != FORMAT || file.version != VERSION {
            return Err(UsageError(format!(
                "{} is {} version {}; this forage reads {FORMAT} version {VERSION}",
                path.display(),
                file.format,
                file.version
            ))
            .into());
        }
        Ok(file)
    }

    pub fn decode(&self) -> Result<Decoded, UsageError> {
        let bad = |what: &str| UsageError(format!("the recording's {what} are damaged"));
        let frame_bytes = base64_decode(&self.frames).ok_or_else(|| bad("frames"))?;
        if frame_bytes.len() != self.frame_steps.len() * self.robots * ROBOT_BYTES {
            return Err(bad("frames"));
        }
        let scale = self.position_scale_m;
        let frames = frame_bytes
            .chunks_exact((self.robots * ROBOT_BYTES).max(1))
            .map(|frame| {
                frame
                    .chunks_exact(ROBOT_BYTES)
                    .map(|r| RobotState {
                        x_m: f64::from(i16::from_le_bytes([r[0], r[1]])) * scale,
                        y_m: f64::from(i16::from_le_bytes([r[2], r[3]])) * scale,
                        heading_rad: f64::from(r[4]) / 256.0 * TAU,
                        task: TaskIdx(r[5] & 1),
                        behaviour: Behaviour::from_code(r[5] >> 1).unwrap_or(Behaviour::Start),
                    })
                    .collect()
            })
            .collect();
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
                colour: TaskIdx(p[12] & 1),
                present: p[12] & 2 != 0,
            })
            .collect::<Vec<_>>();
        if pucks.iter().any(|p| p.puck_idx >= self.pucks) {
            return Err(bad("pucks"));
        }
        Ok(Decoded { frames, pucks })
    }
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
mod tests {
    use super::*;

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
