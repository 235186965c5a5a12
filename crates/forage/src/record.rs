//! A run's trajectory for the replay viewer: robots' poses, tasks and behaviours at sampled
//! steps, with their thresholds when they adapt and their stimuli when the policy keeps them;
//! the pucks as events (they appear, move, change colour and are gripped), the puck histories
//! at each observation with History1's estimate from them, and the measures of every step.
//! A run with robot events (`model::event`) also keeps each robot's status as it changes and
//! the robots each event touched.
//!
//! `Recording::record` reads a `Sim` after set-up and after every step (see
//! the `on_step` observer of `sim::run`); it only reads, so a recorded run is the same run. Encoding the
//! recording into a file is the binary's business.

use crate::model::event::EventKind;
use crate::model::measure::StepMeasures;
use crate::model::scenario::{MAX_TASKS, PolicySpec, TaskIdx, Weights};
use crate::policy::Policy;
use crate::policy::history::history_estimate;
use crate::sim::Sim;
use crate::world::geometry::Vec2;
pub use crate::world::pucks::Puck;

pub use crate::robot::Behaviour;
pub use crate::sim::Status;

/// A status as one byte, the code a recording and the live lab's status view store:
/// 0 active, 1 failed, 2 removed, 3 pending (an `add` robot not brought in yet).
pub fn status_code(status: Status) -> u8 {
    match status {
        Status::Active => 0,
        Status::Failed => 1,
        Status::Removed => 2,
        Status::Pending => 3,
    }
}

/// The status of a code of [`status_code`]; `None` for any other byte.
pub fn status_of_code(code: u8) -> Option<Status> {
    [Status::Active, Status::Failed, Status::Removed, Status::Pending].get(usize::from(code)).copied()
}

/// One robot in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotPose {
    /// The robot's centre, in m from the arena's centre.
    pub position: Vec2,
    /// Its heading in radians, in [−π, π).
    pub heading_rad: f64,
    /// The task it holds (a pausing robot holds its new one).
    pub task: TaskIdx,
    /// What it did in the step.
    pub behaviour: Behaviour,
}

/// The robots after step `step`. Per-task values are arrays of `MAX_TASKS` whose slots past
/// the run's tasks are 0, as the simulator keeps them.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The steps done when the frame was taken (0: after set-up).
    pub step: u64,
    /// Every robot, by robot index.
    pub robots: Vec<RobotPose>,
    /// Each robot's thresholds after the step, by robot index, when the variant's thresholds
    /// adapt; empty when they are fixed (they are then `Recording::thresholds` throughout).
    pub thresholds: Vec<[f64; MAX_TASKS]>,
    /// Each robot's own stimuli after the step (`None` before its first decision), when the
    /// policy keeps them (the `deficit` stimulus); empty when no robot has any.
    pub stimuli: Vec<Option<[f64; MAX_TASKS]>>,
}

/// Puck `puck_idx` is in this state after step `step` (step 0: the initial placement).
/// A gripped puck that regenerates shows as a move to its new place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PuckEvent {
    /// The step after which the puck is in this state.
    pub step: u64,
    /// Which puck, by index.
    pub puck_idx: usize,
    /// Its state: where it is, its colour, whether it is in the arena.
    pub puck: Puck,
}

/// Robot `robot_idx` observed in step `step`; its puck history is now `history` (oldest
/// first), and History1's estimate of each task's demand from it is `estimate` (`None` for an
/// empty history; slots past the run's tasks are 0).
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryEvent {
    /// The step in which the robot observed.
    pub step: u64,
    /// Which robot, by index.
    pub robot_idx: usize,
    /// Its puck history after the observation, oldest first.
    pub history: Vec<TaskIdx>,
    /// History1's estimate of each task's demand from that history.
    pub estimate: Option<[f64; MAX_TASKS]>,
}

/// Robot `robot_idx` has status `status` after step `step` (step 0: after set-up), and kept
/// it since the change before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StatusChange {
    /// The step after which the robot has this status.
    pub step: u64,
    /// Which robot slot, by index.
    pub robot_idx: usize,
    /// Its status from then on.
    pub status: Status,
}

/// One event of the run as it happened: it was applied once `step` steps had run (so its
/// changes show after step `step + 1`), and it took, or brought in, `robots`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EventRecord {
    /// The event's step, as the scenario gives it.
    pub step: u64,
    /// What it did.
    pub kind: EventKind,
    /// The robots it removed, failed, added or restored, ascending.
    pub robots: Vec<usize>,
}

