//! The simulation of one run: its state, its set-up, and what observers can read of it.
//!
//! A step reads as sense → act → observe:
//! 1. **sense**: every robot reads its sensors from the world as it was at the start of the
//!    step and picks one action and its new heading by the behaviour priorities of
//!    docs/model.md §2 (a pure function of that snapshot and the robot's own random stream);
//! 2. **act**: actions are applied in robot order; a move is shortened where it would overlap
//!    a body or cross the wall, and a puck two robots reach in one step goes to the first;
//! 3. **observe**: robots whose observation clock ran out record what their camera sees and
//!    re-evaluate their task; switches take effect together at the end of the step, and
//!    gripped pucks regenerate.
//!
//! The state is plain data addressed by robot index, one array per field, laid out for what
//! the step reads (positions, headings, tasks and pauses in sense; positions in act; histories
//! only in observe); scratch buffers live apart from it and are reused, so a step allocates
//! nothing once the run is set up. The layout is private: observers read a run through
//! [`Sim::robot`], [`Sim::pucks`], [`Sim::history`] and the other accessors below.

mod events;
mod live;
mod parallel;
mod run;
mod step;
#[cfg(test)]
mod tests;

pub use crate::robot::Behaviour;
pub use events::Status;
pub use live::LiveError;
pub use parallel::{Parallelism, ThreadPool};
pub use run::{RunOptions, StepObserver, run, simulate};

use std::borrow::Cow;
use std::f64::consts::{PI, TAU};

use crate::math;
use crate::model::demand;
use crate::model::measure::{RobotTally, StepMeasures};
use crate::model::scenario::{MAX_TASKS, Phase, Scenario, TaskIdx, Variant};
use crate::policy::Policy;
use crate::policy::history::PuckHistory;
use crate::policy::threshold;
use crate::rng::{self, RunSeed};
use crate::robot::Action;
use crate::world::geometry::Vec2;
use crate::world::grid::Grid;
use crate::world::placement;
use crate::world::pucks::{Puck, Pucks};
use crate::world::sensor::Body;
use parallel::CHUNK_ROBOTS;

/// An observing robot's camera buffers; one set per chunk, so that chunks can run at once.
#[derive(Debug, Default)]
struct CameraScratch {
    pucks_seen: Vec<(f64, u32, TaskIdx)>,
    robots_seen: Vec<(f64, u32)>,
    colours_seen: Vec<TaskIdx>,
    tasks_seen: Vec<TaskIdx>,
}

/// Buffers reused from step to step; never part of the state.
#[derive(Debug, Default)]
struct Scratch {
    /// What each robot does in the step (read by observers afterwards).
    actions: Vec<Action>,
    /// The robots whose observation clock ran out in this step, ascending.
    due: Vec<u32>,
    /// The task each due robot decided on, by robot index (read only for due robots).
    new_tasks: Vec<TaskIdx>,
    /// The robots whose grid cell their move changed, for the robot grid's update.
    moved_cell: Vec<u32>,
    regenerations: Vec<(usize, Vec2)>,
    cameras: Vec<CameraScratch>,
    /// The pucks a new phase takes from the tasks with a surplus, in the order they are taken.
    recolour: Vec<usize>,
    candidates: Vec<usize>,
}

/// Every robot's state, one array per field, by robot index.
#[derive(Debug)]
struct Robots {
    position: Vec<Vec2>,
    /// Unit vectors.
    heading: Vec<Vec2>,
    task: Vec<TaskIdx>,
    /// Steps left standing still after a task switch.
    pause_left: Vec<u32>,
    /// Ticks of the observation clock since the last observation.
    vision_clock: Vec<u32>,
    history: Vec<PuckHistory>,
}

