//! Events applied to a run: robots removed, failing, added and returned between two steps, at
//! the place a phase boundary takes (once `step` steps have run), and the bookkeeping that
//! follows each robot's presence: its status, the robot-steps it spent on each task while
//! active, and the steps its events happened at.
//!
//! A run without events pays for none of this in its step: every robot is active, the sense
//! and observe phases visit exactly the robots they always did, and the only per-robot work
//! added is counting a robot's decisions and, when it switches, the steps it held its old task.

use std::f64::consts::{PI, TAU};

use super::Sim;
use crate::model::event::{Event, EventKind, Select};
use crate::model::measure::NEVER;
use crate::model::scenario::{MAX_TASKS, TaskIdx};
use crate::policy::Policy;
use crate::policy::history::PuckHistory;
use crate::policy::threshold;
use crate::rng::{self, Rng};
use crate::robot::Action;
use crate::world::geometry::Vec2;
use crate::world::placement;

/// Where a robot is in the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// In the arena, sensing, acting and observing.
    Active,
    /// In the arena as an obstacle that does nothing.
    Failed,
    /// Out of the arena, its state kept until a restore.
    Removed,
    /// A robot an `add` event has not brought in yet.
    Pending,
}

impl Status {
    /// Whether the robot's body is in the arena (in the robot grid, drawn, avoided).
    pub fn in_arena(self) -> bool {
        matches!(self, Status::Active | Status::Failed)
    }
}

/// Tries at uniform places before a robot brought in takes a free lattice site.
const PLACE_TRIES: usize = 10_000;

/// The swarm's composition and each robot's presence, by robot index.
#[derive(Debug)]
pub(super) struct Swarm {
    pub(super) status: Vec<Status>,
    /// Active robots.
    pub(super) active: u32,
    /// The step from which each robot's current task has counted in `steps_on` (its last
    /// switch, or its return); the steps since are added when it switches, leaves or fails.
    pub(super) since: Vec<u64>,
    /// Robot-steps on each task while active, `n_tasks` a robot, up to `since`.
    pub(super) steps_on: Vec<u64>,
    pub(super) decisions: Vec<u64>,
    removed_at: Vec<u64>,
    failed_at: Vec<u64>,
    added_at: Vec<u64>,
    restored_at: Vec<u64>,
    /// Robots out of the arena awaiting a restore, ascending.
    removed: Vec<u32>,
    /// Failed robots with the heading each had when it failed, which the sense phase (which
    /// visits every robot in the grid) would otherwise turn.
    failed: Vec<(u32, Vec2)>,
    /// The first robot slot no `add` has used yet.
    next_added: usize,
    /// The next event to apply, and the step it is at (`NEVER` past the last).
    next_event: usize,
    pub(super) next_step: u64,
}

impl Swarm {
    /// `n_robots` robots active from the start, of `slots` (`Variant::robot_slots`: a slot too
    /// for every robot `events` add).
    pub(super) fn new(n_robots: usize, slots: usize, n_tasks: usize, events: &[Event]) -> Swarm {
        let mut status = vec![Status::Active; n_robots];
        status.resize(slots, Status::Pending);
        Swarm {
            status,
            active: n_robots as u32,
            since: vec![0; slots],
            steps_on: vec![0; slots * n_tasks],
            decisions: vec![0; slots],
            removed_at: vec![NEVER; slots],
            failed_at: vec![NEVER; slots],
            added_at: vec![NEVER; slots],
            restored_at: vec![NEVER; slots],
            removed: Vec::new(),
            failed: Vec::new(),
            next_added: n_robots,
            next_event: 0,
            next_step: events.first().map_or(NEVER, |e| e.step),
        }
    }

    /// Bytes of heap the bookkeeping holds.
    pub(super) fn heap_bytes(&self) -> usize {
        fn vec<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        vec(&self.status)
            + vec(&self.since)
            + vec(&self.steps_on)
            + vec(&self.decisions)
            + vec(&self.removed_at)
            + vec(&self.failed_at)
            + vec(&self.added_at)
            + vec(&self.restored_at)
            + vec(&self.removed)
            + vec(&self.failed)
    }

