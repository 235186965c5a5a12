//! Sweeps: checking the `[sweep]` table or `[[sweep]]` tables against the variant keys they
//! name, and expanding every variant into the grid of the sweeps that apply to it.

use super::defaults::{
    DEFAULT_FORGET, DEFAULT_HISTORY_LENGTH, DEFAULT_LEARN, DEFAULT_STEEPNESS, DEFAULT_STIMULUS_GAIN,
    DEFAULT_STIMULUS_MAX, default_energy, default_robot, default_world,
};
use super::file::{
    EnergyFile, PhaseFile, PolicyKey, ResponseName, RobotFile, ScenarioFile, SharesFile, StimulusName, SweepFile,
    SweepsFile, VariantFile, WorldFile, in_file_terms, last_key, policies_with,
};
use super::locate::{Path, Problem, Seg, path_string, problem, with};
use super::suggest::{did_you_mean, suggest_in_message};
use super::tasks::{red_green, task_list};
use crate::model::scenario::{
    Choice, PolicySpec, RatioHistory, RatioSwitch, Sweep, SweepCoord, SweepPoint, SweepValue, Task, ThresholdScheme,
    Variant, Weights,
};

/// A checked sweep and what resolution needs to know about its key.
pub(super) struct Axis {
    pub(super) sweep: Sweep,
    /// The sweep's table: `sweep` for a `[sweep]`, `sweep[i]` for the i-th `[[sweep]]`.
    path: Path,
    /// The policies that have the key; `None` for every policy.
    policies: Option<PolicyKey>,
}

impl Axis {
    fn at(&self, key: &'static str) -> Path {
        with(&self.path, key)
    }

    /// The sweep as messages name it: "the [sweep]", or "[[sweep]] `sweep[I]`" in a grid.
    fn name(&self) -> String {
        sweep_name(&self.path)
    }

    /// Whether a variant of `policy` has the swept key (and so is swept).
    pub(super) fn applies_to(&self, policy: &PolicySpec) -> bool {
        self.policies.is_none_or(|p| (p.has)(policy))
    }

    /// A problem at `key`: "no variant has the key", for a sweep that applies to none.
    pub(super) fn applies_to_none(&self) -> Problem {
        let for_what = self.policies.map_or("", |p| p.names);
        problem(
            self.at("key"),
            format!(
                "no variant has `{}` to sweep: it applies only to {for_what}; add such a variant or remove the sweep",
                self.sweep.key
            ),
        )
    }
}

/// The type of value a variant key takes, as messages name it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Whole,
    Number,
    Bool,
    Name,
}

impl Kind {
    fn of(value: &toml::Value) -> Kind {
        match value {
            toml::Value::Integer(_) => Kind::Whole,
            toml::Value::Float(_) => Kind::Number,
            toml::Value::Boolean(_) => Kind::Bool,
            _ => Kind::Name,
        }
    }

    fn expected(self) -> &'static str {
        match self {
            Kind::Whole => "a whole number",
            Kind::Number => "a number",
            Kind::Bool => "true or false",
            Kind::Name => "a name in quotes",
        }
    }

    fn accepts(self, value: &toml::Value) -> bool {
        match self {
            Kind::Whole => value.is_integer(),
            Kind::Number => value.is_integer() || value.is_float(),
            Kind::Bool => value.is_bool(),
            Kind::Name => value.is_str(),
        }
    }
}

