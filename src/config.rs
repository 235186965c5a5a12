//! Scenario files: the serde structs that mirror the TOML format (every key optional, unknown
//! keys refused), their conversion into a validated [`Scenario`], and back into a fully
//! resolved file. Errors name the file, the line and column, and the key, and say what was
//! expected.
//!
//! Pure: text in, `Scenario` or `ScenarioError` out. Reading the file is the caller's job.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::model::scenario::{
    EnergyParams, Phase, PolicySpec, RatioHistory, RatioSwitch, RobotParams, Scenario, Sweep, SweepPoint, SweepValue,
    ThresholdScheme, Variant, VisionClock, Weights, WorldParams,
};
use crate::world::placement;

// ---------------------------------------------------------------------------------------------
// The file format.

/// A scenario file as written. Every field is optional; absent ones take the SPEC's default.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runs: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyFile>,
    #[serde(rename = "phase", skip_serializing_if = "Option::is_none")]
    pub phases: Option<Vec<PhaseFile>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SweepFile>,
    #[serde(rename = "variant", skip_serializing_if = "Option::is_none")]
    pub variants: Option<Vec<VariantFile>>,
}

/// `[sweep]`: one variant key over a list of values, crossed with every variant.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorldFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arena_area_m2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robots: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pucks: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regenerate: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pucks_are_obstacles: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub puck_wall_margin_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub puck_radius_m: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diameter_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_m_per_step: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ir_range_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ir_noise_sd_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grip_distance_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub camera_half_angle_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub camera_range_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vision_period_steps: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vision_clock: Option<VisionClockName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub switch_pause_steps: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub avoid_turn_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_noise_sd_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_noise_sd: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_noise_sd_deg: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnergyFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub move_cost: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grip_cost: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub switch_cost: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub red_fraction: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VariantFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub policy: Option<PolicyName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub history_length: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<ThresholdName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<WeightsName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate_weights: Option<WeightsName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio_switch: Option<RatioSwitchName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio_history: Option<RatioHistoryName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyFile>,
    /// The variant's own demand schedule, replacing the scenario's.
    #[serde(rename = "phase", skip_serializing_if = "Option::is_none")]
    pub phases: Option<Vec<PhaseFile>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PolicyName {
    History1,
    History2,
    Ratio,
    Stochastic,
    Fixed,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ThresholdName {
    Even,
    Random,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WeightsName {
    Uniform,
    Newest,
    Oldest,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RatioSwitchName {
    Proportional,
    Always,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RatioHistoryName {
    Shared,
    Separate,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum VisionClockName {
    Moving,
    Steps,
}

// ---------------------------------------------------------------------------------------------
// Errors.

/// A scenario that cannot be used, and where the problem is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    /// The file's path, or `built-in NAME`.
    pub origin: String,
    /// 1-based line and column, where the problem has a place in the file.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// The dotted key, e.g. `variant[2].history_length`.
    pub key: Option<String>,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let (Some(line), Some(column)) = (self.line, self.column) {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": ")?;
        if let Some(key) = &self.key {
            write!(f, "`{key}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// A key path inside the document.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Seg {
    Key(&'static str),
    Index(usize),
}

type Path = Vec<Seg>;

fn path_string(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{}]", i + 1)),
        }
    }
    out
}

/// A problem found while resolving, before it is placed in the file.
struct Problem {
    path: Path,
    message: String,
}

fn problem(path: Path, message: impl Into<String>) -> Problem {
    Problem { path, message: message.into() }
}

// ---------------------------------------------------------------------------------------------
// Defaults (SPEC §1–§5).

fn default_world() -> WorldParams {
    WorldParams {
        arena_area_m2: 315.0,
        robots: 20,
        pucks: 50,
        regenerate: true,
        pucks_are_obstacles: false,
        puck_wall_margin_m: 0.65,
        puck_radius_m: 0.05,
    }
}

fn default_robot() -> RobotParams {
    RobotParams {
        diameter_m: 0.30,
        speed_m_per_step: 0.25,
        ir_range_m: 0.5,
        ir_noise_sd_m: 0.02,
        grip_distance_m: 0.30,
        camera_half_angle_deg: 30.0,
        camera_range_m: 5.0,
        vision_period_steps: 8,
        vision_clock: VisionClock::Moving,
        switch_pause_steps: 0,
        avoid_turn_deg: 45.0,
        turn_noise_sd_deg: 15.0,
        speed_noise_sd: 0.05,
        heading_noise_sd_deg: 2.0,
    }
}

fn default_energy() -> EnergyParams {
    EnergyParams { move_cost: 1.0, grip_cost: 1.0, switch_cost: 0.0 }
}

/// fig3's schedule: 30 % → 80 % → 50 % red, 1000 steps each.
fn default_phases() -> Vec<Phase> {
    [0.3, 0.8, 0.5].iter().map(|&red_fraction| Phase { steps: 1000, red_fraction }).collect()
}

/// fig3's variants.
fn default_variants() -> Vec<VariantFile> {
    [("History1", PolicyName::History1), ("History2", PolicyName::History2), ("Ratio", PolicyName::Ratio)]
        .into_iter()
        .map(|(name, policy)| VariantFile { name: Some(name.into()), policy: Some(policy), ..VariantFile::default() })
        .collect()
}

const DEFAULT_HISTORY_LENGTH: usize = 20;

/// Limits that keep a scenario within what the simulator's index types and a machine can hold.
const MAX_ROBOTS: i64 = 100_000_000;
const MAX_PUCKS: i64 = 100_000_000;
const MAX_RUNS: i64 = 1_000_000;
const MAX_PHASE_STEPS: i64 = 1_000_000_000;
const MAX_TOTAL_STEPS: u64 = 10_000_000_000;
const MAX_HISTORY_LENGTH: i64 = 100_000;
const MAX_ARENA_AREA_M2: f64 = 1e12;

/// The scenario every key's default describes: fig3.
pub fn defaults() -> Scenario {
    parse("", "defaults").expect("the defaults are a valid scenario")
}

// ---------------------------------------------------------------------------------------------
// Parsing and resolution.

/// Parses and validates a scenario file's text. `origin` names it in error messages.
pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
    let file: ScenarioFile = toml::from_str(text).map_err(|e| {
        let offset = e.span().map(|s| s.start);
        let (line, column) = offset.map(|o| line_column(text, o)).unzip();
        ScenarioError {
            origin: origin.to_string(),
            line,
            column,
            key: offset.and_then(|o| key_at(text, o)),
            message: if toml::de::DeTable::parse(text).is_err() {
                format!("invalid TOML: {}", tidy_toml_message(e.message()))
            } else {
                tidy_toml_message(e.message())
            },
        }
    })?;
    resolve(&file, origin).map_err(|p| {
        let offset = locate(text, &p.path);
        let (line, column) = offset.map(|o| line_column(text, o)).unzip();
        ScenarioError { origin: origin.to_string(), line, column, key: Some(path_string(&p.path)), message: p.message }
    })
}

/// The TOML reader's message in the file's terms rather than Rust's (`i64`, `struct WorldFile`).
fn tidy_toml_message(message: &str) -> String {
    let mut text = message.trim().replace('\n', " ");
    if text.contains(" as i128, expected i64") {
        text = text.replace("invalid type: integer", "the integer").replace(
            " as i128, expected i64",
            " is too large; expected a whole number from -9223372036854775808 to 9223372036854775807",
        );
    }
    text = text.replace("expected i64", "expected a whole number");
    for (rust, file) in [
        ("struct ScenarioFile", "a scenario table"),
        ("struct WorldFile", "a table of world keys ([world])"),
        ("struct RobotFile", "a table of robot keys ([robot])"),
        ("struct EnergyFile", "a table of energy keys ([energy])"),
        ("struct PhaseFile", "a table of phase keys ([[phase]])"),
        ("struct VariantFile", "a table of variant keys ([[variant]])"),
        ("struct SweepFile", "a table of sweep keys ([sweep])"),
    ] {
        text = text.replace(rust, file);
    }
    text
}

/// A number as an error message shows it: exponent notation when very large or small.
fn number_text(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

fn resolve(file: &ScenarioFile, origin: &str) -> Result<Scenario, Problem> {
    let name = match &file.name {
        Some(name) if name.trim().is_empty() => {
            return Err(problem(vec![Seg::Key("name")], "expected a non-empty name"));
        }
        Some(name) => name.clone(),
        None => default_name(origin),
    };
    let runs = int_in(file.runs, 20, 1, MAX_RUNS, vec![Seg::Key("runs")], "a whole number of runs")? as u64;
    let seed = int_in(file.seed, 1, 0, i64::MAX, vec![Seg::Key("seed")], "a seed")? as u64;

    let mut world = default_world();
    let mut robot = default_robot();
    let mut energy = default_energy();
    apply_world(&mut world, file.world.as_ref(), &[Seg::Key("world")])?;
    apply_robot(&mut robot, file.robot.as_ref(), &[Seg::Key("robot")])?;
    apply_energy(&mut energy, file.energy.as_ref(), &[Seg::Key("energy")])?;
    check_fit(&world, &robot, &[], file.world.as_ref(), None)?;

    let phase_files: Vec<PhaseFile> = match &file.phases {
        None => default_phases().iter().map(PhaseFile::from).collect(),
        Some(phases) => phases.clone(),
    };
    let phases = resolve_phases(&phase_files, &[Seg::Key("phase")])?;
    let sweep = file.sweep.as_ref().map(resolve_sweep).transpose()?;

    let variant_files = match &file.variants {
        None => default_variants(),
        Some(v) if v.is_empty() => return Err(problem(vec![Seg::Key("variant")], "expected at least one [[variant]]")),
        Some(v) => v.clone(),
    };
    let context = VariantContext {
        world: &world,
        robot: &robot,
        energy: &energy,
        phases: &phases,
        world_file: file.world.as_ref(),
    };
    let mut variants: Vec<Variant> = Vec::with_capacity(variant_files.len());
    for (idx, vf) in variant_files.iter().enumerate() {
        let base = resolve_variant(vf, idx, &context)?;
        let expanded = match &sweep {
            None => vec![base],
            Some(sweep) => expand_sweep(sweep, vf, idx, &base, &phase_files, &context)?,
        };
        for variant in expanded {
            if variants.iter().any(|v| v.name == variant.name) {
                return Err(problem(
                    vec![Seg::Key("variant"), Seg::Index(idx), Seg::Key("name")],
                    format!("the variant name \"{}\" is used twice; names must be unique", variant.name),
                ));
            }
            variants.push(variant);
        }
    }
    Ok(Scenario {
        name,
        description: file.description.clone().unwrap_or_default(),
        runs,
        seed,
        world,
        robot,
        energy,
        phases,
        sweep,
        variants,
    })
}

/// The scenario-level values a variant starts from.
struct VariantContext<'a> {
    world: &'a WorldParams,
    robot: &'a RobotParams,
    energy: &'a EnergyParams,
    phases: &'a [Phase],
    world_file: Option<&'a WorldFile>,
}

fn resolve_phases(files: &[PhaseFile], prefix: &[Seg]) -> Result<Vec<Phase>, Problem> {
    if files.is_empty() {
        return Err(problem(prefix.to_vec(), "expected at least one [[phase]]"));
    }
    let phases: Vec<Phase> =
        files.iter().enumerate().map(|(i, p)| resolve_phase(p, prefix, i)).collect::<Result<_, _>>()?;
    let total_steps: u64 = phases.iter().map(|p| p.steps).sum();
    if total_steps > MAX_TOTAL_STEPS {
        return Err(problem(
            prefix.to_vec(),
            format!("the phases add up to {total_steps} steps; at most {MAX_TOTAL_STEPS} are allowed"),
        ));
    }
    Ok(phases)
}

/// Checks a `[sweep]` table: a key of the right shape, a non-empty list of distinct scalars.
fn resolve_sweep(file: &SweepFile) -> Result<Sweep, Problem> {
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

fn sweep_value_to_toml(value: &SweepValue) -> toml::Value {
    match value {
        SweepValue::Integer(v) => toml::Value::Integer(*v),
        SweepValue::Float(v) => toml::Value::Float(*v),
        SweepValue::Bool(v) => toml::Value::Boolean(*v),
        SweepValue::Text(v) => toml::Value::String(v.clone()),
    }
}

/// The variants that `sweep` makes of variant file `file` (already resolved as `base`).
fn expand_sweep(
    sweep: &Sweep,
    file: &VariantFile,
    idx: usize,
    base: &Variant,
    scenario_phases: &[PhaseFile],
    context: &VariantContext<'_>,
) -> Result<Vec<Variant>, Problem> {
    let mut out = Vec::with_capacity(sweep.values.len());
    for (value_idx, value) in sweep.values.iter().enumerate() {
        let at_value = || vec![Seg::Key("sweep"), Seg::Key("values")];
        let swept = with_swept_value(file, &sweep.key, value, scenario_phases).map_err(|(unknown_key, message)| {
            let path = if unknown_key { vec![Seg::Key("sweep"), Seg::Key("key")] } else { at_value() };
            problem(path, message)
        })?;
        let mut variant = resolve_variant(&swept, idx, context).map_err(|p| {
            problem(at_value(), format!("with `{}` = {value} in variant \"{}\": {}", sweep.key, base.name, p.message))
        })?;
        variant.name = format!("{} {}={value}", base.name, sweep.label);
        variant.sweep = Some(SweepPoint { base: base.name.clone(), value_idx, value: value.clone() });
        out.push(variant);
    }
    Ok(out)
}

/// `file` with `key` set to `value`. Errors say whether the key itself is unknown.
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
        let message = tidy_toml_message(e.message());
        let unknown = message.contains("unknown field");
        (unknown, format!("cannot sweep `{key}`: {message}"))
    })
}

/// A file's name without directory or extension, as the default scenario name.
fn default_name(origin: &str) -> String {
    let base = origin.rsplit(['/', '\\']).next().unwrap_or(origin);
    let stem = base.strip_suffix(".toml").unwrap_or(base);
    if stem.is_empty() { "scenario".into() } else { stem.into() }
}

fn with(prefix: &[Seg], key: &'static str) -> Path {
    let mut path = prefix.to_vec();
    path.push(Seg::Key(key));
    path
}

fn int_in(value: Option<i64>, default: i64, min: i64, max: i64, path: Path, what: &str) -> Result<i64, Problem> {
    let Some(v) = value else { return Ok(default) };
    if v < min || v > max {
        return Err(problem(path, format!("expected {what} from {min} to {max}, found {v}")));
    }
    Ok(v)
}

/// A finite float in [min, max] (`min_open` makes the lower bound exclusive).
fn float_in(
    value: Option<f64>,
    default: f64,
    min: f64,
    min_open: bool,
    max: f64,
    path: Path,
    what: &str,
) -> Result<f64, Problem> {
    let Some(v) = value else { return Ok(default) };
    let low_ok = if min_open { v > min } else { v >= min };
    if !v.is_finite() || !low_ok || v > max {
        let low = if min_open { format!("greater than {min}") } else { format!("at least {min}") };
        return Err(problem(path, format!("expected {what} {low} and at most {max}, found {}", number_text(v))));
    }
    Ok(v)
}

fn apply_world(world: &mut WorldParams, file: Option<&WorldFile>, prefix: &[Seg]) -> Result<(), Problem> {
    let Some(f) = file else { return Ok(()) };
    let p = |key| with(prefix, key);
    world.arena_area_m2 = float_in(
        f.arena_area_m2,
        world.arena_area_m2,
        0.0,
        true,
        MAX_ARENA_AREA_M2,
        p("arena_area_m2"),
        "an area in m²",
    )?;
    world.robots = int_in(f.robots, world.robots as i64, 1, MAX_ROBOTS, p("robots"), "a number of robots")? as usize;
    world.pucks = int_in(f.pucks, world.pucks as i64, 0, MAX_PUCKS, p("pucks"), "a number of pucks")? as usize;
    world.regenerate = f.regenerate.unwrap_or(world.regenerate);
    world.pucks_are_obstacles = f.pucks_are_obstacles.unwrap_or(world.pucks_are_obstacles);
    world.puck_wall_margin_m = float_in(
        f.puck_wall_margin_m,
        world.puck_wall_margin_m,
        0.0,
        false,
        1e6,
        p("puck_wall_margin_m"),
        "a margin in m",
    )?;
    world.puck_radius_m =
        float_in(f.puck_radius_m, world.puck_radius_m, 0.0, false, 10.0, p("puck_radius_m"), "a radius in m")?;
    Ok(())
}

fn apply_robot(robot: &mut RobotParams, file: Option<&RobotFile>, prefix: &[Seg]) -> Result<(), Problem> {
    let Some(f) = file else { return Ok(()) };
    let p = |key| with(prefix, key);
    robot.diameter_m = float_in(f.diameter_m, robot.diameter_m, 0.0, true, 100.0, p("diameter_m"), "a diameter in m")?;
    robot.speed_m_per_step = float_in(
        f.speed_m_per_step,
        robot.speed_m_per_step,
        0.0,
        true,
        100.0,
        p("speed_m_per_step"),
        "a speed in m per step",
    )?;
    robot.ir_range_m = float_in(f.ir_range_m, robot.ir_range_m, 0.0, false, 100.0, p("ir_range_m"), "a range in m")?;
    robot.ir_noise_sd_m = float_in(
        f.ir_noise_sd_m,
        robot.ir_noise_sd_m,
        0.0,
        false,
        100.0,
        p("ir_noise_sd_m"),
        "a standard deviation in m",
    )?;
    robot.grip_distance_m =
        float_in(f.grip_distance_m, robot.grip_distance_m, 0.0, true, 100.0, p("grip_distance_m"), "a distance in m")?;
    robot.camera_half_angle_deg = float_in(
        f.camera_half_angle_deg,
        robot.camera_half_angle_deg,
        0.0,
        true,
        180.0,
        p("camera_half_angle_deg"),
        "a half-angle in degrees",
    )?;
    robot.camera_range_m =
        float_in(f.camera_range_m, robot.camera_range_m, 0.0, true, 1000.0, p("camera_range_m"), "a range in m")?;
    robot.vision_period_steps = int_in(
        f.vision_period_steps,
        robot.vision_period_steps.into(),
        1,
        1_000_000,
        p("vision_period_steps"),
        "a period in steps",
    )? as u32;
    if let Some(clock) = f.vision_clock {
        robot.vision_clock = match clock {
            VisionClockName::Moving => VisionClock::Moving,
            VisionClockName::Steps => VisionClock::Steps,
        };
    }
    robot.switch_pause_steps = int_in(
        f.switch_pause_steps,
        robot.switch_pause_steps.into(),
        0,
        1_000_000_000,
        p("switch_pause_steps"),
        "a pause in steps",
    )? as u32;
    robot.avoid_turn_deg = float_in(
        f.avoid_turn_deg,
        robot.avoid_turn_deg,
        0.0,
        false,
        360.0,
        p("avoid_turn_deg"),
        "an angle in degrees",
    )?;
    robot.turn_noise_sd_deg = float_in(
        f.turn_noise_sd_deg,
        robot.turn_noise_sd_deg,
        0.0,
        false,
        360.0,
        p("turn_noise_sd_deg"),
        "a standard deviation in degrees",
    )?;
    robot.speed_noise_sd = float_in(
        f.speed_noise_sd,
        robot.speed_noise_sd,
        0.0,
        false,
        1.0,
        p("speed_noise_sd"),
        "a relative standard deviation",
    )?;
    robot.heading_noise_sd_deg = float_in(
        f.heading_noise_sd_deg,
        robot.heading_noise_sd_deg,
        0.0,
        false,
        360.0,
        p("heading_noise_sd_deg"),
        "a standard deviation in degrees",
    )?;
    Ok(())
}

fn apply_energy(energy: &mut EnergyParams, file: Option<&EnergyFile>, prefix: &[Seg]) -> Result<(), Problem> {
    let Some(f) = file else { return Ok(()) };
    let p = |key| with(prefix, key);
    energy.move_cost = float_in(f.move_cost, energy.move_cost, 0.0, false, 1e9, p("move_cost"), "a cost")?;
    energy.grip_cost = float_in(f.grip_cost, energy.grip_cost, 0.0, false, 1e9, p("grip_cost"), "a cost")?;
    energy.switch_cost = float_in(f.switch_cost, energy.switch_cost, 0.0, false, 1e9, p("switch_cost"), "a cost")?;
    Ok(())
}

/// The robots must fit in the arena and the puck zone must exist. The problem is placed at the
/// key the file wrote that most likely caused it.
fn check_fit(
    world: &WorldParams,
    robot: &RobotParams,
    prefix: &[Seg],
    world_file: Option<&WorldFile>,
    scenario_world_file: Option<&WorldFile>,
) -> Result<(), Problem> {
    let wrote = |f: Option<&WorldFile>, get: fn(&WorldFile) -> bool| f.is_some_and(get);
    let place = |key: &'static str, get: fn(&WorldFile) -> bool| -> Path {
        if wrote(world_file, get) {
            with(&[prefix, &[Seg::Key("world")]].concat(), key)
        } else if wrote(scenario_world_file, get) {
            vec![Seg::Key("world"), Seg::Key(key)]
        } else {
            with(&[prefix, &[Seg::Key("world")]].concat(), key)
        }
    };
    let radius = world.arena_radius_m();
    let r = robot.radius_m();
    let centre_limit = radius - r;
    if centre_limit <= 0.0 {
        return Err(problem(
            place("arena_area_m2", |f| f.arena_area_m2.is_some()),
            format!(
                "an arena of {} m² (radius {radius:.3} m) cannot hold a robot of diameter {} m",
                world.arena_area_m2, robot.diameter_m
            ),
        ));
    }
    // A crowd covering well under the lattice's density always fits; only count near the limit.
    let loose = (world.robots as f64) * (2.0 * r) * (2.0 * r) <= 0.5 * centre_limit * centre_limit;
    if !loose {
        let capacity = placement::robot_capacity(centre_limit, r);
        if world.robots > capacity {
            return Err(problem(
                place("robots", |f| f.robots.is_some()),
                format!(
                    "{} robots of diameter {} m do not fit in an arena of {} m²; at most {capacity} fit",
                    world.robots, robot.diameter_m, world.arena_area_m2
                ),
            ));
        }
    }
    if world.puck_wall_margin_m >= radius {
        return Err(problem(
            place("puck_wall_margin_m", |f| f.puck_wall_margin_m.is_some()),
            format!("expected a margin below the arena radius ({radius:.3} m), found {}", world.puck_wall_margin_m),
        ));
    }
    Ok(())
}

