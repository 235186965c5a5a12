//! What a run measures (docs/model.md §6): the swarm's counters after every step and each robot's
//! tallies at the end. Counts are cumulative from step 0.

use crate::model::scenario::N_TASKS;

/// The swarm's state and cumulative counters after a step (step 0 is the initial state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepMeasures {
    pub step: u64,
    /// Robots whose task is red, a pausing robot counting for its new task.
    pub red_robots: u32,
    /// Pucks gripped, by colour.
    pub foraged: [u64; N_TASKS],
    /// Task switches, by the task switched to.
    pub switches_to: [u64; N_TASKS],
    /// The true share of red among the pucks in the arena (0 when none is left).
    pub red_puck_fraction: f64,
    /// Robot-steps spent wandering (behaviour 5).
    pub wandering_steps: u64,
    /// Moves shortened or refused to keep bodies apart and inside the wall.
    pub blocked: u64,
    /// Policy evaluations, one per observation.
    pub decisions: u64,
    /// Robot-steps in which the robot moved forward (for the energy measure).
    pub moving_steps: u64,
}

impl StepMeasures {
    pub fn switches(&self) -> u64 {
        self.switches_to.iter().sum()
    }

    pub fn foraged_total(&self) -> u64 {
        self.foraged.iter().sum()
    }
}

/// One robot's totals over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotTally {
    pub theta_red: f64,
    pub foraged: [u64; N_TASKS],
    pub switches_to: [u64; N_TASKS],
}

/// Everything a run produces: measures for steps 0..=total, and per-robot tallies.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    pub steps: Vec<StepMeasures>,
    pub robots: Vec<RobotTally>,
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
}

impl FieldKind {
    /// Bytes of the value in a unit file.
    pub const fn width(self) -> usize {
        match self {
            FieldKind::Count32 => 4,
            FieldKind::Count | FieldKind::Real => 8,
        }
    }

    /// The value as a CSV cell: counts in decimal, reals in the shortest text that reads back
    /// to the same bits.
    pub fn text(self, raw: u64) -> String {
        match self {
            FieldKind::Count32 | FieldKind::Count => raw.to_string(),
            FieldKind::Real => f64::from_bits(raw).to_string(),
        }
    }

    /// A CSV cell read back into its raw value; `None` if it is not a value of this kind.
    pub fn parse(self, text: &str) -> Option<u64> {
        match self {
            FieldKind::Count32 => text.parse::<u32>().ok().map(u64::from),
            FieldKind::Count => text.parse().ok(),
            FieldKind::Real => text.parse::<f64>().ok().map(f64::to_bits),
        }
    }

    /// The value as a JSON number.
    pub fn json(self, raw: u64) -> serde_json::Value {
        match self {
            FieldKind::Count32 | FieldKind::Count => raw.into(),
            FieldKind::Real => f64::from_bits(raw).into(),
        }
    }
}

/// One measure of a record type `T`: its column name, its kind, and how to read and write it
/// as a raw 64-bit value (a count, or a real's bits). The tables [`STEP_FIELDS`] and
/// [`ROBOT_FIELDS`] are the one definition of the measures: the CSV columns, the unit files,
/// the recording's measures and the loader of a finished folder are all derived from them, so
/// a new measure is a field of the struct and a line of its table.
pub struct Field<T> {
    pub name: &'static str,
    pub kind: FieldKind,
    pub get: fn(&T) -> u64,
    pub set: fn(&mut T, u64),
}

macro_rules! field {
    ($name:literal, $kind:ident, |$r:ident| $get:expr, |$w:ident, $v:ident| $set:expr) => {
        Field { name: $name, kind: FieldKind::$kind, get: |$r| $get, set: |$w, $v| $set }
    };
}

/// The per-step measures, in the order of their CSV columns (after `variant,run`) and of
/// their bytes in a unit file.
pub const STEP_FIELDS: &[Field<StepMeasures>] = &[
    field!("step", Count, |m| m.step, |m, v| m.step = v),
    field!("red_robots", Count32, |m| u64::from(m.red_robots), |m, v| m.red_robots = v as u32),
    field!("foraged_red", Count, |m| m.foraged[0], |m, v| m.foraged[0] = v),
    field!("foraged_green", Count, |m| m.foraged[1], |m, v| m.foraged[1] = v),
    field!("switches_to_red", Count, |m| m.switches_to[0], |m, v| m.switches_to[0] = v),
    field!("switches_to_green", Count, |m| m.switches_to[1], |m, v| m.switches_to[1] = v),
    field!("red_puck_fraction", Real, |m| m.red_puck_fraction.to_bits(), |m, v| m.red_puck_fraction =
        f64::from_bits(v)),
    field!("wandering_steps", Count, |m| m.wandering_steps, |m, v| m.wandering_steps = v),
    field!("blocked", Count, |m| m.blocked, |m, v| m.blocked = v),
    field!("decisions", Count, |m| m.decisions, |m, v| m.decisions = v),
    field!("moving_steps", Count, |m| m.moving_steps, |m, v| m.moving_steps = v),
];

/// The per-robot tallies, in the order of their CSV columns (after `variant,run,robot`) and
/// of their bytes in a unit file.
pub const ROBOT_FIELDS: &[Field<RobotTally>] = &[
    field!("theta_red", Real, |t| t.theta_red.to_bits(), |t, v| t.theta_red = f64::from_bits(v)),
    field!("foraged_red", Count, |t| t.foraged[0], |t, v| t.foraged[0] = v),
    field!("foraged_green", Count, |t| t.foraged[1], |t, v| t.foraged[1] = v),
    field!("switches_to_red", Count, |t| t.switches_to[0], |t, v| t.switches_to[0] = v),
    field!("switches_to_green", Count, |t| t.switches_to[1], |t, v| t.switches_to[1] = v),
];

/// Bytes of one record of `fields` in a unit file.
pub fn record_width<T>(fields: &[Field<T>]) -> usize {
    fields.iter().map(|f| f.kind.width()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field's setter writes what its getter reads, and no two fields share a slot, so the
    /// tables cover each measure once.
    #[test]
    fn every_field_round_trips_alone() {
        fn check<T: Default + PartialEq + std::fmt::Debug>(fields: &[Field<T>]) {
            for (idx, field) in fields.iter().enumerate() {
                let mut record = T::default();
                let raw = if field.kind == FieldKind::Real { 0.375f64.to_bits() } else { 7 };
                (field.set)(&mut record, raw);
                for (other_idx, other) in fields.iter().enumerate() {
                    let read = (other.get)(&record);
                    let expected = if other_idx == idx { raw } else { (other.get)(&T::default()) };
                    assert_eq!(read, expected, "{} written, {} read", field.name, other.name);
                }
                assert_eq!(field.kind.parse(&field.kind.text(raw)), Some(raw), "{}", field.name);
            }
        }
        check(STEP_FIELDS);
        check(ROBOT_FIELDS);
        assert_eq!(record_width(STEP_FIELDS), 84);
        assert_eq!(record_width(ROBOT_FIELDS), 40);
    }
}
