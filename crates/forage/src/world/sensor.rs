//! The robot's sensors as pure functions of a read-only view of the world: the gather of a
//! robot's neighbours, the eight IR rays of obstacle avoidance that read them, the one pass
//! over the pucks of its task that finds what it can grip and what it can approach, and the
//! forward camera's whole view at an observation (docs/model.md §2).

use crate::model::scenario::{RobotParams, TaskIdx, WorldParams};
use crate::rng::{self, Rng};
use crate::world::geometry::{self, Vec2};
use crate::world::grid::Grid;
use crate::world::pucks::Pucks;

/// The number of IR sensors; the first half look right of the heading, the second half left.
pub const N_IR: usize = 8;

/// Sensor `k` points at −90° + k·180°/7 from the heading (there is no sensor at 0°).
pub fn ir_angle_rad(k: usize) -> f64 {
    (-90.0 + k as f64 * 180.0 / (N_IR - 1) as f64).to_radians()
}

/// Numbers derived once per run from the parameters, so the hot loop does not recompute them.
#[derive(Clone, Debug)]
pub struct Body {
    pub arena_radius_m: f64,
    pub robot_radius_m: f64,
    /// A robot's centre stays within this distance of the arena's centre.
    pub centre_limit_m: f64,
    pub ir_range_m: f64,
    pub ir_noise_sd_m: f64,
    pub grip_distance_m: f64,
    pub camera_range_m: f64,
    pub camera_cos_half: f64,
    /// Unit vectors of the camera sector's edges relative to the heading (right, left), for
    /// the box a camera query scans.
    pub camera_edge_dirs: [Vec2; 2],
    /// Pucks' radius when they are obstacles, `None` when they are points.
    pub obstacle_puck_radius_m: Option<f64>,
    pub max_step_m: f64,
    /// Unit vectors of the IR sensors relative to the heading, so that a step rotates them
    /// instead of computing eight sines and cosines.
    pub ir_dirs: [Vec2; N_IR],
    /// A robot whose centre is within this distance of the arena's centre cannot see the
    /// wall with any IR ray (negative when every robot might).
    pub ir_wall_free_m: f64,
    /// How far a robot's neighbour gather reaches: as far as its IR can see a body, and as far
    /// as a robot can be that might come in the way of its move.
    pub gather_m: f64,
    /// The farthest another robot's centre can be for the IR to see its body.
    pub ir_reach_m: f64,
    /// The unit vectors of the avoidance turns: left (counter-clockwise) by the avoid angle,
    /// right by it, and the half turn.
    pub turn_left: Vec2,
    pub turn_right: Vec2,
    pub turn_back: Vec2,
    pub turn_noise_sd_rad: f64,
    pub heading_noise_sd_rad: f64,
}

impl Body {
    pub fn new(world: &WorldParams, robot: &RobotParams) -> Body {
        let arena_radius_m = world.arena_radius_m();
        Body {
            arena_radius_m,
            robot_radius_m: robot.radius_m(),
            centre_limit_m: arena_radius_m - robot.radius_m(),
            ir_range_m: robot.ir_range_m,
            ir_noise_sd_m: robot.ir_noise_sd_m,
            grip_distance_m: robot.grip_distance_m,
            camera_range_m: robot.camera_range_m,
            camera_cos_half: crate::math::cos(robot.camera_half_angle_deg.to_radians()),
            camera_edge_dirs: [
                Vec2::from_angle(-robot.camera_half_angle_deg.to_radians()),
                Vec2::from_angle(robot.camera_half_angle_deg.to_radians()),
            ],
            obstacle_puck_radius_m: world.pucks_are_obstacles.then_some(world.puck_radius_m),
            max_step_m: robot.max_step_m(),
            ir_dirs: std::array::from_fn(|k| Vec2::from_angle(ir_angle_rad(k))),
            // A ray starts at the rim, at most |centre| + radius from the arena's centre, so the
            // wall is at least R − |centre| − radius along it; a margin absorbs rounding.
            ir_wall_free_m: arena_radius_m
                - robot.radius_m()
                - ir_horizon_m(robot.ir_range_m, robot.ir_noise_sd_m)
                - WALL_MARGIN_M,
            gather_m: (2.0 * robot.radius_m() + ir_horizon_m(robot.ir_range_m, robot.ir_noise_sd_m)).max(clear_m(
                robot.radius_m(),
                robot.max_step_m(),
                robot.max_step_m(),
            )),
            ir_reach_m: 2.0 * robot.radius_m() + ir_horizon_m(robot.ir_range_m, robot.ir_noise_sd_m),
            turn_left: Vec2::from_angle(robot.avoid_turn_deg.to_radians()),
            turn_right: Vec2::from_angle(-robot.avoid_turn_deg.to_radians()),
            turn_back: Vec2::from_angle(std::f64::consts::PI),
            turn_noise_sd_rad: robot.turn_noise_sd_deg.to_radians(),
            heading_noise_sd_rad: robot.heading_noise_sd_deg.to_radians(),
        }
    }
}

