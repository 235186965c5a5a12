//! The fully resolved scenario written back as a file: every key spelled out, so that parsing
//! it gives the same scenario back. Its bytes are hashed for the unit store, so they must only
//! change on purpose: what came after the paper's two tasks and rule (`[[task]]`, `shares`, the
//! response rule's keys) is written only where a scenario leaves them, and a two-task scenario
//! with the paper's rule is written as it always was.

use serde::Serialize;

use super::defaults::default_tasks;
use super::file::{
    EnergyFile, PhaseFile, ResponseName, RobotFile, ScenarioFile, StimulusName, SweepFile, SweepsFile, TaskFile,
    VariantFile, WorldFile,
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

fn variant_file(v: &Variant, tasks: &[Task]) -> VariantFile {
    let mut f = VariantFile {
        name: Some(v.name.clone()),
        history_length: Some(v.history_length as i64),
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

/// The keys of a rule that differ from the paper's, each with the parameters it brings spelled
/// out (`steepness` with the sigmoid, `task_order` with `cumulative`, …).
fn write_rule(f: &mut VariantFile, rule: &Rule, tasks: &[Task]) {
    if rule.choice == Choice::Cumulative {
        f.choice = Some(Choice::Cumulative);
        let order = &rule.task_order[..tasks.len()];
        f.task_order = Some(order.iter().map(|&t| tasks[usize::from(t)].name.clone()).collect());
    }
    if let Response::Sigmoid { steepness } = rule.response {
        f.response = Some(ResponseName::Sigmoid);
        f.steepness = Some(steepness);
    }
    if let Some(Adapt { learn, forget }) = rule.adapt {
        f.adapt = Some(true);
        f.learn = Some(learn);
        f.forget = Some(forget);
    }
    if let Stimulus::Deficit { gain, max } = rule.stimulus {
        f.stimulus = Some(StimulusName::Deficit);
        f.stimulus_gain = Some(gain);
        f.stimulus_max = Some(max);
    }
}

/// The `[[task]]` tables, colours spelled out; none for the paper's red and green.
fn task_files(tasks: &[Task]) -> Option<Vec<TaskFile>> {
    (tasks != default_tasks().as_slice()).then(|| {
        tasks.iter().map(|t| TaskFile { name: Some(t.name.clone()), colour: Some(t.colour.to_string()) }).collect()
    })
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

/// The fully resolved scenario as a file. A swept scenario is written as its base variants,
/// without the keys its sweeps set, and its sweeps: one as `[sweep]`, several as `[[sweep]]`.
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
    let file = ScenarioFile {
        name: Some(scenario.name.clone()),
        description: Some(scenario.description.clone()),
        runs: Some(scenario.runs as i64),
        // Written only when set, so that the files (and hashes) of jobs from run 0 stay as they were.
        first_run: (scenario.first_run != 0).then_some(scenario.first_run as i64),
        seed: Some(scenario.seed as i64),
        tasks: task_files(&scenario.tasks),
        world: Some((&scenario.world).into()),
        robot: Some((&scenario.robot).into()),
        energy: Some((&scenario.energy).into()),
        phases: Some(scenario.phases.iter().map(|p| PhaseFile::of(p, red_green)).collect()),
        sweeps,
        variants: Some(variants),
    };
    // Invariant: every field is a plain TOML value, so serialisation cannot fail.
    toml::to_string(&file).expect("a resolved scenario serialises")
}
