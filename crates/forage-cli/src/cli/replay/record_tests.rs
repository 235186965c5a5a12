//! Tests of the recording: encoding and decoding round trips for two to eight tasks, the
//! version 1 upgrade, and damaged files refused.

use super::*;
use crate::cli::replay::base64::base64_decode;
use crate::cli::replay::decode::v1_tasks;
use forage::TaskIdx;
use forage::model::scenario::{Adapt, Rgb, Rule, Stimulus, Task, ThresholdScheme};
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

/// Run 0 of a 12-robot scenario of 90 steps with one event of each kind (remove 3 at step 20,
/// fail 2 at 40, add 4 at 50, restore at 70), a frame kept every `every` steps.
pub(crate) fn event_recording(every: u64) -> (Scenario, Unit, Recording) {
    let text = "name = \"events\"\nruns = 1\n[world]\nrobots = 12\npucks = 30\narena_area_m2 = 189\n\
                [[phase]]\nsteps = 90\nred_fraction = 0.3\n[[event]]\nstep = 20\nremove = 3\n\
                [[event]]\nstep = 40\nfail = 2\n[[event]]\nstep = 50\nadd = 4\n[[event]]\nstep = 70\nrestore = true\n";
    let s = forage::config::parse(text, "test").unwrap();
    let variant = &s.variants[0];
    let policy = BuiltinPolicy::for_variant(variant);
    let mut recording = Recording::new(every, variant.total_steps());
    let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| recording.record(sim);
    run(&s, variant, &policy, RunSeed(3), RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() });
    (s, Unit { variant_idx: 0, run_idx: 0 }, recording)
}

/// A run with robot events: the file lists the events with their robots and carries the status
/// changes, which decode to the library's; a file without events has none of the three fields;
/// a damaged status stream or an event naming a robot beyond the file's is refused.
#[test]
fn robot_events_and_statuses_round_trip() {
    let (s, unit, recording) = event_recording(4);
    let file = encode(&s, unit, &recording);
    assert_eq!(file.robots, 16);
    let events = file.events.as_ref().unwrap();
    let kinds: Vec<(u64, &str, usize)> = events.iter().map(|e| (e.step, e.kind.as_str(), e.robots.len())).collect();
    assert_eq!(kinds, [(20, "remove", 3), (40, "fail", 2), (50, "add", 4), (70, "restore", 3)]);
    assert_eq!(file.status_changes, Some(recording.statuses.len()));
    let text = serde_json::to_string(&file).unwrap();
    assert!(text.ends_with(&format!(",\"status_data\":\"{}\"}}", file.status_data.as_ref().unwrap())));
    let decoded = RecordingFile::parse(&text).unwrap().decode().unwrap();
    let want: Vec<(u64, usize, forage::record::Status)> =
        recording.statuses.iter().map(|c| (c.step, c.robot_idx, c.status)).collect();
    let got: Vec<(u64, usize, forage::record::Status)> =
        decoded.statuses.iter().map(|c| (c.step, c.robot_idx, c.status)).collect();
    assert_eq!(got, want);
    // 4 pending slots at step 0, 3 removed, 2 failed, 4 added, 3 restored.
    assert_eq!(got.len(), 4 + 3 + 2 + 4 + 3);

    let damaged = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
        edit(&mut value);
        RecordingFile::parse(&value.to_string()).and_then(|f| f.decode().map(|_| ()).map_err(|e| e.0)).unwrap_err()
    };
    assert!(damaged(&|v| v["status_changes"] = 2.into()).contains("status changes are damaged"));
    assert!(damaged(&|v| v["status_data"] = serde_json::Value::Null).contains("status changes are damaged"));
    let bad_code = crate::cli::replay::base64::base64_encode(&[0, 0, 0, 0, 1, 0, 0, 0, 4]);
    assert!(
        damaged(&|v| {
            v["status_changes"] = 1.into();
            v["status_data"] = bad_code.clone().into()
        })
        .contains("status changes")
    );
    let bad_robot = crate::cli::replay::base64::base64_encode(&[0, 0, 0, 0, 16, 0, 0, 0, 1]);
    assert!(
        damaged(&|v| {
            v["status_changes"] = 1.into();
            v["status_data"] = bad_robot.clone().into()
        })
        .contains("status changes")
    );
    assert!(damaged(&|v| v["events"][0]["robots"][0] = 16.into()).contains("events are damaged"));

    // Without events: none of the fields, written or read.
    let (s, unit, recording) = n_task_recording(2, 10);
    let file = encode(&s, unit, &recording);
    assert_eq!((&file.events, file.status_changes, &file.status_data), (&None, None, &None));
    let text = serde_json::to_string(&file).unwrap();
    assert!(!text.contains("\"status_data\"") && !text.contains("\"events\""));
    assert!(RecordingFile::parse(&text).unwrap().decode().unwrap().statuses.is_empty());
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
    assert!(decoded.histories.iter().any(|h| h.history.contains(&TaskIdx::RED) && h.history.contains(&TaskIdx::GREEN)));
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