/// How far from a robot's start another robot must be for the move of `distance_m` to be
/// clear of it whatever that robot does in the same step (moving up to `max_step_m` first):
/// farther than this, the other's `move_fraction_disc` is a clamped root well above 1, that is
/// exactly 1.0; the margin absorbs rounding.
pub fn clear_m(robot_radius_m: f64, distance_m: f64, max_step_m: f64) -> f64 {
    2.0 * robot_radius_m + distance_m + max_step_m + MOVE_CLEAR_MARGIN_M
}

/// The slack of `clear_m`: far more than rounding, far less than a body.
const MOVE_CLEAR_MARGIN_M: f64 = 1e-6;

/// Hits farther than this along an IR ray cannot fire even with noise of a few σ; they are
/// not read.
fn ir_horizon_m(ir_range_m: f64, ir_noise_sd_m: f64) -> f64 {
    ir_range_m + 5.0 * ir_noise_sd_m
}

/// The slack kept by the shortcuts that skip work which provably cannot change a reading.
const WALL_MARGIN_M: f64 = 1e-6;

/// The most neighbours a robot's gather keeps for its IR; past them it says so, and the IR asks
/// the grid again (only in swarms packed far denser than any the paper runs).
pub const MAX_NEIGHBOURS: usize = 16;

/// What a robot's one neighbour gather at the start of a step found: the other robots within
/// `Body::gather_m` (their centres and squared distances), read by its IR and by the clearance
/// of its move. One buffer serves every robot a worker senses (`gather` refills it).
#[derive(Clone, Debug)]
pub struct Neighbours {
    near: [(Vec2, f64); MAX_NEIGHBOURS],
    count: usize,
    /// More robots were within reach than `near` holds.
    pub overflow: bool,
}

impl Default for Neighbours {
    fn default() -> Neighbours {
        Neighbours { near: [(Vec2::ZERO, 0.0); MAX_NEIGHBOURS], count: 0, overflow: false }
    }
}

impl Neighbours {
    /// The robots gathered, as (centre, squared distance), in the grid's order.
    pub fn near(&self) -> &[(Vec2, f64)] {
        &self.near[..self.count]
    }

    /// Whether no other robot is within `distance_m`. Invariant: distance_m ≤ `Body::gather_m`,
    /// or the answer would miss robots the gather left out.
    pub fn none_within(&self, distance_m: f64) -> bool {
        !self.overflow && self.near().iter().all(|&(_, d2)| d2 > distance_m * distance_m)
    }
}

/// Gathers into `out` the robots other than `robot_idx` within `Body::gather_m` of `position`.
#[inline]
pub fn gather(view: &WorldView<'_>, robot_idx: usize, position: Vec2, out: &mut Neighbours) {
    let gather_m = view.body.gather_m + view.robot_drift_m;
    let gather2 = gather_m * gather_m;
    out.count = 0;
    out.overflow = false;
    view.robot_grid.for_each_near(position, gather_m, |other| {
        let centre = view.robot_positions[other as usize];
        let d2 = centre.distance_squared(position);
        if d2 <= gather2 && other as usize != robot_idx {
            if out.count < MAX_NEIGHBOURS {
                out.near[out.count] = (centre, d2);
                out.count += 1;
            } else {
                out.overflow = true;
            }
        }
    });
}

