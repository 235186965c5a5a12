//! Recovery after an event (docs/model.md §6): the allocation error a run had before the event,
//! and how many steps it took after it to come back to that level and stay there.

use crate::model::measure::{StepMeasures, robot_share};

/// The steps before an event whose allocation error is the level to recover.
pub const BEFORE_STEPS: u64 = 200;
/// The window the error is averaged over after the event.
pub const WINDOW_STEPS: u64 = 50;
/// How far above the level before the averaged error may be to count as recovered.
pub const TOLERANCE: f64 = 0.05;
/// How long the averaged error must stay within the tolerance.
pub const HOLD_STEPS: u64 = 100;

/// One run's recovery from one event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recovery {
    /// The mean allocation error over the (up to) 200 steps before the event.
    pub error_before: f64,
    /// The steps after the event until the error, averaged over the last 50 steps since the
    /// event, is within 0.05 above `error_before` and stays so for 100 steps, all before the
    /// next event (or the end of the run); `None` when it never is.
    pub recovery_steps: Option<u64>,
}

/// The allocation error after step `m`: the mean over tasks of |robot share − puck share|,
/// robot shares of the active robots.
pub fn allocation_error(m: &StepMeasures, n_robots: usize, n_tasks: usize) -> f64 {
    (0..n_tasks).map(|t| (robot_share(m, t, n_robots) - m.puck_share[t]).abs()).sum::<f64>() / n_tasks as f64
}

/// The recovery of a run with measures `steps` (after steps 0..=total) from an event at step
/// `event` (between rows `event` and `event + 1`), the next event at `until` (or the end).
/// Invariant: 1 ≤ event < until ≤ the last row.
pub fn recovery(steps: &[StepMeasures], n_robots: usize, n_tasks: usize, event: u64, until: u64) -> Recovery {
    assert!(event >= 1 && event < until && (until as usize) < steps.len(), "an event at {event} before {until}");
    let error: Vec<f64> = steps.iter().map(|m| allocation_error(m, n_robots, n_tasks)).collect();
    let from = event.saturating_sub(BEFORE_STEPS - 1).max(1);
    let before = &error[from as usize..=event as usize];
    let error_before = before.iter().sum::<f64>() / before.len() as f64;
    // The averaged error at each row after the event, its window starting no earlier than the
    // event.
    let averaged: Vec<f64> = (event + 1..=until)
        .map(|s| {
            let start = (s + 1).saturating_sub(WINDOW_STEPS).max(event + 1);
            let window = &error[start as usize..=s as usize];
            window.iter().sum::<f64>() / window.len() as f64
        })
        .collect();
    let within: Vec<bool> = averaged.iter().map(|&e| e <= error_before + TOLERANCE).collect();
    // The first d (row event + d) from which HOLD_STEPS rows in a row are within.
    let mut run = 0u64;
    let mut recovery_steps = None;
    for (offset, &ok) in within.iter().enumerate() {
        run = if ok { run + 1 } else { 0 };
        if run == HOLD_STEPS {
            recovery_steps = Some(offset as u64 + 2 - HOLD_STEPS);
            break;
        }
    }
    Recovery { error_before, recovery_steps }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run of two tasks whose allocation error is `error(step)`: all robots red, the red puck
    /// share 1 − error.
    fn steps(total: u64, error: impl Fn(u64) -> f64) -> Vec<StepMeasures> {
        (0..=total)
            .map(|step| {
                let mut m = StepMeasures { step, active_robots: 10, ..StepMeasures::default() };
                m.task_robots[0] = 10;
                m.puck_share[0] = 1.0 - error(step);
                m.puck_share[1] = error(step);
                m
            })
            .collect()
    }

    /// An error of 0.1 that jumps to 0.5 for the 30 steps after the event at 300: the window
    /// of 50 steps holds few enough of them (at most 6, 0.1 + 0.4·6/50 = 0.148) from 74 steps
    /// after the event on.
    #[test]
    fn recovery_of_a_jump_by_hand() {
        let s = steps(1000, |step| if (301..=330).contains(&step) { 0.5 } else { 0.1 });
        let r = recovery(&s, 10, 2, 300, 1000);
        assert!((r.error_before - 0.1).abs() < 1e-12);
        assert_eq!(r.recovery_steps, Some(74));
        // The same run with the next event too soon for the error to hold 100 steps.
        assert_eq!(recovery(&s, 10, 2, 300, 300 + 74 + 98).recovery_steps, None);
        assert_eq!(recovery(&s, 10, 2, 300, 300 + 74 + 99).recovery_steps, Some(74));
    }

    /// An error that never comes back, and one that never left.
    #[test]
    fn no_recovery_and_none_needed() {
        let worse = steps(800, |step| if step > 200 { 0.3 } else { 0.0 });
        assert_eq!(recovery(&worse, 10, 2, 200, 800).recovery_steps, None);
        let flat = steps(800, |_| 0.2);
        assert_eq!(recovery(&flat, 10, 2, 200, 800).recovery_steps, Some(1));
        // An event before 200 steps have run takes the steps there are.
        let early = steps(400, |step| if step <= 50 { 0.0 } else { 0.4 });
        assert_eq!(recovery(&early, 10, 2, 50, 400).error_before, 0.0);
    }
}
