//! The validated description of an experiment: the world, the robots, the demand phases and
//! the named variants to compare. A `Scenario` is only built by `config` from a checked file,
//! so its invariants (listed on each type) hold by construction and the simulator never has to
//! check them again.

use std::f64::consts::PI;

use crate::model::event::{Event, EventKind};

/// At most this many tasks. Per-robot and per-step values are fixed arrays of this size, so
/// that a step allocates nothing whatever the number of tasks.
pub const MAX_TASKS: usize = 8;

/// At most this many runs per variant: the bound of the scenario file's `runs` and of every
/// shell's override of it.
pub const MAX_RUNS: u64 = 1_000_000;

pub use crate::model::task::TaskIdx;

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
    /// The name the outputs use for the task's columns and fields (`foraged_<name>`, …).
    pub name: String,
    /// The colour of the task's pucks, robots and lines in the figures and the viewer.
    pub colour: Rgb,
}

/// The arena and what is in it (docs/model.md §1).
/// Invariants: area > 0; the robots fit (see `config`); 0 ≤ margin < arena radius.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldParams {
    /// The arena's area in m²: a disc of radius √(area/π) centred at the origin (315 m² by
    /// default, §2.1).
    pub arena_area_m2: f64,
    /// The number of robots, M.
    pub robots: usize,
    /// The number of pucks at the start, of every colour together.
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
    /// The arena's radius R in m, √(area/π).
    pub fn arena_radius_m(&self) -> f64 {
        (self.arena_area_m2 / PI).sqrt()
    }

    /// The radius in m of the disc pucks are placed in: the arena's less the wall margin.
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
    /// The body's diameter in m (a robot is a disc).
    pub diameter_m: f64,
    /// The commanded forward speed in m per step (a step is 1 s).
    pub speed_m_per_step: f64,
    /// How far in m from the body's rim an IR sensor fires (§2.2.2).
    pub ir_range_m: f64,
    /// The standard deviation in m of an IR reading's noise.
    pub ir_noise_sd_m: f64,
    /// A puck of the robot's own task strictly closer than this (in m, centre to puck) can be
    /// gripped (§2.2.4).
    pub grip_distance_m: f64,
    /// The camera sees this far either side of the heading, in degrees (§2.2.1's ±30°).
    pub camera_half_angle_deg: f64,
    /// The camera sees this far from the robot's centre, in m.
    pub camera_range_m: f64,
    /// A robot observes when its observation clock reaches this many ticks (docs/model.md §2.9).
    pub vision_period_steps: u32,
    /// Which steps tick the observation clock.
    pub vision_clock: VisionClock,
    /// Steps a robot stands still after switching task.
    pub switch_pause_steps: u32,
    /// The turn of an avoidance, in degrees, before its noise.
    pub avoid_turn_deg: f64,
    /// The standard deviation of an avoidance turn's noise, in degrees.
    pub turn_noise_sd_deg: f64,
    /// Relative: the speed actually driven is speed × (1 + N(0, sd)).
    pub speed_noise_sd: f64,
    /// The standard deviation of the heading's noise on every move, in degrees.
    pub heading_noise_sd_deg: f64,
}

impl RobotParams {
    /// The body's radius r in m.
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
    /// Energy per robot-step moving forward.
    pub move_cost: f64,
    /// Energy per puck gripped.
    pub grip_cost: f64,
    /// Energy per task switch.
    pub switch_cost: f64,
}

/// One demand phase (docs/model.md §5). Invariants: steps ≥ 1; one share per task of the
/// scenario, each ≥ 0, summing to 1 within 10⁻⁹.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Phase {
    /// How many steps the phase lasts.
    pub steps: u64,
    /// The demand: each task's target share of the pucks, in task order.
    pub shares: Vec<f64>,
    /// The robot keys the phase sets for its steps (the variant's values where it sets none).
    pub robot: PhaseRobot,
}

