//! The model's defaults (docs/model.md §1–§6), which a file's absent keys take, and the limits that keep a
//! scenario within what the simulator's index types and a machine can hold.

use super::file::{POLICIES, VariantFile};
use crate::model::scenario::{EnergyParams, MAX_TASKS, Phase, Rgb, RobotParams, Task, VisionClock, WorldParams};

pub(super) fn default_world() -> WorldParams {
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

pub(super) fn default_robot() -> RobotParams {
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

pub(super) fn default_energy() -> EnergyParams {
    EnergyParams { move_cost: 1.0, grip_cost: 1.0, switch_cost: 0.0 }
}

/// The colour of a listed task that gives none, by its index: the paper's red and green, then
/// five of Okabe and Ito's colour-blind-safe colours (blue, orange, reddish purple, sky blue,
/// yellow) and a grey, chosen to stay apart from each other and from the first two.
pub(super) const PALETTE: [Rgb; MAX_TASKS] = [
    Rgb(200, 50, 50),
    Rgb(40, 150, 60),
    Rgb(0, 114, 178),
    Rgb(230, 159, 0),
    Rgb(204, 121, 167),
    Rgb(86, 180, 233),
    Rgb(240, 228, 66),
    Rgb(153, 153, 153),
];

/// The paper's two tasks, in its colours.
pub(super) fn default_tasks() -> Vec<Task> {
    vec![Task { name: "red".into(), colour: PALETTE[0] }, Task { name: "green".into(), colour: PALETTE[1] }]
}

/// fig3's schedule: 30 % → 80 % → 50 % red, 1000 steps each.
pub(super) fn default_phases() -> Vec<Phase> {
    [0.3, 0.8, 0.5]
        .iter()
        .map(|&red: &f64| Phase { steps: 1000, shares: vec![red, 1.0 - red], ..Phase::default() })
        .collect()
}

/// fig3's variants: the first three policies, each with its default parameters.
pub(super) fn default_variants() -> Vec<VariantFile> {
    ["History1", "History2", "Ratio"]
        .into_iter()
        .zip(POLICIES)
        .map(|(name, policy)| VariantFile { name: Some(name.into()), policy: Some(policy), ..VariantFile::default() })
        .collect()
}

/// The policy of a variant that names none.
pub(super) const DEFAULT_POLICY: crate::model::scenario::PolicySpec = POLICIES[0];

pub(super) const DEFAULT_HISTORY_LENGTH: usize = 20;

/// The sigmoid's steepness n when `response = "sigmoid"` gives none (Bonabeau et al.'s n = 2).
pub(super) const DEFAULT_STEEPNESS: f64 = 2.0;
/// The adaptive thresholds' rates, per decision: Theraulaz et al.'s ratio ξ : φ = 10 : 1 at a
/// size that suits thresholds in [0, 1] changed once per observation.
pub(super) const DEFAULT_LEARN: f64 = 0.01;
pub(super) const DEFAULT_FORGET: f64 = 0.001;
/// The `deficit` stimulus's gain and ceiling. A ceiling of 1 would leave a saturated
/// specialist (θ = 0 on its task, 1 on the others) beyond recruiting.
pub(super) const DEFAULT_STIMULUS_GAIN: f64 = 0.1;
pub(super) const DEFAULT_STIMULUS_MAX: f64 = 2.0;
/// The steepest sigmoid: beyond it S^n underflows for small shares.
pub(super) const MAX_STEEPNESS: f64 = 100.0;
pub(super) const MAX_STIMULUS_GAIN: f64 = 100.0;
pub(super) const MAX_STIMULUS_MAX: f64 = 1e6;

pub(super) const MAX_ROBOTS: i64 = 100_000_000;
pub(super) const MAX_PUCKS: i64 = 100_000_000;
pub(super) const MAX_RUNS: i64 = crate::model::scenario::MAX_RUNS as i64;
pub(super) const MAX_PHASE_STEPS: i64 = 1_000_000_000;
pub(super) const MAX_TOTAL_STEPS: u64 = 10_000_000_000;
pub(super) const MAX_HISTORY_LENGTH: i64 = 100_000;
pub(super) const MAX_ARENA_AREA_M2: f64 = 1e12;