fn resolve_phase(file: &PhaseFile, prefix: &[Seg], idx: usize) -> Result<Phase, Problem> {
    let mut base = prefix.to_vec();
    base.push(Seg::Index(idx));
    let Some(steps) = file.steps else {
        return Err(problem(with(&base, "steps"), "every [[phase]] needs `steps`, a whole number of steps"));
    };
    let Some(red_fraction) = file.red_fraction else {
        return Err(problem(with(&base, "red_fraction"), "every [[phase]] needs `red_fraction`, a number from 0 to 1"));
    };
    let steps = int_in(Some(steps), 0, 1, MAX_PHASE_STEPS, with(&base, "steps"), "a number of steps")? as u64;
    let red_fraction = float_in(Some(red_fraction), 0.0, 0.0, false, 1.0, with(&base, "red_fraction"), "a fraction")?;
    Ok(Phase { steps, red_fraction })
}

impl From<&Phase> for PhaseFile {
    fn from(p: &Phase) -> PhaseFile {
        PhaseFile { steps: Some(p.steps as i64), red_fraction: Some(p.red_fraction) }
    }
}

fn resolve_variant(file: &VariantFile, idx: usize, context: &VariantContext<'_>) -> Result<Variant, Problem> {
    let base = vec![Seg::Key("variant"), Seg::Index(idx)];
    let policy_name = file.policy.unwrap_or(PolicyName::History1);
    let key = |k| with(&base, k);
    let reject_unless = |present: bool, applies: bool, name: &'static str, for_what: &str| {
        if present && !applies {
            Err(problem(
                key(name),
                format!(
                    "`{name}` applies only to {for_what}; this variant's policy is \"{}\"",
                    policy_key(policy_name)
                ),
            ))
        } else {
            Ok(())
        }
    };
    let threshold_policy = matches!(policy_name, PolicyName::History1 | PolicyName::History2);
    reject_unless(file.thresholds.is_some(), threshold_policy, "thresholds", "policies history1 and history2")?;
    reject_unless(file.weights.is_some(), threshold_policy, "weights", "policies history1 and history2")?;
    reject_unless(
        file.estimate_weights.is_some(),
        policy_name == PolicyName::History2,
        "estimate_weights",
        "policy history2",
    )?;
    reject_unless(file.ratio_switch.is_some(), policy_name == PolicyName::Ratio, "ratio_switch", "policy ratio")?;
    reject_unless(file.ratio_history.is_some(), policy_name == PolicyName::Ratio, "ratio_history", "policy ratio")?;

    let weights = weights_of(file.weights);
    let policy = match policy_name {
        PolicyName::History1 => PolicySpec::History1 { weights },
        PolicyName::History2 => PolicySpec::History2 { weights, estimate_weights: weights_of(file.estimate_weights) },
        PolicyName::Ratio => PolicySpec::Ratio {
            switch: match file.ratio_switch.unwrap_or(RatioSwitchName::Proportional) {
                RatioSwitchName::Proportional => RatioSwitch::Proportional,
                RatioSwitchName::Always => RatioSwitch::Always,
            },
            history: match file.ratio_history.unwrap_or(RatioHistoryName::Shared) {
                RatioHistoryName::Shared => RatioHistory::Shared,
                RatioHistoryName::Separate => RatioHistory::Separate,
            },
        },
        PolicyName::Stochastic => PolicySpec::Stochastic,
        PolicyName::Fixed => PolicySpec::Fixed,
    };
    let name = match &file.name {
        Some(n) if n.trim().is_empty() => return Err(problem(key("name"), "expected a non-empty variant name")),
        Some(n) => n.clone(),
        None => policy_key(policy_name).to_string(),
    };
    let history_length = int_in(
        file.history_length,
        DEFAULT_HISTORY_LENGTH as i64,
        1,
        MAX_HISTORY_LENGTH,
        key("history_length"),
        "a history length",
    )? as usize;
    let thresholds = match file.thresholds.unwrap_or(ThresholdName::Even) {
        ThresholdName::Even => ThresholdScheme::Even,
        ThresholdName::Random => ThresholdScheme::Random,
    };

    let mut v_world = context.world.clone();
    let mut v_robot = context.robot.clone();
    let mut v_energy = context.energy.clone();
    apply_world(&mut v_world, file.world.as_ref(), &with(&base, "world"))?;
    apply_robot(&mut v_robot, file.robot.as_ref(), &with(&base, "robot"))?;
    apply_energy(&mut v_energy, file.energy.as_ref(), &with(&base, "energy"))?;
    check_fit(&v_world, &v_robot, &base, file.world.as_ref(), context.world_file)?;
    let phases = match &file.phases {
        None => context.phases.to_vec(),
        Some(files) => resolve_phases(files, &with(&base, "phase"))?,
    };
    Ok(Variant {
        name,
        policy,
        history_length,
        thresholds,
        world: v_world,
        robot: v_robot,
        energy: v_energy,
        phases,
        overridden: overridden_keys(file),
        sweep: None,
    })
}

