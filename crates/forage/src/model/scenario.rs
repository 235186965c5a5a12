//! The validated description of an experiment: the world, the robots, the demand phases and
//! the named variants to compare. A `Scenario` is only built by `config` from a checked file,
//! so its invariants (listed on each type) hold by construction and the simulator never has to
//! check them again.

use std::f64::consts::PI;

/// At most this many tasks. Per-robot and per-step values are fixed arrays of this size, so
/// that a step allocates nothing whatever the number of tasks.
pub const MAX_TASKS: usize = 8;

/// At most this many runs per variant: the bound of the scenario file's `runs` and of every
/// shell's override of it.
pub const MAX_RUNS: u64 = 1_000_000;

/// A task, which is also the colour of the pucks it forages: an index into `Scenario::tasks`.
/// Task 0 and task 1 are `red` and `green` in every scenario that does not list its tasks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TaskIdx(pub u8);

impl TaskIdx {
    pub const RED: TaskIdx = TaskIdx(0);
    pub const GREEN: TaskIdx = TaskIdx(1);

    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A colour for figures and the viewer, as `#rrggbb` writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// `#rrggbb` (case-insensitive); `None` for anything else.
    pub fn parse(text: &str) -> Option<Rgb> {
        let hex = text.strip_prefix('#')?;
        if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        Some(Rgb(byte(0)?, byte(2)?, byte(4)?))
    }
}

impl std::fmt::Display for Rgb {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// One task of a scenario. Invariant: the name is letters, digits, `_` and `-`, unique in its
/// scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    pub name: String,
    pub colour: Rgb,
}

/// The arena and what is in it (docs/model.md §1).
/// Invariants: area > 0; the robots fit (see `config`); 0 ≤ margin < arena radius.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldParams {
    pub arena_area_m2: f64,
    pub robots: usize,
    pub pucks: usize,
    /// A gripped puck reappears, same colour, at a random point of the puck zone.
    pub regenerate: bool,
    /// Pucks have bodies that robots must avoid (all but those of the robot's own task).
    pub pucks_are_obstacles: bool,
    /// Pucks are placed no closer than this to the wall (docs/model.md, "The puck zone and the wall trap").
    pub puck_wall_margin_m: f64,
    /// A puck's radius when pucks are obstacles; pucks are points otherwise.
    pub puck_radius_m: f64,
}

impl WorldParams {
    pub fn arena_radius_m(&self) -> f64 {
        (self.arena_area_m2 / PI).sqrt()
    }

    pub fn puck_zone_radius_m(&self) -> f64 {
        self.arena_radius_m() - self.puck_wall_margin_m
    }
}

/// When a robot's observation clock ticks (docs/model.md §2.9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum VisionClock {
    /// Only steps in which the robot moved forward count (the paper's "every 2 m").
    Moving,
    /// Every time step counts.
    Steps,
}

/// A robot's body, sensors and noise (docs/model.md §2).
/// Invariants: every length, speed and standard deviation is finite and ≥ 0; diameter,
/// speed, camera range and vision period are > 0; the camera half-angle is in (0°, 180°].
#[derive(Clone, Debug, PartialEq)]
pub struct RobotParams {
    pub diameter_m: f64,
    pub speed_m_per_step: f64,
    pub ir_range_m: f64,
    pub ir_noise_sd_m: f64,
    pub grip_distance_m: f64,
    pub camera_half_angle_deg: f64,
    pub camera_range_m: f64,
    pub vision_period_steps: u32,
    pub vision_clock: VisionClock,
    pub switch_pause_steps: u32,
    pub avoid_turn_deg: f64,
    pub turn_noise_sd_deg: f64,
    /// Relative: the speed actually driven is speed × (1 + N(0, sd)).
    pub speed_noise_sd: f64,
    pub heading_noise_sd_deg: f64,
}

impl RobotParams {
    pub fn radius_m(&self) -> f64 {
        self.diameter_m / 2.0
    }

    /// The farthest a robot can travel in one step: the noisy speed is capped at twice the
    /// commanded one (a 20σ event at the default noise), which bounds neighbour searches.
    pub fn max_step_m(&self) -> f64 {
        2.0 * self.speed_m_per_step
    }
}

/// Energy accounting (docs/model.md §6): energy = move × moving steps + grip × grips + switch × switches.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyParams {
    pub move_cost: f64,
    pub grip_cost: f64,
    pub switch_cost: f64,
}

/// One demand phase (docs/model.md §5). Invariants: steps ≥ 1; one share per task of the
/// scenario, each ≥ 0, summing to 1 within 10⁻⁹.
#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
    pub steps: u64,
    pub shares: Vec<f64>,
}

impl Phase {
    /// The share of task 0 (red in a two-task scenario).
    pub fn red_fraction(&self) -> f64 {
        self.shares[0]
    }
}

