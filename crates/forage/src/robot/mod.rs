//! A robot's behaviour in a step: the actions it can take, what observers are told it did,
//! and the behaviour priorities (pause, avoid, grip, approach, wander) that pick one from what
//! its sensors read. A robot's state lives in the run (`sim`), laid out by field; here it is
//! read through a `Pose`.

use crate::math;
use crate::model::scenario::{RobotParams, TaskIdx};
use crate::rng::{self, Rng};
use crate::world::geometry::Vec2;
use crate::world::sensor::{self, Neighbours, WorldView};

/// What a robot's behaviour reads of its own state at the start of a step.
#[derive(Clone, Copy, Debug)]
pub struct Pose {
    pub position: Vec2,
    /// The unit vector of its heading.
    pub heading: Vec2,
    pub task: TaskIdx,
    /// Steps left standing still after a task switch.
    pub pause_left: u32,
}

/// What a robot does in a step, chosen in the sense phase; the heading it turns to is chosen
/// with it and set at once (it is the robot's own, which no other robot reads).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Standing still after a task switch.
    Pause,
    /// Obstacle avoidance: a turn in place.
    Turn,
    /// Gripping the puck with this index.
    Grip { puck_idx: u32 },
    /// Moving forward along the new heading by `distance_m`, approaching a puck or wandering.
    /// `clear` when no other robot can be in the way whatever it does in this step, so that
    /// act, which runs robot by robot, need not look.
    Move { distance_m: f64, wandering: bool, clear: bool },
    /// Nothing at all: a robot that failed, left the arena or has not joined yet (`sim::events`).
    /// Sense never picks it; its observation clock does not run.
    Idle,
}

// Invariant: an action stays within 16 bytes (one is kept per robot).
const _: () = assert!(std::mem::size_of::<Action>() <= 16);

/// What a robot did in a step, as observers (the recording, the replay, the live lab) see it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Behaviour {
    /// The initial state: no step taken yet.
    Start = 0,
    /// Standing still after a task switch.
    Pause = 1,
    /// Turning away from an obstacle.
    Avoid = 2,
    /// Gripping a puck.
    Grip = 3,
    /// Moving toward a puck of its own colour.
    Approach = 4,
    /// Moving straight on.
    Wander = 5,
}

impl Behaviour {
    /// The behaviours' names, by code, as the recording and the viewer write them.
    pub const NAMES: [&'static str; 6] = ["start", "pause", "avoid", "grip", "approach", "wander"];

    /// What a robot taking `action` is seen doing.
    pub(crate) fn of(action: &Action) -> Behaviour {
        match action {
            // A failed robot stands still, as a pausing one does.
            Action::Pause | Action::Idle => Behaviour::Pause,
            Action::Turn => Behaviour::Avoid,
            Action::Grip { .. } => Behaviour::Grip,
            Action::Move { wandering: false, .. } => Behaviour::Approach,
            Action::Move { wandering: true, .. } => Behaviour::Wander,
        }
    }

    /// The behaviour of code `code` (its `repr(u8)`), if there is one.
    pub fn from_code(code: u8) -> Option<Behaviour> {
        [Behaviour::Start, Behaviour::Pause, Behaviour::Avoid, Behaviour::Grip, Behaviour::Approach, Behaviour::Wander]
            .get(code as usize)
            .copied()
    }
}

/// `heading` turned by the rotation whose unit vector is `by`, brought back to unit length by
/// one Newton step (so that rounding cannot make a heading drift in length over a run).
#[inline]
pub fn turned(heading: Vec2, by: Vec2) -> Vec2 {
    let h = heading.rotate(by);
    h * (1.5 - 0.5 * h.length_squared())
}

/// The unit vector of a normal noise angle of sd `sd_rad` (no draw when it is 0).
#[inline]
fn noise_turn(rng: &mut Rng, sd_rad: f64) -> Vec2 {
    let (sin, cos) = math::sin_cos_small(rng::gaussian(rng, sd_rad));
    Vec2::new(cos, sin)
}

/// The behaviour priorities (docs/model.md §2) for robot `robot_idx` in `pose`: pause, avoid,
/// grip, approach, wander. Returns the action and the heading the robot turns to; `near` is the
/// caller's buffer for the robot's neighbours.
pub fn choose_action(
    view: &WorldView<'_>,
    params: &RobotParams,
    robot_idx: usize,
    pose: &Pose,
    near: &mut Neighbours,
    rng: &mut Rng,
) -> (Action, Vec2) {
    if pose.pause_left > 0 {
        return (Action::Pause, pose.heading);
    }
    let body = view.body;
    sensor::gather(view, robot_idx, pose.position, near);
    let (right, left) = sensor::ir_sides(view, robot_idx, pose.position, pose.heading, pose.task, near, rng);
    if right || left {
        let turn = match (right, left) {
            (true, true) => body.turn_back,
            (true, false) => body.turn_left, // obstacle on the right: turn left (CCW)
            (false, _) => body.turn_right,
        };
        let noise = noise_turn(rng, body.turn_noise_sd_rad);
        return (Action::Turn, turned(turned(pose.heading, turn), noise));
    }
    let targets = sensor::targets(view, pose.position, pose.heading, pose.task);
    if let Some((puck_idx, _)) = targets.grip {
        return (Action::Grip { puck_idx }, pose.heading);
    }
    let speed = noisy_speed(params, rng);
    let noise = noise_turn(rng, body.heading_noise_sd_rad);
    let (heading, distance_m, wandering) = match targets.approach {
        // A puck at the robot's own centre (a grip distance of 0) gives no direction to turn to.
        Some((_, d2, offset)) if d2 > 0.0 => {
            let d = d2.sqrt();
            (turned(offset * (1.0 / d), noise), speed.min(d), false)
        }
        _ => (turned(pose.heading, noise), speed, targets.approach.is_none()),
    };
    let clear = near.none_within(sensor::clear_m(body.robot_radius_m, distance_m, body.max_step_m));
    (Action::Move { distance_m, wandering, clear }, heading)
}

/// The speed actually driven: the commanded speed with relative Gaussian noise, kept within
/// [0, 2 × commanded] (see `RobotParams::max_step_m`).
fn noisy_speed(params: &RobotParams, rng: &mut Rng) -> f64 {
    let factor = 1.0 + rng::gaussian(rng, params.speed_noise_sd);
    params.speed_m_per_step * factor.clamp(0.0, 2.0)
}
