//! The scenario file's schema: serde structs that mirror the TOML format key for key (every key
//! optional, unknown keys refused), and the value readers that word type errors in the file's
//! terms rather than Rust's.

use std::fmt;
use std::sync::LazyLock;

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use crate::model::scenario::{
    Choice, EnergyParams, Phase, PolicySpec, RatioHistory, RatioSwitch, RobotParams, ThresholdScheme, VisionClock,
    Weights, WorldParams,
};

/// A scenario file as written. Every field is optional; absent ones take the model's default (docs/model.md).
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a scenario table")]
pub struct ScenarioFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub runs: Option<i64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub first_run: Option<i64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub seed: Option<i64>,
    /// The tasks in order; `red` and `green` when absent.
    #[serde(rename = "task", skip_serializing_if = "Option::is_none")]
    pub tasks: Option<Vec<TaskFile>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyFile>,
    #[serde(rename = "phase", skip_serializing_if = "Option::is_none")]
    pub phases: Option<Vec<PhaseFile>>,
    #[serde(rename = "sweep", skip_serializing_if = "Option::is_none")]
    pub sweeps: Option<SweepsFile>,
    #[serde(rename = "variant", skip_serializing_if = "Option::is_none")]
    pub variants: Option<Vec<VariantFile>>,
    /// Changes to the swarm during a run (`config::events`).
    #[serde(rename = "event", skip_serializing_if = "Option::is_none")]
    pub events: Option<Vec<EventFile>>,
}

/// The sweeps as the file writes them: one `[sweep]` table, or `[[sweep]]` tables that make a
/// grid. Both forms are kept so that a file is written back in the form it was read in.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum SweepsFile {
    One(SweepFile),
    Many(Vec<SweepFile>),
}

// By hand, because an untagged enum's reader would replace every error inside a sweep table
// with "did not match any variant".
impl<'de> Deserialize<'de> for SweepsFile {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<SweepsFile, D::Error> {
        deserializer.deserialize_any(SweepsVisitor)
    }
}

struct SweepsVisitor;

impl<'de> Visitor<'de> for SweepsVisitor {
    type Value = SweepsFile;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a table of sweep keys ([sweep]) or a list of them ([[sweep]])")
    }

    fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<SweepsFile, A::Error> {
        SweepFile::deserialize(de::value::MapAccessDeserializer::new(map)).map(SweepsFile::One)
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<SweepsFile, A::Error> {
        Vec::<SweepFile>::deserialize(de::value::SeqAccessDeserializer::new(seq)).map(SweepsFile::Many)
    }
}

/// One sweep: a variant key over a list of values, crossed with every variant that has the key.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a table of sweep keys ([sweep])")]
pub struct SweepFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
}

/// One `[[task]]`: a name and, optionally, the colour of its pucks.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a table of task keys ([[task]])")]
pub struct TaskFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `"#rrggbb"`; checked by resolution, so that the message can say what a colour looks like.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub colour: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a table of world keys ([world])")]
pub struct WorldFile {
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub arena_area_m2: Option<f64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub robots: Option<i64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub pucks: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regenerate: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pucks_are_obstacles: Option<bool>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub puck_wall_margin_m: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub puck_radius_m: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a table of robot keys ([robot])")]
pub struct RobotFile {
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub diameter_m: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub speed_m_per_step: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub ir_range_m: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub ir_noise_sd_m: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub grip_distance_m: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub camera_half_angle_deg: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub camera_range_m: Option<f64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub vision_period_steps: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vision_clock: Option<VisionClock>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub switch_pause_steps: Option<i64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub avoid_turn_deg: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub turn_noise_sd_deg: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub speed_noise_sd: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub heading_noise_sd_deg: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a table of energy keys ([energy])")]
pub struct EnergyFile {
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub move_cost: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub grip_cost: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub switch_cost: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a table of phase keys ([[phase]])")]
pub struct PhaseFile {
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub steps: Option<i64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub red_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shares: Option<SharesFile>,
    /// The robot keys a phase may set for its steps (`model::scenario::PhaseRobot`).
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub turn_noise_sd_deg: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub heading_noise_sd_deg: Option<f64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub vision_period_steps: Option<i64>,
}

/// A phase's shares as the file writes them: a list in task order, or a table by task name
/// (absent tasks 0). The table keeps the file's order, so that messages and a copied phase
/// follow the text.
#[derive(Clone, Debug, PartialEq)]
pub enum SharesFile {
    List(Vec<f64>),
    Named(Vec<(String, f64)>),
}

impl Serialize for SharesFile {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            SharesFile::List(shares) => shares.serialize(serializer),
            SharesFile::Named(named) => {
                let mut map = serializer.serialize_map(Some(named.len()))?;
                for (name, share) in named {
                    map.serialize_entry(name, share)?;
                }
                map.end()
            }
        }
    }
}

// By hand, for the same reason as `SweepsFile`'s, and so that each share is read as a number
// in the file's terms.
impl<'de> Deserialize<'de> for SharesFile {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<SharesFile, D::Error> {
        deserializer.deserialize_any(SharesVisitor)
    }
}

struct SharesVisitor;

impl<'de> Visitor<'de> for SharesVisitor {
    type Value = SharesFile;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a list of shares, one per task ([0.5, 0.5]), or a table of them by task name ({ red = 0.5 })")
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<SharesFile, A::Error> {
        let mut shares = Vec::new();
        while let Some(Share(share)) = seq.next_element()? {
            shares.push(share);
        }
        Ok(SharesFile::List(shares))
    }

    fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<SharesFile, A::Error> {
        let mut named = Vec::new();
        while let Some((name, Share(share))) = map.next_entry::<String, Share>()? {
            named.push((name, share));
        }
        Ok(SharesFile::Named(named))
    }
}

/// One share: a number, whole or not.
struct Share(f64);

impl<'de> Deserialize<'de> for Share {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Share, D::Error> {
        deserializer.deserialize_f64(NumberVisitor).map(Share)
    }
}

/// How a threshold policy responds, as the file names it (`response`); the steepness is its
/// own key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ResponseName {
    Deterministic,
    Sigmoid,
}

/// What a threshold policy responds to, as the file names it (`stimulus`); the gain and the
/// maximum are their own keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StimulusName {
    Demand,
    Deficit,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, expecting = "a table of variant keys ([[variant]])")]
pub struct VariantFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The policy the file names. Only its name is read and written: the parameters are the
    /// variant's other keys, so a policy read from a file has its default parameters until
    /// resolution sets them.
    #[serde(
        default,
        deserialize_with = "policy_by_name",
        serialize_with = "policy_name",
        skip_serializing_if = "Option::is_none"
    )]
    pub policy: Option<PolicySpec>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub history_length: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<ThresholdScheme>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<Weights>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate_weights: Option<Weights>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio_switch: Option<RatioSwitch>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio_history: Option<RatioHistory>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub choice: Option<Choice>,
    /// Task names, in the order of their intervals under `cumulative`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task_order: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub response: Option<ResponseName>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub steepness: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adapt: Option<bool>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub learn: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub forget: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stimulus: Option<StimulusName>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub stimulus_gain: Option<f64>,
    #[serde(default, deserialize_with = "number", skip_serializing_if = "Option::is_none")]
    pub stimulus_max: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotFile>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyFile>,
    /// The variant's own demand schedule, replacing the scenario's.
    #[serde(rename = "phase", skip_serializing_if = "Option::is_none")]
    pub phases: Option<Vec<PhaseFile>>,
    /// The variant's own events, replacing the scenario's.
    #[serde(rename = "event", skip_serializing_if = "Option::is_none")]
    pub events: Option<Vec<EventFile>>,
}

// ---------------------------------------------------------------------------------------------
// Policies by name.

/// Every policy with the parameters it has when the variant sets none, in the order error
/// messages list them. The names are the domain's own (`PolicySpec::key`).
pub const POLICIES: [PolicySpec; 5] = [
    PolicySpec::History1 { weights: Weights::Uniform },
    PolicySpec::History2 { weights: Weights::Uniform, estimate_weights: Weights::Uniform },
    PolicySpec::Ratio { switch: RatioSwitch::Proportional, history: RatioHistory::Shared },
    PolicySpec::Stochastic,
    PolicySpec::Fixed,
];

