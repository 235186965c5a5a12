//! The simulation of one run: its state, its set-up, and the step.
//!
//! A step reads as sense → act → observe:
//! 1. **sense**: every robot reads its sensors from the world as it was at the start of the
//!    step and picks one action by the behaviour priorities of docs/model.md §2 (a pure function of
//!    that snapshot and the robot's own random stream);
//! 2. **act**: actions are applied in robot order; a move is shortened where it would overlap
//!    a body or cross the wall, and a puck two robots reach in one step goes to the first;
//! 3. **observe**: robots whose observation clock ran out record what their camera sees and
//!    re-evaluate their task; switches take effect together at the end of the step, and
//!    gripped pucks regenerate.
//!
//! The state is plain data addressed by index; scratch buffers live apart from it and are
//! reused, so a step allocates nothing once the run is set up.

mod parallel;
mod run;
mod step;
#[cfg(test)]
mod tests;

pub use parallel::Parallelism;
pub use run::{RunOptions, StepObserver, run, simulate};

use std::f64::consts::{PI, TAU};

use crate::model::demand;
use crate::model::measure::{RobotTally, StepMeasures};
use crate::model::scenario::{MAX_TASKS, Phase, Scenario, TaskIdx, Variant};
use crate::policy::Policy;
use crate::policy::history::PuckHistory;
use crate::policy::threshold;
use crate::rng::{self, Rng, RunSeed};
pub use crate::robot::{Action, Robot};
use crate::world::geometry::Vec2;
use crate::world::grid::Grid;
use crate::world::placement;
use crate::world::sensor::{Body, Puck, PuckGrid};
use parallel::CHUNK_ROBOTS;

/// An observing robot's camera buffers; one set per chunk, so that chunks can run at once.
#[derive(Debug, Default)]
struct CameraScratch {
    pucks_seen: Vec<(f64, usize)>,
    robots_seen: Vec<(f64, usize)>,
    colours_seen: Vec<TaskIdx>,
    tasks_seen: Vec<TaskIdx>,
}

/// Buffers reused from step to step; never part of the state.
#[derive(Debug, Default)]
struct Scratch {
    actions: Vec<Action>,
    /// Each robot's random stream for the current step, carried from phase to phase.
    rngs: Vec<Rng>,
    due: Vec<bool>,
    new_tasks: Vec<TaskIdx>,
    /// Every robot's task at the start of the observe phase, read by robots that see it.
    tasks: Vec<TaskIdx>,
    regenerations: Vec<(usize, Vec2)>,
    cameras: Vec<CameraScratch>,
    /// The pucks a new phase takes from the tasks with a surplus, in the order they are taken.
    recolour: Vec<usize>,
    candidates: Vec<usize>,
}

/// One run of one variant: everything that changes while it runs.
pub struct Sim<'a, P: Policy> {
    variant: &'a Variant,
    phases: &'a [Phase],
    policy: &'a P,
    seed: RunSeed,
    n_tasks: usize,
    body: Body,
    /// Steps done so far.
    step: u64,
    robot_positions: Vec<Vec2>,
    robots: Vec<Robot>,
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
    /// robot: the tallies' counts, kept compact (a `RobotTally` holds every slot of
    /// `MAX_TASKS`, four times 64 bytes) and expanded by `tallies`.
    foraged: Vec<u64>,
    switches_to: Vec<u64>,
    pucks: Vec<Puck>,
    /// Present pucks of each colour, kept up to date by every change to the pucks so that the
    /// puck share costs O(1) instead of a scan of all pucks.
    present_by_colour: [usize; MAX_TASKS],
    robot_grid: Grid,
    puck_grid: PuckGrid,
    measures: StepMeasures,
    scratch: Scratch,
}