fn weights_of(name: Option<WeightsName>) -> Weights {
    match name.unwrap_or(WeightsName::Uniform) {
        WeightsName::Uniform => Weights::Uniform,
        WeightsName::Newest => Weights::Newest,
        WeightsName::Oldest => Weights::Oldest,
    }
}

fn policy_key(name: PolicyName) -> &'static str {
    match name {
        PolicyName::History1 => "history1",
        PolicyName::History2 => "history2",
        PolicyName::Ratio => "ratio",
        PolicyName::Stochastic => "stochastic",
        PolicyName::Fixed => "fixed",
    }
}

/// The `table.key` names a variant file sets under `[variant.world]`, `[variant.robot]` and
/// `[variant.energy]`.
fn overridden_keys(file: &VariantFile) -> Vec<String> {
    let mut keys = Vec::new();
    let mut add = |table: &str, value: Option<toml::Table>| {
        for key in value.into_iter().flat_map(|t| t.into_iter().map(|(k, _)| k)) {
            keys.push(format!("{table}.{key}"));
        }
    };
    add("world", file.world.as_ref().and_then(|w| toml::Table::try_from(w).ok()));
    add("robot", file.robot.as_ref().and_then(|r| toml::Table::try_from(r).ok()));
    add("energy", file.energy.as_ref().and_then(|e| toml::Table::try_from(e).ok()));
    keys
}

