//! A robot: its state, the actions it can take in a step, and the behaviour priorities that
//! pick one (pause, avoid, grip, approach, wander) from what its sensors read.

use crate::model::scenario::{RobotParams, TaskIdx};
use crate::policy::history::PuckHistory;
use crate::rng::{self, Rng};
use crate::world::geometry::{self, Vec2, wrap_angle_rad};
use crate::world::sensor::{self, WorldView};

/// A robot's state.
#[derive(Clone, Debug)]
pub struct Robot {
    pub heading_rad: f64,
    /// The unit vector of `heading_rad`, kept beside it so that a step's sensors do not compute
    /// its sine and cosine again. Invariant: always `Vec2::from_angle(heading_rad)`, bit for
    /// bit (set only through `Robot::set_heading` or together with the angle it came from).
    pub heading_dir: Vec2,
    pub task: TaskIdx,
    /// Steps left standing still after a task switch.
    pub pause_left: u32,
    /// Ticks of the observation clock since the last observation.
    pub vision_clock: u32,
    pub history: PuckHistory,
}

impl Robot {
    /// Turns the robot to `heading_rad` (and its unit vector with it).
    pub fn set_heading(&mut self, heading_rad: f64) {
        self.set_heading_dir(heading_rad, Vec2::from_angle(heading_rad));
    }

    /// Turns the robot to `heading_rad`, whose unit vector the caller has already computed.
    pub fn set_heading_dir(&mut self, heading_rad: f64, heading_dir: Vec2) {
        // Invariant: the cached direction is the angle's.
        debug_assert_eq!(heading_dir, Vec2::from_angle(heading_rad), "a heading and its direction disagree");
        self.heading_rad = heading_rad;
        self.heading_dir = heading_dir;
    }
}

/// What a robot does in a step, chosen in the sense phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Standing still after a task switch.
    Pause,
    /// Obstacle avoidance: a turn in place by this angle.
    Turn { delta_rad: f64 },
    /// Gripping the puck with this index.
    Grip { puck_idx: usize },
    /// Moving forward along `heading_rad` (whose unit vector is `heading_dir`) by `distance_m`:
    /// approaching a puck or wandering. The displacement is `heading_dir * distance_m`, and
    /// `clear_t` the fraction of it the wall allows when no other robot can be in the way; both
    /// are worked out in the sense phase, which can run in parallel, so that act, which cannot,
    /// does less. (48 bytes: the step keeps one action per robot.)
    Move { heading_rad: f64, heading_dir: Vec2, distance_m: f64, wandering: bool, clear_t: ClearFraction },
}

// Invariant: an action stays within 48 bytes on 64-bit targets (one is kept per robot).
const _: () = assert!(std::mem::size_of::<Action>() <= 48);

/// The fraction of a move the wall allows when no other robot can be in its way, or `None`
/// when one might be: an `Option<f64>` in 8 bytes, NaN standing for `None`.
#[derive(Clone, Copy, Debug)]
pub struct ClearFraction(f64);

impl ClearFraction {
    pub fn new(fraction: Option<f64>) -> ClearFraction {
        // Invariant: a fraction is a number (the wall's fraction is clamped to [0, 1]).
        debug_assert!(fraction.is_none_or(|t| !t.is_nan()), "a NaN fraction");
        ClearFraction(fraction.unwrap_or(f64::NAN))
    }

    pub fn get(self) -> Option<f64> {
        (!self.0.is_nan()).then_some(self.0)
    }
}

impl PartialEq for ClearFraction {
    fn eq(&self, other: &ClearFraction) -> bool {
        self.get() == other.get()
    }
}

/// The behaviour priorities (docs/model.md §2) for one robot: pause, avoid, grip, approach, wander.
pub fn choose_action(
    view: &WorldView<'_>,
    params: &RobotParams,
    robot_idx: usize,
    robot: &Robot,
    rng: &mut Rng,
) -> Action {
    if robot.pause_left > 0 {
        return Action::Pause;
    }
    let heading_dir = robot.heading_dir;
    let (right, left) = sensor::ir_sides_dir(view, robot_idx, heading_dir, robot.task, rng);
    if right || left {
        let turn_deg = match (right, left) {
            (true, true) => 180.0,
            (true, false) => params.avoid_turn_deg, // obstacle on the right: turn left (CCW)
            (false, _) => -params.avoid_turn_deg,
        };
        let noise_deg = rng::gaussian(rng, params.turn_noise_sd_deg);
        return Action::Turn { delta_rad: (turn_deg + noise_deg).to_radians() };
    }
    let position = view.robot_positions[robot_idx];
    if let Some((puck_idx, _)) = sensor::nearest_puck_within(view, position, robot.task, params.grip_distance_m) {
        return Action::Grip { puck_idx };
    }
    let speed = noisy_speed(params, rng);
    let heading_noise_rad = rng::gaussian(rng, params.heading_noise_sd_deg).to_radians();
    let (heading_rad, distance_m, wandering) =
        match sensor::nearest_puck_in_view_dir(view, position, heading_dir, robot.task) {
            Some((puck_idx, d2)) => {
                let bearing = (view.pucks[puck_idx].position - position).angle_rad();
                (wrap_angle_rad(bearing + heading_noise_rad), speed.min(d2.sqrt()), false)
            }
            None => (wrap_angle_rad(robot.heading_rad + heading_noise_rad), speed, true),
        };
    let new_dir = Vec2::from_angle(heading_rad);
    let clear_t = ClearFraction::new(clear_move_fraction(view, robot_idx, new_dir * distance_m));
    Action::Move { heading_rad, heading_dir: new_dir, distance_m, wandering, clear_t }
}

/// How much of `delta` robot `robot_idx` may move when no other robot can be in its way,
/// reading the step-start positions: `None` if some robot, after moving its own full step
/// first, could come within contact distance of the path; otherwise the wall's fraction,
/// which is then the whole answer of the act phase's collision test (pucks as obstacles
/// aside, which act still checks because grips change them during act).
fn clear_move_fraction(view: &WorldView<'_>, robot_idx: usize, delta: Vec2) -> Option<f64> {
    let body = view.body;
    let from = view.robot_positions[robot_idx];
    let length = delta.length();
    if length == 0.0 {
        return None;
    }
    // Farther than this, a robot's `move_fraction_disc` is a clamped root well above 1, that
    // is exactly 1.0, wherever it moved in this step; the margin absorbs rounding.
    let clear_m = 2.0 * body.robot_radius_m + length + body.max_step_m + MOVE_CLEAR_MARGIN_M;
    let mut clear = true;
    view.robot_grid.for_each_near(from, clear_m, |other| {
        clear &= other == robot_idx || view.robot_positions[other].distance_squared(from) > clear_m * clear_m;
    });
    clear.then(|| geometry::move_fraction_wall(from, delta, body.centre_limit_m))
}

/// The slack of `clear_move_fraction`: far more than rounding, far less than a body.
const MOVE_CLEAR_MARGIN_M: f64 = 1e-6;

/// The speed actually driven: the commanded speed with relative Gaussian noise, kept within
/// [0, 2 × commanded] (see `RobotParams::max_step_m`).
fn noisy_speed(params: &RobotParams, rng: &mut Rng) -> f64 {
    let factor = 1.0 + rng::gaussian(rng, params.speed_noise_sd);
    params.speed_m_per_step * factor.clamp(0.0, 2.0)
}