/// How each robot's response thresholds are set (Eq. 5–6, §4.5; docs/model.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ThresholdScheme {
    /// θ_i,red = (i−1)/(M−1), evenly spaced over the swarm (two tasks, or `cumulative`).
    Even,
    /// Uniform on the simplex, drawn at set-up (for two tasks θ_red uniform in [0, 1]).
    Random,
    /// θ_ij = 1/N for every robot and task.
    Equal,
}

/// How a robot turns its estimates and thresholds into a task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Choice {
    /// The task maximising S_j − θ_j (Eq. 2).
    Argmax,
    /// The task whose interval of the cumulative estimate holds the robot's number u.
    Cumulative,
}

/// Whether the chosen task is taken at once or drawn (`response`, `steepness`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Response {
    /// The paper's rule: the best task is taken.
    Deterministic,
    /// Bonabeau et al.: task j with probability T_j / Σ T, T_j = S_j^n / (S_j^n + θ_j^n).
    Sigmoid { steepness: f64 },
}

/// Adaptive thresholds (Theraulaz et al.): after each decision the held task's threshold falls
/// by `learn`, every other rises by `forget`, each kept in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adapt {
    pub learn: f64,
    pub forget: f64,
}

/// What a threshold policy responds to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stimulus {
    /// The demand estimate S_j itself (the paper).
    Demand,
    /// A per-robot stimulus that grows with the gap between the puck share and the robot share
    /// of each task the robot sees: s_j ← min(max, max(0, s_j + gain·(p̂_j − r̂_j))).
    Deficit { gain: f64, max: f64 },
}

/// The response rule of a threshold policy (History1, History2): the choice, the response, the
/// adaptation and the stimulus. Invariants (checked by `config`): `cumulative` has a
/// deterministic response, no adaptation and the demand stimulus; `task_order` holds each of the
/// scenario's task indices once in its first N slots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule {
    pub choice: Choice,
    /// The order of the tasks' intervals under `cumulative`.
    pub task_order: [u8; MAX_TASKS],
    pub response: Response,
    pub adapt: Option<Adapt>,
    pub stimulus: Stimulus,
}

impl Default for Rule {
    /// The paper's rule: `argmax`, deterministic, fixed thresholds, the demand as stimulus.
    fn default() -> Rule {
        Rule {
            choice: Choice::Argmax,
            task_order: IDENTITY_ORDER,
            response: Response::Deterministic,
            adapt: None,
            stimulus: Stimulus::Demand,
        }
    }
}

/// The tasks in their own order.
pub const IDENTITY_ORDER: [u8; MAX_TASKS] = [0, 1, 2, 3, 4, 5, 6, 7];

/// How the entries of a history are weighted (Fig. 10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Weights {
    Uniform,
    /// 1², 2², …, L² with the newest entry heaviest.
    Newest,
    /// The same reversed: the oldest entry heaviest.
    Oldest,
}

/// When the ratio model switches once its condition holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RatioSwitch {
    /// With probability |p̂ − r̂|.
    Proportional,
    /// Always.
    Always,
}

/// What the ratio model remembers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RatioHistory {
    /// One view history of the last L sightings, pucks and robots together.
    Shared,
    /// Two histories of length L, one of pucks and one of robots.
    Separate,
}

/// A task policy and its parameters (docs/model.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicySpec {
    History1 { weights: Weights },
    History2 { weights: Weights, estimate_weights: Weights },
    Ratio { switch: RatioSwitch, history: RatioHistory },
    Stochastic,
    Fixed,
}

impl PolicySpec {
    /// The name used in scenario files.
    pub fn key(&self) -> &'static str {
        match self {
            PolicySpec::History1 { .. } => "history1",
            PolicySpec::History2 { .. } => "history2",
            PolicySpec::Ratio { .. } => "ratio",
            PolicySpec::Stochastic => "stochastic",
            PolicySpec::Fixed => "fixed",
        }
    }

    /// Whether the policy decides by response thresholds (and so uses `thresholds`).
    pub fn uses_thresholds(&self) -> bool {
        matches!(self, PolicySpec::History1 { .. } | PolicySpec::History2 { .. })
    }
}

/// One named arm of the experiment: a policy and the full parameters it runs with (the
/// scenario's, with the variant's overrides and its sweep value applied).
/// Invariants: history_length ≥ 1; at least one phase.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    pub name: String,
    pub policy: PolicySpec,
    pub history_length: usize,
    pub thresholds: ThresholdScheme,
    /// The response rule; threshold policies use it, the others keep the default.
    pub rule: Rule,
    pub world: WorldParams,
    pub robot: RobotParams,
    pub energy: EnergyParams,
    /// The demand schedule: the scenario's, unless the variant (or its sweep) sets its own.
    pub phases: Vec<Phase>,
    /// Which `[world]`, `[robot]` and `[energy]` keys the variant set itself, so that the
    /// resolved scenario file writes them back as overrides.
    pub overridden: Vec<String>,
    /// Where the variant sits in the scenario's sweeps, if any applies to it.
    pub sweep: Option<SweepPoint>,
}

