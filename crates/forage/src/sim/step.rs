//! The step: sense → act → observe, then the end of the step (switches take effect, gripped
//! pucks regenerate, the robot grid follows the robots that changed cell, the step's measures
//! are recorded).

#[cfg(feature = "parallel")]
use rayon::prelude::*;

#[cfg(feature = "parallel")]
use super::parallel::Scatter;
use super::parallel::{CHUNK_ROBOTS, Parallelism};
use super::{CameraScratch, Sim};
use crate::model::demand;
use crate::model::scenario::{TaskIdx, VisionClock};
use crate::policy::history::PuckHistory;
use crate::policy::response;
use crate::policy::{Observation, Policy};
use crate::rng::Rng;
use crate::robot::{Action, Pose, choose_action};
use crate::world::geometry::{self, Vec2};
use crate::world::placement;
use crate::world::sensor::{self, Neighbours, WorldView};

impl<P: Policy> Sim<'_, P> {
    /// Advances the run by one step.
    pub fn step(&mut self) {
        self.step_with(Parallelism::Sequential);
    }

    /// Advances the run by one step, sensing and observing in parallel on `pool`'s workers.
    /// The result is byte-identical to `step`; act stays sequential (moves are applied in robot
    /// order against current positions).
    #[cfg(feature = "parallel")]
    pub fn step_parallel(&mut self, pool: &rayon::ThreadPool) {
        self.step_with(Parallelism::Pool(pool));
    }

    /// Advances the run by one step with the given parallelism.
    pub fn step_with(&mut self, parallelism: Parallelism<'_>) {
        self.begin_phase_if_due();
        self.apply_events_if_due();
        self.pucks.refresh();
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
        for (idx, p) in self.phases.iter().enumerate() {
            if start == self.step {
                phase = Some(idx);
                break;
            }
            start += p.steps;
        }
        let Some(phase_idx) = phase else { return };
        if self.step == 0 {
            return; // Set-up already coloured the pucks and set the robot keys of the first phase.
        }
        self.enter_phase_robot(phase_idx);
        let phase = &self.phases[phase_idx];
        let mut rng = self.seed.world_step(self.step);
        let mut present = self.pucks.present_by_colour();
        let targets = demand::target_counts(&phase.shares, present.iter().sum());
        let (taken, candidates) = (&mut self.scratch.recolour, &mut self.scratch.candidates);
        taken.clear();
        for (task, &target) in targets.iter().enumerate().take(self.n_tasks) {
            let surplus = present[task].saturating_sub(target);
            if surplus == 0 {
                continue;
            }
            let colour = TaskIdx(task as u8);
            let pucks = &self.pucks;
            candidates.clear();
            candidates.extend((0..pucks.len()).filter(|&i| pucks.is_present(i) && pucks.colour(i) == colour));
            placement::partial_shuffle(&mut rng, candidates, surplus);
            taken.extend_from_slice(&candidates[..surplus]);
            present[task] -= surplus;
        }
        let mut next = taken.iter();
        for (task, &target) in targets.iter().enumerate().take(self.n_tasks) {
            let deficit = target.saturating_sub(present[task]);
            for &puck_idx in next.by_ref().take(deficit) {
                self.pucks.recolour(puck_idx, TaskIdx(task as u8));
            }
            present[task] += deficit;
        }
        // Invariant: the targets add up to the pucks present, so every puck taken found a task.
        debug_assert!(next.next().is_none(), "pucks left without a colour");
    }

    /// Sense: every robot picks its action and heading from the world as it is at the start of
    /// the step.
    ///
    /// Robots are visited in the robot grid's cell order rather than by index: a robot's
    /// action does not depend on the order, and neighbours in the grid read the same cells
    /// and pucks, which keeps them in cache in large swarms. Each robot writes only its own
    /// action and heading; no robot reads another's heading.
    fn sense(&mut self, parallelism: Parallelism<'_>) {
        let view = WorldView {
            body: &self.body,
            robot_positions: &self.robots.position,
            robot_grid: &self.robot_grid,
            robot_drift_m: 0.0,
            pucks: &self.pucks,
        };
        let params = &self.variant.robot;
        let (streams, step) = (self.seed.robot_steps(), self.step);
        let (task, pause_left) = (&self.robots.task[..], &self.robots.pause_left[..]);
        let headings = &mut self.robots.heading;
        let actions = &mut self.scratch.actions;
        let order = self.robot_grid.entries();
        // Invariant: the per-robot buffers were sized for the swarm at set-up, and the robot
        // grid holds every robot in the arena once, so `order` holds no robot index twice (every
        // index, in a run without events).
        assert!(actions.len() == task.len() && order.len() <= task.len());
        debug_assert!(is_distinct(order, task.len()), "the robot grid's order holds a robot twice");
        let sense_one = |robot_idx: usize, heading: Vec2, near: &mut Neighbours| {
            let mut rng = streams.stream(step, robot_idx as u64);
            let pose = Pose {
                position: view.robot_positions[robot_idx],
                heading,
                task: task[robot_idx],
                pause_left: pause_left[robot_idx],
            };
            choose_action(&view, params, robot_idx, &pose, near, &mut rng)
        };
        match parallelism {
            Parallelism::Sequential => {
                let mut near = Neighbours::default();
                for &robot_idx in order {
                    let robot_idx = robot_idx as usize;
                    (actions[robot_idx], headings[robot_idx]) = sense_one(robot_idx, headings[robot_idx], &mut near);
                }
            }
            #[cfg(not(feature = "parallel"))]
            Parallelism::Pool(never) => match *never {},
            #[cfg(feature = "parallel")]
            Parallelism::Pool(pool) => {
                let actions = Scatter::new(actions);
                let headings = Scatter::new(headings);
                pool.install(|| {
                    order.par_chunks(CHUNK_ROBOTS).for_each(|chunk| {
                        let mut near = Neighbours::default();
                        for &robot_idx in chunk {
                            let robot_idx = robot_idx as usize;
                            // SAFETY: `order` holds no index twice (asserted above), so each index is
                            // read and written by exactly one chunk, and nothing else touches the
                            // buffers until `pool.install` returns.
                            unsafe {
                                let (action, heading) = sense_one(robot_idx, headings.read(robot_idx), &mut near);
                                actions.write(robot_idx, action);
                                headings.write(robot_idx, heading);
                            }
                        }
                    })
                });
            }
        }
        // Failed robots are in the grid, so sense visited them; they keep still.
        self.swarm.hold_failed(&mut self.robots.heading, &mut self.scratch.actions);
    }

    /// Act: actions take effect in robot order. A robot that failed or is out of the arena is
    /// idle: nothing happens to it, and its observation clock stands.
    fn act(&mut self) {
        let n_robots = self.n_robots();
        self.scratch.due.clear();
        self.scratch.regenerations.clear();
        self.scratch.moved_cell.clear();
        let clock = self.variant.robot.vision_clock;
        let period = self.vision_period_steps;
        for robot_idx in 0..n_robots {
            let mut moved = false;
            match self.scratch.actions[robot_idx] {
                Action::Idle => continue,
                Action::Pause => self.robots.pause_left[robot_idx] -= 1,
                Action::Turn => {}
                Action::Grip { puck_idx } => self.grip(robot_idx, puck_idx as usize),
                Action::Move { distance_m, wandering, clear } => {
                    moved = self.try_move(robot_idx, self.robots.heading[robot_idx] * distance_m, clear);
                    self.measures.wandering_steps += u64::from(wandering);
                }
            }
            self.measures.moving_steps += u64::from(moved);
            let ticks = &mut self.robots.vision_clock[robot_idx];
            if moved || clock == VisionClock::Steps {
                *ticks += 1;
            }
            if *ticks >= period {
                *ticks = 0;
                self.scratch.due.push(robot_idx as u32);
            }
        }
    }

    /// Grips `puck_idx` unless a robot earlier in this step already took it.
    fn grip(&mut self, robot_idx: usize, puck_idx: usize) {
        let Some(colour) = self.pucks.take(puck_idx) else { return };
        self.measures.foraged[colour.index()] += 1;
        self.foraged[robot_idx * self.n_tasks + colour.index()] += 1;
        if self.variant.world.regenerate {
            let mut rng = self.seed.regeneration(self.step, robot_idx as u64);
            let position = placement::puck_position(&mut rng, self.variant.world.puck_zone_radius_m());
            self.scratch.regenerations.push((puck_idx, position));
        }
    }

    /// Moves robot `robot_idx` by `delta`, shortened to keep it clear of every body and inside
    /// the wall. Returns whether it moved at all; a shortened or refused move counts as blocked.
    /// When sense found that no other robot can be in the way (`clear`), none is read: every one
    /// would allow the whole move (exactly 1.0).
    fn try_move(&mut self, robot_idx: usize, delta: Vec2, clear: bool) -> bool {
        let body = &self.body;
        let from = self.robots.position[robot_idx];
        let length = delta.length();
        if length == 0.0 {
            return false;
        }
        let mut t = geometry::move_fraction_wall(from, delta, body.centre_limit_m);
        if !clear {
            let min_gap = 2.0 * body.robot_radius_m;
            // Others may have moved up to one step since the grid was built.
            let reach = min_gap + length + body.max_step_m;
            let positions = &self.robots.position;
            self.robot_grid.for_each_near(from, reach, |other| {
                if other as usize != robot_idx {
                    t = t.min(geometry::move_fraction_disc(from, delta, positions[other as usize], min_gap));
                }
            });
        }
        if let Some(puck_radius_m) = body.obstacle_puck_radius_m {
            let task = self.robots.task[robot_idx];
            let pucks = &self.pucks;
            let gap = body.robot_radius_m + puck_radius_m;
            let r = gap + length;
            let (min, max) = (from - Vec2::new(r, r), from + Vec2::new(r, r));
            for layer in (0..pucks.n_layers()).filter(|&layer| layer != task.index()) {
                pucks.grid().for_each_in_layer_box(layer, min, max, |puck| {
                    if pucks.is_present(puck.idx as usize) {
                        t = t.min(geometry::move_fraction_disc(from, delta, puck.position, gap));
                    }
                });
            }
        }
        if t < 1.0 {
            self.measures.blocked += 1;
            // Stop a hair short of contact so that rounding cannot leave bodies overlapping.
            t = (t - CONTACT_MARGIN_M / length).max(0.0);
        }
        if t <= 0.0 {
            return false;
        }
        let to = from + delta * t;
        self.robots.position[robot_idx] = to;
        if self.robot_grid.cell_changes(robot_idx, to) {
            self.scratch.moved_cell.push(robot_idx as u32);
        }
        true
    }

    /// Observe: robots whose clock ran out record their camera view and decide their task.
    /// Decisions read the world as the act phase left it and take effect together afterwards,
    /// so that robots deciding later in the step still see the tasks others had.
    fn observe(&mut self, parallelism: Parallelism<'_>) {
        let view = WorldView {
            body: &self.body,
            robot_positions: &self.robots.position,
            robot_grid: &self.robot_grid,
            robot_drift_m: self.body.max_step_m,
            pucks: &self.pucks,
        };
        let n_tasks = self.n_tasks;
        let puck_share = self.pucks.share();
        let puck_share = &puck_share[..n_tasks];
        let with_robots = self.policy.sees_robots();
        let policy = self.policy;
        let adapt = self.variant.rule.adapt;
        let (seed, step) = (self.seed, self.step);
        let (tasks, headings) = (&self.robots.task[..], &self.robots.heading[..]);
        let scratch = &mut self.scratch;
        let due = &scratch.due[..];
        type Chunk<'c, M> =
            ((&'c mut [PuckHistory], &'c mut [M]), (&'c mut [TaskIdx], (&'c mut [f64], &'c mut CameraScratch)));
        // Each chunk of robot indices writes only its own robots' histories, memories,
        // thresholds and new tasks, visiting only its due robots (a run of the ascending `due`).
        let observe_chunk =
            |chunk_idx: usize, ((histories, memories), (new_tasks, (thresholds, camera))): Chunk<'_, P::Memory>| {
                let first = chunk_idx * CHUNK_ROBOTS;
                let from = due.partition_point(|&r| (r as usize) < first);
                let to = due.partition_point(|&r| (r as usize) < first + histories.len());
                for &robot_idx in &due[from..to] {
                    let robot_idx = robot_idx as usize;
                    let offset = robot_idx - first;
                    sensor::camera_view(
                        &view,
                        robot_idx,
                        headings[robot_idx],
                        with_robots,
                        &mut camera.pucks_seen,
                        &mut camera.robots_seen,
                    );
                    camera.colours_seen.clear();
                    camera.colours_seen.extend(camera.pucks_seen.iter().map(|&(_, _, colour)| colour));
                    camera.tasks_seen.clear();
                    camera.tasks_seen.extend(camera.robots_seen.iter().map(|&(_, other)| tasks[other as usize]));
                    let history = &mut histories[offset];
                    for &colour in &camera.colours_seen {
                        history.push(colour);
                    }
                    let seen = Observation {
                        robot_idx,
                        task: tasks[robot_idx],
                        thresholds: &thresholds[offset * n_tasks..(offset + 1) * n_tasks],
                        history,
                        pucks_seen: &camera.colours_seen,
                        robots_seen: &camera.tasks_seen,
                        puck_share,
                    };
                    let mut rng = seed.observation(step, robot_idx as u64);
                    let choice = policy.decide(&mut memories[offset], &seen, &mut rng);
                    // Invariant: a policy returns one of the scenario's tasks.
                    assert!(choice.index() < n_tasks, "policy returned task {choice:?} of {n_tasks}");
                    // Thresholds adapt after a decision made on something seen.
                    if let Some(adapt) = adapt.filter(|_| !history.is_empty()) {
                        let theta = &mut thresholds[offset * n_tasks..(offset + 1) * n_tasks];
                        response::adapt(theta, choice.index(), adapt.learn, adapt.forget);
                    }
                    new_tasks[offset] = choice;
                }
            };
        let (histories, memories) = (&mut self.robots.history, &mut self.memories);
        match parallelism {
            Parallelism::Sequential => histories
                .chunks_mut(CHUNK_ROBOTS)
                .zip(memories.chunks_mut(CHUNK_ROBOTS))
                .zip(
                    scratch
                        .new_tasks
                        .chunks_mut(CHUNK_ROBOTS)
                        .zip(self.thresholds.chunks_mut(CHUNK_ROBOTS * n_tasks).zip(scratch.cameras.iter_mut())),
                )
                .enumerate()
                .for_each(|(i, c)| observe_chunk(i, c)),
            #[cfg(not(feature = "parallel"))]
            Parallelism::Pool(never) => match *never {},
            #[cfg(feature = "parallel")]
            Parallelism::Pool(pool) => pool.install(|| {
                histories
                    .par_chunks_mut(CHUNK_ROBOTS)
                    .zip(memories.par_chunks_mut(CHUNK_ROBOTS))
                    .zip(scratch.new_tasks.par_chunks_mut(CHUNK_ROBOTS).zip(
                        self.thresholds.par_chunks_mut(CHUNK_ROBOTS * n_tasks).zip(scratch.cameras.par_iter_mut()),
                    ))
                    .enumerate()
                    .for_each(|(i, c)| observe_chunk(i, c))
            }),
        }
        // Every observation is a decision; a policy with nothing to go on keeps the task.
        self.measures.decisions += due.len() as u64;
    }

    /// Applies the step's switches and regenerations, brings the robot grid up to date with the
    /// robots that changed cell, and records the step's measures.
    fn finish_step(&mut self) {
        let pause = self.variant.robot.switch_pause_steps;
        let swarm = &mut self.swarm;
        for &robot_idx in &self.scratch.due {
            let robot_idx = robot_idx as usize;
            let (old, new) = (self.robots.task[robot_idx], self.scratch.new_tasks[robot_idx]);
            swarm.decisions[robot_idx] += 1;
            if new != old {
                // The old task held through this step.
                swarm.steps_on[robot_idx * self.n_tasks + old.index()] += self.step + 1 - swarm.since[robot_idx];
                swarm.since[robot_idx] = self.step + 1;
                self.robots.task[robot_idx] = new;
                self.robots.pause_left[robot_idx] = pause;
                self.task_robots[old.index()] -= 1;
                self.task_robots[new.index()] += 1;
                self.measures.switches_to[new.index()] += 1;
                self.switches_to[robot_idx * self.n_tasks + new.index()] += 1;
            }
        }
        let (positions, status) = (&self.robots.position, &self.swarm.status);
        self.robot_grid.moved(&mut self.scratch.moved_cell, |idx| status[idx].in_arena().then(|| positions[idx]));
        for &(puck_idx, position) in &self.scratch.regenerations {
            self.pucks.put(puck_idx, position);
        }
        if self.variant.world.pucks_are_obstacles && !self.scratch.regenerations.is_empty() {
            let mut rng = self.seed.puck_placement(self.step);
            self.move_pucks_off_robots(&mut rng);
        }
        self.step += 1;
        self.measures.step = self.step;
        self.measures.task_robots = self.task_robots;
        self.measures.active_robots = self.swarm.active;
        self.measures.puck_share = self.pucks.share();
    }

    /// With pucks as obstacles, a puck must not lie inside a robot's body: such pucks are
    /// placed again (a bounded number of tries, after which the puck stays where it is).
    /// Invariant: the robot grid is up to date with the robots' positions.
    pub(super) fn move_pucks_off_robots(&mut self, rng: &mut Rng) {
        let Some(puck_radius_m) = self.body.obstacle_puck_radius_m else { return };
        let gap = self.body.robot_radius_m + puck_radius_m;
        let zone = self.variant.world.puck_zone_radius_m();
        for puck_idx in 0..self.pucks.len() {
            let start = self.pucks.position(puck_idx);
            let mut position = start;
            for _ in 0..100 {
                let mut overlaps = false;
                let positions = &self.robots.position;
                self.robot_grid.for_each_near(position, gap, |other| {
                    overlaps |= positions[other as usize].distance_squared(position) < gap * gap;
                });
                if !overlaps {
                    break;
                }
                position = placement::puck_position(rng, zone);
            }
            if position != start {
                self.pucks.move_to(puck_idx, position);
            }
        }
    }
}

/// Whether `order` holds no index twice, each below `n` (the parallel sense phase's safety rests
/// on it; checked in debug builds, since the check costs a pass and an allocation).
fn is_distinct(order: &[u32], n: usize) -> bool {
    let mut seen = vec![false; n];
    order.iter().all(|&idx| seen.get_mut(idx as usize).is_some_and(|s| !std::mem::replace(s, true)))
}

/// How far short of contact a blocked move stops.
const CONTACT_MARGIN_M: f64 = 1e-9;
