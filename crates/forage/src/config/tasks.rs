//! The tasks and the demand schedule of a file: `[[task]]` tables (names, colours, how many),
//! and each `[[phase]]`'s steps and shares (a list, a table by task name, or `red_fraction` for
//! the paper's red and green), checked against the tasks.

use super::defaults::{MAX_PHASE_STEPS, MAX_TOTAL_STEPS, PALETTE, default_tasks};
use super::file::{PhaseFile, SharesFile, TaskFile};
use super::locate::{Path, Problem, Seg, problem, with};
use super::range::{computed_text, count, float_in, int_in};
use super::suggest::did_you_mean;
use crate::model::scenario::{MAX_TASKS, Phase, PhaseRobot, Rgb, Task};

/// The `[[task]]` tables, or the paper's red and green when the file has none.
pub(super) fn resolve_tasks(files: Option<&[TaskFile]>) -> Result<Vec<Task>, Problem> {
    let Some(files) = files else { return Ok(default_tasks()) };
    if files.len() < 2 {
        return Err(problem(
            vec![Seg::Key("task")],
            format!(
                "expected at least 2 [[task]] tables, found {}; a scenario without any has the tasks red and green",
                files.len()
            ),
        ));
    }
    if files.len() > MAX_TASKS {
        return Err(problem(
            vec![Seg::Key("task"), Seg::Index(MAX_TASKS)],
            format!("a scenario has at most {MAX_TASKS} tasks, and this [[task]] is number {}", MAX_TASKS + 1),
        ));
    }
    let mut tasks: Vec<Task> = Vec::with_capacity(files.len());
    for (idx, file) in files.iter().enumerate() {
        let base = vec![Seg::Key("task"), Seg::Index(idx)];
        let Some(name) = &file.name else {
            return Err(problem(base, "every [[task]] needs `name`, of letters, digits, `_` and `-`"));
        };
        // Task names become column names and labels, so they are kept to characters that need
        // no quoting anywhere.
        let plain = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if name.is_empty() || !name.chars().all(plain) {
            return Err(problem(
                with(&base, "name"),
                format!("expected a task name of ASCII letters, digits, `_` and `-`, found \"{name}\""),
            ));
        }
        if tasks.iter().any(|t| &t.name == name) {
            return Err(problem(
                with(&base, "name"),
                format!("the task name \"{name}\" is used twice; names must be unique"),
            ));
        }
        let colour = match &file.colour {
            None => PALETTE[idx],
            Some(text) => Rgb::parse(text).ok_or_else(|| {
                problem(
                    with(&base, "colour"),
                    format!("expected a colour as \"#rrggbb\" in hexadecimal (e.g. \"#0072b2\"), found \"{text}\""),
                )
            })?,
        };
        tasks.push(Task { name: name.clone(), colour });
    }
    Ok(tasks)
}

/// Whether the tasks are the paper's two by name, for which `red_fraction` says the shares.
pub(super) fn red_green(tasks: &[Task]) -> bool {
    matches!(tasks, [red, green] if red.name == "red" && green.name == "green")
}

/// The tasks' names as messages list them: `a`, `b`, `c`.
pub(super) fn task_list(tasks: &[Task]) -> String {
    let quoted: Vec<String> = tasks.iter().map(|t| format!("`{}`", t.name)).collect();
    quoted.join(", ")
}

pub(super) fn resolve_phases(files: &[PhaseFile], prefix: &[Seg], tasks: &[Task]) -> Result<Vec<Phase>, Problem> {
    if files.is_empty() {
        return Err(problem(prefix.to_vec(), "expected at least one [[phase]]"));
    }
    let phases: Vec<Phase> =
        files.iter().enumerate().map(|(i, p)| resolve_phase(p, prefix, i, tasks)).collect::<Result<_, _>>()?;
    let total_steps: u64 = phases.iter().map(|p| p.steps).sum();
    if total_steps > MAX_TOTAL_STEPS {
        return Err(problem(
            prefix.to_vec(),
            format!("the phases add up to {total_steps} steps; at most {MAX_TOTAL_STEPS} are allowed"),
        ));
    }
    Ok(phases)
}