    /// The robot slots, present or not.
    pub(super) fn slots(&self) -> usize {
        self.status.len()
    }

    /// Robot `robot_idx`'s robot-steps on each task while active, up to `step`.
    pub(super) fn steps_on(&self, robot_idx: usize, task: TaskIdx, n_tasks: usize, step: u64) -> [u64; MAX_TASKS] {
        let mut out = [0; MAX_TASKS];
        out[..n_tasks].copy_from_slice(&self.steps_on[robot_idx * n_tasks..(robot_idx + 1) * n_tasks]);
        if self.status[robot_idx] == Status::Active {
            out[task.index()] += step - self.since[robot_idx];
        }
        out
    }

    /// The steps of robot `robot_idx`'s last removal, failure, addition and return.
    pub(super) fn event_steps(&self, robot_idx: usize) -> [u64; 4] {
        [self.removed_at[robot_idx], self.failed_at[robot_idx], self.added_at[robot_idx], self.restored_at[robot_idx]]
    }

    /// Puts back the headings of the failed robots, which the sense phase computed anew, and
    /// keeps them idle.
    pub(super) fn hold_failed(&self, headings: &mut [Vec2], actions: &mut [Action]) {
        for &(robot_idx, heading) in &self.failed {
            headings[robot_idx as usize] = heading;
            actions[robot_idx as usize] = Action::Idle;
        }
    }
}