/// Every variant key with a value of the type it takes: the table that a sweep's key is
/// looked up in. Built from a variant file that sets every key, so a key added to the format
/// is sweepable without being listed again here.
fn variant_schema() -> toml::Table {
    let every_key = VariantFile {
        name: None,
        policy: None,
        history_length: Some(DEFAULT_HISTORY_LENGTH as i64),
        thresholds: Some(ThresholdScheme::Even),
        weights: Some(Weights::Uniform),
        estimate_weights: Some(Weights::Uniform),
        ratio_switch: Some(RatioSwitch::Proportional),
        ratio_history: Some(RatioHistory::Shared),
        choice: Some(Choice::Argmax),
        task_order: Some(Vec::new()),
        response: Some(ResponseName::Deterministic),
        steepness: Some(DEFAULT_STEEPNESS),
        adapt: Some(false),
        learn: Some(DEFAULT_LEARN),
        forget: Some(DEFAULT_FORGET),
        stimulus: Some(StimulusName::Demand),
        stimulus_gain: Some(DEFAULT_STIMULUS_GAIN),
        stimulus_max: Some(DEFAULT_STIMULUS_MAX),
        world: Some(WorldFile::from(&default_world())),
        robot: Some(RobotFile::from(&default_robot())),
        energy: Some(EnergyFile::from(&default_energy())),
        phases: Some(vec![PhaseFile {
            steps: Some(1),
            red_fraction: Some(0.5),
            shares: Some(SharesFile::List(vec![0.5, 0.5])),
            turn_noise_sd_deg: Some(0.0),
            heading_noise_sd_deg: Some(0.0),
            vision_period_steps: Some(1),
        }]),
        // Events are tables of their own, not a value a sweep could set.
        events: None,
    };
    // Invariant: a variant file of plain values always converts to a table.
    toml::Table::try_from(&every_key).unwrap_or_default()
}

/// The tables a sweep key may name before its dot.
const TABLES: [&str; 4] = ["world", "robot", "energy", "phase"];

/// The type of value `key` takes, or why it cannot be swept.
fn key_kind(schema: &toml::Table, key: &str) -> Result<Kind, String> {
    let unknown = |field: &str, table: &toml::Table, what: &str| {
        let names: Vec<&str> = table
            .iter()
            .filter(|(k, v)| !TABLES.contains(&k.as_str()) && !v.is_array())
            .map(|(k, _)| k.as_str())
            .collect();
        let listed: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
        format!(
            "cannot sweep `{key}`: unknown field `{field}`, expected one of {}{what}{}",
            listed.join(", "),
            did_you_mean(field, &names)
        )
    };
    let shape = || {
        format!(
            "cannot sweep `{key}`: expected a variant key such as `history_length`, `thresholds`, \
             `robot.vision_period_steps`, `world.pucks` or `phase.red_fraction` (every phase)"
        )
    };
    let value = match key.split('.').collect::<Vec<_>>().as_slice() {
        [k] if k.is_empty() || matches!(*k, "name" | "policy") || TABLES.contains(k) => return Err(shape()),
        [k] => schema.get(*k).ok_or_else(|| unknown(k, schema, " (or `world.X`, `robot.X`, `energy.X`, `phase.X`)"))?,
        [table, field] if TABLES.contains(table) && !field.is_empty() => {
            let inner = match schema.get(*table) {
                Some(toml::Value::Table(t)) => t,
                Some(toml::Value::Array(items)) => items.first().and_then(toml::Value::as_table).ok_or_else(shape)?,
                _ => return Err(shape()),
            };
            inner.get(*field).ok_or_else(|| unknown(field, inner, ""))?
        }
        _ => return Err(shape()),
    };
    if value.is_array() {
        return Err(format!(
            "cannot sweep `{key}`: it takes a list, and a sweep's values are single numbers, booleans or names; \
             write one variant per list instead"
        ));
    }
    Ok(Kind::of(value))
}

/// A sweep at `path` as messages name it: "the [sweep]", or "[[sweep]] `sweep[I]`" in a grid.
fn sweep_name(path: &[Seg]) -> String {
    match path {
        [_] => "the [sweep]".to_string(),
        _ => format!("[[sweep]] `{}`", path_string(path)),
    }
}

/// The file's sweep tables, each with its path: `sweep` for a `[sweep]`, `sweep[i]` for the
/// i-th `[[sweep]]`.
fn sweep_tables(file: Option<&SweepsFile>) -> Vec<(&SweepFile, Path)> {
    match file {
        None => Vec::new(),
        Some(SweepsFile::One(one)) => vec![(one, vec![Seg::Key("sweep")])],
        Some(SweepsFile::Many(many)) => {
            many.iter().enumerate().map(|(i, s)| (s, vec![Seg::Key("sweep"), Seg::Index(i)])).collect()
        }
    }
}