/// The robot keys a phase may set (docs/model.md §5): the noises that no geometry of the run
/// depends on and the observation period. `None` keeps the variant's value.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseRobot {
    /// `turn_noise_sd_deg` for the phase's steps.
    pub turn_noise_sd_deg: Option<f64>,
    /// `heading_noise_sd_deg` for the phase's steps.
    pub heading_noise_sd_deg: Option<f64>,
    /// `vision_period_steps` for the phase's steps.
    pub vision_period_steps: Option<u32>,
}

impl PhaseRobot {
    /// Whether the phase sets no robot key.
    pub fn is_empty(&self) -> bool {
        *self == PhaseRobot::default()
    }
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
    Sigmoid {
        /// The exponent n: the larger, the nearer the deterministic rule.
        steepness: f64,
    },
}

/// Adaptive thresholds (Theraulaz et al.): after each decision the held task's threshold falls
/// by `learn`, every other rises by `forget`, each kept in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adapt {
    /// ξ: how much the held task's threshold falls at each decision.
    pub learn: f64,
    /// φ: how much every other task's threshold rises at each decision.
    pub forget: f64,
}

/// What a threshold policy responds to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stimulus {
    /// The demand estimate S_j itself (the paper).
    Demand,
    /// A per-robot stimulus that grows with the gap between the puck share and the robot share
    /// of each task the robot sees: s_j ← min(max, max(0, s_j + gain·(p̂_j − r̂_j))).
    Deficit {
        /// g: the rate at which the stimulus follows the gap, up and down.
        gain: f64,
        /// The cap of every stimulus.
        max: f64,
    },
}

/// The response rule of a threshold policy (History1, History2): the choice, the response, the
/// adaptation and the stimulus. Invariants (checked by `config`): `cumulative` has a
/// deterministic response, no adaptation and the demand stimulus; `task_order` holds each of the
/// scenario's task indices once in its first N slots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule {
    /// How the task is chosen from the estimates and thresholds.
    pub choice: Choice,
    /// The order of the tasks' intervals under `cumulative`.
    pub task_order: [u8; MAX_TASKS],
    /// Whether the chosen task is taken at once or drawn.
    pub response: Response,
    /// How the thresholds adapt, or `None` for fixed thresholds.
    pub adapt: Option<Adapt>,
    /// What the rule responds to.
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
    /// Every entry weighs 1 (the paper's History1 and History2).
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

/// A task policy and its parameters (docs/model.md §4), as a variant names it; the policy
/// that runs is `policy::BuiltinPolicy::for_variant`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicySpec {
    /// History1 (Eq. 3): the threshold rule on the share of each colour in the puck history.
    History1 {
        /// How the history's entries are weighted.
        weights: Weights,
    },
    /// History2 (Eq. 4): the threshold rule on the mean of the last L History1 estimates.
    History2 {
        /// How each History1 estimate weights its history's entries.
        weights: Weights,
        /// How the mean weights the L estimates.
        estimate_weights: Weights,
    },
    /// The ratio model of Jones & Matarić: the share of pucks seen against the share of robots
    /// seen.
    Ratio {
        /// When a robot switches once the condition holds.
        switch: RatioSwitch,
        /// What it remembers of what it saw.
        history: RatioHistory,
    },
    /// The stochastic optimum (§4.1): each task with the true share of its pucks, global
    /// knowledge and no history.
    Stochastic,
    /// No division of labour: every robot keeps its first task.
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
    /// The name the outputs give the variant; unique in its scenario.
    pub name: String,
    /// The task policy.
    pub policy: PolicySpec,
    /// L: the capacity of a robot's histories (every policy's robots keep a puck history).
    pub history_length: usize,
    /// How each robot's thresholds are set.
    pub thresholds: ThresholdScheme,
    /// The response rule; threshold policies use it, the others keep the default.
    pub rule: Rule,
    /// The world the variant runs in: the scenario's `[world]` with the variant's overrides.
    pub world: WorldParams,
    /// Its robots: the scenario's `[robot]` with the variant's overrides.
    pub robot: RobotParams,
    /// Its energy costs: the scenario's `[energy]` with the variant's overrides.
    pub energy: EnergyParams,
    /// The demand schedule: the scenario's, unless the variant (or its sweep) sets its own.
    pub phases: Vec<Phase>,
    /// Changes to the swarm during the run: the scenario's, unless the variant sets its own;
    /// empty for a swarm that keeps its robots.
    pub events: Vec<Event>,
    /// Which `[world]`, `[robot]` and `[energy]` keys the variant set itself, so that the
    /// resolved scenario file writes them back as overrides.
    pub overridden: Vec<String>,
    /// Where the variant sits in the scenario's sweeps, if any applies to it.
    pub sweep: Option<SweepPoint>,
}