// ---------------------------------------------------------------------------------------------
// Finding keys in the text.

/// The dotted path of the innermost key whose span holds byte `offset`, e.g. `world.robotz`.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut path = String::new();
    let mut table = doc.get_ref();
    'descend: loop {
        for (key, value) in table.iter() {
            let key_span = key.span();
            let value_span = value.span();
            let holds = |s: &std::ops::Range<usize>| s.start <= offset && offset < s.end.max(s.start + 1);
            if holds(&key_span) || holds(&value_span) || within_table(value.get_ref(), offset) {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(key.get_ref());
                match value.get_ref() {
                    toml::de::DeValue::Table(t) => {
                        table = t;
                        continue 'descend;
                    }
                    toml::de::DeValue::Array(items) => {
                        for (i, item) in items.iter().enumerate() {
                            if let toml::de::DeValue::Table(t) = item.get_ref() {
                                if holds(&item.span()) || within_table(item.get_ref(), offset) {
                                    path.push_str(&format!("[{}]", i + 1));
                                    table = t;
                                    continue 'descend;
                                }
                            }
                        }
                        return Some(path);
                    }
                    _ => return Some(path),
                }
            }
        }
        return if path.is_empty() { None } else { Some(path) };
    }
}

/// Whether any key or value inside `value` (a table) spans `offset`.
fn within_table(value: &toml::de::DeValue<'_>, offset: usize) -> bool {
    match value {
        toml::de::DeValue::Table(t) => t.iter().any(|(k, v)| {
            let (ks, vs) = (k.span(), v.span());
            (ks.start <= offset && offset < ks.end)
                || (vs.start <= offset && offset < vs.end)
                || within_table(v.get_ref(), offset)
        }),
        toml::de::DeValue::Array(items) => items.iter().any(|i| within_table(i.get_ref(), offset)),
        _ => false,
    }
}

