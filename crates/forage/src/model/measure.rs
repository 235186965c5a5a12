//! What a run measures (docs/model.md §6): the swarm's counters after every step, each robot's
//! tallies at the end, and the division-of-labour indices of each phase. Counts are cumulative
//! from step 0.

use crate::model::scenario::MAX_TASKS;

/// The swarm's state and cumulative counters after a step (step 0 is the initial state). Per-task
/// values are arrays of `MAX_TASKS`; the slots past the scenario's tasks stay 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepMeasures {
    /// The number of steps done: 0 for the state after set-up.
    pub step: u64,
    /// Robots on each task, a pausing robot counting for its new task.
    pub task_robots: [u32; MAX_TASKS],
    /// Pucks gripped, by colour.
    pub foraged: [u64; MAX_TASKS],
    /// Task switches, by the task switched to.
    pub switches_to: [u64; MAX_TASKS],
    /// The true share of each colour among the pucks in the arena (0 when none is left).
    pub puck_share: [f64; MAX_TASKS],
    /// Robot-steps spent wandering (behaviour 5).
    pub wandering_steps: u64,
    /// Moves shortened or refused to keep bodies apart and inside the wall.
    pub blocked: u64,
    /// Policy evaluations, one per observation.
    pub decisions: u64,
    /// Robot-steps in which the robot moved forward (for the energy measure).
    pub moving_steps: u64,
    /// Robots present and not failed (`model::event`): the robots the shares are of.
    pub active_robots: u32,
}

impl StepMeasures {
    /// Task switches to any task since step 0.
    pub fn switches(&self) -> u64 {
        self.switches_to.iter().sum()
    }

    /// Pucks of every task gripped since step 0.
    pub fn foraged_total(&self) -> u64 {
        self.foraged.iter().sum()
    }
}

/// One robot's totals over a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotTally {
    /// The robot's thresholds at the start of the run, by task.
    pub theta: [f64; MAX_TASKS],
    /// Its thresholds at the end (the same unless thresholds adapt).
    pub theta_end: [f64; MAX_TASKS],
    /// The pucks it gripped, by colour.
    pub foraged: [u64; MAX_TASKS],
    /// Its task switches, by the task switched to.
    pub switches_to: [u64; MAX_TASKS],
    /// The steps it spent on each task while active (a step counts for the task the robot held
    /// in it): row i of the matrix the division-of-labour indices are computed from.
    pub steps_on: [u64; MAX_TASKS],
    /// Its decisions (observations), the denominator of its switching frequency.
    pub decisions: u64,
    /// The step of its last removal, failure, addition and return, [`NEVER`] when it had none.
    pub removed_at: u64,
    /// See `removed_at`.
    pub failed_at: u64,
    /// See `removed_at`.
    pub added_at: u64,
    /// See `removed_at`.
    pub restored_at: u64,
}

/// A tally's step of an event that never happened to the robot (written as an empty cell).
pub const NEVER: u64 = u64::MAX;

impl Default for RobotTally {
    fn default() -> RobotTally {
        RobotTally {
            theta: [0.0; MAX_TASKS],
            theta_end: [0.0; MAX_TASKS],
            foraged: [0; MAX_TASKS],
            switches_to: [0; MAX_TASKS],
            steps_on: [0; MAX_TASKS],
            decisions: 0,
            removed_at: NEVER,
            failed_at: NEVER,
            added_at: NEVER,
            restored_at: NEVER,
        }
    }
}

/// Everything a run produces: measures for steps 0..=total, per-robot tallies, and the
/// division of labour within each phase.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// The swarm's measures after set-up (index 0) and after every step (index s after step s).
    pub steps: Vec<StepMeasures>,
    /// Each robot slot's tallies at the end of the run, by robot index (the robots at the start,
    /// then every robot an `add` event brings in).
    pub robots: Vec<RobotTally>,
    /// The division-of-labour indices of each phase of the variant's schedule, in order.
    pub phases: Vec<PhaseIndices>,
}

/// The standard indices of division of labour of a stretch of a run (`model::dol` computes
/// them; docs/model.md §10), each in [0, 1] but F, which is in [−1, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Indices {
    /// I(robots; tasks) / H(tasks): how well a robot's identity predicts its task.
    pub robots_to_tasks: f64,
    /// I / H(robots): how well a task predicts which robots do it.
    pub tasks_to_robots: f64,
    /// I / √(H(robots)·H(tasks)).
    pub symmetric: f64,
    /// The mean over robots that decided at least once of F_i = 1 − 2 C_i, C_i the share of
    /// the robot's decisions that switched its task: 1 for robots that never switch, 0 for
    /// two tasks picked at random, −1 for robots that switch at every decision. 0 when no
    /// robot decided.
    pub specialisation_f: f64,
}

