//! The step: sense → act → observe, then the end-of-step bookkeeping (switches take effect,
//! gripped pucks regenerate, the step's measures are recorded).

use rayon::prelude::*;

use super::parallel::{CHUNK_ROBOTS, Parallelism, Scatter};
use super::{CameraScratch, Sim, count_present, share_of};
use crate::model::demand;
use crate::model::scenario::{MAX_TASKS, TaskIdx, VisionClock};
use crate::policy::response;
use crate::policy::{Observation, Policy};
use crate::rng::Rng;
use crate::robot::{Action, Robot, choose_action};
use crate::world::geometry::{self, Vec2, wrap_angle_rad};
use crate::world::placement;
use crate::world::sensor::{self, WorldView};

impl<P: Policy> Sim<'_, P> {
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
        self.update_grids(parallelism);
        self.sense(parallelism);
        self.act();
        self.observe(parallelism);
        self.finish_step();
    }

    /// At the first step of every phase but the first, recolours pucks so that each task has
    /// its share of the pucks present (docs/model.md §5): every task with a surplus, in index
    /// order, gives up a uniformly chosen subset of its pucks, and the pucks taken, in that order,
    /// go to the tasks with a deficit, in index order.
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
        let targets = demand::target_counts(&phase.shares, present);
        let (taken, candidates) = (&mut self.scratch.recolour, &mut self.scratch.candidates);
        taken.clear();
        for (task, &target) in targets.iter().enumerate().take(self.n_tasks) {
            let surplus = self.present_by_colour[task].saturating_sub(target);
            if surplus == 0 {
                continue;
            }
            let colour = TaskIdx(task as u8);
            candidates.clear();
            candidates
                .extend((0..self.pucks.len()).filter(|&i| self.pucks[i].present && self.pucks[i].colour == colour));
            placement::partial_shuffle(&mut rng, candidates, surplus);
            taken.extend_from_slice(&candidates[..surplus]);
            self.present_by_colour[task] -= surplus;
        }
        let mut next = taken.iter();
        for (task, &target) in targets.iter().enumerate().take(self.n_tasks) {
            let deficit = target.saturating_sub(self.present_by_colour[task]);
            for &puck_idx in next.by_ref().take(deficit) {
                self.pucks[puck_idx].colour = TaskIdx(task as u8);
            }
            self.present_by_colour[task] += deficit;
        }
        // Invariant: the targets add up to the pucks present, so every puck taken found a task.
        debug_assert!(next.next().is_none(), "pucks left without a colour");
    }

    /// Brings both grids up to date with the robots and pucks; on a pool the two at once.
    fn update_grids(&mut self, parallelism: Parallelism<'_>) {
        let (robot_grid, robot_positions) = (&mut self.robot_grid, &self.robot_positions);
        let (puck_grid, pucks) = (&mut self.puck_grid, &self.pucks);
        let mut follow_robots = || robot_grid.follow(robot_positions);
        let mut refresh_pucks = || puck_grid.refresh(pucks);
        match parallelism {
            Parallelism::Sequential => {
                follow_robots();
                refresh_pucks();
            }
            Parallelism::Pool(pool) => {
                pool.install(|| rayon::join(follow_robots, refresh_pucks));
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
        let (streams, step, robots) = (self.seed.robot_steps(), self.step, &self.robots[..]);
        let scratch = &mut self.scratch;
        let order = self.robot_grid.entries();
        // Invariant: the per-robot buffers were sized for the swarm at set-up, and the robot
        // grid holds every robot once (it follows every robot), so `order` is
        // a permutation of the robot indices.
        assert!(scratch.actions.len() == robots.len() && order.len() == robots.len());
        debug_assert!(is_permutation(order), "the robot grid's order is not a permutation");
        let sense_one = |robot_idx: usize| {
            let mut rng = streams.stream(step, robot_idx as u64);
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
                    robot.set_heading(wrap_angle_rad(robot.heading_rad + delta_rad));
                }
                Action::Grip { puck_idx } => self.grip(robot_idx, puck_idx),
                Action::Move { heading_rad, heading_dir, distance_m, wandering, clear_t } => {
                    self.robots[robot_idx].set_heading_dir(heading_rad, heading_dir);
                    // The same product sense formed, so the same bits.
                    moved = self.try_move(robot_idx, heading_dir * distance_m, clear_t.get());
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
        self.puck_grid.note_change(puck_idx);
        let colour = puck.colour.index();
        self.present_by_colour[colour] -= 1;
        self.measures.foraged[colour] += 1;
        self.foraged[robot_idx * self.n_tasks + colour] += 1;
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
        let n_tasks = self.n_tasks;
        let puck_share = share_of(self.present_by_colour);
        let puck_share = &puck_share[..n_tasks];
        let with_robots = self.policy.sees_robots();
        let policy = self.policy;
        let adapt = self.variant.rule.adapt;
        let scratch = &mut self.scratch;
        // Tasks as they were before this step's decisions, which are held in `new_tasks`.
        for ((task, new_task), robot) in scratch.tasks.iter_mut().zip(scratch.new_tasks.iter_mut()).zip(&self.robots) {
            *task = robot.task;
            *new_task = robot.task;
        }
        let tasks = &scratch.tasks[..];
        let due = &scratch.due[..];
        type Chunk<'c, M> = (
            ((&'c mut [Robot], &'c mut [M]), (&'c mut [Rng], &'c mut [TaskIdx])),
            (&'c mut [f64], &'c mut CameraScratch),
        );
        // Each chunk writes only its own robots' histories, memories, streams, thresholds and
        // new tasks, and returns how many decided.
        let observe_chunk =
            |chunk_idx: usize,
             (((robots, memories), (rngs, new_tasks)), (thresholds, camera)): Chunk<'_, P::Memory>| {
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
                        robot.heading_dir,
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
                        thresholds: &thresholds[offset * n_tasks..(offset + 1) * n_tasks],
                        history: &robot.history,
                        pucks_seen: &camera.colours_seen,
                        robots_seen: &camera.tasks_seen,
                        puck_share,
                    };
                    let choice = policy.decide(&mut memories[offset], &seen, &mut rngs[offset]);
                    // Invariant: a policy returns one of the scenario's tasks.
                    assert!(choice.index() < n_tasks, "policy returned task {choice:?} of {n_tasks}");
                    // Thresholds adapt after a decision made on something seen.
                    if let Some(adapt) = adapt.filter(|_| !robot.history.is_empty()) {
                        let theta = &mut thresholds[offset * n_tasks..(offset + 1) * n_tasks];
                        response::adapt(theta, choice.index(), adapt.learn, adapt.forget);
                    }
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
                .zip(self.thresholds.chunks_mut(CHUNK_ROBOTS * n_tasks).zip(scratch.cameras.iter_mut()))
                .enumerate()
                .map(|(i, c)| observe_chunk(i, c))
                .sum(),
            Parallelism::Pool(pool) => pool.install(|| {
                self.robots
                    .par_chunks_mut(CHUNK_ROBOTS)
                    .zip(self.memories.par_chunks_mut(CHUNK_ROBOTS))
                    .zip(scratch.rngs.par_chunks_mut(CHUNK_ROBOTS).zip(scratch.new_tasks.par_chunks_mut(CHUNK_ROBOTS)))
                    .zip(self.thresholds.par_chunks_mut(CHUNK_ROBOTS * n_tasks).zip(scratch.cameras.par_iter_mut()))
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
        let mut task_robots = [0u32; MAX_TASKS];
        for (robot_idx, robot) in self.robots.iter_mut().enumerate() {
            let new_task = self.scratch.new_tasks[robot_idx];
            if new_task != robot.task {
                robot.task = new_task;
                robot.pause_left = pause;
                self.measures.switches_to[new_task.index()] += 1;
                self.switches_to[robot_idx * self.n_tasks + new_task.index()] += 1;
            }
            task_robots[robot.task.index()] += 1;
        }
        for &(puck_idx, position) in &self.scratch.regenerations {
            let puck = &mut self.pucks[puck_idx];
            puck.position = position;
            puck.present = true;
            self.puck_grid.note_change(puck_idx);
            self.present_by_colour[puck.colour.index()] += 1;
        }
        if self.variant.world.pucks_are_obstacles && !self.scratch.regenerations.is_empty() {
            let mut rng = self.seed.puck_placement(self.step);
            self.move_pucks_off_robots(&mut rng);
        }
        self.step += 1;
        self.measures.step = self.step;
        self.measures.task_robots = task_robots;
        self.measures.puck_share = self.puck_share();
    }

    pub(super) fn puck_share(&self) -> [f64; MAX_TASKS] {
        // Invariant: the running counts match the pucks (checked by a full scan in debug builds).
        debug_assert_eq!(self.present_by_colour, count_present(&self.pucks));
        share_of(self.present_by_colour)
    }

    /// With pucks as obstacles, a puck must not lie inside a robot's body: such pucks are
    /// placed again (a bounded number of tries, after which the puck stays where it is).
    pub(super) fn move_pucks_off_robots(&mut self, rng: &mut Rng) {
        let Some(puck_radius_m) = self.body.obstacle_puck_radius_m else { return };
        let gap = self.body.robot_radius_m + puck_radius_m;
        self.robot_grid.follow(&self.robot_positions);
        let zone = self.variant.world.puck_zone_radius_m();
        for puck_idx in 0..self.pucks.len() {
            let mut moved = false;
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
                moved = true;
            }
            if moved {
                self.puck_grid.note_change(puck_idx);
            }
        }
    }
}

/// Whether `order` holds every index below its length exactly once (the parallel sense phase's
/// safety rests on it; checked in debug builds, since the check costs a pass and an allocation).
fn is_permutation(order: &[u32]) -> bool {
    let mut seen = vec![false; order.len()];
    order.iter().all(|&idx| seen.get_mut(idx as usize).is_some_and(|s| !std::mem::replace(s, true)))
}

/// How far short of contact a blocked move stops.
const CONTACT_MARGIN_M: f64 = 1e-9;