/// The byte offset of the key at `path` in the text (or of the nearest enclosing one it has).
fn locate(text: &str, path: &[Seg]) -> Option<usize> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut found = None;
    let mut table = doc.get_ref();
    let mut segs = path.iter().peekable();
    while let Some(seg) = segs.next() {
        let Seg::Key(name) = seg else { return found };
        let Some((key, value)) = table.iter().find(|(k, _)| k.get_ref() == name) else { return found };
        found = Some(key.span().start);
        match value.get_ref() {
            toml::de::DeValue::Table(t) => table = t,
            toml::de::DeValue::Array(items) => {
                let Some(Seg::Index(i)) = segs.next() else { return found };
                let item = items.get(*i)?;
                found = Some(item.span().start);
                match item.get_ref() {
                    toml::de::DeValue::Table(t) => table = t,
                    _ => return found,
                }
            }
            _ => return found,
        }
    }
    found
}

// ---------------------------------------------------------------------------------------------
// Writing a resolved scenario back.

impl From<&WorldParams> for WorldFile {
    fn from(w: &WorldParams) -> WorldFile {
        WorldFile {
            arena_area_m2: Some(w.arena_area_m2),
            robots: Some(w.robots as i64),
            pucks: Some(w.pucks as i64),
            regenerate: Some(w.regenerate),
            pucks_are_obstacles: Some(w.pucks_are_obstacles),
            puck_wall_margin_m: Some(w.puck_wall_margin_m),
            puck_radius_m: Some(w.puck_radius_m),
        }
    }
}