/// What sensors read: positions of robots and pucks, with grids built over them. Robot
/// positions may have moved up to `robot_drift_m` since `robot_grid` was built.
pub struct WorldView<'a> {
    pub body: &'a Body,
    pub robot_positions: &'a [Vec2],
    pub robot_grid: &'a Grid,
    pub robot_drift_m: f64,
    pub pucks: &'a Pucks,
}

/// Which sides' IR sensors fire for robot `robot_idx` at `position` heading along the unit
/// vector `heading`, whose neighbours were gathered into `near`. Each ray starts at the robot's
/// rim and sees other robots' bodies, the wall, and (when pucks are obstacles) pucks not of the
/// robot's own task. A reading is the distance to the nearest hit plus Gaussian noise; it fires
/// when below range.
#[inline]
pub fn ir_sides(
    view: &WorldView<'_>,
    robot_idx: usize,
    position: Vec2,
    heading: Vec2,
    task: TaskIdx,
    near: &Neighbours,
    rng: &mut Rng,
) -> (bool, bool) {
    let body = view.body;
    // Far from the wall every ray's wall distance exceeds the horizon, so it cannot fire.
    let sees_wall =
        body.ir_wall_free_m <= 0.0 || position.length_squared() >= body.ir_wall_free_m * body.ir_wall_free_m;
    let reach2 = (body.ir_reach_m + view.robot_drift_m) * (body.ir_reach_m + view.robot_drift_m);
    let robot_in_reach = near.overflow || near.near().iter().any(|&(_, d2)| d2 <= reach2);
    if !sees_wall && !robot_in_reach && body.obstacle_puck_radius_m.is_none() {
        // Nothing within reach: every ray would read infinity, and none draws noise.
        return (false, false);
    }
    ir_rays(view, robot_idx, position, heading, task, near, sees_wall, rng)
}

/// The rays of `ir_sides`, once something may be within their reach.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn ir_rays(
    view: &WorldView<'_>,
    robot_idx: usize,
    position: Vec2,
    heading: Vec2,
    task: TaskIdx,
    near: &Neighbours,
    sees_wall: bool,
    rng: &mut Rng,
) -> (bool, bool) {
    let body = view.body;
    let horizon_m = ir_horizon_m(body.ir_range_m, body.ir_noise_sd_m);
    let mut rays = [(Vec2::ZERO, Vec2::ZERO); N_IR];
    for (k, ray) in rays.iter_mut().enumerate() {
        let dir = body.ir_dirs[k].rotate(heading);
        *ray = (position + dir * body.robot_radius_m, dir);
    }
    let mut nearest_m = [f64::INFINITY; N_IR];
    if sees_wall {
        for (nearest, &(origin, dir)) in nearest_m.iter_mut().zip(&rays) {
            *nearest = geometry::ray_wall_distance(origin, dir, body.arena_radius_m);
        }
    }
    let mut hit = |centre: Vec2, radius_m: f64| {
        for (k, &(origin, dir)) in rays.iter().enumerate() {
            if let Some(d) = geometry::ray_disc_distance(origin, dir, centre, radius_m) {
                nearest_m[k] = nearest_m[k].min(d);
            }
        }
    };
    if near.overflow {
        let reach_m = body.ir_reach_m + view.robot_drift_m;
        view.robot_grid.for_each_near(position, reach_m, |other| {
            let centre = view.robot_positions[other as usize];
            if other as usize != robot_idx && centre.distance_squared(position) <= reach_m * reach_m {
                hit(centre, body.robot_radius_m);
            }
        });
    } else {
        let reach_m = body.ir_reach_m + view.robot_drift_m;
        for &(centre, d2) in near.near() {
            if d2 <= reach_m * reach_m {
                hit(centre, body.robot_radius_m);
            }
        }
    }
    if let Some(puck_radius_m) = body.obstacle_puck_radius_m {
        let r = body.robot_radius_m + horizon_m + puck_radius_m;
        let (min, max) = (position - Vec2::new(r, r), position + Vec2::new(r, r));
        for layer in (0..view.pucks.n_layers()).filter(|&layer| layer != task.index()) {
            view.pucks.grid().for_each_in_layer_box(layer, min, max, |puck| {
                if view.pucks.is_present(puck.idx as usize) {
                    hit(puck.position, puck_radius_m);
                }
            });
        }
    }
    let (mut right, mut left) = (false, false);
    for (k, &d) in nearest_m.iter().enumerate() {
        if d <= horizon_m && d + rng::gaussian(rng, body.ir_noise_sd_m) < body.ir_range_m {
            if k < N_IR / 2 {
                right = true;
            } else {
                left = true;
            }
        }
    }
    (right, left)
}