/// Refuses a value that the file's top-level `[world]`, `[robot]` or `[energy]` table sets
/// for a key a sweep varies: the sweep gives every variant each of its values, so that value
/// would be replaced in every variant, unseen. It is refused at its key, as a variant's own
/// value of a swept key is (`expand`). `phase.X` is not refused: every `[[phase]]` must state
/// its steps and its shares, and a sweep over `phase.X` sets X in every phase, as its key says.
pub(super) fn refuse_replaced_top_level(file: &ScenarioFile) -> Result<(), Problem> {
    for (sweep, path) in sweep_tables(file.sweeps.as_ref()) {
        let Some((section, field)) = sweep.key.as_deref().and_then(|key| key.split_once('.')) else { continue };
        let table = match section {
            "world" => file.world.as_ref().and_then(|t| toml::Table::try_from(t).ok()),
            "robot" => file.robot.as_ref().and_then(|t| toml::Table::try_from(t).ok()),
            "energy" => file.energy.as_ref().and_then(|t| toml::Table::try_from(t).ok()),
            _ => None,
        };
        if table.is_some_and(|t| t.contains_key(field)) {
            let key = format!("{section}.{field}");
            return Err(problem(
                vec![Seg::Named(section.to_string()), Seg::Named(field.to_string())],
                format!(
                    "[{section}] sets `{field}`, but {} sweeps `{key}` in every variant, so this value would never \
                     run; remove it here or from the sweep",
                    sweep_name(&path)
                ),
            ));
        }
    }
    Ok(())
}

/// Checks the file's sweeps: each a known key, its values of the key's type and distinct;
/// no key or label twice; `phase.red_fraction` only for the tasks red and green.
pub(super) fn resolve_sweeps(file: Option<&SweepsFile>, tasks: &[Task]) -> Result<Vec<Axis>, Problem> {
    let tables = sweep_tables(file);
    let schema = variant_schema();
    let mut axes: Vec<Axis> = Vec::with_capacity(tables.len());
    for (table, path) in tables {
        let axis = resolve_sweep(table, path, &schema)?;
        if axis.sweep.key == "phase.red_fraction" && !red_green(tasks) {
            return Err(problem(
                axis.at("key"),
                format!(
                    "cannot sweep `phase.red_fraction`: it is for the two default tasks, red and green, and this \
                     scenario's tasks are {}",
                    task_list(tasks)
                ),
            ));
        }
        if let Some(earlier) = axes.iter().find(|a| a.sweep.key == axis.sweep.key) {
            return Err(problem(
                axis.at("key"),
                format!(
                    "`{}` is swept twice, here and at `{}`; sweep a key once, with all its values",
                    axis.sweep.key,
                    path_string(&earlier.path)
                ),
            ));
        }
        if let Some(earlier) = axes.iter().find(|a| a.sweep.label == axis.sweep.label) {
            return Err(problem(
                axis.at("label"),
                format!(
                    "the label \"{}\" is also the label of `{}` (key \"{}\"); labels name the sweeps in variant \
                     names, so they must differ",
                    axis.sweep.label,
                    path_string(&earlier.path),
                    earlier.sweep.key
                ),
            ));
        }
        axes.push(axis);
    }
    Ok(axes)
}