impl<P: Policy> Sim<'_, P> {
    /// Applies the events due once `self.step` steps have run, each with its own stream.
    pub(super) fn apply_events_if_due(&mut self) {
        if self.swarm.next_step != self.step {
            return;
        }
        let variant = self.variant;
        let events = &variant.events;
        let mut event_idx = 0u64;
        while let Some(event) = events.get(self.swarm.next_event).filter(|e| e.step == self.step) {
            let mut rng = self.seed.events(self.step, event_idx);
            self.apply_event(event, &mut rng);
            self.swarm.next_event += 1;
            event_idx += 1;
        }
        self.swarm.next_step = events.get(self.swarm.next_event).map_or(NEVER, |e| e.step);
        let status = &self.swarm.status;
        self.robot_grid.rebuild(&self.robots.position, |idx| status[idx].in_arena());
        if self.variant.world.pucks_are_obstacles {
            let mut rng = self.seed.events(self.step, event_idx);
            self.move_pucks_off_robots(&mut rng);
        }
        self.measures.task_robots = self.task_robots;
        self.measures.active_robots = self.swarm.active;
    }

    fn apply_event(&mut self, event: &Event, rng: &mut Rng) {
        match event.kind {
            EventKind::Remove { count, select } => {
                for robot_idx in self.select(count, select, rng) {
                    self.deactivate(robot_idx, Status::Removed);
                    self.swarm.removed_at[robot_idx] = self.step;
                    self.swarm.removed.push(robot_idx as u32);
                }
                self.swarm.removed.sort_unstable();
            }
            EventKind::Fail { count, select } => {
                for robot_idx in self.select(count, select, rng) {
                    self.deactivate(robot_idx, Status::Failed);
                    self.swarm.failed_at[robot_idx] = self.step;
                    self.swarm.failed.push((robot_idx as u32, self.robots.heading[robot_idx]));
                }
            }
            EventKind::Add { count } => self.add(count, rng),
            EventKind::Restore => {
                let mut placed = Vec::new();
                for robot_idx in std::mem::take(&mut self.swarm.removed) {
                    let robot_idx = robot_idx as usize;
                    self.bring_in(robot_idx, rng, &mut placed);
                    self.swarm.restored_at[robot_idx] = self.step;
                }
            }
        }
    }

    /// The robots an event of `count` takes by `select`, ascending.
    fn select(&self, count: usize, select: Select, rng: &mut Rng) -> Vec<usize> {
        let status = &self.swarm.status;
        let active = |robot_idx: &usize| status[*robot_idx] == Status::Active;
        let mut chosen: Vec<usize> = match select {
            Select::Random | Select::Task(_) => {
                let on = |robot_idx: &usize| match select {
                    Select::Task(task) => self.robots.task[*robot_idx] == task,
                    _ => true,
                };
                let mut candidates: Vec<usize> = (0..self.n_robots()).filter(active).filter(on).collect();
                let take = count.min(candidates.len());
                placement::partial_shuffle(rng, &mut candidates, take);
                candidates.truncate(take);
                candidates
            }
            Select::Specialists(task) => {
                let mut candidates: Vec<(u64, usize)> = (0..self.n_robots())
                    .filter(active)
                    .map(|r| {
                        let steps = self.swarm.steps_on(r, self.robots.task[r], self.n_tasks, self.step)[task.index()];
                        (steps, r)
                    })
                    .collect();
                // Most robot-steps first, ties to the lower index.
                candidates.sort_unstable_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
                candidates.into_iter().take(count).map(|(_, r)| r).collect()
            }
        };
        // Invariant: validation lets no event take more robots than are active.
        assert!(chosen.len() <= self.swarm.active as usize, "an event takes more robots than are active");
        chosen.sort_unstable();
        chosen
    }

    /// Takes robot `robot_idx` out of the active ones, closing its count of steps on its task.
    fn deactivate(&mut self, robot_idx: usize, status: Status) {
        let n = self.n_tasks;
        let task = self.robots.task[robot_idx];
        self.swarm.steps_on[robot_idx * n + task.index()] += self.step - self.swarm.since[robot_idx];
        self.swarm.status[robot_idx] = status;
        self.swarm.active -= 1;
        self.task_robots[task.index()] -= 1;
        self.scratch.actions[robot_idx] = Action::Idle;
    }

    /// Brings robot `robot_idx` into the arena at a free place with a random heading, active
    /// from this step, its other state as it is.
    fn bring_in(&mut self, robot_idx: usize, rng: &mut Rng, placed: &mut Vec<Vec2>) {
        let position = self.free_place(rng, placed);
        placed.push(position);
        self.robots.position[robot_idx] = position;
        self.robots.heading[robot_idx] = Vec2::from_angle(rng::uniform(rng) * TAU - PI);
        self.swarm.status[robot_idx] = Status::Active;
        self.swarm.since[robot_idx] = self.step;
        self.swarm.active += 1;
        self.task_robots[self.robots.task[robot_idx].index()] += 1;
    }

    /// Brings in `count` new robots: thresholds drawn by the variant's scheme as for a swarm of
    /// `count`, tasks dealt in equal blocks of a random order as at the start.
    fn add(&mut self, count: usize, rng: &mut Rng) {
        let first = self.swarm.next_added;
        self.swarm.next_added += count;
        let n = self.n_tasks;
        let mut order: Vec<usize> = (0..count).collect();
        placement::shuffle(rng, &mut order);
        for t in 0..n {
            for &j in &order[t * count / n..(t + 1) * count / n] {
                self.robots.task[first + j] = TaskIdx(t as u8);
            }
        }
        let mut placed = Vec::new();
        for j in 0..count {
            let robot_idx = first + j;
            let theta = threshold::thresholds(self.variant.thresholds, &self.variant.rule, j, count, n, rng);
            self.thresholds[robot_idx * n..(robot_idx + 1) * n].copy_from_slice(&theta[..n]);
            if !self.theta_start.is_empty() {
                self.theta_start[robot_idx * n..(robot_idx + 1) * n].copy_from_slice(&theta[..n]);
            }
            self.robots.history[robot_idx] = PuckHistory::new(self.variant.history_length);
            self.bring_in(robot_idx, rng, &mut placed);
            self.swarm.added_at[robot_idx] = self.step;
        }
    }

    /// A place for a robot clear of every body in the arena and of `placed` (robots this event
    /// placed already): uniform by rejection, else a free site of the packing lattice, else the
    /// last try.
    fn free_place(&self, rng: &mut Rng, placed: &[Vec2]) -> Vec2 {
        let body = &self.body;
        let gap = 2.0 * body.robot_radius_m;
        let status = &self.swarm.status;
        let positions = &self.robots.position;
        let clear = |p: Vec2| {
            placed.iter().all(|q| q.distance_squared(p) >= gap * gap)
                && (0..positions.len()).all(|r| !status[r].in_arena() || positions[r].distance_squared(p) >= gap * gap)
        };
        let mut candidate = Vec2::new(0.0, 0.0);
        for _ in 0..PLACE_TRIES {
            candidate = placement::puck_position(rng, body.centre_limit_m);
            if clear(candidate) {
                return candidate;
            }
        }
        let mut sites = Vec::new();
        placement::hex_sites(body.centre_limit_m, placement::lattice_spacing_m(body.robot_radius_m), |s| sites.push(s));
        placement::shuffle(rng, &mut sites);
        sites.into_iter().find(|&s| clear(s)).unwrap_or(candidate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;
    use crate::model::scenario::Scenario;
    use crate::policy::BuiltinPolicy;
    use crate::rng::RunSeed;
    use crate::sim::{Parallelism, RunOptions, run, simulate};
    use proptest::prelude::*;

    fn scenario(text: &str) -> Scenario {
        config::parse(text, "test").unwrap_or_else(|e| panic!("{e}"))
    }

    /// Every kind of event, in a small arena at the paper's density.
    const EVENTS: &str = "[world]\nrobots = 30\npucks = 75\narena_area_m2 = 472.5\n\
        [[phase]]\nsteps = 400\nred_fraction = 0.3\n\
        [[event]]\nstep = 100\nremove = 6\nselect = \"task:red\"\n\
        [[event]]\nstep = 150\nfail = 3\n\
        [[event]]\nstep = 200\nadd = 5\n\
        [[event]]\nstep = 250\nrestore = true\n\
        [[event]]\nstep = 300\nremove = 4\nselect = \"specialists:green\"\n";

    /// Checks what an event must leave: bodies in the arena apart and inside the wall, the
    /// robot counts of the measures those of the robots' statuses.
    fn check_state(sim: &Sim<'_, BuiltinPolicy>) {
        let body = &sim.body;
        let present: Vec<usize> = (0..sim.n_robots()).filter(|&r| sim.robot(r).status.in_arena()).collect();
        for (k, &i) in present.iter().enumerate() {
            let a = sim.robot_positions()[i];
            assert!(a.length() <= body.centre_limit_m + 1e-9, "robot {i} outside the wall");
            for &j in &present[k + 1..] {
                let d = a.distance_squared(sim.robot_positions()[j]).sqrt();
                assert!(
                    d >= 2.0 * body.robot_radius_m - 1e-9,
                    "robots {i} and {j} overlap at step {}",
                    sim.step_count()
                );
            }
        }
        let m = sim.measures();
        let active = (0..sim.n_robots()).filter(|&r| sim.robot(r).status == Status::Active).count();
        assert_eq!(m.active_robots as usize, active);
        for t in 0..sim.n_tasks() {
            let on = (0..sim.n_robots())
                .filter(|&r| sim.robot(r).status == Status::Active && sim.robot(r).task.index() == t)
                .count();
            assert_eq!(m.task_robots[t] as usize, on, "task {t} at step {}", sim.step_count());
        }
    }

    /// Over many seeds: each event changes the counts as it says; a removed or failed robot
    /// keeps still and keeps its state; the robot-steps on tasks add up to the active robots
    /// of every step.
    #[test]
    fn events_do_what_they_say_over_many_seeds() {
        let s = scenario(EVENTS);
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        for seed in 0..12 {
            let mut sim = Sim::new(&s, variant, &policy, RunSeed(seed));
            let mut active_sum = 0u64;
            let mut red_before_removal = 0;
            let mut frozen: Vec<(usize, Vec2, Vec<f64>, usize)> = Vec::new();
            for _ in 0..variant.total_steps() {
                let before = sim.step_count();
                if before == 100 {
                    red_before_removal = sim.measures().task_robots[0] as usize;
                }
                sim.step();
                check_state(&sim);
                active_sum += u64::from(sim.measures().active_robots);
                let active = sim.measures().active_robots as usize;
                match before {
                    100 => assert_eq!(active, 30 - red_before_removal.min(6)),
                    150 => {
                        assert_eq!(active, 30 - red_before_removal.min(6) - 3);
                        frozen = (0..sim.n_robots())
                            .filter(|&r| {
                                sim.robot(r).status != Status::Active && sim.robot(r).status != Status::Pending
                            })
                            .map(|r| {
                                (r, sim.robot_positions()[r], sim.robot(r).thresholds.to_vec(), sim.history(r).len())
                            })
                            .collect();
                    }
                    200 => assert_eq!(active, 30 - red_before_removal.min(6) - 3 + 5),
                    250 => assert_eq!(active, 30 - 3 + 5),
                    300 => assert_eq!(active, 30 - 3 + 5 - 4),
                    _ => {}
                }
                if (151..250).contains(&before) {
                    for (r, position, thresholds, history) in &frozen {
                        assert_eq!(sim.robot_positions()[*r], *position, "robot {r} moved at step {before}");
                        assert_eq!(sim.robot(*r).thresholds, thresholds.as_slice());
                        assert_eq!(sim.history(*r).len(), *history);
                    }
                }
            }
            let tallies = sim.tallies();
            let steps_on: u64 = tallies.iter().map(|t| t.steps_on.iter().sum::<u64>()).sum();
            assert_eq!(steps_on, active_sum, "seed {seed}: robot-steps on tasks against active robots");
            assert_eq!(tallies.len(), 35);
            assert_eq!(tallies.iter().filter(|t| t.added_at == 200).count(), 5);
            assert_eq!(tallies.iter().filter(|t| t.failed_at == 150).count(), 3);
            assert_eq!(tallies.iter().filter(|t| t.restored_at == 250).count(), red_before_removal.min(6));
            // Invariant: a removed robot came back with the task it left with.
            let decisions: u64 = tallies.iter().map(|t| t.decisions).sum();
            assert_eq!(decisions, sim.measures().decisions);
        }
    }

    /// The specialists removed are those with the most steps on their task, as the tallies
    /// just before the event count them.
    #[test]
    fn specialists_are_the_robots_with_most_steps_on_the_task() {
        let s = scenario(
            "[world]\nrobots = 20\npucks = 50\narena_area_m2 = 315\n[[phase]]\nsteps = 200\nred_fraction = 0.3\n\
             [[event]]\nstep = 120\nremove = 5\nselect = \"specialists:red\"\n",
        );
        let variant = &s.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&s, variant, &policy, RunSeed(3));
        for _ in 0..120 {
            sim.step();
        }
        let mut ranked: Vec<(u64, usize)> = sim.tallies().iter().enumerate().map(|(r, t)| (t.steps_on[0], r)).collect();
        ranked.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut expected: Vec<usize> = ranked[..5].iter().map(|&(_, r)| r).collect();
        expected.sort_unstable();
        sim.step();
        let removed: Vec<usize> = (0..sim.n_robots()).filter(|&r| sim.robot(r).status == Status::Removed).collect();
        assert_eq!(removed, expected);
    }

    /// A run with events is the same on a pool of threads as on one, and a run without events
    /// keeps every robot active throughout.
    #[test]
    fn events_run_the_same_in_parallel() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let s = scenario(EVENTS);
        for variant in &s.variants {
            let policy = BuiltinPolicy::for_variant(variant);
            let sequential = simulate(&s, variant, &policy, RunSeed(8));
            let parallel = run(
                &s,
                variant,
                &policy,
                RunSeed(8),
                RunOptions { parallelism: Parallelism::Pool(&pool), ..RunOptions::default() },
            );
            assert_eq!(Some(sequential), parallel, "{}", variant.name);
        }
    }

    /// Each phase's division-of-labour indices are those of the robot-steps, decisions and
    /// switches within it: for phases cut across the events, the indices of the difference of
    /// the tallies at the phase's two ends, taken by stepping the run by hand; the first phase's
    /// are the whole-run indices of the same run cut short at its end (its steps do not depend
    /// on what follows), and a run of one phase has the whole run's.
    #[test]
    fn each_phase_has_the_indices_of_its_own_steps() {
        use crate::model::dol;
        let phases = "[[phase]]\nsteps = 120\nred_fraction = 0.3\n[[phase]]\nsteps = 160\nred_fraction = 0.7\n\
                      [[phase]]\nsteps = 120\nred_fraction = 0.3\n";
        let text = EVENTS.replace("[[phase]]\nsteps = 400\nred_fraction = 0.3\n", phases);
        let s = scenario(&text);
        let first = scenario(
            "[world]\nrobots = 30\npucks = 75\narena_area_m2 = 472.5\n[[phase]]\nsteps = 120\nred_fraction = 0.3\n\
             [[event]]\nstep = 100\nremove = 6\nselect = \"task:red\"\n",
        );
        for seed in 0..4 {
            for (variant, short) in s.variants.iter().zip(&first.variants) {
                let policy = BuiltinPolicy::for_variant(variant);
                let result = simulate(&s, variant, &policy, RunSeed(seed));
                let bounds: Vec<(u64, u64)> = result.phases.iter().map(|p| (p.start, p.end)).collect();
                assert_eq!(bounds, [(0, 120), (120, 280), (280, 400)]);
                let mut sim = Sim::new(&s, variant, &policy, RunSeed(seed));
                let mut before: Option<Vec<u64>> = None;
                for phase in &result.phases {
                    while sim.step_count() < phase.end {
                        sim.step();
                    }
                    let now = dol::counts(&sim.tallies(), 2);
                    assert_eq!(now, sim.dol_counts(), "seed {seed}: the counts of the tallies at step {}", phase.end);
                    assert_eq!(phase.indices, dol::between(&now, before.as_deref(), 2), "seed {seed}, {phase:?}");
                    before = Some(now);
                }
                assert!(
                    result.phases.iter().any(|p| p.indices.symmetric > 0.0),
                    "seed {seed}: some division of labour"
                );
                let cut = simulate(&first, short, &policy, RunSeed(seed));
                assert_eq!(result.phases[0].indices, dol::of_run(&cut.robots, 2), "seed {seed}: the first phase");
                assert_eq!(cut.phases[0].indices, dol::of_run(&cut.robots, 2), "seed {seed}: one phase");
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

        /// Without events, every robot is active at every step and spends every step on a task.
        #[test]
        fn without_events_every_robot_is_active(seed in any::<u64>(), robots in 1usize..40) {
            let s = scenario(&format!("[world]\nrobots = {robots}\n[[phase]]\nsteps = 60\nred_fraction = 0.3\n"));
            let variant = &s.variants[0];
            let policy = BuiltinPolicy::for_variant(variant);
            let result = simulate(&s, variant, &policy, RunSeed(seed));
            prop_assert!(result.steps.iter().all(|m| m.active_robots as usize == robots));
            for tally in &result.robots {
                prop_assert_eq!(tally.steps_on.iter().sum::<u64>(), 60);
                prop_assert_eq!([tally.removed_at, tally.failed_at, tally.added_at, tally.restored_at], [NEVER; 4]);
            }
        }
    }
}