/// Whether a point at `offset` from a robot's centre lies in its camera sector.
#[inline]
pub fn in_camera(body: &Body, heading_dir: Vec2, offset: Vec2) -> bool {
    let d2 = offset.length_squared();
    if d2 > body.camera_range_m * body.camera_range_m {
        return false;
    }
    let along = offset.dot(heading_dir);
    // Compare cosines without a square root where the sign already decides.
    if body.camera_cos_half >= 0.0 {
        along >= 0.0 && along * along >= body.camera_cos_half * body.camera_cos_half * d2
    } else {
        along >= 0.0 || along * along <= body.camera_cos_half * body.camera_cos_half * d2
    }
}

/// The corners (min, max) of a box that holds the camera sector of a robot at `position`
/// heading along `heading_dir`, widened by `pad_m`. A sector of half-angle up to 90° spans
/// its apex, its two edge ends and the arc's extreme points on the axes it crosses; that box
/// is about a quarter of the square around the camera's range, so queries scan fewer cells.
pub fn camera_box(body: &Body, position: Vec2, heading_dir: Vec2, pad_m: f64) -> (Vec2, Vec2) {
    let range_m = body.camera_range_m;
    // The margin covers rounding in the edge directions and in `in_camera`'s test.
    let pad_m = pad_m + WALL_MARGIN_M;
    if body.camera_cos_half < 0.0 {
        let half = Vec2::new(range_m + pad_m, range_m + pad_m);
        return (position - half, position + half);
    }
    let right = position + body.camera_edge_dirs[0].rotate(heading_dir) * range_m;
    let left = position + body.camera_edge_dirs[1].rotate(heading_dir) * range_m;
    // Plain comparisons: the points are numbers, and `f64::min`'s NaN rules cost instructions.
    let lower = |a: f64, b: f64| if a < b { a } else { b };
    let upper = |a: f64, b: f64| if a > b { a } else { b };
    let mut min = Vec2::new(lower(lower(position.x, right.x), left.x), lower(lower(position.y, right.y), left.y));
    let mut max = Vec2::new(upper(upper(position.x, right.x), left.x), upper(upper(position.y, right.y), left.y));
    // The arc reaches the full range along an axis direction inside the sector.
    let c = body.camera_cos_half;
    if heading_dir.x >= c {
        max.x = position.x + range_m;
    }
    if -heading_dir.x >= c {
        min.x = position.x - range_m;
    }
    if heading_dir.y >= c {
        max.y = position.y + range_m;
    }
    if -heading_dir.y >= c {
        min.y = position.y - range_m;
    }
    (min - Vec2::new(pad_m, pad_m), max + Vec2::new(pad_m, pad_m))
}

/// The pucks of a robot's own task it could act on: the nearest present one within the grip
/// distance in any direction, and the nearest in the camera sector, each as (index, squared
/// distance, offset from the robot). Ties go to the lower index.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Targets {
    pub grip: Option<(u32, f64)>,
    pub approach: Option<(u32, f64, Vec2)>,
}

