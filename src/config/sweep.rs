//! `[sweep]`: checking the table, and expanding every variant into one copy per swept value.

use super::file::{PhaseFile, SweepFile, VariantFile};
use super::locate::{Problem, Seg, problem};
use crate::model::scenario::{Sweep, SweepPoint, SweepValue, Variant};

/// Checks a `[sweep]` table: a key of the right shape, a non-empty list of distinct scalars.
pub(super) fn resolve_sweep(file: &SweepFile) -> Result<Sweep, Problem> {
    let key_path = vec![Seg::Key("sweep"), Seg::Key("key")];
    let Some(key) = &file.key else {
        return Err(problem(
            vec![Seg::Key("sweep")],
            "a [sweep] needs `key`, the variant key to vary (e.g. \"history_length\")",
        ));
    };
    let segments: Vec<&str> = key.split('.').collect();
    let shape_ok = match segments.as_slice() {
        [k] => !k.is_empty() && !matches!(*k, "name" | "policy" | "world" | "robot" | "energy" | "phase"),
        [table, field] => matches!(*table, "world" | "robot" | "energy" | "phase") && !field.is_empty(),
        _ => false,
    };
    if !shape_ok {
        return Err(problem(
            key_path,
            format!(
                "cannot sweep `{key}`: expected a variant key such as `history_length`, `thresholds`, \
                 `robot.vision_period_steps`, `world.pucks` or `phase.red_fraction` (every phase)"
            ),
        ));
    }
    let Some(raw_values) = &file.values else {
        return Err(problem(vec![Seg::Key("sweep")], "a [sweep] needs `values`, a list of the values to run"));
    };
    if raw_values.is_empty() {
        return Err(problem(vec![Seg::Key("sweep"), Seg::Key("values")], "expected at least one value to sweep"));
    }
    let mut values = Vec::with_capacity(raw_values.len());
    for (i, raw) in raw_values.iter().enumerate() {
        let value = match raw {
            toml::Value::Integer(v) => SweepValue::Integer(*v),
            toml::Value::Float(v) => SweepValue::Float(*v),
            toml::Value::Boolean(v) => SweepValue::Bool(*v),
            toml::Value::String(v) => SweepValue::Text(v.clone()),
            other => {
                return Err(problem(
                    vec![Seg::Key("sweep"), Seg::Key("values")],
                    format!("value {} is a {}; expected numbers, booleans or strings", i + 1, other.type_str()),
                ));
            }
        };
        if values.iter().any(|v: &SweepValue| v.to_string() == value.to_string()) {
            return Err(problem(
                vec![Seg::Key("sweep"), Seg::Key("values")],
                format!("the value {value} appears twice"),
            ));
        }
        values.push(value);
    }
    let label = match &file.label {
        Some(label) if label.trim().is_empty() => {
            return Err(problem(vec![Seg::Key("sweep"), Seg::Key("label")], "expected a non-empty label"));
        }
        Some(label) => label.clone(),
        None => segments.last().map_or_else(String::new, |s| s.to_string()),
    };
    Ok(Sweep { key: key.clone(), label, values })
}

pub(super) fn sweep_value_to_toml(value: &SweepValue) -> toml::Value {
    match value {
        SweepValue::Integer(v) => toml::Value::Integer(*v),
        SweepValue::Float(v) => toml::Value::Float(*v),
        SweepValue::Bool(v) => toml::Value::Boolean(*v),
        SweepValue::Text(v) => toml::Value::String(v.clone()),
    }
}

/// The variants that `sweep` makes of variant file `file` (already resolved as `base`).
/// `resolve` turns a swept copy of the file into its variant; its problems are the sweep's.
pub(super) fn expand_sweep(
    sweep: &Sweep,
    file: &VariantFile,
    base: &Variant,
    scenario_phases: &[PhaseFile],
    resolve: impl Fn(&VariantFile) -> Result<Variant, Problem>,
) -> Result<Vec<Variant>, Problem> {
    let mut out = Vec::with_capacity(sweep.values.len());
    for (value_idx, value) in sweep.values.iter().enumerate() {
        let at_value = || vec![Seg::Key("sweep"), Seg::Key("values")];
        let swept = with_swept_value(file, &sweep.key, value, scenario_phases).map_err(|(unknown_key, message)| {
            let path = if unknown_key { vec![Seg::Key("sweep"), Seg::Key("key")] } else { at_value() };
            problem(path, message)
        })?;
        let mut variant = resolve(&swept).map_err(|p| {
            problem(at_value(), format!("with `{}` = {value} in variant \"{}\": {}", sweep.key, base.name, p.message))
        })?;
        variant.name = format!("{} {}={value}", base.name, sweep.label);
        variant.sweep = Some(SweepPoint { base: base.name.clone(), value_idx, value: value.clone() });
        out.push(variant);
    }
    Ok(out)
}

/// `file` with `key` set to `value`, read back through the schema so that the value is checked
/// as if the file had written it. Errors say whether the key itself is unknown.
fn with_swept_value(
    file: &VariantFile,
    key: &str,
    value: &SweepValue,
    scenario_phases: &[PhaseFile],
) -> Result<VariantFile, (bool, String)> {
    let mut table = toml::Table::try_from(file).map_err(|e| (false, e.to_string()))?;
    let value = sweep_value_to_toml(value);
    match key.split_once('.') {
        None => {
            table.insert(key.to_string(), value);
        }
        Some(("phase", field)) => {
            let phases = file.phases.as_deref().unwrap_or(scenario_phases);
            let list: Vec<toml::Value> = phases
                .iter()
                .map(|phase| {
                    let mut t = toml::Table::try_from(phase).unwrap_or_default();
                    t.insert(field.to_string(), value.clone());
                    toml::Value::Table(t)
                })
                .collect();
            table.insert("phase".into(), toml::Value::Array(list));
        }
        Some((section, field)) => {
            let entry = table.entry(section.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(t) = entry {
                t.insert(field.to_string(), value);
            }
        }
    }
    table.try_into::<VariantFile>().map_err(|e| {
        let message = e.message().trim().to_string();
        // The one place that reads serde's words: an unknown key and a value of the wrong type
        // fail alike here, and only the first belongs at `sweep.key`.
        let unknown = message.starts_with("unknown field");
        (unknown, format!("cannot sweep `{key}`: {message}"))
    })
}