/// Robot grid cells are sized so that the neighbourhood of every per-step query (IR, moves)
/// spans few cells; puck cells so that a camera query spans few.
fn robot_cell_m(body: &Body) -> f64 {
    2.0 * body.robot_radius_m + body.ir_range_m + 2.0 * body.max_step_m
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

        let robot_positions = placement::place_robots(&mut rng, n_robots, body.centre_limit_m, body.robot_radius_m);
        let mut tasks = vec![TaskIdx::RED; n_robots];
        let mut order: Vec<usize> = (0..n_robots).collect();
        placement::shuffle(&mut rng, &mut order);
        // Block j of the order, [⌊j·M/N⌋, ⌊(j+1)·M/N⌋), takes task j.
        for task in 0..n_tasks {
            let block = &order[task * n_robots / n_tasks..(task + 1) * n_robots / n_tasks];
            for &robot_idx in block {
                tasks[robot_idx] = TaskIdx(task as u8);
            }
        }
        let robots: Vec<Robot> = tasks
            .iter()
            .map(|&task| {
                let heading_rad = rng::uniform(&mut rng) * TAU - PI;
                Robot {
                    heading_rad,
                    heading_dir: Vec2::from_angle(heading_rad),
                    task,
                    pause_left: 0,
                    vision_clock: 0,
                    history: PuckHistory::new(variant.history_length),
                }
            })
            .collect();
        let thresholds: Vec<[f64; MAX_TASKS]> = (0..n_robots)
            .map(|robot_idx| {
                threshold::thresholds(variant.thresholds, &variant.rule, robot_idx, n_robots, n_tasks, &mut rng)
            })
            .collect();
        let thresholds: Vec<f64> = thresholds.iter().flat_map(|t| t[..n_tasks].iter().copied()).collect();
        let theta_start = if variant.rule.adapt.is_some() { thresholds.clone() } else { Vec::new() };

        // The first target count of pucks by index take task 0, the next task 1, and so on.
        let targets = demand::target_counts(&variant.phases[0].shares, world.pucks);
        let mut colours = Vec::with_capacity(world.pucks);
        for (task, &count) in targets[..n_tasks].iter().enumerate() {
            colours.extend(std::iter::repeat_n(TaskIdx(task as u8), count));
        }
        let pucks: Vec<Puck> = colours
            .into_iter()
            .map(|colour| Puck {
                position: placement::puck_position(&mut rng, world.puck_zone_radius_m()),
                colour,
                present: true,
            })
            .collect();

        let mut sim = Sim {
            variant,
            phases: &variant.phases,
            policy,
            seed,
            n_tasks,
            robot_grid: Grid::new(body.arena_radius_m, robot_cell_m(&body), n_robots),
            puck_grid: PuckGrid::new(body.arena_radius_m, puck_cell_m(&body), world.pucks),
            body,
            step: 0,
            memories: (0..n_robots).map(|_| policy.memory(variant.history_length)).collect(),
            robot_positions,
            robots,
            thresholds,
            theta_start,
            foraged: vec![0; n_robots * n_tasks],
            switches_to: vec![0; n_robots * n_tasks],
            present_by_colour: count_present(&pucks),
            pucks,
            measures: StepMeasures::default(),
            scratch: Scratch {
                // Sized once here, so the step never grows a buffer that depends on n_robots.
                actions: vec![Action::Pause; n_robots],
                rngs: vec![Rng::new(0); n_robots],
                due: vec![false; n_robots],
                new_tasks: vec![TaskIdx::GREEN; n_robots],
                tasks: vec![TaskIdx::GREEN; n_robots],
                cameras: (0..n_robots.div_ceil(CHUNK_ROBOTS).max(1)).map(|_| CameraScratch::default()).collect(),
                ..Scratch::default()
            },
        };
        if world.pucks_are_obstacles {
            sim.move_pucks_off_robots(&mut rng);
        }
        for robot in &sim.robots {
            sim.measures.task_robots[robot.task.index()] += 1;
        }
        sim.measures.puck_share = sim.puck_share();
        sim
    }

    /// Bytes of heap the run's state and scratch hold (capacity × element size of every
    /// buffer, including each robot's history and memory as the policy reports them), for
    /// the memory figure of `forage bench`.
    pub fn heap_bytes(&self) -> usize {
        fn vec<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let s = &self.scratch;
        let histories: usize = self.robots.iter().map(|r| r.history.heap_bytes()).sum();
        let memories: usize = self.memories.iter().map(|m| self.policy.memory_heap_bytes(m)).sum();
        let cameras: usize = s
            .cameras
            .iter()
            .map(|c| vec(&c.pucks_seen) + vec(&c.robots_seen) + vec(&c.colours_seen) + vec(&c.tasks_seen))
            .sum();
        vec(&self.robot_positions)
            + vec(&self.robots)
            + histories
            + vec(&self.memories)
            + memories
            + vec(&self.thresholds)
            + vec(&self.theta_start)
            + vec(&self.foraged)
            + vec(&self.switches_to)
            + vec(&self.pucks)
            + self.robot_grid.heap_bytes()
            + self.puck_grid.heap_bytes()
            + vec(&s.actions)
            + vec(&s.rngs)
            + vec(&s.due)
            + vec(&s.new_tasks)
            + vec(&s.tasks)
            + vec(&s.regenerations)
            + vec(&s.cameras)
            + cameras
            + vec(&s.recolour)
            + vec(&s.candidates)
    }

    pub fn step_count(&self) -> u64 {
        self.step
    }

    pub fn measures(&self) -> &StepMeasures {
        &self.measures
    }

    pub fn robot_positions(&self) -> &[Vec2] {
        &self.robot_positions
    }

    pub fn robots(&self) -> &[Robot] {
        &self.robots
    }

    pub fn pucks(&self) -> &[Puck] {
        &self.pucks
    }

    /// Each robot's tally so far: its thresholds at the start and now, the pucks it foraged and
    /// the switches it made, by task (slots past the scenario's tasks 0).
    pub fn tallies(&self) -> Vec<RobotTally> {
        let n = self.n_tasks;
        (0..self.robots.len())
            .map(|robot_idx| {
                let slots = robot_idx * n..(robot_idx + 1) * n;
                let mut tally = RobotTally::default();
                tally.theta[..n].copy_from_slice(&self.thresholds_at_start()[slots.clone()]);
                tally.theta_end[..n].copy_from_slice(&self.thresholds[slots.clone()]);
                tally.foraged[..n].copy_from_slice(&self.foraged[slots.clone()]);
                tally.switches_to[..n].copy_from_slice(&self.switches_to[slots]);
                tally
            })
            .collect()
    }

    /// Every robot's thresholds at the start of the run, `n_tasks` a robot.
    fn thresholds_at_start(&self) -> &[f64] {
        // Invariant: thresholds change during a run only when they adapt, and only then is a
        // copy of the starting ones kept.
        if self.theta_start.is_empty() { &self.thresholds } else { &self.theta_start }
    }

    pub fn body(&self) -> &Body {
        &self.body
    }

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

    /// What each robot did in the last step (empty before the first step).
    pub fn actions(&self) -> &[Action] {
        if self.step == 0 { &[] } else { &self.scratch.actions }
    }

    /// Which robots observed (and so pushed to their history and decided) in the last step
    /// (empty before the first step).
    pub fn observed(&self) -> &[bool] {
        if self.step == 0 { &[] } else { &self.scratch.due }
    }
}

/// The number of present pucks of each colour, by a scan.
fn count_present(pucks: &[Puck]) -> [usize; MAX_TASKS] {
    let mut counts = [0usize; MAX_TASKS];
    for puck in pucks.iter().filter(|p| p.present) {
        counts[puck.colour.index()] += 1;
    }
    counts
}

/// The share of each colour among present pucks, from their counts.
fn share_of(counts: [usize; MAX_TASKS]) -> [f64; MAX_TASKS] {
    let total: usize = counts.iter().sum();
    if total == 0 {
        return [0.0; MAX_TASKS];
    }
    counts.map(|c| c as f64 / total as f64)
}