/// The directions of the eight IR sensors relative to the heading, right to left, in radians:
/// the rays the viewer draws.
pub fn ir_angles_rad() -> [f64; crate::world::sensor::N_IR] {
    std::array::from_fn(crate::world::sensor::ir_angle_rad)
}

pub use crate::sim::Geometry;

/// A whole run's trajectory. Frames are kept every `every` steps and at the last step;
/// everything else is kept for every step.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Frames are kept every this many steps (≥ 1), and at the last step.
    pub every: u64,
    /// The run's length in steps.
    pub total_steps: u64,
    /// The arena, body and sensor sizes a viewer draws.
    pub geometry: Geometry,
    /// L, the capacity of the puck histories.
    pub history_length: usize,
    /// The number of pucks, so puck indices run `0..n_pucks`.
    pub n_pucks: usize,
    /// The number of tasks of the run.
    pub n_tasks: usize,
    /// Each robot's thresholds by task after set-up, by robot index.
    pub thresholds: Vec<[f64; MAX_TASKS]>,
    /// The robots at every `every`-th step and at the last, in step order.
    pub frames: Vec<Frame>,
    /// Every change of a puck, in step order: each puck's placement at step 0, then its grips,
    /// moves and recolourings.
    pub puck_events: Vec<PuckEvent>,
    /// Every observation of every robot, in step order.
    pub histories: Vec<HistoryEvent>,
    /// The measures after each step, step 0 first.
    pub measures: Vec<StepMeasures>,
    /// Whether the run has robot events; without them every robot is active throughout and
    /// `statuses` and `events` stay empty.
    pub has_events: bool,
    /// Every change of a robot's status, in step order then robot order: at step 0 each robot
    /// slot that is not active after set-up (those `add` events fill later), then each change.
    pub statuses: Vec<StatusChange>,
    /// The run's events in the order they were applied, with the robots each touched.
    pub events: Vec<EventRecord>,
    /// The pucks at the last recorded step, to find what changed.
    last_pucks: Vec<Puck>,
    /// The robots' statuses at the last recorded step, when the run has events.
    last_status: Vec<Status>,
}

impl Recording {
    /// An empty recording of a run of `total_steps` steps that keeps a frame every `every`
    /// steps. Invariant: every ≥ 1.
    pub fn new(every: u64, total_steps: u64) -> Recording {
        assert!(every >= 1, "a recording keeps at least every step");
        Recording {
            every,
            total_steps,
            geometry: Geometry::default(),
            history_length: 0,
            n_pucks: 0,
            n_tasks: 0,
            thresholds: Vec::new(),
            frames: Vec::new(),
            puck_events: Vec::new(),
            histories: Vec::new(),
            measures: Vec::new(),
            has_events: false,
            statuses: Vec::new(),
            events: Vec::new(),
            last_pucks: Vec::new(),
            last_status: Vec::new(),
        }
    }

    /// Records the state of `sim`; called after set-up and after every step, in order.
    pub fn record<P: Policy>(&mut self, sim: &Sim<'_, P>) {
        let step = sim.step_count();
        if step == 0 {
            self.start(sim);
        }
        self.measures.push(*sim.measures());
        if step.is_multiple_of(self.every) || step == self.total_steps {
            let robots = sim
                .robots()
                .map(|robot| RobotPose {
                    position: robot.position,
                    heading_rad: robot.heading_rad,
                    task: robot.task,
                    behaviour: robot.behaviour,
                })
                .collect();
            // Thresholds change only under adaptation, as the step changes them.
            let thresholds = if sim.variant().rule.adapt.is_some() { sim.thresholds() } else { Vec::new() };
            let stimuli: Vec<Option<[f64; MAX_TASKS]>> = (0..sim.n_robots()).map(|r| sim.stimuli(r).copied()).collect();
            let stimuli = if stimuli.iter().any(Option::is_some) { stimuli } else { Vec::new() };
            self.frames.push(Frame { step, robots, thresholds, stimuli });
        }
        for (puck_idx, (puck, last)) in sim.pucks().zip(&mut self.last_pucks).enumerate() {
            if step == 0 || puck != *last {
                self.puck_events.push(PuckEvent { step, puck_idx, puck });
                *last = puck;
            }
        }
        let weights = match sim.variant().policy {
            PolicySpec::History1 { weights } | PolicySpec::History2 { weights, .. } => weights,
            _ => Weights::Uniform,
        };
        for &robot_idx in sim.observed() {
            let history = sim.history(robot_idx as usize);
            self.histories.push(HistoryEvent {
                step,
                robot_idx: robot_idx as usize,
                history: history.iter().collect(),
                estimate: history_estimate(history, weights),
            });
        }
        if self.has_events {
            self.record_statuses(sim);
        }
    }

