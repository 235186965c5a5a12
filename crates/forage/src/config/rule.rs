//! A threshold policy's response rule from a variant's keys: the choice, the task order, the
//! response, the adaptation and the stimulus, with the thresholds' default that depends on
//! them, and every combination that does not fit refused at its key.

use super::defaults::{
    DEFAULT_FORGET, DEFAULT_LEARN, DEFAULT_STEEPNESS, DEFAULT_STIMULUS_GAIN, DEFAULT_STIMULUS_MAX, MAX_STEEPNESS,
    MAX_STIMULUS_GAIN, MAX_STIMULUS_MAX,
};
use super::file::{ResponseName, StimulusName, VariantFile};
use super::locate::{Problem, Seg, problem, with};
use super::range::float_in;
use super::suggest::did_you_mean;
use super::tasks::task_list;
use crate::model::scenario::{
    Adapt, Choice, IDENTITY_ORDER, MAX_TASKS, Response, Rule, Stimulus, Task, ThresholdScheme,
};

/// A threshold policy's response rule and thresholds from the variant's keys (at `base`).
///
/// The thresholds default to `even` (Eq. 5–6), except under `argmax` with other than two
/// tasks, where `even` is undefined: there they default to `random`, uniform on the simplex.
/// A key that only means something with another key's setting (`steepness` without the
/// sigmoid, `task_order` without `cumulative`, …) is refused rather than ignored, at the key.
pub(super) fn resolve_rule(
    file: &VariantFile,
    base: &[Seg],
    tasks: &[Task],
) -> Result<(Rule, ThresholdScheme), Problem> {
    let key = |k| with(base, k);
    let choice = file.choice.unwrap_or(Choice::Argmax);
    let cumulative = choice == Choice::Cumulative;
    // `cumulative` gives a robot one number, not a threshold per task, so the parts of the rule
    // that act on per-task thresholds have nothing to act on.
    let argmax_only = |name: &'static str, setting: &str| {
        Err(problem(
            key(name),
            format!(
                "`{setting}` needs `choice = \"argmax\"`: under `cumulative` a robot holds one number, not a \
                 threshold per task"
            ),
        ))
    };
    let only_with = |present: bool, name: &'static str, setting: &str| {
        if present { Err(problem(key(name), format!("`{name}` applies only with `{setting}`"))) } else { Ok(()) }
    };

    let mut task_order = IDENTITY_ORDER;
    if let Some(order) = &file.task_order {
        only_with(!cumulative, "task_order", "choice = \"cumulative\"")?;
        task_order = resolve_task_order(order, &key("task_order"), tasks)?;
    }

    let response = match file.response.unwrap_or(ResponseName::Deterministic) {
        ResponseName::Sigmoid if cumulative => return argmax_only("response", "response = \"sigmoid\""),
        ResponseName::Sigmoid => Response::Sigmoid {
            steepness: float_in(
                file.steepness,
                DEFAULT_STEEPNESS,
                0.0,
                true,
                MAX_STEEPNESS,
                key("steepness"),
                "a steepness",
            )?,
        },
        ResponseName::Deterministic => {
            only_with(file.steepness.is_some(), "steepness", "response = \"sigmoid\"")?;
            Response::Deterministic
        }
    };

    let adapt = if file.adapt == Some(true) {
        if cumulative {
            return argmax_only("adapt", "adapt = true");
        }
        let rate = |value, default, name| float_in(value, default, 0.0, false, 1.0, key(name), "a threshold step");
        Some(Adapt {
            learn: rate(file.learn, DEFAULT_LEARN, "learn")?,
            forget: rate(file.forget, DEFAULT_FORGET, "forget")?,
        })
    } else {
        only_with(file.learn.is_some(), "learn", "adapt = true")?;
        only_with(file.forget.is_some(), "forget", "adapt = true")?;
        None
    };

    let stimulus = match file.stimulus.unwrap_or(StimulusName::Demand) {
        StimulusName::Deficit if cumulative => return argmax_only("stimulus", "stimulus = \"deficit\""),
        StimulusName::Deficit => Stimulus::Deficit {
            gain: float_in(
                file.stimulus_gain,
                DEFAULT_STIMULUS_GAIN,
                0.0,
                true,
                MAX_STIMULUS_GAIN,
                key("stimulus_gain"),
                "a stimulus gain",
            )?,
            max: float_in(
                file.stimulus_max,
                DEFAULT_STIMULUS_MAX,
                0.0,
                true,
                MAX_STIMULUS_MAX,
                key("stimulus_max"),
                "a stimulus ceiling",
            )?,
        },
        StimulusName::Demand => {
            only_with(file.stimulus_gain.is_some(), "stimulus_gain", "stimulus = \"deficit\"")?;
            only_with(file.stimulus_max.is_some(), "stimulus_max", "stimulus = \"deficit\"")?;
            Stimulus::Demand
        }
    };

    let n = tasks.len();
    let thresholds = match (file.thresholds, choice) {
        (None, Choice::Argmax) if n != 2 => ThresholdScheme::Random,
        (None, _) => ThresholdScheme::Even,
        (Some(ThresholdScheme::Even), Choice::Argmax) if n != 2 => {
            return Err(problem(
                key("thresholds"),
                format!(
                    "`thresholds = \"even\"` (Eq. 5–6) is defined for two tasks, and this scenario has {n}; under \
                     `choice = \"argmax\"` use `random` or `equal`, or set `choice = \"cumulative\"` to keep `even`"
                ),
            ));
        }
        (Some(ThresholdScheme::Equal), Choice::Cumulative) => {
            return Err(problem(
                key("thresholds"),
                "`thresholds = \"equal\"` has no meaning under `choice = \"cumulative\"`, where a robot holds one \
                 number; use `even` or `random`",
            ));
        }
        (Some(scheme), _) => scheme,
    };
    Ok((Rule { choice, task_order, response, adapt, stimulus }, thresholds))
}

/// `task_order` (at `path`): every task's name once, as indices in the first N slots; the
/// slots past the tasks keep the identity's, so that the tasks' own order is `IDENTITY_ORDER`.
pub(super) fn resolve_task_order(order: &[String], path: &[Seg], tasks: &[Task]) -> Result<[u8; MAX_TASKS], Problem> {
    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
    let expected = format!("expected each of the scenario's tasks ({}) once", task_list(tasks));
    let mut indices = IDENTITY_ORDER;
    for (slot, name) in order.iter().enumerate() {
        let Some(task) = names.iter().position(|n| n == name) else {
            return Err(problem(
                path.to_vec(),
                format!("no task is named `{name}`; {expected}{}", did_you_mean(name, &names)),
            ));
        };
        if order[..slot].contains(name) {
            return Err(problem(path.to_vec(), format!("`{name}` is listed twice; {expected}")));
        }
        // A known name not yet listed: at most MAX_TASKS of them, so the slot exists; the check
        // keeps that a fact of this function rather than of its callers.
        if slot < MAX_TASKS {
            indices[slot] = task as u8;
        }
    }
    if let Some(missing) = names.iter().find(|n| !order.iter().any(|o| o == *n)) {
        return Err(problem(path.to_vec(), format!("`{missing}` is missing; {expected}")));
    }
    Ok(indices)
}