/// The geometry of a run that observers draw, fixed for the run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    /// The arena's radius.
    pub arena_radius_m: f64,
    /// A robot's radius; its centre stays within `arena_radius_m − robot_radius_m` of the
    /// arena's centre.
    pub robot_radius_m: f64,
    /// The camera's half-angle.
    pub camera_half_angle_rad: f64,
    /// The camera's range, from the robot's centre.
    pub camera_range_m: f64,
    /// How far an IR ray sees from the robot's rim.
    pub ir_range_m: f64,
}

/// A robot as observers see it after a step.
#[derive(Clone, Copy, Debug)]
pub struct RobotView<'s> {
    /// Its centre.
    pub position: Vec2,
    /// The heading's unit vector.
    pub heading: Vec2,
    /// The heading's angle from the x axis, in (−π, π].
    pub heading_rad: f64,
    /// The task it holds.
    pub task: TaskIdx,
    /// What it did in the last step (`Start` before the first).
    pub behaviour: Behaviour,
    /// Its thresholds, one per task.
    pub thresholds: &'s [f64],
    /// Whether it is active, failed, out of the arena or yet to join (`model::event`).
    pub status: Status,
}

/// One run of one variant: everything that changes while it runs.
pub struct Sim<'a, P: Policy> {
    variant: &'a Variant,
    /// The demand schedule: the variant's, until a live change (`live`) replaces its rest.
    phases: Cow<'a, [Phase]>,
    policy: &'a P,
    seed: RunSeed,
    n_tasks: usize,
    body: Body,
    /// The observation period in force: the variant's, or the phase's (`live`).
    vision_period_steps: u32,
    /// Steps done so far.
    step: u64,
    robots: Robots,
    memories: Vec<P::Memory>,
    /// Each robot's thresholds by task, `n_tasks` a robot (robot r's are
    /// `thresholds[r·n_tasks..(r + 1)·n_tasks]`); they change during a run only when the
    /// variant's thresholds adapt.
    thresholds: Vec<f64>,
    /// Each robot's thresholds at the start of the run, `n_tasks` a robot (its tally's `theta`),
    /// kept only when the variant's thresholds adapt: otherwise they are `thresholds` and this
    /// is empty.
    theta_start: Vec<f64>,
    /// Pucks of each task each robot foraged and switches it made to each task, `n_tasks` a
    /// robot: the tallies' counts, kept compact and expanded by `tallies`.
    foraged: Vec<u64>,
    switches_to: Vec<u64>,
    pucks: Pucks,
    robot_grid: Grid,
    /// Robots on each task, kept with every switch.
    task_robots: [u32; MAX_TASKS],
    measures: StepMeasures,
    scratch: Scratch,
    /// Which robots are present and active, and what each spent its steps on (`events`).
    swarm: events::Swarm,
}

/// Robot grid cells are as wide as a robot's neighbour gather (the box it scans), so that the
/// gather reads at most two rows of two cells; puck cells so that a camera query spans few.
/// At the paper's density a wider robot cell would hold more robots than a gather needs, a
/// narrower one make more (empty) cells to scan and keep.
fn robot_cell_m(body: &Body) -> f64 {
    2.0 * body.gather_m
}

fn puck_cell_m(body: &Body) -> f64 {
    (body.camera_range_m / 2.0).max(body.grip_distance_m).max(0.5)
}

