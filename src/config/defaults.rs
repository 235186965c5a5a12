//! The model's defaults (docs/model.md §1–§6), which a file's absent keys take, and the limits that keep a
//! scenario within what the simulator's index types and a machine can hold.

use super::file::{POLICIES, VariantFile};
use crate::model::scenario::{EnergyParams, Phase, Rgb, RobotParams, Task, VisionClock, WorldParams};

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

/// The paper's two tasks, in its colours.
pub(super) fn default_tasks() -> Vec<Task> {
    vec![Task { name: "red".into(), colour: Rgb(200, 50, 50) }, Task { name: "green".into(), colour: Rgb(40, 150, 60) }]
}

/// fig3's schedule: 30 % → 80 % → 50 % red, 1000 steps each.
pub(super) fn default_phases() -> Vec<Phase> {
    [0.3, 0.8, 0.5].iter().map(|&red: &f64| Phase { steps: 1000, shares: vec![red, 1.0 - red] }).collect()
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

pub(super) const MAX_ROBOTS: i64 = 100_000_000;
pub(super) const MAX_PUCKS: i64 = 100_000_000;
pub(super) const MAX_RUNS: i64 = 1_000_000;
pub(super) const MAX_PHASE_STEPS: i64 = 1_000_000_000;
pub(super) const MAX_TOTAL_STEPS: u64 = 10_000_000_000;
pub(super) const MAX_HISTORY_LENGTH: i64 = 100_000;
pub(super) const MAX_ARENA_AREA_M2: f64 = 1e12;