    /// Keeps the statuses that changed in the step and, after a step that applied events, the
    /// robots each of them touched.
    fn record_statuses<P: Policy>(&mut self, sim: &Sim<'_, P>) {
        let step = sim.step_count();
        for (robot_idx, last) in self.last_status.iter_mut().enumerate() {
            let status = sim.robot(robot_idx).status;
            if status != *last || (step == 0 && status != Status::Active) {
                self.statuses.push(StatusChange { step, robot_idx, status });
                *last = status;
            }
        }
        // Events apply at the start of the step after their own, before anything moves.
        let applied: Vec<_> = sim.variant().events.iter().filter(|e| e.step + 1 == step).collect();
        if applied.is_empty() {
            return;
        }
        let tallies = sim.tallies();
        for event in applied {
            let robots = tallies
                .iter()
                .enumerate()
                .filter(|(_, t)| {
                    let at = match event.kind {
                        EventKind::Remove { .. } => t.removed_at,
                        EventKind::Fail { .. } => t.failed_at,
                        EventKind::Add { .. } => t.added_at,
                        EventKind::Restore => t.restored_at,
                    };
                    at == event.step
                })
                .map(|(robot_idx, _)| robot_idx)
                .collect();
            self.events.push(EventRecord { step: event.step, kind: event.kind, robots });
        }
    }

    fn start<P: Policy>(&mut self, sim: &Sim<'_, P>) {
        let variant = sim.variant();
        self.geometry = sim.geometry();
        self.history_length = variant.history_length;
        self.n_pucks = sim.pucks().len();
        self.n_tasks = sim.n_tasks();
        self.thresholds = sim.thresholds();
        self.last_pucks = sim.pucks().collect();
        self.has_events = !variant.events.is_empty();
        if self.has_events {
            self.last_status = vec![Status::Active; sim.n_robots()];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;
    use crate::policy::BuiltinPolicy;
    use crate::rng::RunSeed;
    use crate::sim::{RunOptions, run, simulate};

    const TEXT: &str = "[world]\nrobots = 12\npucks = 30\n[[phase]]\nsteps = 60\nred_fraction = 0.3\n\
                        [[phase]]\nsteps = 45\nred_fraction = 0.8\n[[variant]]\npolicy = \"history1\"\n";

    /// Run 4 of `variant` with every step recorded into `recording`.
    fn record_run(
        s: &crate::Scenario,
        variant: &crate::Variant,
        policy: &BuiltinPolicy,
        recording: &mut Recording,
    ) -> crate::RunResult {
        let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| recording.record(sim);
        let options = RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() };
        run(s, variant, policy, RunSeed(4), options).unwrap()
    }

    fn recorded(every: u64) -> (crate::Scenario, Recording) {
        let s = config::parse(TEXT, "test").unwrap();
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut recording = Recording::new(every, s.total_steps());
        record_run(&s, variant, &policy, &mut recording);
        (s, recording)
    }

    #[test]
    fn recording_does_not_change_the_run() {
        let s = config::parse(TEXT, "test").unwrap();
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut recording = Recording::new(1, s.total_steps());
        let with = record_run(&s, variant, &policy, &mut recording);
        assert_eq!(with, simulate(&s, variant, &policy, RunSeed(4)));
        assert_eq!(recording.measures, with.steps);
    }

    #[test]
    fn frames_are_sampled_and_the_last_step_is_kept() {
        let (_, every_step) = recorded(1);
        assert_eq!(every_step.frames.len(), 106);
        let (_, sampled) = recorded(10);
        let steps: Vec<u64> = sampled.frames.iter().map(|f| f.step).collect();
        assert_eq!(steps, [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 105]);
        assert!(sampled.frames[0].robots.iter().all(|r| r.behaviour == Behaviour::Start));
        assert!(sampled.frames[1].robots.iter().all(|r| r.behaviour != Behaviour::Start));
        // Sampling changes only which frames are kept.
        assert_eq!(sampled.frames[3], every_step.frames[30]);
        assert_eq!(sampled.puck_events, every_step.puck_events);
    }

    #[test]
    fn puck_events_replay_to_the_final_pucks() {
        let s = config::parse(TEXT, "test").unwrap();
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut recording = Recording::new(7, s.total_steps());
        let mut final_pucks = Vec::new();
        let mut final_histories = Vec::new();
        let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| {
            recording.record(sim);
            final_pucks = sim.pucks().collect();
            final_histories = (0..sim.n_robots()).map(|r| sim.history(r).iter().collect::<Vec<_>>()).collect();
        };
        run(&s, variant, &policy, RunSeed(4), RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() });
        let initial = recording.puck_events.iter().filter(|e| e.step == 0).count();
        assert_eq!(initial, 30);
        let mut pucks = vec![None; 30];
        for event in &recording.puck_events {
            pucks[event.puck_idx] = Some(event.puck);
        }
        let pucks: Vec<Puck> = pucks.into_iter().map(Option::unwrap).collect();
        assert_eq!(pucks, final_pucks);
        // The last history event of each robot is its history at the end.
        assert!(!recording.histories.is_empty());
        for (robot_idx, history) in final_histories.iter().enumerate() {
            let last = recording.histories.iter().rev().find(|e| e.robot_idx == robot_idx);
            assert_eq!(last.map_or(&Vec::new(), |e| &e.history), history, "robot {robot_idx}");
        }
        assert_eq!(recording.thresholds.len(), 12);
        assert_eq!(recording.thresholds[11][..2], [1.0, 0.0]);
        assert_eq!(recording.n_tasks, 2);
        // History1 with fixed thresholds and the demand stimulus: neither is kept per frame.
        assert!(recording.frames.iter().all(|f| f.thresholds.is_empty() && f.stimuli.is_empty()));
    }

