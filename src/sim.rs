//! The simulation of one run: its state, its set-up, and the step.
//!
//! A step reads as sense → act → observe:
//! 1. **sense**: every robot reads its sensors from the world as it was at the start of the
//!    step and picks one action by the behaviour priorities of SPEC §2 (a pure function of
//!    that snapshot and the robot's own random stream);
//! 2. **act**: actions are applied in robot order; a move is shortened where it would overlap
//!    a body or cross the wall, and a puck two robots reach in one step goes to the first;
//! 3. **observe**: robots whose observation clock ran out record what their camera sees and
//!    re-evaluate their task; switches take effect together at the end of the step, and
//!    gripped pucks regenerate.
//!
//! The state is plain data addressed by index; scratch buffers live apart from it and are
//! reused, so a step allocates nothing once the run is set up.

use std::f64::consts::{PI, TAU};

use rayon::prelude::*;

use crate::geometry::{self, Vec2, wrap_angle_rad};
use crate::grid::Grid;
use crate::history::PuckHistory;
use crate::measure::{RobotTally, RunResult, StepMeasures};
use crate::placement;
use crate::policy::{Observation, Policy};
use crate::rng::{self, Rng, RunSeed};
use crate::scenario::{N_TASKS, Phase, Scenario, TaskIdx, Variant, VisionClock};
use crate::sensor::{self, Body, Puck, WorldView};
use crate::threshold;

/// A robot's state.
#[derive(Clone, Debug)]
pub struct Robot {
    pub heading_rad: f64,
    pub task: TaskIdx,
    /// Steps left standing still after a task switch.
    pub pause_left: u32,
    /// Ticks of the observation clock since the last observation.
    pub vision_clock: u32,
    pub history: PuckHistory,
}

/// What a robot does in a step, chosen in the sense phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Standing still after a task switch.
    Pause,
    /// Obstacle avoidance: a turn in place by this angle.
    Turn { delta_rad: f64 },
    /// Gripping the puck with this index.
    Grip { puck_idx: usize },
    /// Moving forward along `heading_rad` by `distance_m`: approaching a puck or wandering.
    /// `delta` is the displacement, and `clear_t` the fraction of it the wall allows when no
    /// other robot can be in the way (`None` when one might be); both are worked out in the
    /// sense phase, which can run in parallel, so that act, which cannot, does less.
    Move { heading_rad: f64, distance_m: f64, wandering: bool, delta: Vec2, clear_t: Option<f64> },
}

/// How a step spreads its work: on the calling thread, or over a rayon pool's workers in
/// chunks of robots. Both give the same bytes, because every robot's sense and observe reads
/// only the step-start snapshot (or the state act left) and writes only its own slots.
#[derive(Clone, Copy)]
pub enum Parallelism<'p> {
    Sequential,
    Pool(&'p rayon::ThreadPool),
}

/// Robots per parallel work item: large enough that scheduling costs little, small enough
/// that two workers share the load of a step evenly.
const CHUNK_ROBOTS: usize = 2048;

/// A slice that several threads write at distinct indices. It exists for the sense phase,
/// which visits robots in grid order and so cannot split the buffers into chunks by index.
struct Scatter<'s, T> {
    ptr: *mut T,
    len: usize,
    _borrow: std::marker::PhantomData<&'s mut [T]>,
}

// SAFETY: a `Scatter` is only written through `write`, whose callers guarantee that no two
// threads write the same index; `T: Send` lets the values cross threads.
unsafe impl<T: Send> Sync for Scatter<'_, T> {}

impl<'s, T> Scatter<'s, T> {
    fn new(slice: &'s mut [T]) -> Scatter<'s, T> {
        Scatter { ptr: slice.as_mut_ptr(), len: slice.len(), _borrow: std::marker::PhantomData }
    }

    /// Overwrites element `idx` (without dropping the old value, so only for `Copy`-like `T`).
    ///
    /// # Safety
    /// No other thread may read or write element `idx` while the `Scatter` lives.
    unsafe fn write(&self, idx: usize, value: T) {
        // Invariant: writes stay inside the slice.
        assert!(idx < self.len, "index {idx} outside a slice of {}", self.len);
        // SAFETY: in bounds (asserted) and not aliased (the caller's guarantee).
        unsafe { self.ptr.add(idx).write(value) };
    }
}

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
    recolour: Vec<usize>,
}