impl From<&RobotParams> for RobotFile {
    fn from(r: &RobotParams) -> RobotFile {
        RobotFile {
            diameter_m: Some(r.diameter_m),
            speed_m_per_step: Some(r.speed_m_per_step),
            ir_range_m: Some(r.ir_range_m),
            ir_noise_sd_m: Some(r.ir_noise_sd_m),
            grip_distance_m: Some(r.grip_distance_m),
            camera_half_angle_deg: Some(r.camera_half_angle_deg),
            camera_range_m: Some(r.camera_range_m),
            vision_period_steps: Some(r.vision_period_steps.into()),
            vision_clock: Some(match r.vision_clock {
                VisionClock::Moving => VisionClockName::Moving,
                VisionClock::Steps => VisionClockName::Steps,
            }),
            switch_pause_steps: Some(r.switch_pause_steps.into()),
            avoid_turn_deg: Some(r.avoid_turn_deg),
            turn_noise_sd_deg: Some(r.turn_noise_sd_deg),
            speed_noise_sd: Some(r.speed_noise_sd),
            heading_noise_sd_deg: Some(r.heading_noise_sd_deg),
        }
    }
}

impl From<&EnergyParams> for EnergyFile {
    fn from(e: &EnergyParams) -> EnergyFile {
        EnergyFile { move_cost: Some(e.move_cost), grip_cost: Some(e.grip_cost), switch_cost: Some(e.switch_cost) }
    }
}