    /// `s` with `n` tasks (2 to 8), every phase's shares `shares(phase)`, and its variants'
    /// rule `rule`; the scenario file cannot list tasks yet, so the tests build them.
    pub(crate) fn with_tasks(
        mut s: crate::Scenario,
        n: usize,
        shares: impl Fn(usize) -> Vec<f64>,
        rule: crate::model::scenario::Rule,
    ) -> crate::Scenario {
        use crate::model::scenario::{Rgb, Task};
        let tasks = [
            ("red", Rgb(200, 50, 50)),
            ("green", Rgb(40, 150, 60)),
            ("blue", Rgb(40, 90, 200)),
            ("amber", Rgb(230, 160, 20)),
            ("violet", Rgb(140, 60, 170)),
            ("teal", Rgb(20, 150, 150)),
            ("grey", Rgb(110, 110, 110)),
            ("pink", Rgb(230, 110, 170)),
        ];
        s.tasks = tasks[..n].iter().map(|&(name, colour)| Task { name: name.into(), colour }).collect();
        for phases in std::iter::once(&mut s.phases).chain(s.variants.iter_mut().map(|v| &mut v.phases)) {
            for (idx, phase) in phases.iter_mut().enumerate() {
                phase.shares = shares(idx);
            }
        }
        for v in &mut s.variants {
            v.rule = rule;
        }
        s
    }