/// The policies that have a variant key, and how messages name them.
#[derive(Clone, Copy)]
pub(super) struct PolicyKey {
    pub(super) has: fn(&PolicySpec) -> bool,
    pub(super) names: &'static str,
}

/// The policies that have variant key `key`; `None` when every policy has it. A variant may
/// not set a key its policy lacks, and a sweep over the key leaves such a variant out.
pub(super) fn policies_with(key: &str) -> Option<PolicyKey> {
    let (has, names): (fn(&PolicySpec) -> bool, _) = match key {
        "history_length" => {
            (|p| !matches!(p, PolicySpec::Stochastic | PolicySpec::Fixed), "policies history1, history2 and ratio")
        }
        "thresholds" | "weights" | "choice" | "task_order" | "response" | "steepness" | "adapt" | "learn"
        | "forget" | "stimulus" | "stimulus_gain" | "stimulus_max" => {
            (PolicySpec::uses_thresholds, "policies history1 and history2")
        }
        "estimate_weights" => (|p| matches!(p, PolicySpec::History2 { .. }), "policy history2"),
        "ratio_switch" | "ratio_history" => (|p| matches!(p, PolicySpec::Ratio { .. }), "policy ratio"),
        _ => return None,
    };
    Some(PolicyKey { has, names })
}

/// The policy names, kept for the life of the program because serde's errors want them so.
static POLICY_NAMES: LazyLock<Vec<&'static str>> = LazyLock::new(|| POLICIES.iter().map(PolicySpec::key).collect());

fn policy_by_name<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<PolicySpec>, D::Error> {
    let name = String::deserialize(deserializer)?;
    match POLICIES.iter().find(|p| p.key() == name) {
        Some(policy) => Ok(Some(*policy)),
        None => Err(de::Error::unknown_variant(&name, &POLICY_NAMES)),
    }
}

// ---------------------------------------------------------------------------------------------
// Names from a fixed list, in the file's terms.

/// What messages call a value of `field`, a key that takes one name from a fixed list, and
/// the names serde expects for it ("one of `even`, `random`, `equal`"); `None` for any other
/// key.
fn named_value(field: &str) -> Option<(&'static str, String)> {
    let (noun, expected) = match field {
        "policy" => ("policy", expected_names_in(&POLICY_NAMES)),
        "thresholds" => ("threshold scheme", expected_names::<ThresholdScheme>()),
        "weights" | "estimate_weights" => ("weighting", expected_names::<Weights>()),
        "ratio_switch" => ("ratio switch", expected_names::<RatioSwitch>()),
        "ratio_history" => ("ratio history", expected_names::<RatioHistory>()),
        "choice" => ("choice", expected_names::<Choice>()),
        "response" => ("response", expected_names::<ResponseName>()),
        "stimulus" => ("stimulus", expected_names::<StimulusName>()),
        "vision_clock" => ("vision clock", expected_names::<VisionClock>()),
        _ => return None,
    };
    Some((noun, expected))
}

/// serde's list of the names an enum takes, from the message it gives for a name it lacks,
/// so that the list is always the type's own.
fn expected_names<T: de::DeserializeOwned>() -> String {
    let unknown = T::deserialize(de::value::StrDeserializer::<de::value::Error>::new("")).err();
    let message = unknown.map(|e| e.to_string()).unwrap_or_default();
    message.split_once(", expected ").map_or_else(String::new, |(_, names)| names.to_string())
}

/// The same list for names serde does not know as an enum's (the policies).
fn expected_names_in(names: &'static [&'static str]) -> String {
    let unknown: de::value::Error = de::Error::unknown_variant("", names);
    unknown.to_string().split_once(", expected ").map_or_else(String::new, |(_, names)| names.to_string())
}

/// serde's message about the value of `field` (the key's last part) in the file's terms. An
/// enum's value is a "variant" to serde, and a variant is an arm of the experiment in forage,
/// so "unknown variant `histroy1`" becomes "unknown policy `histroy1`"; a value of the wrong
/// type for such a key, which the TOML reader words "wanted string or table", says which names
/// the key takes. Any other message is returned as it is.
pub(super) fn in_file_terms(message: &str, field: Option<&str>) -> String {
    let named = field.and_then(named_value);
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        let noun = named.as_ref().map_or("value", |(noun, _)| noun);
        return format!("unknown {noun} `{rest}");
    }
    match named {
        Some((noun, expected)) if message == "wanted string or table" && !expected.is_empty() => {
            format!("invalid type: expected the name of a {noun} in quotes, {expected}")
        }
        _ => message.to_string(),
    }
}