fn weights_name(w: Weights) -> WeightsName {
    match w {
        Weights::Uniform => WeightsName::Uniform,
        Weights::Newest => WeightsName::Newest,
        Weights::Oldest => WeightsName::Oldest,
    }
}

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
    match v.policy {
        PolicySpec::History1 { weights } => {
            f.policy = Some(PolicyName::History1);
            f.weights = Some(weights_name(weights));
        }
        PolicySpec::History2 { weights, estimate_weights } => {
            f.policy = Some(PolicyName::History2);
            f.weights = Some(weights_name(weights));
            f.estimate_weights = Some(weights_name(estimate_weights));
        }
        PolicySpec::Ratio { switch, history } => {
            f.policy = Some(PolicyName::Ratio);
            f.ratio_switch = Some(match switch {
                RatioSwitch::Proportional => RatioSwitchName::Proportional,
                RatioSwitch::Always => RatioSwitchName::Always,
            });
            f.ratio_history = Some(match history {
                RatioHistory::Shared => RatioHistoryName::Shared,
                RatioHistory::Separate => RatioHistoryName::Separate,
            });
        }
        PolicySpec::Stochastic => f.policy = Some(PolicyName::Stochastic),
        PolicySpec::Fixed => f.policy = Some(PolicyName::Fixed),
    }
    if v.policy.uses_thresholds() {
        f.thresholds = Some(match v.thresholds {
            ThresholdScheme::Even => ThresholdName::Even,
            ThresholdScheme::Random => ThresholdName::Random,
        });
    }
    f.world = only_overridden(WorldFile::from(&v.world), "world", &v.overridden);
    f.robot = only_overridden(RobotFile::from(&v.robot), "robot", &v.overridden);
    f.energy = only_overridden(EnergyFile::from(&v.energy), "energy", &v.overridden);
    f
}

