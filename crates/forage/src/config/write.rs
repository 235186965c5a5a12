//! The fully resolved scenario written back as a file: every key in force spelled out, with
//! the value it resolved to, so that parsing it gives the same scenario back. A key is written
//! only where it applies: a variant key for the policies that have it (`history_length` not for
//! `stochastic` and `fixed`), a rule key only with the setting it belongs to (`steepness` with
//! the sigmoid, `task_order` with `cumulative`, …), and a swept key only in its sweep, since each
//! of these would be refused in a file. Its bytes are hashed for the unit store, so they must
//! only change on purpose.

use serde::Serialize;

use super::events::event_file;
use super::file::{
    EnergyFile, PhaseFile, ResponseName, RobotFile, ScenarioFile, StimulusName, SweepFile, SweepsFile, TaskFile,
    VariantFile, WorldFile, policies_with,
};
use super::sweep::sweep_value_to_toml;
use super::tasks::red_green;
use crate::model::scenario::{Adapt, Choice, PolicySpec, Response, Rule, Scenario, Stimulus, Sweep, Task, Variant};

/// Keeps only the keys of `full` that `overridden` lists under `table`.
fn only_overridden<T: Serialize + serde::de::DeserializeOwned>(
    full: T,
    table: &str,
    overridden: &[String],
) -> Option<T> {
    let mut t = toml::Table::try_from(full).ok()?;
    t.retain(|key, _| overridden.iter().any(|o| o.strip_prefix(table).and_then(|r| r.strip_prefix('.')) == Some(key)));
    if t.is_empty() { None } else { t.try_into().ok() }
}

/// `full` without the keys in `keys` that name a key of `table` (`robot.X` for `[robot]`).
fn without_swept<T: Serialize + serde::de::DeserializeOwned>(full: T, table: &str, keys: &[&str]) -> Option<T> {
    let mut t = toml::Table::try_from(full).ok()?;
    t.retain(|key, _| !keys.iter().any(|k| k.strip_prefix(table).and_then(|r| r.strip_prefix('.')) == Some(key)));
    if t.is_empty() { None } else { t.try_into().ok() }
}

fn variant_file(v: &Variant, tasks: &[Task]) -> VariantFile {
    let has = |key| policies_with(key).is_none_or(|p| (p.has)(&v.policy));
    let mut f = VariantFile {
        name: Some(v.name.clone()),
        history_length: has("history_length").then_some(v.history_length as i64),
        ..VariantFile::default()
    };
    f.policy = Some(v.policy);
    match v.policy {
        PolicySpec::History1 { weights } => f.weights = Some(weights),
        PolicySpec::History2 { weights, estimate_weights } => {
            f.weights = Some(weights);
            f.estimate_weights = Some(estimate_weights);
        }
        PolicySpec::Ratio { switch, history } => {
            f.ratio_switch = Some(switch);
            f.ratio_history = Some(history);
        }
        PolicySpec::Stochastic | PolicySpec::Fixed => {}
    }
    if v.policy.uses_thresholds() {
        f.thresholds = Some(v.thresholds);
        write_rule(&mut f, &v.rule, tasks);
    }
    f.world = only_overridden(WorldFile::from(&v.world), "world", &v.overridden);
    f.robot = only_overridden(RobotFile::from(&v.robot), "robot", &v.overridden);
    f.energy = only_overridden(EnergyFile::from(&v.energy), "energy", &v.overridden);
    f
}

/// Every key of a rule: the choice, the response, the adaptation and the stimulus, each with
/// the parameters its setting brings (`task_order` with `cumulative`, `steepness` with the
/// sigmoid, `learn` and `forget` with `adapt = true`, the gain and ceiling with `deficit`);
/// a parameter of another setting would be refused, so it is not written.
fn write_rule(f: &mut VariantFile, rule: &Rule, tasks: &[Task]) {
    f.choice = Some(rule.choice);
    if rule.choice == Choice::Cumulative {
        let order = &rule.task_order[..tasks.len()];
        f.task_order = Some(order.iter().map(|&t| tasks[usize::from(t)].name.clone()).collect());
    }
    match rule.response {
        Response::Deterministic => f.response = Some(ResponseName::Deterministic),
        Response::Sigmoid { steepness } => {
            f.response = Some(ResponseName::Sigmoid);
            f.steepness = Some(steepness);
        }
    }
    f.adapt = Some(rule.adapt.is_some());
    if let Some(Adapt { learn, forget }) = rule.adapt {
        f.learn = Some(learn);
        f.forget = Some(forget);
    }
    match rule.stimulus {
        Stimulus::Demand => f.stimulus = Some(StimulusName::Demand),
        Stimulus::Deficit { gain, max } => {
            f.stimulus = Some(StimulusName::Deficit);
            f.stimulus_gain = Some(gain);
            f.stimulus_max = Some(max);
        }
    }
}