/// The indices of one phase of a run: the robot-steps, decisions and switches after step
/// `start` up to and including step `end`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseIndices {
    /// The phase covers the steps after `start`…
    pub start: u64,
    /// …up to and including `end`.
    pub end: u64,
    /// Its indices.
    pub indices: Indices,
}

impl RunResult {
    /// The measures after the last step.
    pub fn last(&self) -> &StepMeasures {
        // Invariant: a run result always holds step 0.
        self.steps.last().expect("a run result holds at least step 0")
    }
}

/// How a measure's value is stored: its width in a unit file and how it is written as text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldKind {
    /// A count that fits 32 bits (a number of robots).
    Count32,
    /// A count.
    Count,
    /// A real number, stored as its IEEE bits so that a round trip is exact.
    Real,
    /// The step something happened at, or [`NEVER`]: an empty cell, a JSON `null`.
    Step,
}

impl FieldKind {
    /// Bytes of the value in a unit file.
    pub const fn width(self) -> usize {
        match self {
            FieldKind::Count32 => 4,
            FieldKind::Count | FieldKind::Real | FieldKind::Step => 8,
        }
    }

    /// The value as a CSV cell: counts in decimal, reals in the shortest text that reads back
    /// to the same bits.
    pub fn text(self, raw: u64) -> String {
        let mut out = String::new();
        self.write_text(raw, &mut out);
        out
    }

    /// `text`, appended to `out` (the CSV writer reuses one buffer for every cell).
    pub fn write_text(self, raw: u64, out: &mut String) {
        use std::fmt::Write as _;
        let _ = match self {
            FieldKind::Count32 | FieldKind::Count => write!(out, "{raw}"),
            FieldKind::Real => write!(out, "{}", f64::from_bits(raw)),
            FieldKind::Step if raw == NEVER => Ok(()),
            FieldKind::Step => write!(out, "{raw}"),
        };
    }

    /// A CSV cell read back into its raw value; `None` if it is not a value of this kind.
    pub fn parse(self, text: &str) -> Option<u64> {
        match self {
            FieldKind::Count32 => text.parse::<u32>().ok().map(u64::from),
            FieldKind::Count => text.parse().ok(),
            FieldKind::Real => text.parse::<f64>().ok().map(f64::to_bits),
            FieldKind::Step if text.is_empty() => Some(NEVER),
            FieldKind::Step => text.parse().ok().filter(|&s| s != NEVER),
        }
    }

    /// The value as a JSON number.
    pub fn json(self, raw: u64) -> serde_json::Value {
        match self {
            FieldKind::Count32 | FieldKind::Count => raw.into(),
            FieldKind::Real => f64::from_bits(raw).into(),
            FieldKind::Step if raw == NEVER => serde_json::Value::Null,
            FieldKind::Step => raw.into(),
        }
    }
}

/// One measure of a record type `T`: its column name, its kind, and how to read and write it
/// as a raw 64-bit value (a count, or a real's bits). [`step_fields`] and [`robot_fields`] are
/// the one definition of the measures for a scenario's tasks: the CSV columns, the unit files,
/// the recording's measures and the loader of a finished folder are all derived from them, so
/// a new measure is a field of the struct and a line of its list.
pub struct Field<T> {
    /// The column name (`foraged_red`, `theta_green_end`, …).
    pub name: String,
    /// How the value is stored and written.
    pub kind: FieldKind,
    /// The task a per-task measure is about (0 for the others).
    task: usize,
    /// A column that came with events (`model::event`): a table writes it after the sweep
    /// columns, so that every column a swept table had before keeps its place.
    pub late: bool,
    get: fn(&T, usize) -> u64,
    set: fn(&mut T, usize, u64),
}

impl<T> Field<T> {
    /// The task slot this field reads (0 for a measure that is not per task).
    pub fn task(&self) -> usize {
        self.task
    }

    /// The measure's raw value in `record`: a count, or a real's IEEE bits ([`FieldKind`]).
    pub fn read(&self, record: &T) -> u64 {
        (self.get)(record, self.task)
    }

    /// Sets the measure in `record` from its raw value, as [`Field::read`] gives it.
    pub fn write(&self, record: &mut T, raw: u64) {
        (self.set)(record, self.task, raw)
    }
}

fn field<T>(
    name: String,
    kind: FieldKind,
    task: usize,
    get: fn(&T, usize) -> u64,
    set: fn(&mut T, usize, u64),
) -> Field<T> {
    Field { name, kind, task, get, set, late: false }
}