pub(super) fn resolve_phase(file: &PhaseFile, prefix: &[Seg], idx: usize, tasks: &[Task]) -> Result<Phase, Problem> {
    let mut base = prefix.to_vec();
    base.push(Seg::Index(idx));
    let Some(steps) = file.steps else {
        return Err(problem(with(&base, "steps"), "every [[phase]] needs `steps`, a whole number of steps"));
    };
    let steps = int_in(Some(steps), 0, 1, MAX_PHASE_STEPS, with(&base, "steps"), "a number of steps")? as u64;
    let shares = match (file.red_fraction, &file.shares) {
        (Some(_), Some(_)) => {
            return Err(problem(
                with(&base, "shares"),
                "this [[phase]] gives both `red_fraction` and `shares`; give one of them",
            ));
        }
        (Some(_), None) if !red_green(tasks) => {
            return Err(problem(
                with(&base, "red_fraction"),
                format!(
                    "`red_fraction` is for the two default tasks, red and green, and this scenario's tasks are {}; \
                     give `shares`, one per task",
                    task_list(tasks)
                ),
            ));
        }
        (Some(red), None) => {
            let red = float_in(Some(red), 0.0, 0.0, false, 1.0, with(&base, "red_fraction"), "a fraction")?;
            vec![red, 1.0 - red]
        }
        // The two-task message is the one files written before tasks could be listed knew.
        (None, None) if red_green(tasks) => {
            return Err(problem(
                with(&base, "red_fraction"),
                "every [[phase]] needs `red_fraction`, a number from 0 to 1 (or `shares`, one per task)",
            ));
        }
        (None, None) => {
            return Err(problem(
                with(&base, "shares"),
                format!("every [[phase]] needs `shares`, one per task ({}), summing to 1", task_list(tasks)),
            ));
        }
        (None, Some(shares)) => resolve_shares(shares, &with(&base, "shares"), tasks)?,
    };
    // A phase's noise keys take the bounds of the `[robot]` keys they stand in for.
    let noise_sd_deg = |value: Option<f64>, key: &'static str| {
        value
            .map(|v| float_in(Some(v), 0.0, 0.0, false, 360.0, with(&base, key), "a standard deviation in degrees"))
            .transpose()
    };
    let robot = PhaseRobot {
        turn_noise_sd_deg: noise_sd_deg(file.turn_noise_sd_deg, "turn_noise_sd_deg")?,
        heading_noise_sd_deg: noise_sd_deg(file.heading_noise_sd_deg, "heading_noise_sd_deg")?,
        vision_period_steps: file
            .vision_period_steps
            .map(|v| int_in(Some(v), 1, 1, 1_000_000, with(&base, "vision_period_steps"), "a period in steps"))
            .transpose()?
            .map(|v| v as u32),
    };
    Ok(Phase { steps, shares, robot })
}

/// A phase's `shares` (at `path`), one per task in task order: each in [0, 1], summing to 1.
pub(super) fn resolve_shares(file: &SharesFile, path: &[Seg], tasks: &[Task]) -> Result<Vec<f64>, Problem> {
    let at = |seg: Seg| [path, &[seg]].concat();
    let share = |value: f64, place: Path| float_in(Some(value), 0.0, 0.0, false, 1.0, place, "a share");
    let shares = match file {
        SharesFile::List(list) => {
            if list.len() != tasks.len() {
                let (how, order) = if list.len() > tasks.len() { ("too many", "") } else { ("too few", " in order") };
                let verb = if list.len() == 1 { "is" } else { "are" };
                return Err(problem(
                    path.to_vec(),
                    format!(
                        "{} {verb} {how} for the {} tasks ({}); expected one share per task{order}, \
                         or a table of shares by task name",
                        count(list.len(), "share", "shares"),
                        tasks.len(),
                        task_list(tasks)
                    ),
                ));
            }
            list.iter().enumerate().map(|(i, &v)| share(v, at(Seg::Index(i)))).collect::<Result<Vec<_>, _>>()?
        }
        SharesFile::Named(named) => {
            let mut shares = vec![0.0; tasks.len()];
            for (name, value) in named {
                let place = at(Seg::Named(name.clone()));
                let Some(task) = tasks.iter().position(|t| &t.name == name) else {
                    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
                    return Err(problem(
                        place,
                        format!(
                            "a share for an unknown task `{name}`; this scenario's tasks are {}{}",
                            task_list(tasks),
                            did_you_mean(name, &names)
                        ),
                    ));
                };
                shares[task] = share(*value, place)?;
            }
            shares
        }
    };
    let sum: f64 = shares.iter().sum();
    if (sum - 1.0).abs() > SHARE_SUM_TOLERANCE {
        return Err(problem(
            path.to_vec(),
            format!("the shares sum to {}; expected them to sum to 1 (within 1e-9)", computed_text(sum)),
        ));
    }
    Ok(shares)
}

/// How far from 1 a phase's shares may sum: a file's decimals (0.1, 0.2, 0.7) rarely add up
/// to exactly 1 in floating point.
pub(super) const SHARE_SUM_TOLERANCE: f64 = 1e-9;