impl Variant {
    /// The length of the variant's run: its phases' steps together.
    pub fn total_steps(&self) -> u64 {
        total_steps(&self.phases)
    }

    /// The robot slots of a run: the robots at the start and every robot an `add` event brings
    /// in (a run's tallies have one per slot).
    pub fn robot_slots(&self) -> usize {
        let added: usize =
            self.events.iter().map(|e| if let EventKind::Add { count } = e.kind { count } else { 0 }).sum();
        self.world.robots + added
    }

    /// Each phase as (start, end): the phase covers the steps after `start` up to and including
    /// `end`, so `end` of one phase is `start` of the next, and the first starts at 0.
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
    /// A whole number (`history_length`, `world.robots`, …).
    Integer(i64),
    /// A real number (`phase.red_fraction`, `robot.speed_m_per_step`, …).
    Float(f64),
    /// A switch (`world.regenerate`, …).
    Bool(bool),
    /// A name (`policy`, `thresholds`, `weights`, …).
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
    /// How swept variants' names write the key (`L` in `History1 L=10`); the key itself unless
    /// the file gives one.
    pub label: String,
    /// The values, in the order the swept variants take them.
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
    /// The value, as an index into that sweep's `values`.
    pub value_idx: usize,
    /// The value itself.
    pub value: SweepValue,
}

/// A whole experiment. Invariants: 2 ≤ tasks ≤ MAX_TASKS, every phase of every variant has one
/// share per task; 1 ≤ runs ≤ MAX_RUNS; first_run + runs ≤ i64::MAX; seed ≤ i64::MAX; at least one phase
/// and one variant; variant names are unique; sweep keys and labels are unique, and every
/// sweep applies to at least one variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The scenario's name: the output folder's and `summary.json`'s (a file's stem unless the
    /// file gives one).
    pub name: String,
    /// One line on what the scenario is for (`forage scenarios` lists it).
    pub description: String,
    /// Runs per variant (the paper's 20 by default), 1 to [`MAX_RUNS`].
    pub runs: u64,
    /// The index of the job's first run: the runs are `first_run .. first_run + runs`, so a
    /// single run of a larger job can be run again alone, with its seed.
    pub first_run: u64,
    /// The job's seed: run r of every variant runs with `rng::RunSeed::for_run(seed, r)`.
    pub seed: u64,
    /// The tasks, in order (2 to `MAX_TASKS`; `red` and `green` unless the file lists them).
    pub tasks: Vec<Task>,
    /// The scenario's `[world]`; each variant holds the one it runs with.
    pub world: WorldParams,
    /// The scenario's `[robot]`; each variant holds the one it runs with.
    pub robot: RobotParams,
    /// The scenario's `[energy]`; each variant holds the one it runs with.
    pub energy: EnergyParams,
    /// The scenario's demand schedule; each variant holds the one it runs with.
    pub phases: Vec<Phase>,
    /// The scenario's `[[event]]`s, checked against its own schedule and world; each variant
    /// holds the ones it runs with.
    pub events: Vec<Event>,
    /// The sweeps, outermost first; empty when the scenario has none.
    pub sweeps: Vec<Sweep>,
    /// The variants in job order, a swept variant expanded into one per point of its sweeps.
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