/// The per-step measures of a scenario with tasks `tasks` (their names, in order), in the
/// order of their CSV columns (after `variant,run`) and of their bytes in a unit file. The first
/// task's robots and puck share sit where a two-task scenario has always had `red_robots` and
/// `red_puck_fraction`; the other tasks' come after `moving_steps`, so that the columns of a
/// two-task scenario are the ones it had before there could be more tasks, green's added last.
pub fn step_fields(tasks: &[&str]) -> Vec<Field<StepMeasures>> {
    use FieldKind::{Count, Count32, Real};
    let mut fields: Vec<Field<StepMeasures>> =
        vec![field("step".into(), Count, 0, |m, _| m.step, |m, _, v| m.step = v)];
    let robots = |t: usize| -> Field<StepMeasures> {
        field(
            format!("{}_robots", tasks[t]),
            Count32,
            t,
            |m, t| u64::from(m.task_robots[t]),
            |m, t, v| m.task_robots[t] = v as u32,
        )
    };
    let puck_share = |t: usize| -> Field<StepMeasures> {
        field(
            format!("{}_puck_fraction", tasks[t]),
            Real,
            t,
            |m, t| m.puck_share[t].to_bits(),
            |m, t, v| m.puck_share[t] = f64::from_bits(v),
        )
    };
    fields.push(robots(0));
    for (t, name) in tasks.iter().enumerate() {
        fields.push(field(format!("foraged_{name}"), Count, t, |m, t| m.foraged[t], |m, t, v| m.foraged[t] = v));
    }
    for (t, name) in tasks.iter().enumerate() {
        fields.push(field(
            format!("switches_to_{name}"),
            Count,
            t,
            |m, t| m.switches_to[t],
            |m, t, v| m.switches_to[t] = v,
        ));
    }
    fields.push(puck_share(0));
    fields.push(field("wandering_steps".into(), Count, 0, |m, _| m.wandering_steps, |m, _, v| m.wandering_steps = v));
    fields.push(field("blocked".into(), Count, 0, |m, _| m.blocked, |m, _, v| m.blocked = v));
    fields.push(field("decisions".into(), Count, 0, |m, _| m.decisions, |m, _, v| m.decisions = v));
    fields.push(field("moving_steps".into(), Count, 0, |m, _| m.moving_steps, |m, _, v| m.moving_steps = v));
    fields.extend((1..tasks.len()).map(robots));
    fields.extend((1..tasks.len()).map(puck_share));
    fields.push(Field {
        late: true,
        ..field(
            "active_robots".into(),
            Count32,
            0,
            |m, _| u64::from(m.active_robots),
            |m, _, v| m.active_robots = v as u32,
        )
    });
    fields
}

/// The per-robot tallies of a scenario with tasks `tasks`, in the order of their CSV columns
/// (after `variant,run,robot`) and of their bytes in a unit file: as for [`step_fields`], the
/// two-task columns first (`theta_red`, foraged and switches per task), then the other tasks'
/// starting thresholds, then every task's threshold at the end of the run.
pub fn robot_fields(tasks: &[&str]) -> Vec<Field<RobotTally>> {
    use FieldKind::{Count, Real, Step};
    let theta = |t: usize| -> Field<RobotTally> {
        field(
            format!("theta_{}", tasks[t]),
            Real,
            t,
            |r, t| r.theta[t].to_bits(),
            |r, t, v| r.theta[t] = f64::from_bits(v),
        )
    };
    let mut fields = vec![theta(0)];
    for (t, name) in tasks.iter().enumerate() {
        fields.push(field(format!("foraged_{name}"), Count, t, |r, t| r.foraged[t], |r, t, v| r.foraged[t] = v));
    }
    for (t, name) in tasks.iter().enumerate() {
        fields.push(field(
            format!("switches_to_{name}"),
            Count,
            t,
            |r, t| r.switches_to[t],
            |r, t, v| r.switches_to[t] = v,
        ));
    }
    fields.extend((1..tasks.len()).map(theta));
    for (t, name) in tasks.iter().enumerate() {
        fields.push(field(
            format!("theta_{name}_end"),
            Real,
            t,
            |r, t| r.theta_end[t].to_bits(),
            |r, t, v| r.theta_end[t] = f64::from_bits(v),
        ));
    }
    // The columns events brought, after every column there was before them.
    let late = |f: Field<RobotTally>| Field { late: true, ..f };
    for (t, name) in tasks.iter().enumerate() {
        fields.push(late(field(
            format!("steps_on_{name}"),
            Count,
            t,
            |r, t| r.steps_on[t],
            |r, t, v| r.steps_on[t] = v,
        )));
    }
    fields.push(late(field("removed_at".into(), Step, 0, |r, _| r.removed_at, |r, _, v| r.removed_at = v)));
    fields.push(late(field("failed_at".into(), Step, 0, |r, _| r.failed_at, |r, _, v| r.failed_at = v)));
    fields.push(late(field("added_at".into(), Step, 0, |r, _| r.added_at, |r, _, v| r.added_at = v)));
    fields.push(late(field("restored_at".into(), Step, 0, |r, _| r.restored_at, |r, _, v| r.restored_at = v)));
    fields.push(late(field("decisions".into(), Count, 0, |r, _| r.decisions, |r, _, v| r.decisions = v)));
    fields
}