impl Variant {
    pub fn total_steps(&self) -> u64 {
        total_steps(&self.phases)
    }

    pub fn phase_bounds(&self) -> Vec<(u64, u64)> {
        phase_bounds(&self.phases)
    }

    /// The number of tasks: one share per task in every phase.
    pub fn n_tasks(&self) -> usize {
        self.phases[0].shares.len()
    }
}

/// One value of a sweep: a TOML scalar.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum SweepValue {
    Integer(i64),
    Float(f64),
    Bool(bool),
    Text(String),
}

impl SweepValue {
    /// The value as a number, for plotting against it (text values have none).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            SweepValue::Integer(i) => Some(*i as f64),
            SweepValue::Float(f) => Some(*f),
            SweepValue::Bool(_) | SweepValue::Text(_) => None,
        }
    }
}

impl std::fmt::Display for SweepValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SweepValue::Integer(i) => write!(f, "{i}"),
            SweepValue::Float(x) => write!(f, "{x}"),
            SweepValue::Bool(b) => write!(f, "{b}"),
            SweepValue::Text(t) => f.write_str(t),
        }
    }
}

/// One of a scenario's sweeps: one key of every variant that has it takes each of `values` in
/// turn. The sweeps together make a grid: every variant becomes one variant per combination
/// of the values of the sweeps that apply to it, the first sweep outermost, named
/// `"{variant} {label}={value}"` with one `label=value` per sweep.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sweep {
    /// The key as a variant would write it: `history_length`, `robot.vision_period_steps`,
    /// `world.pucks`, `phase.red_fraction` (every phase), …
    pub key: String,
    pub label: String,
    pub values: Vec<SweepValue>,
}

/// A swept variant's place in the scenario's sweeps.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// The name of the variant before the sweeps.
    pub base: String,
    /// One coordinate for each sweep that applies to the base variant, in the order of
    /// `Scenario::sweeps` (a sweep over a key the variant's policy lacks leaves it out).
    pub coords: Vec<SweepCoord>,
}

impl SweepPoint {
    /// The variant's value of sweep `sweep` (an index into `Scenario::sweeps`), if that sweep
    /// applies to it.
    pub fn value_of(&self, sweep: usize) -> Option<&SweepValue> {
        self.coords.iter().find(|c| c.sweep == sweep).map(|c| &c.value)
    }
}

/// A swept variant's value of one sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCoord {
    /// The sweep, as an index into `Scenario::sweeps`.
    pub sweep: usize,
    /// The value, as an index into that sweep's `values`, and the value itself.
    pub value_idx: usize,
    pub value: SweepValue,
}

/// A whole experiment. Invariants: 2 ≤ tasks ≤ MAX_TASKS, every phase of every variant has one
/// share per task; runs ≥ 1; first_run + runs ≤ i64::MAX; at least one phase
/// and one variant; variant names are unique; sweep keys and labels are unique, and every
/// sweep applies to at least one variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub runs: u64,
    /// The index of the job's first run: the runs are `first_run .. first_run + runs`, so a
    /// single run of a larger job can be run again alone, with its seed.
    pub first_run: u64,
    pub seed: u64,
    /// The tasks, in order (2 to `MAX_TASKS`; `red` and `green` unless the file lists them).
    pub tasks: Vec<Task>,
    pub world: WorldParams,
    pub robot: RobotParams,
    pub energy: EnergyParams,
    /// The scenario's demand schedule; each variant holds the one it runs with.
    pub phases: Vec<Phase>,
    /// The sweeps, outermost first; empty when the scenario has none.
    pub sweeps: Vec<Sweep>,
    pub variants: Vec<Variant>,
}

impl Scenario {
    /// The length of the scenario's schedule (a variant may run its own: `Variant::total_steps`).
    pub fn total_steps(&self) -> u64 {
        total_steps(&self.phases)
    }

    /// The task names, in order.
    pub fn task_names(&self) -> Vec<&str> {
        self.tasks.iter().map(|t| t.name.as_str()).collect()
    }
}

fn total_steps(phases: &[Phase]) -> u64 {
    phases.iter().map(|p| p.steps).sum()
}

/// The first step of each phase, and the first step of the next as its end.
fn phase_bounds(phases: &[Phase]) -> Vec<(u64, u64)> {
    let mut start = 0;
    phases
        .iter()
        .map(|phase| {
            let bounds = (start, start + phase.steps);
            start += phase.steps;
            bounds
        })
        .collect()
}