/// Checks one sweep table: a key of the right shape, a non-empty list of distinct scalars of
/// the key's type.
fn resolve_sweep(file: &SweepFile, path: Path, schema: &toml::Table) -> Result<Axis, Problem> {
    let at = |key| with(&path, key);
    let Some(key) = &file.key else {
        return Err(problem(path, "a [sweep] needs `key`, the variant key to vary (e.g. \"history_length\")"));
    };
    let kind = key_kind(schema, key).map_err(|message| problem(at("key"), message))?;
    let Some(raw_values) = &file.values else {
        return Err(problem(path, "a [sweep] needs `values`, a list of the values to run"));
    };
    if raw_values.is_empty() {
        return Err(problem(at("values"), "expected at least one value to sweep"));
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
                    at("values"),
                    format!("value {i} is a {}; expected numbers, booleans or strings", other.type_str()),
                ));
            }
        };
        let over = format!("cannot sweep `{key}` over {raw} (value {i})");
        if !kind.accepts(raw) {
            let found = match raw {
                toml::Value::Integer(_) => "a whole number",
                toml::Value::Float(_) => "a decimal number",
                toml::Value::Boolean(_) => "a boolean",
                _ => "a string",
            };
            return Err(problem(at("values"), format!("{over}: expected {}, found {found}", kind.expected())));
        }
        // A name is checked against the names the key takes, by reading it as a variant would.
        if kind == Kind::Name {
            let mut alone = toml::Table::new();
            set_key(&mut alone, key, raw.clone(), &[]);
            if let Err(e) = alone.try_into::<VariantFile>() {
                let message = suggest_in_message(&in_file_terms(e.message().trim(), Some(last_key(key))));
                return Err(problem(at("values"), format!("{over}: {message}")));
            }
        }
        if values.iter().any(|v: &SweepValue| v.to_string() == value.to_string()) {
            return Err(problem(at("values"), format!("the value {value} appears twice")));
        }
        values.push(value);
    }
    let label = match &file.label {
        Some(label) if label.trim().is_empty() => return Err(problem(at("label"), "expected a non-empty label")),
        Some(label) => label.clone(),
        None => key.rsplit('.').next().unwrap_or(key).to_string(),
    };
    let policies = if key.contains('.') { None } else { policies_with(key) };
    Ok(Axis { sweep: Sweep { key: key.clone(), label, values }, path, policies })
}

pub(super) fn sweep_value_to_toml(value: &SweepValue) -> toml::Value {
    match value {
        SweepValue::Integer(v) => toml::Value::Integer(*v),
        SweepValue::Float(v) => toml::Value::Float(*v),
        SweepValue::Bool(v) => toml::Value::Boolean(*v),
        SweepValue::Text(v) => toml::Value::String(v.clone()),
    }
}

