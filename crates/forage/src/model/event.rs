//! Events: changes to the swarm at a given step of a run (robots removed, failing, added or
//! returned), validated by `config` so that the simulator can apply them without checking.

use crate::model::task::TaskIdx;

/// Which robots an event that removes or fails robots takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Select {
    /// A uniform choice among the active robots.
    Random,
    /// A uniform choice among the active robots on this task at the event's step; when fewer
    /// hold it than the event asks for, all of them.
    Task(TaskIdx),
    /// The active robots with the most robot-steps on this task so far, ties to the lower index.
    Specialists(TaskIdx),
}

/// What an event does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// `count` robots leave the arena, keeping their state.
    Remove {
        /// How many.
        count: usize,
        /// Which.
        select: Select,
    },
    /// `count` robots stop where they are and keep their bodies.
    Fail {
        /// How many.
        count: usize,
        /// Which.
        select: Select,
    },
    /// `count` new robots join at random free places.
    Add {
        /// How many.
        count: usize,
    },
    /// Every robot removed so far comes back, in the state it left in.
    Restore,
}

impl EventKind {
    /// The event's key in a scenario file: `remove`, `fail`, `add` or `restore`.
    pub fn key(&self) -> &'static str {
        match self {
            EventKind::Remove { .. } => "remove",
            EventKind::Fail { .. } => "fail",
            EventKind::Add { .. } => "add",
            EventKind::Restore => "restore",
        }
    }
}

/// One event. Invariants (from `config`): 1 ≤ step < the variant's steps; no two events of one
/// kind share a step; a removal or failure takes at most the robots active then; a restore
/// has robots to bring back; the robots present never exceed what the arena holds. Events
/// are in step order, and those of one step in the order the file lists them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Event {
    /// The event happens once this many steps have run, between rows `step` and `step + 1` of
    /// the time series, as a phase boundary does.
    pub step: u64,
    /// What it does.
    pub kind: EventKind,
}