/// One pass over the pucks of colour `task` that the camera sector or the grip disc can hold:
/// the grid's cells under the camera's box widened to take in the grip disc, in the colour's
/// layer alone, positions read from the grid's entries.
#[inline]
pub fn targets(view: &WorldView<'_>, position: Vec2, heading: Vec2, task: TaskIdx) -> Targets {
    let body = view.body;
    let grip2 = body.grip_distance_m * body.grip_distance_m;
    let range2 = body.camera_range_m * body.camera_range_m;
    let cos2 = body.camera_cos_half * body.camera_cos_half;
    let narrow = body.camera_cos_half >= 0.0;
    let (min, max) = camera_box(body, position, heading, 0.0);
    let reach = body.grip_distance_m + WALL_MARGIN_M;
    let lower = |a: f64, b: f64| if a < b { a } else { b };
    let upper = |a: f64, b: f64| if a > b { a } else { b };
    let min = Vec2::new(lower(min.x, position.x - reach), lower(min.y, position.y - reach));
    let max = Vec2::new(upper(max.x, position.x + reach), upper(max.y, position.y + reach));
    // The nearest so far of each kind, as (squared distance, index): ties go to the lower index.
    let (mut grip, mut approach) = ((f64::INFINITY, u32::MAX), (f64::INFINITY, u32::MAX));
    let mut approach_offset = Vec2::ZERO;
    let nearer = |d2: f64, idx: u32, best: (f64, u32)| d2 < best.0 || (d2 == best.0 && idx < best.1);
    view.pucks.grid().for_each_in_layer_box(task.index(), min, max, |puck| {
        let offset = puck.position - position;
        let d2 = offset.length_squared();
        if d2 > range2 && d2 >= grip2 {
            return;
        }
        if d2 < grip2 && nearer(d2, puck.idx, grip) {
            grip = (d2, puck.idx);
        }
        // The camera sector (`in_camera`), its range already tested.
        let along = offset.dot(heading);
        let in_view = d2 <= range2
            && if narrow {
                along >= 0.0 && along * along >= cos2 * d2
            } else {
                along >= 0.0 || along * along <= cos2 * d2
            };
        if in_view && nearer(d2, puck.idx, approach) {
            approach = (d2, puck.idx);
            approach_offset = offset;
        }
    });
    Targets {
        grip: (grip.1 != u32::MAX).then_some((grip.1, grip.0)),
        approach: (approach.1 != u32::MAX).then_some((approach.1, approach.0, approach_offset)),
    }
}