/// The variants that the sweeps make of variant file `file` (the `idx`-th, resolved as `base`):
/// one per combination of the values of the sweeps that apply to it, the first sweep
/// outermost; `base` alone when none applies. `resolve` turns a swept copy of the file into
/// its variant; its problems are the sweep's.
pub(super) fn expand(
    axes: &[Axis],
    file: &VariantFile,
    idx: usize,
    base: Variant,
    scenario_phases: &[PhaseFile],
    resolve: impl Fn(&VariantFile) -> Result<Variant, Problem>,
) -> Result<Vec<Variant>, Problem> {
    let applying: Vec<(usize, &Axis)> = axes.iter().enumerate().filter(|(_, a)| a.applies_to(&base.policy)).collect();
    if applying.is_empty() {
        return Ok(vec![base]);
    }
    // Invariant: a variant file of plain values always converts to a table.
    let table = toml::Table::try_from(file).unwrap_or_default();
    for (_, axis) in &applying {
        if let Some(place) = set_by(&table, &axis.sweep.key, idx) {
            return Err(problem(
                place,
                format!(
                    "variant \"{}\" sets `{key}` itself, and {} sweeps `{key}` in every variant that has it, \
                     which would ignore this value; remove it here or from the sweep",
                    base.name,
                    axis.name(),
                    key = axis.sweep.key,
                ),
            ));
        }
    }
    let build = |coords: &[SweepCoord]| -> Result<Variant, Problem> {
        let mut swept = table.clone();
        for c in coords {
            set_key(&mut swept, &axes[c.sweep].sweep.key, sweep_value_to_toml(&c.value), scenario_phases);
        }
        let settings: Vec<String> =
            coords.iter().map(|c| format!("`{}` = {}", axes[c.sweep].sweep.key, c.value)).collect();
        // Invariant: the last coordinate's sweep is the last that applies.
        let at_values = axes[coords[coords.len() - 1].sweep].at("values");
        let swept: VariantFile = swept.try_into().map_err(|e| {
            problem(at_values.clone(), format!("cannot sweep {}: {}", settings.join(", "), e.message().trim()))
        })?;
        resolve(&swept).map_err(|p| {
            problem(
                at_values.clone(),
                format!("with {} in variant \"{}\": {}", settings.join(", "), base.name, p.message),
            )
        })
    };
    let coord = |sweep: usize, value_idx: usize| SweepCoord {
        sweep,
        value_idx,
        value: axes[sweep].sweep.values[value_idx].clone(),
    };
    // Each value alone first, so that a value that fails by itself is blamed on its own sweep.
    if applying.len() > 1 {
        for &(sweep, axis) in &applying {
            for value_idx in 0..axis.sweep.values.len() {
                build(&[coord(sweep, value_idx)])?;
            }
        }
    }
    let mut out = Vec::new();
    let mut odometer = vec![0usize; applying.len()];
    loop {
        let coords: Vec<SweepCoord> =
            applying.iter().zip(&odometer).map(|(&(sweep, _), &value_idx)| coord(sweep, value_idx)).collect();
        let mut variant = build(&coords)?;
        let labels: String = coords.iter().map(|c| format!(" {}={}", axes[c.sweep].sweep.label, c.value)).collect();
        variant.name = format!("{}{labels}", base.name);
        variant.sweep = Some(SweepPoint { base: base.name.clone(), coords });
        out.push(variant);
        // The last sweep turns fastest, so the first is outermost.
        let mut digit = applying.len();
        loop {
            if digit == 0 {
                return Ok(out);
            }
            digit -= 1;
            odometer[digit] += 1;
            if odometer[digit] < applying[digit].1.sweep.values.len() {
                break;
            }
            odometer[digit] = 0;
        }
    }
}

/// Where variant `idx` (as `table`) sets `key` itself, if it does. Its own `[[variant.phase]]`
/// tables set every phase key.
fn set_by(table: &toml::Table, key: &str, idx: usize) -> Option<Path> {
    let variant = vec![Seg::Key("variant"), Seg::Index(idx)];
    match key.split_once('.') {
        None => table.contains_key(key).then(|| [variant, vec![Seg::Named(key.to_string())]].concat()),
        Some(("phase", _)) => table.contains_key("phase").then(|| with(&variant, "phase")),
        Some((section, field)) => {
            let inner = table.get(section)?.as_table()?;
            inner
                .contains_key(field)
                .then(|| [variant, vec![Seg::Named(section.to_string()), Seg::Named(field.to_string())]].concat())
        }
    }
}

/// Sets `key` to `value` in variant table `table`: `phase.X` in every phase of the variant's
/// schedule (the scenario's, `scenario_phases`, unless an earlier sweep already copied it in).
fn set_key(table: &mut toml::Table, key: &str, value: toml::Value, scenario_phases: &[PhaseFile]) {
    match key.split_once('.') {
        None => {
            table.insert(key.to_string(), value);
        }
        Some(("phase", field)) => {
            let phases = table.entry("phase").or_insert_with(|| {
                let copies =
                    scenario_phases.iter().map(|p| toml::Value::Table(toml::Table::try_from(p).unwrap_or_default()));
                toml::Value::Array(copies.collect())
            });
            if let toml::Value::Array(items) = phases {
                for item in items {
                    if let toml::Value::Table(t) = item {
                        // A swept red fraction says the phase's shares, which it replaces.
                        if field == "red_fraction" {
                            t.remove("shares");
                        }
                        t.insert(field.to_string(), value.clone());
                    }
                }
            }
        }
        Some((section, field)) => {
            let entry = table.entry(section.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(t) = entry {
                t.insert(field.to_string(), value);
            }
        }
    }
}
