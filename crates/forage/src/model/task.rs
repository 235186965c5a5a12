//! The task index: which task a robot holds and which colour a puck is, the one type that the
//! scenario, its events and everything downstream name a task by.

/// A task, which is also the colour of the pucks it forages: an index into `Scenario::tasks`.
/// Task 0 and task 1 are `red` and `green` in every scenario that does not list its tasks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TaskIdx(pub u8);

impl TaskIdx {
    /// Task 0: red, in a scenario that does not list its tasks.
    pub const RED: TaskIdx = TaskIdx(0);
    /// Task 1: green, in a scenario that does not list its tasks.
    pub const GREEN: TaskIdx = TaskIdx(1);

    /// The task as an index into `Scenario::tasks` and the per-task arrays.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