/// One run of one variant: everything that changes while it runs.
pub struct Sim<'a, P: Policy> {
    variant: &'a Variant,
    phases: &'a [Phase],
    policy: &'a P,
    seed: RunSeed,
    body: Body,
    /// Steps done so far.
    step: u64,
    robot_positions: Vec<Vec2>,
    robots: Vec<Robot>,
    memories: Vec<P::Memory>,
    thresholds: Vec<[f64; N_TASKS]>,
    tallies: Vec<RobotTally>,
    pucks: Vec<Puck>,
    /// Present pucks of each colour, kept up to date by every change to the pucks so that the
    /// puck share costs O(1) instead of a scan of all pucks.
    present_by_colour: [usize; N_TASKS],
    robot_grid: Grid,
    puck_grid: Grid,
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
    /// runs with): robots at random non-overlapping places with random headings, a random half
    /// of them red, pucks at random in the puck zone.
    pub fn new(_scenario: &'a Scenario, variant: &'a Variant, policy: &'a P, seed: RunSeed) -> Sim<'a, P> {
        let world = &variant.world;
        let body = Body::new(world, &variant.robot);
        let mut rng = seed.setup();
        let n_robots = world.robots;

        let robot_positions = placement::place_robots(&mut rng, n_robots, body.centre_limit_m, body.robot_radius_m);
        let mut tasks = vec![TaskIdx::GREEN; n_robots];
        let mut order: Vec<usize> = (0..n_robots).collect();
        placement::shuffle(&mut rng, &mut order);
        for &robot_idx in &order[..n_robots / 2] {
            tasks[robot_idx] = TaskIdx::RED;
        }
        let robots: Vec<Robot> = tasks
            .iter()
            .map(|&task| Robot {
                heading_rad: rng::uniform(&mut rng) * TAU - PI,
                task,
                pause_left: 0,
                vision_clock: 0,
                history: PuckHistory::new(variant.history_length),
            })
            .collect();
        let thresholds: Vec<[f64; N_TASKS]> = (0..n_robots)
            .map(|robot_idx| threshold::thresholds(variant.thresholds, robot_idx, n_robots, &mut rng))
            .collect();
        let tallies = thresholds.iter().map(|t| RobotTally { theta_red: t[0], ..RobotTally::default() }).collect();

        let n_red = red_target(variant.phases[0].red_fraction, world.pucks);
        let pucks: Vec<Puck> = (0..world.pucks)
            .map(|puck_idx| Puck {
                position: placement::puck_position(&mut rng, world.puck_zone_radius_m()),
                colour: if puck_idx < n_red { TaskIdx::RED } else { TaskIdx::GREEN },
                present: true,
            })
            .collect();

        let mut sim = Sim {
            variant,
            phases: &variant.phases,
            policy,
            seed,
            robot_grid: Grid::new(body.arena_radius_m, robot_cell_m(&body), n_robots),
            puck_grid: Grid::new(body.arena_radius_m, puck_cell_m(&body), world.pucks),
            body,
            step: 0,
            memories: (0..n_robots).map(|_| policy.memory(variant.history_length)).collect(),
            robot_positions,
            robots,
            thresholds,
            tallies,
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
        sim.measures.red_robots = sim.robots.iter().filter(|r| r.task == TaskIdx::RED).count() as u32;
        sim.measures.red_puck_fraction = sim.puck_share()[0];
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
            + vec(&self.tallies)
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

    pub fn tallies(&self) -> &[RobotTally] {
        &self.tallies
    }

    pub fn body(&self) -> &Body {
        &self.body
    }

    pub fn variant(&self) -> &Variant {
        self.variant
    }

    /// Each robot's response thresholds, by task.
    pub fn thresholds(&self) -> &[[f64; N_TASKS]] {
        &self.thresholds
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

    /// Advances the run by one step.
    pub fn step(&mut self) {
        self.step_with(Parallelism::Sequential);
    }

    /// Advances the run by one step, sensing and observing in parallel on `pool`'s workers.
    /// The result is byte-identical to `step`; act stays sequential (moves are applied in robot
    /// order against current positions).
    pub fn step_parallel(&mut self, pool: &rayon::ThreadPool) {
        self.step_with(Parallelism::Pool(pool));
    }

    /// Advances the run by one step with the given parallelism.
    pub fn step_with(&mut self, parallelism: Parallelism<'_>) {
        self.begin_phase_if_due();
        self.rebuild_grids(parallelism);
        self.sense(parallelism);
        self.act();
        self.observe(parallelism);
        self.finish_step();
    }

    /// At the first step of every phase but the first, recolours pucks of the surplus colour,
    /// chosen uniformly, until the phase's share is red (SPEC §4).
    fn begin_phase_if_due(&mut self) {
        let mut start = 0;
        let mut phase = None;
        for p in self.phases {
            if start == self.step {
                phase = Some(p);
                break;
            }
            start += p.steps;
        }
        let Some(phase) = phase else { return };
        if self.step == 0 {
            return; // Set-up already coloured the pucks for the first phase.
        }
        let mut rng = self.seed.world_step(self.step);
        let present: usize = self.present_by_colour.iter().sum();
        let target = red_target(phase.red_fraction, present);
        let red = self.present_by_colour[TaskIdx::RED.index()];
        let (from, to, n_change) = if red > target {
            (TaskIdx::RED, TaskIdx::GREEN, red - target)
        } else {
            (TaskIdx::GREEN, TaskIdx::RED, target - red)
        };
        let candidates = &mut self.scratch.recolour;
        candidates.clear();
        candidates.extend((0..self.pucks.len()).filter(|&i| self.pucks[i].present && self.pucks[i].colour == from));
        placement::partial_shuffle(&mut rng, candidates, n_change);
        for &puck_idx in &candidates[..n_change] {
            self.pucks[puck_idx].colour = to;
        }
        self.present_by_colour[from.index()] -= n_change;
        self.present_by_colour[to.index()] += n_change;
    }

    /// Rebuilds both grids; on a pool the two are built at once.
    fn rebuild_grids(&mut self, parallelism: Parallelism<'_>) {
        let (robot_grid, robot_positions) = (&mut self.robot_grid, &self.robot_positions);
        let (puck_grid, pucks) = (&mut self.puck_grid, &self.pucks);
        let mut rebuild_robots = || robot_grid.rebuild(robot_positions, |_| true);
        let mut rebuild_pucks = || {
            puck_grid.rebuild_with(pucks.len(), |puck_idx| pucks[puck_idx].present.then(|| pucks[puck_idx].position))
        };
        match parallelism {
            Parallelism::Sequential => {
                rebuild_robots();
                rebuild_pucks();
            }
            Parallelism::Pool(pool) => {
                pool.install(|| rayon::join(rebuild_robots, rebuild_pucks));
            }
        }
    }

    /// Sense: every robot picks its action from the world as it is at the start of the step.
    ///
    /// Robots are visited in the robot grid's cell order rather than by index: a robot's
    /// action does not depend on the order, and neighbours in the grid read the same cells
    /// and pucks, which keeps them in cache in large swarms (at a million robots, index order
    /// cost twice as much per robot as at a thousand).
    fn sense(&mut self, parallelism: Parallelism<'_>) {
        let view = WorldView {
            body: &self.body,
            robot_positions: &self.robot_positions,
            robot_grid: &self.robot_grid,
            robot_drift_m: 0.0,
            pucks: &self.pucks,
            puck_grid: &self.puck_grid,
        };
        let params = &self.variant.robot;
        let (seed, step, robots) = (self.seed, self.step, &self.robots[..]);
        let scratch = &mut self.scratch;
        let order = self.robot_grid.entries();
        // Invariant: the per-robot buffers were sized for the swarm at set-up, and the robot
        // grid holds every robot once (it is rebuilt with every robot included), so `order` is
        // a permutation of the robot indices.
        assert!(scratch.actions.len() == robots.len() && order.len() == robots.len());
        let sense_one = |robot_idx: usize| {
            let mut rng = seed.robot_step(step, robot_idx as u64);
            let action = choose_action(&view, params, robot_idx, &robots[robot_idx], &mut rng);
            (action, rng)
        };
        match parallelism {
            Parallelism::Sequential => {
                for &robot_idx in order {
                    let robot_idx = robot_idx as usize;
                    (scratch.actions[robot_idx], scratch.rngs[robot_idx]) = sense_one(robot_idx);
                }
            }
            Parallelism::Pool(pool) => {
                let actions = Scatter::new(&mut scratch.actions);
                let rngs = Scatter::new(&mut scratch.rngs);
                pool.install(|| {
                    order.par_chunks(CHUNK_ROBOTS).for_each(|chunk| {
                        for &robot_idx in chunk {
                            let robot_idx = robot_idx as usize;
                            let (action, rng) = sense_one(robot_idx);
                            // SAFETY: `order` is a permutation (asserted above), so each index is
                            // written by exactly one chunk, and nothing reads the buffers
                            // until `pool.install` returns.
                            unsafe {
                                actions.write(robot_idx, action);
                                rngs.write(robot_idx, rng);
                            }
                        }
                    })
                });
            }
        }
    }

    /// Act: actions take effect in robot order.
    fn act(&mut self) {
        let n_robots = self.robots.len();
        self.scratch.due.fill(false);
        self.scratch.regenerations.clear();
        let clock = self.variant.robot.vision_clock;
        let period = self.variant.robot.vision_period_steps;
        for robot_idx in 0..n_robots {
            let mut moved = false;
            match self.scratch.actions[robot_idx] {
                Action::Pause => {
                    self.robots[robot_idx].pause_left -= 1;
                }
                Action::Turn { delta_rad } => {
                    let robot = &mut self.robots[robot_idx];
                    robot.heading_rad = wrap_angle_rad(robot.heading_rad + delta_rad);
                }
                Action::Grip { puck_idx } => self.grip(robot_idx, puck_idx),
                Action::Move { heading_rad, wandering, delta, clear_t, .. } => {
                    self.robots[robot_idx].heading_rad = heading_rad;
                    moved = self.try_move(robot_idx, delta, clear_t);
                    self.measures.wandering_steps += u64::from(wandering);
                }
            }
            self.measures.moving_steps += u64::from(moved);
            let robot = &mut self.robots[robot_idx];
            if moved || clock == VisionClock::Steps {
                robot.vision_clock += 1;
            }
            if robot.vision_clock >= period {
                robot.vision_clock = 0;
                self.scratch.due[robot_idx] = true;
            }
        }
    }

    /// Grips `puck_idx` unless a robot earlier in this step already took it.
    fn grip(&mut self, robot_idx: usize, puck_idx: usize) {
        let puck = &mut self.pucks[puck_idx];
        if !puck.present {
            return;
        }
        puck.present = false;
        let colour = puck.colour.index();
        self.present_by_colour[colour] -= 1;
        self.measures.foraged[colour] += 1;
        self.tallies[robot_idx].foraged[colour] += 1;
        if self.variant.world.regenerate {
            let rng = &mut self.scratch.rngs[robot_idx];
            let position = placement::puck_position(rng, self.variant.world.puck_zone_radius_m());
            self.scratch.regenerations.push((puck_idx, position));
        }
    }

    /// Moves robot `robot_idx` by `delta`, shortened to keep it clear of every body and inside
    /// the wall. Returns whether it moved at all; a shortened or refused move counts as blocked.
    /// `clear_t`, when the sense phase found no robot that could be in the way, is the wall's
    /// fraction: every robot would then allow the whole move (exactly 1.0), so none is read.
    fn try_move(&mut self, robot_idx: usize, delta: Vec2, clear_t: Option<f64>) -> bool {
        let body = &self.body;
        let from = self.robot_positions[robot_idx];
        let length = delta.length();
        if length == 0.0 {
            return false;
        }
        let mut t = match clear_t {
            Some(t) => t,
            None => {
                let mut t = geometry::move_fraction_wall(from, delta, body.centre_limit_m);
                let min_gap = 2.0 * body.robot_radius_m;
                // Others may have moved up to one step since the grid was built.
                let reach = min_gap + length + body.max_step_m;
                let positions = &self.robot_positions;
                self.robot_grid.for_each_near(from, reach, |other| {
                    if other != robot_idx {
                        t = t.min(geometry::move_fraction_disc(from, delta, positions[other], min_gap));
                    }
                });
                t
            }
        };
        if let Some(puck_radius_m) = body.obstacle_puck_radius_m {
            let task = self.robots[robot_idx].task;
            let pucks = &self.pucks;
            let gap = body.robot_radius_m + puck_radius_m;
            self.puck_grid.for_each_near(from, gap + length, |puck_idx| {
                let puck = &pucks[puck_idx];
                if puck.present && puck.colour != task {
                    t = t.min(geometry::move_fraction_disc(from, delta, puck.position, gap));
                }
            });
        }
        if t < 1.0 {
            self.measures.blocked += 1;
            // Stop a hair short of contact so that rounding cannot leave bodies overlapping.
            t = (t - CONTACT_MARGIN_M / length).max(0.0);
        }
        if t <= 0.0 {
            return false;
        }
        self.robot_positions[robot_idx] = from + delta * t;
        true
    }

    /// Observe: robots whose clock ran out record their camera view and decide their task.
    /// Decisions read the world as the act phase left it and take effect together afterwards.
    fn observe(&mut self, parallelism: Parallelism<'_>) {
        let view = WorldView {
            body: &self.body,
            robot_positions: &self.robot_positions,
            robot_grid: &self.robot_grid,
            robot_drift_m: self.body.max_step_m,
            pucks: &self.pucks,
            puck_grid: &self.puck_grid,
        };
        let puck_share = share_of(self.present_by_colour);
        let with_robots = self.policy.sees_robots();
        let (policy, thresholds) = (self.policy, &self.thresholds[..]);
        let scratch = &mut self.scratch;
        // Tasks as they were before this step's decisions, which are held in `new_tasks`.
        for ((task, new_task), robot) in scratch.tasks.iter_mut().zip(scratch.new_tasks.iter_mut()).zip(&self.robots) {
            *task = robot.task;
            *new_task = robot.task;
        }
        let tasks = &scratch.tasks[..];
        let due = &scratch.due[..];
        type Chunk<'c, M> =
            (((&'c mut [Robot], &'c mut [M]), (&'c mut [Rng], &'c mut [TaskIdx])), &'c mut CameraScratch);
        // Each chunk writes only its own robots' histories, memories, streams and new tasks,
        // and returns how many decided.
        let observe_chunk =
            |chunk_idx: usize, (((robots, memories), (rngs, new_tasks)), camera): Chunk<'_, P::Memory>| {
                let first = chunk_idx * CHUNK_ROBOTS;
                let mut decisions = 0u64;
                for offset in 0..robots.len() {
                    let robot_idx = first + offset;
                    if !due[robot_idx] {
                        continue;
                    }
                    let robot = &mut robots[offset];
                    sensor::camera_view(
                        &view,
                        robot_idx,
                        robot.heading_rad,
                        with_robots,
                        &mut camera.pucks_seen,
                        &mut camera.robots_seen,
                    );
                    camera.colours_seen.clear();
                    camera
                        .colours_seen
                        .extend(camera.pucks_seen.iter().map(|&(_, puck_idx)| view.pucks[puck_idx].colour));
                    camera.tasks_seen.clear();
                    camera.tasks_seen.extend(camera.robots_seen.iter().map(|&(_, other)| tasks[other]));
                    for &colour in &camera.colours_seen {
                        robot.history.push(colour);
                    }
                    // Every observation is a decision; a policy with nothing to go on keeps the task.
                    decisions += 1;
                    let seen = Observation {
                        robot_idx,
                        task: robot.task,
                        thresholds: &thresholds[robot_idx],
                        history: &robot.history,
                        pucks_seen: &camera.colours_seen,
                        robots_seen: &camera.tasks_seen,
                        puck_share: &puck_share,
                    };
                    let choice = policy.decide(&mut memories[offset], &seen, &mut rngs[offset]);
                    // Invariant: a policy returns one of the scenario's tasks.
                    assert!(choice.index() < N_TASKS, "policy returned task {choice:?}");
                    // Held back until the step ends, so that robots deciding later in this step
                    // still see the task this robot had.
                    new_tasks[offset] = choice;
                }
                decisions
            };
        let decisions: u64 = match parallelism {
            Parallelism::Sequential => self
                .robots
                .chunks_mut(CHUNK_ROBOTS)
                .zip(self.memories.chunks_mut(CHUNK_ROBOTS))
                .zip(scratch.rngs.chunks_mut(CHUNK_ROBOTS).zip(scratch.new_tasks.chunks_mut(CHUNK_ROBOTS)))
                .zip(scratch.cameras.iter_mut())
                .enumerate()
                .map(|(i, c)| observe_chunk(i, c))
                .sum(),
            Parallelism::Pool(pool) => pool.install(|| {
                self.robots
                    .par_chunks_mut(CHUNK_ROBOTS)
                    .zip(self.memories.par_chunks_mut(CHUNK_ROBOTS))
                    .zip(scratch.rngs.par_chunks_mut(CHUNK_ROBOTS).zip(scratch.new_tasks.par_chunks_mut(CHUNK_ROBOTS)))
                    .zip(scratch.cameras.par_iter_mut())
                    .enumerate()
                    .map(|(i, c)| observe_chunk(i, c))
                    .sum()
            }),
        };
        self.measures.decisions += decisions;
    }

    /// Applies the step's switches and regenerations and records the step's measures.
    fn finish_step(&mut self) {
        let pause = self.variant.robot.switch_pause_steps;
        let mut red_robots = 0u32;
        for (robot_idx, robot) in self.robots.iter_mut().enumerate() {
            let new_task = self.scratch.new_tasks[robot_idx];
            if new_task != robot.task {
                robot.task = new_task;
                robot.pause_left = pause;
                self.measures.switches_to[new_task.index()] += 1;
                self.tallies[robot_idx].switches_to[new_task.index()] += 1;
            }
            red_robots += u32::from(robot.task == TaskIdx::RED);
        }
        for &(puck_idx, position) in &self.scratch.regenerations {
            let puck = &mut self.pucks[puck_idx];
            puck.position = position;
            puck.present = true;
            self.present_by_colour[puck.colour.index()] += 1;
        }
        if self.variant.world.pucks_are_obstacles && !self.scratch.regenerations.is_empty() {
            let mut rng = self.seed.puck_placement(self.step);
            self.move_pucks_off_robots(&mut rng);
        }
        self.step += 1;
        self.measures.step = self.step;
        self.measures.red_robots = red_robots;
        self.measures.red_puck_fraction = self.puck_share()[0];
    }

    fn puck_share(&self) -> [f64; N_TASKS] {
        // Invariant: the running counts match the pucks (checked by a full scan in debug builds).
        debug_assert_eq!(self.present_by_colour, count_present(&self.pucks));
        share_of(self.present_by_colour)
    }

    /// With pucks as obstacles, a puck must not lie inside a robot's body: such pucks are
    /// placed again (a bounded number of tries, after which the puck stays where it is).
    fn move_pucks_off_robots(&mut self, rng: &mut Rng) {
        let Some(puck_radius_m) = self.body.obstacle_puck_radius_m else { return };
        let gap = self.body.robot_radius_m + puck_radius_m;
        self.robot_grid.rebuild(&self.robot_positions, |_| true);
        let zone = self.variant.world.puck_zone_radius_m();
        for puck_idx in 0..self.pucks.len() {
            for _ in 0..100 {
                let position = self.pucks[puck_idx].position;
                let mut overlaps = false;
                let positions = &self.robot_positions;
                self.robot_grid.for_each_near(position, gap, |other| {
                    overlaps |= positions[other].distance_squared(position) < gap * gap;
                });
                if !overlaps {
                    break;
                }
                self.pucks[puck_idx].position = placement::puck_position(rng, zone);
            }
        }
    }
}

/// How far short of contact a blocked move stops.
const CONTACT_MARGIN_M: f64 = 1e-9;

/// round(fraction × n), the number of red pucks a phase asks for.
fn red_target(red_fraction: f64, n_pucks: usize) -> usize {
    ((red_fraction * n_pucks as f64).round() as usize).min(n_pucks)
}

/// The number of present pucks of each colour, by a scan.
fn count_present(pucks: &[Puck]) -> [usize; N_TASKS] {
    let mut counts = [0usize; N_TASKS];
    for puck in pucks.iter().filter(|p| p.present) {
        counts[puck.colour.index()] += 1;
    }
    counts
}

/// The share of each colour among present pucks, from their counts.
fn share_of(counts: [usize; N_TASKS]) -> [f64; N_TASKS] {
    let total: usize = counts.iter().sum();
    if total == 0 {
        return [0.0; N_TASKS];
    }
    counts.map(|c| c as f64 / total as f64)
}

/// The behaviour priorities of SPEC §2 for one robot: pause, avoid, grip, approach, wander.
pub fn choose_action(
    view: &WorldView<'_>,
    params: &crate::scenario::RobotParams,
    robot_idx: usize,
    robot: &Robot,
    rng: &mut Rng,
) -> Action {
    if robot.pause_left > 0 {
        return Action::Pause;
    }
    let heading_dir = Vec2::from_angle(robot.heading_rad);
    let (right, left) = sensor::ir_sides_dir(view, robot_idx, heading_dir, robot.task, rng);
    if right || left {
        let turn_deg = match (right, left) {
            (true, true) => 180.0,
            (true, false) => params.avoid_turn_deg, // obstacle on the right: turn left (CCW)
            (false, _) => -params.avoid_turn_deg,
        };
        let noise_deg = rng::gaussian(rng, params.turn_noise_sd_deg);
        return Action::Turn { delta_rad: (turn_deg + noise_deg).to_radians() };
    }
    let position = view.robot_positions[robot_idx];
    if let Some((puck_idx, _)) = sensor::nearest_puck_within(view, position, robot.task, params.grip_distance_m) {
        return Action::Grip { puck_idx };
    }
    let speed = noisy_speed(params, rng);
    let heading_noise_rad = rng::gaussian(rng, params.heading_noise_sd_deg).to_radians();
    let (heading_rad, distance_m, wandering) =
        match sensor::nearest_puck_in_view_dir(view, position, heading_dir, robot.task) {
            Some((puck_idx, d2)) => {
                let bearing = (view.pucks[puck_idx].position - position).angle_rad();
                (wrap_angle_rad(bearing + heading_noise_rad), speed.min(d2.sqrt()), false)
            }
            None => (wrap_angle_rad(robot.heading_rad + heading_noise_rad), speed, true),
        };
    let delta = Vec2::from_angle(heading_rad) * distance_m;
    let clear_t = clear_move_fraction(view, robot_idx, delta);
    Action::Move { heading_rad, distance_m, wandering, delta, clear_t }
}

/// How much of `delta` robot `robot_idx` may move when no other robot can be in its way,
/// reading the step-start positions: `None` if some robot, after moving its own full step
/// first, could come within contact distance of the path; otherwise the wall's fraction,
/// which is then the whole answer of the act phase's collision test (pucks as obstacles
/// aside, which act still checks because grips change them during act).
fn clear_move_fraction(view: &WorldView<'_>, robot_idx: usize, delta: Vec2) -> Option<f64> {
    let body = view.body;
    let from = view.robot_positions[robot_idx];
    let length = delta.length();
    if length == 0.0 {
        return None;
    }
    // Farther than this, a robot's `move_fraction_disc` is a clamped root well above 1, that
    // is exactly 1.0, wherever it moved in this step; the margin absorbs rounding.
    let clear_m = 2.0 * body.robot_radius_m + length + body.max_step_m + MOVE_CLEAR_MARGIN_M;
    let mut clear = true;
    view.robot_grid.for_each_near(from, clear_m, |other| {
        clear &= other == robot_idx || view.robot_positions[other].distance_squared(from) > clear_m * clear_m;
    });
    clear.then(|| geometry::move_fraction_wall(from, delta, body.centre_limit_m))
}

/// The slack of `clear_move_fraction`: far more than rounding, far less than a body.
const MOVE_CLEAR_MARGIN_M: f64 = 1e-6;

/// The speed actually driven: the commanded speed with relative Gaussian noise, kept within
/// [0, 2 × commanded] (see `RobotParams::max_step_m`).
fn noisy_speed(params: &crate::scenario::RobotParams, rng: &mut Rng) -> f64 {
    let factor = 1.0 + rng::gaussian(rng, params.speed_noise_sd);
    params.speed_m_per_step * factor.clamp(0.0, 2.0)
}

/// Runs `variant` of `scenario` once with `policy`, from set-up to the last step.
pub fn simulate<P: Policy>(scenario: &Scenario, variant: &Variant, policy: &P, seed: RunSeed) -> RunResult {
    simulate_with(scenario, variant, policy, seed, |_| {})
}

/// `simulate`, each step spread as `parallelism` says; the result is the same for every
/// `parallelism` (a pool is worth it for swarms of tens of thousands of robots).
pub fn simulate_in<P: Policy>(
    scenario: &Scenario,
    variant: &Variant,
    policy: &P,
    seed: RunSeed,
    parallelism: Parallelism<'_>,
) -> RunResult {
    simulate_with_in(scenario, variant, policy, seed, parallelism, |_| {})
}

/// `simulate`, calling `on_step` with the state after set-up and after every step. The hook
/// only reads the state (a recorder, say), so the run is the same with or without it.
pub fn simulate_with<P: Policy>(
    scenario: &Scenario,
    variant: &Variant,
    policy: &P,
    seed: RunSeed,
    on_step: impl FnMut(&Sim<'_, P>),
) -> RunResult {
    simulate_with_in(scenario, variant, policy, seed, Parallelism::Sequential, on_step)
}

/// `simulate_with`, each step spread as `parallelism` says.
pub fn simulate_with_in<P: Policy>(
    scenario: &Scenario,
    variant: &Variant,
    policy: &P,
    seed: RunSeed,
    parallelism: Parallelism<'_>,
    on_step: impl FnMut(&Sim<'_, P>),
) -> RunResult {
    // Invariant: a run that is always told to go on finishes.
    simulate_while(scenario, variant, policy, seed, parallelism, on_step, &|| true)
        .expect("a run told to go on finishes")
}

/// `simulate_with_in` that asks `keep_going` before every step and gives up (`None`) when it
/// says no, so that a caller can stop a long run within a step (the binary's Ctrl-C). A run
/// that is not stopped is the same as `simulate_with_in`'s, step for step.
pub fn simulate_while<P: Policy>(
    scenario: &Scenario,
    variant: &Variant,
    policy: &P,
    seed: RunSeed,
    parallelism: Parallelism<'_>,
    mut on_step: impl FnMut(&Sim<'_, P>),
    keep_going: &dyn Fn() -> bool,
) -> Option<RunResult> {
    let mut sim = Sim::new(scenario, variant, policy, seed);
    let total = variant.total_steps();
    let mut steps = Vec::with_capacity(total as usize + 1);
    steps.push(*sim.measures());
    on_step(&sim);
    for _ in 0..total {
        if !keep_going() {
            return None;
        }
        sim.step_with(parallelism);
        steps.push(*sim.measures());
        on_step(&sim);
    }
    Some(RunResult { steps, robots: sim.tallies().to_vec() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;
    use crate::policy::BuiltinPolicy;
    use proptest::prelude::*;

    /// A scenario from TOML text; tests state only what differs from the defaults.
    fn scenario(text: &str) -> Scenario {
        config::parse(text, "test").unwrap_or_else(|e| panic!("{e}"))
    }

    /// Checks the invariants of SPEC §1–§5 on a run's state.
    fn check_invariants<P: Policy>(sim: &Sim<'_, P>, n_pucks: usize, regenerate: bool) {
        let body = sim.body();
        let positions = sim.robot_positions();
        let min_gap = 2.0 * body.robot_radius_m;
        for (i, a) in positions.iter().enumerate() {
            assert!(a.is_finite(), "robot {i} at {a:?}");
            assert!(a.length() <= body.centre_limit_m + 1e-9, "robot {i} outside the wall: {}", a.length());
            for (j, b) in positions.iter().enumerate().skip(i + 1) {
                let d = a.distance_squared(*b).sqrt();
                assert!(d >= min_gap - 1e-9, "robots {i} and {j} overlap at step {}: {d}", sim.step_count());
            }
        }
        for robot in sim.robots() {
            assert!(robot.history.len() <= robot.history.capacity());
            assert!(robot.heading_rad.is_finite());
        }
        let m = sim.measures();
        let red = sim.robots().iter().filter(|r| r.task == TaskIdx::RED).count();
        let green = sim.robots().iter().filter(|r| r.task == TaskIdx::GREEN).count();
        assert_eq!(red + green, sim.robots().len());
        assert_eq!(m.red_robots as usize, red);
        if regenerate {
            assert_eq!(sim.pucks().iter().filter(|p| p.present).count(), n_pucks, "puck count must stay constant");
        } else {
            let present = sim.pucks().iter().filter(|p| p.present).count() as u64;
            assert_eq!(present + m.foraged_total(), n_pucks as u64);
        }
        assert!(m.red_puck_fraction.is_finite() && (0.0..=1.0).contains(&m.red_puck_fraction));
        let tallies: u64 = sim.tallies().iter().map(|t| t.foraged.iter().sum::<u64>()).sum();
        assert_eq!(tallies, m.foraged_total());
        let switches: u64 = sim.tallies().iter().map(|t| t.switches_to.iter().sum::<u64>()).sum();
        assert_eq!(switches, m.switches());
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

        /// Over random small worlds and seeds: bodies inside the wall and apart, histories no
        /// longer than L, every robot red or green, pucks conserved.
        #[test]
        fn invariants_hold_over_many_seeds(
            seed in any::<u64>(),
            robots in 1usize..60,
            area in 20.0f64..400.0,
            pucks in 0usize..120,
            regenerate in any::<bool>(),
            obstacles in any::<bool>(),
            history_length in 1usize..30,
            policy in prop::sample::select(vec!["history1", "history2", "ratio", "stochastic", "fixed"]),
            pause in 0u32..10,
            clock in prop::sample::select(vec!["moving", "steps"]),
        ) {
            let text = format!(
                "[world]\narena_area_m2 = {area}\nrobots = {robots}\npucks = {pucks}\nregenerate = {regenerate}\n\
                 pucks_are_obstacles = {obstacles}\n[robot]\nswitch_pause_steps = {pause}\nvision_clock = \"{clock}\"\n\
                 vision_period_steps = 3\n[[phase]]\nsteps = 60\nred_fraction = 0.3\n[[phase]]\nsteps = 60\nred_fraction = 0.9\n\
                 [[variant]]\npolicy = \"{policy}\"\nhistory_length = {history_length}\n"
            );
            let Ok(s) = config::parse(&text, "prop") else {
                // Too many robots for a small arena: refused by validation, nothing to run.
                return Ok(());
            };
            let variant = &s.variants[0];
            let policy = BuiltinPolicy::from_spec(variant.policy);
            let mut sim = Sim::new(&s, variant, &policy, RunSeed(seed));
            check_invariants(&sim, pucks, regenerate);
            for _ in 0..variant.total_steps() {
                sim.step();
                check_invariants(&sim, pucks, regenerate);
            }
        }
    }

    /// A step spread over a pool gives exactly the sequential step's state, for swarms of
    /// several chunks and for every policy.
    #[test]
    fn parallel_step_matches_sequential_step() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for policy_name in ["history1", "history2", "ratio", "stochastic"] {
            let s = crate::builtin::at_paper_density(5000, 40, policy_name, 20);
            let variant = &s.variants[0];
            let policy = BuiltinPolicy::from_spec(variant.policy);
            let sequential = simulate_in(&s, variant, &policy, RunSeed(8), Parallelism::Sequential);
            let parallel = simulate_in(&s, variant, &policy, RunSeed(8), Parallelism::Pool(&pool));
            assert_eq!(sequential, parallel, "{policy_name}");
        }
    }

    #[test]
    fn same_seed_same_run_other_seed_other_run() {
        let s = scenario("[[phase]]\nsteps = 300\nred_fraction = 0.3\n");
        for variant in &s.variants {
            let policy = BuiltinPolicy::from_spec(variant.policy);
            let a = simulate(&s, variant, &policy, RunSeed(5));
            let b = simulate(&s, variant, &policy, RunSeed(5));
            let c = simulate(&s, variant, &policy, RunSeed(6));
            assert_eq!(a, b, "{}: the same seed must give the same run", variant.name);
            assert_ne!(a, c, "{}: another seed should give another run", variant.name);
        }
    }

    #[test]
    fn phases_recolour_pucks_to_the_target_share() {
        let s = scenario(
            "[[phase]]\nsteps = 5\nred_fraction = 0.3\n[[phase]]\nsteps = 5\nred_fraction = 0.8\n[[phase]]\nsteps = 5\nred_fraction = 0.5\n",
        );
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::from_spec(variant.policy);
        let result = simulate(&s, variant, &policy, RunSeed(1));
        let shares: Vec<f64> = [0usize, 5, 6, 10, 11, 15].iter().map(|&i| result.steps[i].red_puck_fraction).collect();
        assert_eq!(shares, [0.3, 0.3, 0.8, 0.8, 0.5, 0.5]);
    }

    #[test]
    fn half_the_robots_start_red() {
        for robots in [1, 2, 7, 20] {
            let s = scenario(&format!("[world]\nrobots = {robots}\n"));
            let variant = &s.variants[0];
            let policy = BuiltinPolicy::from_spec(variant.policy);
            let sim = Sim::new(&s, variant, &policy, RunSeed(3));
            assert_eq!(sim.measures().red_robots as usize, robots / 2);
        }
    }

    #[test]
    fn a_paused_robot_stands_still() {
        // With a long pause, every switch freezes the robot; a robot that switched at some
        // step must not move for the pause that follows.
        let s = scenario("[robot]\nswitch_pause_steps = 16\n[[phase]]\nsteps = 400\nred_fraction = 0.8\n");
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::from_spec(variant.policy);
        let mut sim = Sim::new(&s, variant, &policy, RunSeed(2));
        let mut checked = 0;
        for _ in 0..400 {
            let before: Vec<(Vec2, u32)> =
                sim.robot_positions().iter().zip(sim.robots()).map(|(p, r)| (*p, r.pause_left)).collect();
            sim.step();
            for (robot_idx, (position, pause_left)) in before.into_iter().enumerate() {
                if pause_left > 0 {
                    assert_eq!(sim.robot_positions()[robot_idx], position);
                    checked += 1;
                }
            }
        }
        assert!(checked > 0, "no robot ever paused");
    }

    #[test]
    fn fixed_policy_never_switches_and_stochastic_switches_often() {
        let s = scenario(
            "[[phase]]\nsteps = 500\nred_fraction = 0.3\n[[variant]]\nname = \"F\"\npolicy = \"fixed\"\n[[variant]]\nname = \"S\"\npolicy = \"stochastic\"\n",
        );
        let fixed = simulate(&s, &s.variants[0], &BuiltinPolicy::from_spec(s.variants[0].policy), RunSeed(1));
        let stochastic = simulate(&s, &s.variants[1], &BuiltinPolicy::from_spec(s.variants[1].policy), RunSeed(1));
        assert_eq!(fixed.last().switches(), 0);
        assert!(fixed.last().decisions > 0);
        let rate = stochastic.last().switches() as f64 / stochastic.last().decisions as f64;
        assert!((rate - 0.42).abs() < 0.05, "stochastic switches per decision {rate}, want ≈ 2·0.3·0.7");
    }
}