/// Everything in the camera sector of robot `robot_idx`, for an observation: pucks as
/// (squared distance, index, colour) and, when `with_robots`, other robots as (squared
/// distance, index). The lists are sorted farthest first, so that appending them in order puts
/// the nearest last. Pucks gripped earlier in the step are gone.
pub fn camera_view(
    view: &WorldView<'_>,
    robot_idx: usize,
    heading_dir: Vec2,
    with_robots: bool,
    pucks_out: &mut Vec<(f64, u32, TaskIdx)>,
    robots_out: &mut Vec<(f64, u32)>,
) {
    pucks_out.clear();
    robots_out.clear();
    let position = view.robot_positions[robot_idx];
    let body = view.body;
    let (min, max) = camera_box(body, position, heading_dir, 0.0);
    for layer in 0..view.pucks.n_layers() {
        view.pucks.grid().for_each_in_layer_box(layer, min, max, |puck| {
            let offset = puck.position - position;
            if in_camera(body, heading_dir, offset) && view.pucks.is_present(puck.idx as usize) {
                pucks_out.push((offset.length_squared(), puck.idx, TaskIdx(layer as u8)));
            }
        });
    }
    if with_robots {
        let (min, max) = camera_box(body, position, heading_dir, view.robot_drift_m);
        view.robot_grid.for_each_in_box(min, max, |other| {
            let offset = view.robot_positions[other as usize] - position;
            if other as usize != robot_idx && in_camera(body, heading_dir, offset) {
                robots_out.push((offset.length_squared(), other));
            }
        });
    }
    pucks_out.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
    robots_out.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;

    type Scene = (Body, Vec<Vec2>, Grid, Pucks);

    fn scene(robots: &[(f64, f64)], pucks: &[(f64, f64, TaskIdx)]) -> Scene {
        let scenario = config::defaults();
        let body = Body::new(&scenario.world, &scenario.robot);
        let positions: Vec<Vec2> = robots.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let mut robot_grid = Grid::new(body.arena_radius_m, 1.0, 1000);
        robot_grid.rebuild(&positions, |_| true);
        let (puck_positions, colours) = pucks.iter().map(|&(x, y, colour)| (Vec2::new(x, y), colour)).unzip();
        let pucks = Pucks::new(puck_positions, colours, body.arena_radius_m, 2.5, 2);
        (body, positions, robot_grid, pucks)
    }

    fn view(s: &Scene) -> WorldView<'_> {
        WorldView { body: &s.0, robot_positions: &s.1, robot_grid: &s.2, robot_drift_m: 0.0, pucks: &s.3 }
    }

    /// Robot `robot_idx`'s IR sides, heading `heading_rad`, after its neighbour gather.
    fn ir(view: &WorldView<'_>, robot_idx: usize, heading_rad: f64, rng: &mut Rng) -> (bool, bool) {
        let position = view.robot_positions[robot_idx];
        let mut near = Neighbours::default();
        gather(view, robot_idx, position, &mut near);
        ir_sides(view, robot_idx, position, Vec2::from_angle(heading_rad), TaskIdx::RED, &near, rng)
    }

    #[test]
    fn ir_angles_span_the_front_half() {
        assert!((ir_angle_rad(0).to_degrees() + 90.0).abs() < 1e-12);
        assert!((ir_angle_rad(7).to_degrees() - 90.0).abs() < 1e-12);
        assert!((ir_angle_rad(3).to_degrees() + 90.0 / 7.0).abs() < 1e-12);
        assert!((ir_angle_rad(4).to_degrees() - 90.0 / 7.0).abs() < 1e-12);
    }

    /// Hand-placed scenes: (other robots, heading of robot 0 at the origin, expected sides).
    #[test]
    fn ir_sees_robots_on_the_correct_side() {
        type Case<'a> = (&'a [(f64, f64)], f64, (bool, bool));
        let cases: [Case; 6] = [
            (&[], 0.0, (false, false)),
            // A robot 0.5 m to the front-right (−y when heading +x): right side fires.
            (&[(0.3, -0.5)], 0.0, (true, false)),
            (&[(0.3, 0.5)], 0.0, (false, true)),
            (&[(0.3, -0.5), (0.3, 0.5)], 0.0, (true, true)),
            // Behind the robot: the front 180° cannot see it.
            (&[(-0.5, 0.0)], 0.0, (false, false)),
            // Too far: rim 0.15 + range 0.5 + other's radius 0.15 = 0.8 m; at 1.0 m nothing.
            (&[(1.0, 0.0)], 0.0, (false, false)),
        ];
        for (others, heading, want) in cases {
            let mut robots = vec![(0.0, 0.0)];
            robots.extend_from_slice(others);
            let s = scene(&robots, &[]);
            let mut rng = Rng::new(1);
            let got = ir(&view(&s), 0, heading, &mut rng);
            assert_eq!(got, want, "others {others:?}");
        }
    }

    #[test]
    fn ir_sees_the_wall_and_a_robot_dead_ahead() {
        // Directly ahead at 0.6 m centre to centre: the sensors at ±12.9° both hit it.
        let s = scene(&[(0.0, 0.0), (0.6, 0.0)], &[]);
        let mut rng = Rng::new(2);
        assert_eq!(ir(&view(&s), 0, 0.0, &mut rng), (true, true));
        // Facing the wall from 0.4 m inside it: both sides fire.
        let r = s.0.arena_radius_m;
        let s = scene(&[(r - 0.4, 0.0)], &[]);
        assert_eq!(ir(&view(&s), 0, 0.0, &mut rng), (true, true));
        // Facing the centre from the same place: nothing.
        assert_eq!(ir(&view(&s), 0, std::f64::consts::PI, &mut rng), (false, false));
    }

    #[test]
    fn camera_sector_geometry() {
        let s = scene(&[(0.0, 0.0)], &[]);
        let body = &s.0;
        let east = Vec2::new(1.0, 0.0);
        for (offset, want) in [
            ((2.0, 0.0), true),
            ((4.9, 0.0), true),
            ((5.1, 0.0), false),
            ((2.0, 1.0), true),   // 26.6°
            ((2.0, 1.2), false),  // 31.0°
            ((-2.0, 0.0), false), // behind
            ((0.0, 0.0), true),   // at the centre
        ] {
            assert_eq!(in_camera(body, east, Vec2::new(offset.0, offset.1)), want, "{offset:?}");
        }
        let mut wide = body.clone();
        wide.camera_cos_half = crate::math::cos(180f64.to_radians());
        assert!(in_camera(&wide, east, Vec2::new(-2.0, 0.1)));
        wide.camera_cos_half = crate::math::cos(100f64.to_radians());
        assert!(in_camera(&wide, east, Vec2::new(-0.1, 2.0)));
        assert!(!in_camera(&wide, east, Vec2::new(-2.0, 0.1)));
    }

    #[test]
    fn camera_view_orders_nearest_last_and_ignores_what_it_cannot_see() {
        let (r, g) = (TaskIdx::RED, TaskIdx::GREEN);
        let s = scene(&[(0.0, 0.0), (3.0, 0.2)], &[(1.0, 0.0, r), (4.0, 0.5, g), (2.0, 0.1, g), (-1.0, 0.0, r)]);
        let (mut pucks, mut robots) = (Vec::new(), Vec::new());
        camera_view(&view(&s), 0, Vec2::from_angle(0.0), true, &mut pucks, &mut robots);
        let order: Vec<(u32, TaskIdx)> = pucks.iter().map(|p| (p.1, p.2)).collect();
        assert_eq!(order, vec![(1, g), (2, g), (0, r)]);
        assert_eq!(robots.iter().map(|r| r.1).collect::<Vec<_>>(), vec![1]);
        let east = Vec2::from_angle(0.0);
        let green = targets(&view(&s), Vec2::ZERO, east, g);
        assert_eq!(green.approach.map(|n| n.0), Some(2), "the nearest green puck in view");
        assert_eq!(green.grip, None);
        // From (−0.8, 0) facing east: puck 3 lies 0.2 m behind, within the grip distance (which
        // sees in every direction), and puck 0 is the nearest red one in view.
        let red = targets(&view(&s), Vec2::new(-0.8, 0.0), east, r);
        assert_eq!(red.grip.map(|n| n.0), Some(3));
        assert_eq!(red.approach.map(|n| n.0), Some(0));
        // Facing west, the grip still finds puck 3 and the camera sees it too.
        let west = targets(&view(&s), Vec2::new(-0.8, 0.0), Vec2::from_angle(std::f64::consts::PI), r);
        assert_eq!((west.grip.map(|n| n.0), west.approach.map(|n| n.0)), (Some(3), Some(3)));
    }

    /// The one pass over a task's pucks finds what a scan of every puck finds: the nearest
    /// within the grip distance, and the nearest in the camera sector, ties to the lower index.
    #[test]
    fn targets_match_a_scan_of_every_puck() {
        let mut rng = Rng::new(11);
        for case in 0..300 {
            let n = 1 + case % 60;
            let pucks: Vec<(f64, f64, TaskIdx)> = (0..n)
                .map(|_| {
                    (
                        rng::uniform(&mut rng) * 12.0 - 6.0,
                        rng::uniform(&mut rng) * 12.0 - 6.0,
                        TaskIdx((rng::index(&mut rng, 2)) as u8),
                    )
                })
                .collect();
            let s = scene(&[(0.0, 0.0)], &pucks);
            let position = Vec2::new(rng::uniform(&mut rng) * 2.0 - 1.0, rng::uniform(&mut rng) * 2.0 - 1.0);
            let heading = Vec2::from_angle(rng::uniform(&mut rng) * 6.3);
            let task = TaskIdx(case as u8 % 2);
            let found = targets(&view(&s), position, heading, task);
            let nearest = |keep: &dyn Fn(Vec2) -> bool| {
                (0..n)
                    .filter(|&i| pucks[i].2 == task)
                    .map(|i| (Vec2::new(pucks[i].0, pucks[i].1) - position, i))
                    .filter(|&(offset, _)| keep(offset))
                    .min_by(|a, b| a.0.length_squared().total_cmp(&b.0.length_squared()).then(a.1.cmp(&b.1)))
                    .map(|(_, i)| i as u32)
            };
            let grip_m = s.0.grip_distance_m;
            assert_eq!(found.grip.map(|g| g.0), nearest(&|o| o.length_squared() < grip_m * grip_m), "case {case}");
            assert_eq!(found.approach.map(|a| a.0), nearest(&|o| in_camera(&s.0, heading, o)), "case {case}");
        }
    }
}
