//! The `[[event]]` and `[[variant.event]]` tables' validation (their schema is
//! `config::file::EventFile`), against the variant's schedule, tasks and arena, into [`Event`]s.

use super::file::EventFile;
use super::locate::{Path, Problem, Seg, problem, with};
use super::range::int_in;
use super::tasks::task_list;
use crate::model::event::{Event, EventKind, Select};
use crate::model::scenario::{Task, TaskIdx};

/// What validation needs to know of the variant the events belong to.
pub(super) struct EventContext<'a> {
    pub(super) tasks: &'a [Task],
    /// The variant's steps: an event's step must lie inside the run.
    pub(super) total_steps: u64,
    /// The robots at the start.
    pub(super) robots: usize,
    /// The most robots the arena holds at random free places (bodies of failed robots count),
    /// or the robots at the start when they are more.
    pub(super) capacity: usize,
}

/// The events of `files` (at `prefix`, `event` or `variant[i].event`), validated: in step
/// order, those of one step in file order.
pub(super) fn resolve_events(
    files: &[EventFile],
    prefix: &[Seg],
    context: &EventContext<'_>,
) -> Result<Vec<Event>, Problem> {
    let mut events: Vec<(Event, Path)> = Vec::with_capacity(files.len());
    for (idx, file) in files.iter().enumerate() {
        let mut base = prefix.to_vec();
        base.push(Seg::Index(idx));
        events.push((resolve_event(file, &base, context)?, base));
    }
    events.sort_by_key(|(event, _)| event.step);
    // Replay the counts the events leave, so that none takes more robots than are there.
    let (mut active, mut present, mut removed) = (context.robots, context.robots, 0usize);
    for (idx, (event, base)) in events.iter().enumerate() {
        if let Some((_, earlier)) =
            events[..idx].iter().find(|(e, _)| e.step == event.step && e.kind.key() == event.kind.key())
        {
            return Err(problem(
                with(base, event.kind.key()),
                format!(
                    "two `{}` events at step {} (the other is {}); give one event of each kind a step",
                    event.kind.key(),
                    event.step,
                    super::locate::path_string(earlier)
                ),
            ));
        }
        match event.kind {
            EventKind::Remove { count, .. } | EventKind::Fail { count, .. } if count > active => {
                return Err(problem(
                    with(base, event.kind.key()),
                    format!(
                        "{} {count} robots at step {}, but only {active} are active then; expected at most {active}",
                        event.kind.key(),
                        event.step
                    ),
                ));
            }
            EventKind::Remove { count, .. } => {
                active -= count;
                present -= count;
                removed += count;
            }
            EventKind::Fail { count, .. } => active -= count,
            EventKind::Add { count } => {
                active += count;
                present += count;
            }
            EventKind::Restore if removed == 0 => {
                return Err(problem(
                    with(base, "restore"),
                    format!(
                        "a restore at step {} with no robot removed before it; expected a `remove` event at an earlier step",
                        event.step
                    ),
                ));
            }
            EventKind::Restore => {
                active += removed;
                present += removed;
                removed = 0;
            }
        }
        if present > context.capacity {
            return Err(problem(
                with(base, event.kind.key()),
                format!(
                    "after this event {present} robots would be in the arena, and at most {} fit at random free places \
                     (bodies covering an eighth of it)",
                    context.capacity
                ),
            ));
        }
    }
    Ok(events.into_iter().map(|(event, _)| event).collect())
}

fn resolve_event(file: &EventFile, base: &[Seg], context: &EventContext<'_>) -> Result<Event, Problem> {
    let Some(step) = file.step else {
        return Err(problem(with(base, "step"), "every [[event]] needs `step`, the steps run before it happens"));
    };
    let last = context.total_steps as i64 - 1;
    if last < 1 {
        return Err(problem(with(base, "step"), "a run of one step has no room for an event"));
    }
    let step = int_in(Some(step), 0, 1, last, with(base, "step"), "a step inside the run's schedule")? as u64;
    let given: Vec<&str> = [
        file.remove.map(|_| "remove"),
        file.fail.map(|_| "fail"),
        file.add.map(|_| "add"),
        file.restore.map(|_| "restore"),
    ]
    .into_iter()
    .flatten()
    .collect();
    let what = "every [[event]] gives one of `remove`, `fail`, `add` (a number of robots) and `restore = true`";
    let key = match given.as_slice() {
        [] => return Err(problem(with(base, "step"), what)),
        [one] => *one,
        [first, second, ..] => {
            return Err(problem(
                with(base, key_of(second)),
                format!("this [[event]] gives both `{first}` and `{second}`; {what}, one event a table"),
            ));
        }
    };
    let count = |value: Option<i64>, key: &'static str| -> Result<usize, Problem> {
        Ok(int_in(value, 0, 1, super::defaults::MAX_ROBOTS, with(base, key), "a number of robots")? as usize)
    };
    if key != "remove" && key != "fail" && file.select.is_some() {
        return Err(problem(with(base, "select"), format!("`select` is for `remove` and `fail`, not `{key}`")));
    }
    let kind = match key {
        "remove" => {
            EventKind::Remove { count: count(file.remove, "remove")?, select: select(file, base, context.tasks)? }
        }
        "fail" => EventKind::Fail { count: count(file.fail, "fail")?, select: select(file, base, context.tasks)? },
        "add" => EventKind::Add { count: count(file.add, "add")? },
        _ if file.restore == Some(false) => {
            return Err(problem(with(base, "restore"), "expected `restore = true`; leave the event out otherwise"));
        }
        _ => EventKind::Restore,
    };
    Ok(Event { step, kind })
}

fn key_of(name: &str) -> &'static str {
    match name {
        "remove" => "remove",
        "fail" => "fail",
        "add" => "add",
        _ => "restore",
    }
}

fn select(file: &EventFile, base: &[Seg], tasks: &[Task]) -> Result<Select, Problem> {
    let Some(text) = file.select.as_deref() else { return Ok(Select::Random) };
    let expected = format!(
        "expected \"random\", \"task:NAME\" or \"specialists:NAME\" with NAME one of the tasks {}",
        task_list(tasks)
    );
    let task = |name: &str| -> Result<TaskIdx, Problem> {
        tasks.iter().position(|t| t.name == name).map(|t| TaskIdx(t as u8)).ok_or_else(|| {
            problem(with(base, "select"), format!("unknown task `{name}` in `select = \"{text}\"`; {expected}"))
        })
    };
    match text.split_once(':') {
        None if text == "random" => Ok(Select::Random),
        Some(("task", name)) => Ok(Select::Task(task(name)?)),
        Some(("specialists", name)) => Ok(Select::Specialists(task(name)?)),
        _ => Err(problem(with(base, "select"), format!("unknown selection `{text}`; {expected}"))),
    }
}

/// An event in the file's form.
pub(super) fn event_file(event: &Event, tasks: &[Task]) -> EventFile {
    let select = |s: &Select| match s {
        Select::Random => "random".to_string(),
        Select::Task(t) => format!("task:{}", tasks[t.index()].name),
        Select::Specialists(t) => format!("specialists:{}", tasks[t.index()].name),
    };
    let mut f = EventFile { step: Some(event.step as i64), ..EventFile::default() };
    match &event.kind {
        EventKind::Remove { count, select: s } => {
            f.remove = Some(*count as i64);
            f.select = Some(select(s));
        }
        EventKind::Fail { count, select: s } => {
            f.fail = Some(*count as i64);
            f.select = Some(select(s));
        }
        EventKind::Add { count } => f.add = Some(*count as i64),
        EventKind::Restore => f.restore = Some(true),
    }
    f
}