/// The per-phase indices of a run, in the order of their CSV columns (after
/// `variant,run,phase`) and of their bytes in a unit file.
pub fn phase_fields() -> Vec<Field<PhaseIndices>> {
    use FieldKind::{Count, Real};
    vec![
        field("start".into(), Count, 0, |p, _| p.start, |p, _, v| p.start = v),
        field("end".into(), Count, 0, |p, _| p.end, |p, _, v| p.end = v),
        field(
            "dol_robots_to_tasks".into(),
            Real,
            0,
            |p, _| p.indices.robots_to_tasks.to_bits(),
            |p, _, v| p.indices.robots_to_tasks = f64::from_bits(v),
        ),
        field(
            "dol_tasks_to_robots".into(),
            Real,
            0,
            |p, _| p.indices.tasks_to_robots.to_bits(),
            |p, _, v| p.indices.tasks_to_robots = f64::from_bits(v),
        ),
        field(
            "dol_symmetric".into(),
            Real,
            0,
            |p, _| p.indices.symmetric.to_bits(),
            |p, _, v| p.indices.symmetric = f64::from_bits(v),
        ),
        field(
            "specialisation_f".into(),
            Real,
            0,
            |p, _| p.indices.specialisation_f.to_bits(),
            |p, _, v| p.indices.specialisation_f = f64::from_bits(v),
        ),
    ]
}

/// Bytes of one record of `fields` in a unit file.
pub fn record_width<T>(fields: &[Field<T>]) -> usize {
    fields.iter().map(|f| f.kind.width()).sum()
}

/// Task `task`'s share of the robots active after the step of `m`: 0 when none is active. A
/// record without the count of active robots (one that a test builds by hand) counts the
/// swarm's `n_robots`.
pub fn robot_share(m: &StepMeasures, task: usize, n_robots: usize) -> f64 {
    let active =
        if m.active_robots == 0 && m.task_robots.iter().any(|&r| r > 0) { n_robots as u32 } else { m.active_robots };
    if active == 0 { 0.0 } else { f64::from(m.task_robots[task]) / f64::from(active) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field's setter writes what its getter reads, and no two fields share a slot, so the
    /// lists cover each measure once, for every number of tasks.
    #[test]
    fn every_field_round_trips_alone() {
        fn check<T: Default + PartialEq + std::fmt::Debug>(fields: &[Field<T>]) {
            for (idx, field) in fields.iter().enumerate() {
                let mut record = T::default();
                let raw = if field.kind == FieldKind::Real { 0.375f64.to_bits() } else { 7 };
                field.write(&mut record, raw);
                for (other_idx, other) in fields.iter().enumerate() {
                    let read = other.read(&record);
                    let expected = if other_idx == idx { raw } else { other.read(&T::default()) };
                    assert_eq!(read, expected, "{} written, {} read", field.name, other.name);
                }
                assert_eq!(field.kind.parse(&field.kind.text(raw)), Some(raw), "{}", field.name);
            }
        }
        let names = ["a", "b", "c", "d", "e", "f", "g", "h"];
        for n in 2..=MAX_TASKS {
            check(&step_fields(&names[..n]));
            check(&robot_fields(&names[..n]));
        }
        check(&phase_fields());
        assert_eq!(record_width(&step_fields(&names[..2])), 84 + 4 + 8 + 4);
        assert_eq!(record_width(&robot_fields(&names[..2])), 40 + 8 + 16 + 16 + 4 * 8 + 8);
    }

    /// Two tasks named red and green have the columns they had before tasks could be more,
    /// in the same order, with green's robots and shares and the thresholds added after them.
    #[test]
    fn two_task_columns_keep_their_names_and_order() {
        let names = |fields: Vec<String>| fields.join(",");
        let step: Vec<String> = step_fields(&["red", "green"]).into_iter().map(|f| f.name).collect();
        assert_eq!(
            names(step),
            "step,red_robots,foraged_red,foraged_green,switches_to_red,switches_to_green,red_puck_fraction,\
             wandering_steps,blocked,decisions,moving_steps,green_robots,green_puck_fraction,active_robots"
        );
        let robot: Vec<String> = robot_fields(&["red", "green"]).into_iter().map(|f| f.name).collect();
        assert_eq!(
            names(robot),
            "theta_red,foraged_red,foraged_green,switches_to_red,switches_to_green,theta_green,theta_red_end,\
             theta_green_end,steps_on_red,steps_on_green,removed_at,failed_at,added_at,restored_at,decisions"
        );
    }
}