impl<'a, P: Policy> Sim<'a, P> {
    /// Sets up run `seed` of `variant` (of `_scenario`; a variant holds every parameter it
    /// runs with): robots at random non-overlapping places with random headings, their tasks
    /// dealt in N equal blocks of a random order (a random half red for two tasks), pucks at
    /// random in the puck zone, coloured in blocks by index to the first phase's demand.
    pub fn new(_scenario: &'a Scenario, variant: &'a Variant, policy: &'a P, seed: RunSeed) -> Sim<'a, P> {
        let world = &variant.world;
        let body = Body::new(world, &variant.robot);
        let mut rng = seed.setup();
        let n_robots = world.robots;
        let n_tasks = variant.n_tasks();

        let position = placement::place_robots(&mut rng, n_robots, body.centre_limit_m, body.robot_radius_m);
        let mut task = vec![TaskIdx::RED; n_robots];
        let mut order: Vec<usize> = (0..n_robots).collect();
        placement::shuffle(&mut rng, &mut order);
        // Block j of the order, [⌊j·M/N⌋, ⌊(j+1)·M/N⌋), takes task j.
        for t in 0..n_tasks {
            for &robot_idx in &order[t * n_robots / n_tasks..(t + 1) * n_robots / n_tasks] {
                task[robot_idx] = TaskIdx(t as u8);
            }
        }
        let heading: Vec<Vec2> = (0..n_robots).map(|_| Vec2::from_angle(rng::uniform(&mut rng) * TAU - PI)).collect();
        let thresholds: Vec<[f64; MAX_TASKS]> = (0..n_robots)
            .map(|robot_idx| {
                threshold::thresholds(variant.thresholds, &variant.rule, robot_idx, n_robots, n_tasks, &mut rng)
            })
            .collect();
        let thresholds: Vec<f64> = thresholds.iter().flat_map(|t| t[..n_tasks].iter().copied()).collect();
        // Robots that `add` events bring in have their slots from the start, after the first
        // `n_robots`, so that every per-robot buffer keeps its size; nothing is drawn for them
        // here, so the set-up's draws are those of a run without events.
        let swarm = events::Swarm::new(n_robots, variant.robot_slots(), n_tasks, &variant.events);
        let slots = swarm.slots();
        let (mut position, mut heading, mut thresholds) = (position, heading, thresholds);
        position.resize(slots, Vec2::new(0.0, 0.0));
        heading.resize(slots, Vec2::new(1.0, 0.0));
        task.resize(slots, TaskIdx::RED);
        thresholds.resize(slots * n_tasks, 0.0);
        let theta_start = if variant.rule.adapt.is_some() { thresholds.clone() } else { Vec::new() };

        // The first target count of pucks by index take task 0, the next task 1, and so on.
        let targets = demand::target_counts(&variant.phases[0].shares, world.pucks);
        let mut colours = Vec::with_capacity(world.pucks);
        for (t, &count) in targets[..n_tasks].iter().enumerate() {
            colours.extend(std::iter::repeat_n(TaskIdx(t as u8), count));
        }
        let puck_positions: Vec<Vec2> =
            colours.iter().map(|_| placement::puck_position(&mut rng, world.puck_zone_radius_m())).collect();
        let pucks = Pucks::new(puck_positions, colours, body.arena_radius_m, puck_cell_m(&body), n_tasks);

        let mut task_robots = [0u32; MAX_TASKS];
        for t in &task[..n_robots] {
            task_robots[t.index()] += 1;
        }
        let mut robot_grid = Grid::new(body.arena_radius_m, robot_cell_m(&body), slots);
        robot_grid.rebuild(&position, |idx| idx < n_robots);
        let mut actions = vec![Action::Pause; n_robots];
        actions.resize(slots, Action::Idle);
        let mut sim = Sim {
            variant,
            phases: Cow::Borrowed(&variant.phases),
            policy,
            seed,
            n_tasks,
            robot_grid,
            body,
            vision_period_steps: variant.robot.vision_period_steps,
            step: 0,
            memories: (0..slots).map(|_| policy.memory(variant.history_length)).collect(),
            robots: Robots {
                position,
                heading,
                task,
                pause_left: vec![0; slots],
                vision_clock: vec![0; slots],
                history: (0..slots).map(|_| PuckHistory::new(variant.history_length)).collect(),
            },
            thresholds,
            theta_start,
            foraged: vec![0; slots * n_tasks],
            switches_to: vec![0; slots * n_tasks],
            pucks,
            task_robots,
            measures: StepMeasures::default(),
            scratch: Scratch {
                // Sized once here, so the step never grows a buffer that depends on n_robots.
                actions,
                new_tasks: vec![TaskIdx::RED; slots],
                cameras: (0..slots.div_ceil(CHUNK_ROBOTS).max(1)).map(|_| CameraScratch::default()).collect(),
                ..Scratch::default()
            },
            swarm,
        };
        if world.pucks_are_obstacles {
            sim.move_pucks_off_robots(&mut rng);
        }
        sim.enter_phase_robot(0);
        sim.pucks.refresh();
        sim.measures.task_robots = sim.task_robots;
        sim.measures.active_robots = n_robots as u32;
        sim.measures.puck_share = sim.pucks.share();
        sim
    }

    /// Bytes of heap the run's state and scratch hold (capacity × element size of every
    /// buffer, including each robot's history and memory as the policy reports them), for
    /// the memory figure of `forage bench`.
    pub fn heap_bytes(&self) -> usize {
        fn vec<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let (r, s) = (&self.robots, &self.scratch);
        let histories: usize = r.history.iter().map(PuckHistory::heap_bytes).sum();
        let memories: usize = self.memories.iter().map(|m| self.policy.memory_heap_bytes(m)).sum();
        let cameras: usize = s
            .cameras
            .iter()
            .map(|c| vec(&c.pucks_seen) + vec(&c.robots_seen) + vec(&c.colours_seen) + vec(&c.tasks_seen))
            .sum();
        vec(&r.position)
            + vec(&r.heading)
            + vec(&r.task)
            + vec(&r.pause_left)
            + vec(&r.vision_clock)
            + vec(&r.history)
            + histories
            + vec(&self.memories)
            + memories
            + vec(&self.thresholds)
            + vec(&self.theta_start)
            + vec(&self.foraged)
            + vec(&self.switches_to)
            + self.pucks.heap_bytes()
            + self.robot_grid.heap_bytes()
            + vec(&s.actions)
            + vec(&s.due)
            + vec(&s.new_tasks)
            + vec(&s.moved_cell)
            + vec(&s.regenerations)
            + vec(&s.cameras)
            + cameras
            + vec(&s.recolour)
            + vec(&s.candidates)
            + self.swarm.heap_bytes()
    }

    /// The steps done so far (0 after set-up).
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// The measures of the last step (of the set-up before the first).
    pub fn measures(&self) -> &StepMeasures {
        &self.measures
    }

    /// The number of robot slots: the robots at the start and every robot an `add` event
    /// brings in, present or not (`RobotView::status` says which).
    pub fn n_robots(&self) -> usize {
        self.robots.position.len()
    }

    /// Robot `robot_idx` as it is after the last step.
    pub fn robot(&self, robot_idx: usize) -> RobotView<'_> {
        let heading = self.robots.heading[robot_idx];
        let n = self.n_tasks;
        RobotView {
            position: self.robots.position[robot_idx],
            heading,
            heading_rad: math::atan2(heading.y, heading.x),
            task: self.robots.task[robot_idx],
            behaviour: if self.step == 0 { Behaviour::Start } else { Behaviour::of(&self.scratch.actions[robot_idx]) },
            thresholds: &self.thresholds[robot_idx * n..(robot_idx + 1) * n],
            status: self.swarm.status[robot_idx],
        }
    }