    /// Under adaptive thresholds and the `deficit` stimulus, each frame holds every robot's
    /// thresholds and stimuli as the simulator had them at that step.
    #[test]
    fn frames_keep_adapting_thresholds_and_stimuli_for_n_tasks() {
        use crate::model::scenario::{Adapt, Rule, Stimulus};
        let rule = Rule {
            adapt: Some(Adapt { learn: 0.05, forget: 0.01 }),
            stimulus: Stimulus::Deficit { gain: 0.1, max: 2.0 },
            ..Rule::default()
        };
        let shares = |phase: usize| if phase == 0 { vec![0.5, 0.3, 0.2] } else { vec![0.1, 0.2, 0.7] };
        let s = with_tasks(config::parse(TEXT, "test").unwrap(), 3, shares, rule);
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut recording = Recording::new(7, s.total_steps());
        let mut seen = Vec::new();
        let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| {
            recording.record(sim);
            let step = sim.step_count();
            if step.is_multiple_of(7) || step == 105 {
                let stimuli: Vec<_> = (0..sim.n_robots()).map(|r| sim.stimuli(r).copied()).collect();
                seen.push((step, sim.thresholds(), stimuli));
            }
        };
        run(&s, variant, &policy, RunSeed(4), RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() });
        assert_eq!(recording.n_tasks, 3);
        assert_eq!(recording.thresholds, seen[0].1);
        assert_eq!(recording.frames.len(), seen.len());
        for (frame, (step, thresholds, stimuli)) in recording.frames.iter().zip(&seen) {
            assert_eq!(frame.step, *step);
            assert_eq!(&frame.thresholds, thresholds, "step {step}");
            if stimuli.iter().all(Option::is_none) {
                assert!(frame.stimuli.is_empty(), "step {step}");
            } else {
                assert_eq!(&frame.stimuli, stimuli, "step {step}");
            }
        }
        let last = recording.frames.last().unwrap();
        assert_ne!(last.thresholds, recording.thresholds, "the thresholds adapted");
        assert!(last.stimuli.iter().any(Option::is_some), "the robots decided on their stimuli");
        assert!(last.robots.iter().all(|r| r.task.index() < 3));
        let estimate = recording.histories.iter().find_map(|e| e.estimate).unwrap();
        assert!((estimate[..3].iter().sum::<f64>() - 1.0).abs() < 1e-9 && estimate[3..].iter().all(|&e| e == 0.0));
    }

    /// Remove, fail, add and restore in a small arena at the paper's density.
    const EVENTS: &str = "[world]\nrobots = 12\npucks = 30\narena_area_m2 = 189\n\
        [[phase]]\nsteps = 120\nred_fraction = 0.3\n\
        [[event]]\nstep = 20\nremove = 3\n[[event]]\nstep = 40\nfail = 2\n\
        [[event]]\nstep = 60\nadd = 4\n[[event]]\nstep = 80\nrestore = true\n\
        [[event]]\nstep = 80\nremove = 2\nselect = \"task:green\"\n";

    /// Over several seeds: the status stream, replayed from nothing, gives every robot's
    /// `Sim::robot(i).status` after every step, and each event lists the robots whose status it
    /// changed; recording every 5th frame keeps the same stream.
    #[test]
    fn statuses_replay_to_the_sims_and_events_name_their_robots() {
        let s = config::parse(EVENTS, "test").unwrap();
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        for seed in 0..6 {
            let mut recording = Recording::new(1, s.total_steps());
            let mut seen: Vec<Vec<Status>> = Vec::new();
            let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| {
                recording.record(sim);
                seen.push(sim.robots().map(|r| r.status).collect());
            };
            run(
                &s,
                variant,
                &policy,
                RunSeed(seed),
                RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() },
            );
            assert!(recording.has_events);
            assert_eq!(seen[0].len(), 16, "12 robots and 4 slots for the robots added");
            let mut status = vec![Status::Active; 16];
            let mut changes = recording.statuses.iter().peekable();
            for (step, want) in seen.iter().enumerate() {
                while let Some(c) = changes.next_if(|c| c.step <= step as u64) {
                    status[c.robot_idx] = c.status;
                }
                assert_eq!(&status, want, "seed {seed}, step {step}");
            }
            assert!(changes.next().is_none());
            let pending: Vec<usize> = recording.statuses.iter().filter(|c| c.step == 0).map(|c| c.robot_idx).collect();
            assert_eq!(pending, [12, 13, 14, 15]);
            // Each event touched the robots whose status changed after its step as it says.
            let kinds: Vec<(u64, &str, usize)> =
                recording.events.iter().map(|e| (e.step, e.kind.key(), e.robots.len())).collect();
            assert_eq!(
                kinds,
                [(20, "remove", 3), (40, "fail", 2), (60, "add", 4), (80, "restore", 3), (80, "remove", 2)]
            );
            assert_eq!(recording.events[2].robots, [12, 13, 14, 15]);
            assert_eq!(recording.events[3].robots, recording.events[0].robots, "a restore brings back the removed");
            for event in &recording.events[..3] {
                let after = &seen[event.step as usize + 1];
                let want = match event.kind {
                    EventKind::Remove { .. } => Status::Removed,
                    EventKind::Fail { .. } => Status::Failed,
                    _ => Status::Active,
                };
                for &r in &event.robots {
                    assert_eq!((seen[event.step as usize][r] != want, after[r]), (true, want), "robot {r}");
                }
            }
            let mut sampled = Recording::new(5, s.total_steps());
            let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| sampled.record(sim);
            run(
                &s,
                variant,
                &policy,
                RunSeed(seed),
                RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() },
            );
            assert_eq!((sampled.statuses, sampled.events), (recording.statuses, recording.events));
        }
        // A run without events keeps no statuses.
        let (_, plain) = recorded(1);
        assert!(!plain.has_events && plain.statuses.is_empty() && plain.events.is_empty());
        for code in 0..4 {
            assert_eq!(status_of_code(code).map(status_code), Some(code));
        }
        assert_eq!(status_of_code(4), None);
    }
}