/// The `[[task]]` tables, colours spelled out (the paper's red and green too).
fn task_files(tasks: &[Task]) -> Vec<TaskFile> {
    tasks.iter().map(|t| TaskFile { name: Some(t.name.clone()), colour: Some(t.colour.to_string()) }).collect()
}

/// `file` without the keys that sweeps set (`history_length`, `robot.X`, `phase.X` for its
/// whole schedule, …): a base variant leaves them to its sweeps, as the file that made it did.
fn without_swept_keys(file: VariantFile, keys: &[&str]) -> VariantFile {
    let Ok(mut table) = toml::Table::try_from(&file) else { return file };
    for key in keys {
        match key.split_once('.') {
            None => {
                table.remove(*key);
            }
            Some(("phase", _)) => {
                table.remove("phase");
            }
            Some((section, field)) => {
                if let Some(toml::Value::Table(inner)) = table.get_mut(section) {
                    inner.remove(field);
                    if inner.is_empty() {
                        table.remove(section);
                    }
                }
            }
        }
    }
    table.try_into().unwrap_or(file)
}

fn sweep_file(sweep: &Sweep) -> SweepFile {
    SweepFile {
        key: Some(sweep.key.clone()),
        label: Some(sweep.label.clone()),
        values: Some(sweep.values.iter().map(sweep_value_to_toml).collect()),
    }
}

/// [`to_toml`] under a comment that says what the file is and how to use it: what `forage show`
/// prints, ready to copy into a file and edit.
pub fn annotated_toml(scenario: &Scenario) -> String {
    format!(
        "# forage scenario `{}`, fully resolved: every key is spelled out with the value in force.\n\
         # Run it with `forage run FILE.toml`; delete a key to get its default.\n\n{}",
        scenario.name,
        to_toml(scenario)
    )
}

/// The fully resolved scenario as a file. A swept scenario is written as its base variants,
/// without the keys its sweeps set, and its sweeps: one as `[sweep]`, several as `[[sweep]]`;
/// a swept `world.X`, `robot.X` or `energy.X` is left out of the top-level table too.
pub fn to_toml(scenario: &Scenario) -> String {
    let red_green = red_green(&scenario.tasks);
    let mut variants = Vec::new();
    for (idx, v) in scenario.variants.iter().enumerate() {
        let first_of_its_base = match (&v.sweep, idx.checked_sub(1).map(|i| &scenario.variants[i].sweep)) {
            (Some(point), Some(Some(previous))) => previous.base != point.base,
            _ => true,
        };
        if !first_of_its_base {
            continue;
        }
        let mut f = variant_file(v, &scenario.tasks);
        if v.phases != scenario.phases {
            f.phases = Some(v.phases.iter().map(|p| PhaseFile::of(p, red_green)).collect());
        }
        if v.events != scenario.events {
            f.events = Some(v.events.iter().map(|e| event_file(e, &scenario.tasks)).collect());
        }
        if let Some(point) = &v.sweep {
            f.name = Some(point.base.clone());
            let keys: Vec<&str> = point.coords.iter().map(|c| scenario.sweeps[c.sweep].key.as_str()).collect();
            f = without_swept_keys(f, &keys);
        }
        variants.push(f);
    }
    let sweeps = match scenario.sweeps.as_slice() {
        [] => None,
        [one] => Some(SweepsFile::One(sweep_file(one))),
        many => Some(SweepsFile::Many(many.iter().map(sweep_file).collect())),
    };
    let swept: Vec<&str> = scenario.sweeps.iter().map(|s| s.key.as_str()).collect();
    let file = ScenarioFile {
        name: Some(scenario.name.clone()),
        description: Some(scenario.description.clone()),
        runs: Some(scenario.runs as i64),
        first_run: Some(scenario.first_run as i64),
        seed: Some(scenario.seed as i64),
        tasks: Some(task_files(&scenario.tasks)),
        world: without_swept(WorldFile::from(&scenario.world), "world", &swept),
        robot: without_swept(RobotFile::from(&scenario.robot), "robot", &swept),
        energy: without_swept(EnergyFile::from(&scenario.energy), "energy", &swept),
        phases: Some(scenario.phases.iter().map(|p| PhaseFile::of(p, red_green)).collect()),
        sweeps,
        variants: Some(variants),
        events: (!scenario.events.is_empty())
            .then(|| scenario.events.iter().map(|e| event_file(e, &scenario.tasks)).collect()),
    };
    // Invariant: every field is a plain TOML value, so serialisation cannot fail.
    toml::to_string(&file).expect("a resolved scenario serialises")
}
