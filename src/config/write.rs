//! The fully resolved scenario written back as a file: every key spelled out, so that parsing
//! it gives the same scenario back. Its bytes are hashed for the unit store, so they must only
//! change on purpose.

use serde::Serialize;

use super::file::{EnergyFile, PhaseFile, RobotFile, ScenarioFile, SweepFile, VariantFile, WorldFile};
use super::sweep::sweep_value_to_toml;
use crate::model::scenario::{PolicySpec, Scenario, Variant};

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

fn variant_file(v: &Variant) -> VariantFile {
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
    }
    f.world = only_overridden(WorldFile::from(&v.world), "world", &v.overridden);
    f.robot = only_overridden(RobotFile::from(&v.robot), "robot", &v.overridden);
    f.energy = only_overridden(EnergyFile::from(&v.energy), "energy", &v.overridden);
    f
}

/// The fully resolved scenario as a file. A swept scenario is written as its base variants and its `[sweep]`.
pub fn to_toml(scenario: &Scenario) -> String {
    let mut variants = Vec::new();
    for (idx, v) in scenario.variants.iter().enumerate() {
        let first_of_its_base = match (&v.sweep, idx.checked_sub(1).map(|i| &scenario.variants[i].sweep)) {
            (Some(point), Some(Some(previous))) => previous.base != point.base,
            _ => true,
        };
        if !first_of_its_base {
            continue;
        }
        let mut f = variant_file(v);
        if let Some(point) = &v.sweep {
            // The swept key keeps this value in the file; the sweep replaces it in every copy.
            f.name = Some(point.base.clone());
        }
        if v.phases != scenario.phases {
            f.phases = Some(v.phases.iter().map(PhaseFile::from).collect());
        }
        variants.push(f);
    }
    let file = ScenarioFile {
        name: Some(scenario.name.clone()),
        description: Some(scenario.description.clone()),
        runs: Some(scenario.runs as i64),
        seed: Some(scenario.seed as i64),
        world: Some((&scenario.world).into()),
        robot: Some((&scenario.robot).into()),
        energy: Some((&scenario.energy).into()),
        phases: Some(scenario.phases.iter().map(PhaseFile::from).collect()),
        sweep: scenario.sweep.as_ref().map(|s| SweepFile {
            key: Some(s.key.clone()),
            label: Some(s.label.clone()),
            values: Some(s.values.iter().map(sweep_value_to_toml).collect()),
        }),
        variants: Some(variants),
    };
    // Invariant: every field is a plain TOML value, so serialisation cannot fail.
    toml::to_string(&file).expect("a resolved scenario serialises")
}