    /// Every robot, by index.
    pub fn robots(&self) -> impl ExactSizeIterator<Item = RobotView<'_>> + '_ {
        (0..self.n_robots()).map(|robot_idx| self.robot(robot_idx))
    }

    /// Every robot's position, by index.
    pub fn robot_positions(&self) -> &[Vec2] {
        &self.robots.position
    }

    /// Robot `robot_idx`'s puck history, oldest first.
    pub fn history(&self, robot_idx: usize) -> &PuckHistory {
        &self.robots.history[robot_idx]
    }

    /// Every puck, by index.
    pub fn pucks(&self) -> impl ExactSizeIterator<Item = Puck> + '_ {
        self.pucks.iter()
    }

    /// Each robot's tally so far: its thresholds at the start and now, the pucks it foraged and
    /// the switches it made, by task (slots past the scenario's tasks 0).
    pub fn tallies(&self) -> Vec<RobotTally> {
        let n = self.n_tasks;
        (0..self.n_robots())
            .map(|robot_idx| {
                let slots = robot_idx * n..(robot_idx + 1) * n;
                let mut tally = RobotTally::default();
                tally.theta[..n].copy_from_slice(&self.thresholds_at_start()[slots.clone()]);
                tally.theta_end[..n].copy_from_slice(&self.thresholds[slots.clone()]);
                tally.foraged[..n].copy_from_slice(&self.foraged[slots.clone()]);
                tally.switches_to[..n].copy_from_slice(&self.switches_to[slots]);
                tally.steps_on = self.swarm.steps_on(robot_idx, self.robots.task[robot_idx], n, self.step);
                tally.decisions = self.swarm.decisions[robot_idx];
                [tally.removed_at, tally.failed_at, tally.added_at, tally.restored_at] =
                    self.swarm.event_steps(robot_idx);
                tally
            })
            .collect()
    }

    /// What the division-of-labour indices of a stretch of the run are computed from, so far
    /// (`model::dol::counts` from tallies gives the same values): per robot slot, its
    /// robot-steps on each task while active, its decisions and its switches. A phase's
    /// indices are those of the difference of the counts at its two ends.
    pub fn dol_counts(&self) -> Vec<u64> {
        let n = self.n_tasks;
        let mut out = Vec::with_capacity(self.n_robots() * (n + 2));
        for robot_idx in 0..self.n_robots() {
            let steps_on = self.swarm.steps_on(robot_idx, self.robots.task[robot_idx], n, self.step);
            out.extend_from_slice(&steps_on[..n]);
            let switches: u64 = self.switches_to[robot_idx * n..(robot_idx + 1) * n].iter().sum();
            out.extend([self.swarm.decisions[robot_idx], switches]);
        }
        out
    }

    /// Every robot's thresholds at the start of the run, `n_tasks` a robot.
    fn thresholds_at_start(&self) -> &[f64] {
        // Invariant: thresholds change during a run only when they adapt, and only then is a
        // copy of the starting ones kept.
        if self.theta_start.is_empty() { &self.thresholds } else { &self.theta_start }
    }

    /// The run's fixed geometry.
    pub fn geometry(&self) -> Geometry {
        let body = &self.body;
        Geometry {
            arena_radius_m: body.arena_radius_m,
            robot_radius_m: body.robot_radius_m,
            camera_half_angle_rad: self.variant.robot.camera_half_angle_deg.to_radians(),
            camera_range_m: body.camera_range_m,
            ir_range_m: body.ir_range_m,
        }
    }

    /// The variant this run runs.
    pub fn variant(&self) -> &Variant {
        self.variant
    }

    /// Each robot's response thresholds, by task (slots past the scenario's tasks 0), copied out
    /// of the run's compact store.
    pub fn thresholds(&self) -> Vec<[f64; MAX_TASKS]> {
        let n = self.n_tasks;
        self.thresholds
            .chunks_exact(n)
            .map(|theta| {
                let mut all = [0.0; MAX_TASKS];
                all[..n].copy_from_slice(theta);
                all
            })
            .collect()
    }

    /// The number of tasks.
    pub fn n_tasks(&self) -> usize {
        self.n_tasks
    }

    /// Robot `robot_idx`'s own stimuli by task, when its policy keeps them (the `deficit`
    /// stimulus).
    pub fn stimuli(&self, robot_idx: usize) -> Option<&[f64; MAX_TASKS]> {
        self.policy.stimuli(&self.memories[robot_idx])
    }

    /// The robots that observed (and so pushed to their history and decided) in the last step,
    /// ascending (none before the first step).
    pub fn observed(&self) -> &[u32] {
        if self.step == 0 { &[] } else { &self.scratch.due }
    }
}