/// The fully resolved scenario as a file: every key spelled out, so that parsing it gives the
/// same scenario back. A swept scenario is written as its base variants and its `[sweep]`.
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

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> ScenarioError {
        parse(text, "test.toml").expect_err("this scenario should be refused")
    }

    #[test]
    fn an_empty_file_is_fig3() {
        let s = parse("", "x.toml").unwrap();
        assert_eq!(s.name, "x");
        assert_eq!(s.runs, 20);
        assert_eq!(s.world.robots, 20);
        assert_eq!(s.world.pucks, 50);
        assert_eq!(s.phases.len(), 3);
        assert_eq!(s.total_steps(), 3000);
        let names: Vec<&str> = s.variants.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["History1", "History2", "Ratio"]);
        assert!((s.world.arena_radius_m() - 10.0134).abs() < 1e-4);
    }

    #[test]
    fn resolved_file_round_trips() {
        let text = r#"
            name = "rt"
            runs = 3
            [world]
            robots = 30
            [[phase]]
            steps = 10
            red_fraction = 0.25
            [[variant]]
            name = "H2"
            policy = "history2"
            estimate_weights = "oldest"
            [variant.robot]
            camera_half_angle_deg = 10.0
            [[variant]]
            name = "R"
            policy = "ratio"
            ratio_switch = "always"
        "#;
        let first = parse(text, "rt.toml").unwrap();
        let written = to_toml(&first);
        let second = parse(&written, "rt.toml").unwrap();
        assert_eq!(first, second, "resolved file:\n{written}");
        assert_eq!(second.variants[0].robot.camera_half_angle_deg, 10.0);
        assert_eq!(second.variants[1].robot.camera_half_angle_deg, 30.0);
    }

    #[test]
    fn a_sweep_crosses_every_variant_with_every_value() {
        let text = r#"
            [sweep]
            key = "history_length"
            label = "L"
            values = [5, 10]
            [[variant]]
            name = "History1"
            [[variant]]
            name = "History2"
            policy = "history2"
        "#;
        let s = parse(text, "sweep.toml").unwrap();
        let names: Vec<&str> = s.variants.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["History1 L=5", "History1 L=10", "History2 L=5", "History2 L=10"]);
        assert_eq!(s.variants[1].history_length, 10);
        assert_eq!(s.variants[3].sweep.as_ref().unwrap().base, "History2");
        let again = parse(&to_toml(&s), "sweep.toml").unwrap();
        assert_eq!(s, again, "{}", to_toml(&s));
    }

    #[test]
    fn sweeps_reach_robot_world_and_phase_keys() {
        let check = |key: &str, values: &str, probe: &dyn Fn(&Variant) -> f64, want: &[f64]| {
            let text = format!("[sweep]\nkey = \"{key}\"\nvalues = {values}\n[[variant]]\nname = \"H\"\n");
            let s = parse(&text, "t").unwrap_or_else(|e| panic!("{e}"));
            let got: Vec<f64> = s.variants.iter().map(probe).collect();
            assert_eq!(got, want, "{key}");
            assert_eq!(parse(&to_toml(&s), "t").unwrap(), s, "{key} round trip");
        };
        check("robot.vision_period_steps", "[2, 3]", &|v| v.robot.vision_period_steps.into(), &[2.0, 3.0]);
        check("world.pucks", "[10, 150]", &|v| v.world.pucks as f64, &[10.0, 150.0]);
        check("phase.red_fraction", "[0.1, 0.9]", &|v| v.phases[2].red_fraction, &[0.1, 0.9]);
        check("robot.camera_half_angle_deg", "[10, 30.0]", &|v| v.robot.camera_half_angle_deg, &[10.0, 30.0]);
    }

    /// (scenario text, expected line, expected key, words the message must contain)
    #[test]
    fn bad_input_is_located() {
        let cases: &[(&str, Option<usize>, &str, &str)] = &[
            ("runs = 5\n[world]\nrobotz = 3\n", Some(3), "world.robotz", "unknown field"),
            ("[world]\nrobots = -5\n", Some(2), "world.robots", "from 1 to"),
            ("[world]\nrobots = \"many\"\n", Some(2), "world.robots", "invalid type"),
            ("[[phase]]\nsteps = 10\nred_fraction = 1.5\n", Some(3), "phase[1].red_fraction", "fraction"),
            ("[[phase]]\nsteps = 10\n", Some(1), "phase[1].red_fraction", "needs `red_fraction`"),
            ("[[variant]]\nname = \"a\"\npolicy = \"nope\"\n", Some(3), "variant[1].policy", "unknown variant"),
            ("[[variant]]\nname = \"a\"\n[[variant]]\nname = \"a\"\n", Some(4), "variant[2].name", "used twice"),
            (
                "[[variant]]\npolicy = \"ratio\"\nthresholds = \"even\"\n",
                Some(3),
                "variant[1].thresholds",
                "applies only",
            ),
            ("[robot]\ncamera_half_angle_deg = 181.0\n", Some(2), "robot.camera_half_angle_deg", "at most 180"),
            ("[world]\narena_area_m2 = 1.0\nrobots = 100\n", Some(3), "world.robots", "do not fit"),
            (
                "[[variant]]\nname = \"big\"\n[variant.world]\nrobots = 100000\n",
                Some(4),
                "variant[1].world.robots",
                "do not fit",
            ),
            ("seed = -1\n", Some(1), "seed", "from 0"),
            ("runs = 0\n", Some(1), "runs", "from 1"),
            ("phase = []\n", Some(1), "phase", "at least one"),
            ("variant = []\n", Some(1), "variant", "at least one"),
            ("[robot]\nvision_period_steps = 0\n", Some(2), "robot.vision_period_steps", "from 1"),
            ("[[variant]]\nhistory_length = 0\n", Some(2), "variant[1].history_length", "from 1"),
            ("[robot]\nir_range_m = nan\n", Some(2), "robot.ir_range_m", "found NaN"),
            ("[robot]\ncamera_range_m = inf\n", Some(2), "robot.camera_range_m", "found inf"),
            ("runs = = 3\n", Some(1), "", "invalid"),
            ("[sweep]\nkey = \"robot.nope\"\nvalues = [1]\n", Some(2), "sweep.key", "unknown field"),
            ("[sweep]\nkey = \"policy\"\nvalues = [\"ratio\"]\n", Some(2), "sweep.key", "cannot sweep"),
            (
                "[sweep]\nkey = \"history_length\"\nvalues = [5, 0]\n",
                Some(3),
                "sweep.values",
                "with `history_length` = 0",
            ),
            ("[sweep]\nkey = \"history_length\"\nvalues = []\n", Some(3), "sweep.values", "at least one"),
            ("[sweep]\nkey = \"history_length\"\nvalues = [5, 5]\n", Some(3), "sweep.values", "twice"),
            ("[sweep]\nvalues = [5]\n", Some(1), "sweep", "needs `key`"),
            (
                "[sweep]\nkey = \"history_length\"\nvalues = [5]\nlabels = \"L\"\n",
                Some(4),
                "sweep.labels",
                "unknown field",
            ),
        ];
        for &(text, line, key, words) in cases {
            let e = err(text);
            assert_eq!(e.line, line, "{text:?} → {e}");
            if !key.is_empty() {
                assert_eq!(e.key.as_deref(), Some(key), "{text:?} → {e}");
            }
            assert!(e.to_string().contains(words), "{text:?} → {e} (want {words:?})");
            assert!(e.to_string().starts_with("test.toml:"), "{e}");
        }
    }
}