/// The last key of a dotted key path as messages write it: `vision_clock` for
/// `variant[0].robot.vision_clock`.
pub(super) fn last_key(path: &str) -> &str {
    let last = path.rsplit('.').next().unwrap_or(path);
    last.split('[').next().unwrap_or(last)
}

/// Only called for `Some` (the field is skipped when `None`).
fn policy_name<S: Serializer>(policy: &Option<PolicySpec>, serializer: S) -> Result<S::Ok, S::Error> {
    match policy {
        Some(policy) => serializer.serialize_str(policy.key()),
        None => serializer.serialize_none(),
    }
}

// ---------------------------------------------------------------------------------------------
// Numbers in the file's terms.

/// A whole number. Its own reader, so that a type error says "a whole number" and an integer
/// beyond i64 says so with the range, where serde would name `i64` and `i128`.
pub(super) fn whole<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<i64>, D::Error> {
    deserializer.deserialize_i64(WholeVisitor).map(Some)
}

struct WholeVisitor;

impl WholeVisitor {
    fn too_large<E: de::Error>(v: impl fmt::Display) -> E {
        E::custom(format!("the integer `{v}` is too large; expected a whole number from {} to {}", i64::MIN, i64::MAX))
    }
}

impl Visitor<'_> for WholeVisitor {
    type Value = i64;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a whole number")
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<i64, E> {
        Ok(v)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<i64, E> {
        i64::try_from(v).map_err(|_| Self::too_large(v))
    }

    fn visit_i128<E: de::Error>(self, v: i128) -> Result<i64, E> {
        i64::try_from(v).map_err(|_| Self::too_large(v))
    }

    fn visit_u128<E: de::Error>(self, v: u128) -> Result<i64, E> {
        i64::try_from(v).map_err(|_| Self::too_large(v))
    }
}

/// A number, whole or not. Its own reader, so that a type error says "a number", not `f64`.
fn number<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<f64>, D::Error> {
    deserializer.deserialize_f64(NumberVisitor).map(Some)
}

struct NumberVisitor;

impl Visitor<'_> for NumberVisitor {
    type Value = f64;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    // An integer is a number too, as it is to serde's own `f64` reader.
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_i128<E: de::Error>(self, v: i128) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_u128<E: de::Error>(self, v: u128) -> Result<f64, E> {
        Ok(v as f64)
    }
}

// ---------------------------------------------------------------------------------------------
// Domain values in the file's form, every key spelled out.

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
            vision_clock: Some(r.vision_clock),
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

impl PhaseFile {
    /// A phase in the file's form: `red_fraction` when `red_green` (the scenario's tasks are
    /// `red` and `green`) and the shares are exactly that fraction and its complement, as every
    /// file written before tasks could be listed has them; a list of shares otherwise.
    pub fn of(p: &Phase, red_green: bool) -> PhaseFile {
        let steps = Some(p.steps as i64);
        let r = &p.robot;
        let robot = PhaseFile {
            turn_noise_sd_deg: r.turn_noise_sd_deg,
            heading_noise_sd_deg: r.heading_noise_sd_deg,
            vision_period_steps: r.vision_period_steps.map(i64::from),
            ..PhaseFile::default()
        };
        match p.shares.as_slice() {
            &[red, green] if red_green && green == 1.0 - red => PhaseFile { steps, red_fraction: Some(red), ..robot },
            shares => PhaseFile { steps, shares: Some(SharesFile::List(shares.to_vec())), ..robot },
        }
    }
}

/// One `[[event]]` as written: a `step` and exactly one of `remove`, `fail`, `add` and
/// `restore`, with `select` for the first two.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, expecting = "a table of event keys ([[event]])")]
pub struct EventFile {
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub step: Option<i64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub remove: Option<i64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub fail: Option<i64>,
    #[serde(default, deserialize_with = "whole", skip_serializing_if = "Option::is_none")]
    pub add: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restore: Option<bool>,
    /// `"random"`, `"task:NAME"` or `"specialists:NAME"`; checked by resolution, so that the
    /// message can list the tasks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub select: Option<String>,
}
