//! The robot's sensors as pure functions of a read-only view of the world: the eight IR
//! rays of obstacle avoidance and the forward camera (docs/model.md §2).

use crate::model::scenario::{RobotParams, TaskIdx, WorldParams};
use crate::rng::{self, Rng};
use crate::world::geometry::{self, Vec2};
use crate::world::grid::Grid;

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
            camera_cos_half: robot.camera_half_angle_deg.to_radians().cos(),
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
        }
    }
}

/// Hits farther than this along an IR ray cannot fire even with noise of a few σ; they are
/// not read.
fn ir_horizon_m(ir_range_m: f64, ir_noise_sd_m: f64) -> f64 {
    ir_range_m + 5.0 * ir_noise_sd_m
}

/// The slack kept by the shortcuts that skip work which provably cannot change a reading.
const WALL_MARGIN_M: f64 = 1e-6;

/// A puck: a point (or a small disc when pucks are obstacles) of one colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Puck {
    pub position: Vec2,
    pub colour: TaskIdx,
    /// False once gripped, until it regenerates (for good when pucks do not regenerate).
    pub present: bool,
}

/// The present pucks by cell, kept up to date between steps from the pucks that changed: a
/// step grips and regenerates a few pucks, so catching up costs two linear passes where a
/// fresh build scattered every puck into its cell (at a million robots that build was a
/// quarter of the step).
#[derive(Clone, Debug)]
pub struct PuckGrid {
    grid: Grid,
    /// The pucks changed since the grid last caught up.
    changed: Vec<u32>,
}

impl PuckGrid {
    /// An empty grid (see `Grid::new`); the first `refresh` builds it.
    pub fn new(half_width_m: f64, cell_m: f64, n_pucks: usize) -> PuckGrid {
        PuckGrid { grid: Grid::new(half_width_m, cell_m, n_pucks), changed: Vec::new() }
    }

    /// Notes that puck `puck_idx` was gripped, placed or moved. Every such change must be
    /// noted before the next `refresh` (checked against a fresh build in debug builds).
    pub fn note_change(&mut self, puck_idx: usize) {
        self.changed.push(puck_idx as u32);
    }

    /// Brings the grid up to date with `pucks`: afterwards it holds exactly the present ones.
    pub fn refresh(&mut self, pucks: &[Puck]) {
        let position = |puck_idx: usize| pucks[puck_idx].present.then(|| pucks[puck_idx].position);
        if !self.grid.is_built_over(pucks.len()) {
            self.grid.rebuild_with(pucks.len(), position);
            self.changed.clear();
        } else if !self.changed.is_empty() {
            self.grid.update(&mut self.changed, position);
        }
    }

    /// See `Grid::for_each_near`.
    #[inline]
    pub fn for_each_near(&self, centre: Vec2, radius_m: f64, visit: impl FnMut(usize)) {
        self.grid.for_each_near(centre, radius_m, visit);
    }

    /// See `Grid::for_each_in_box`.
    #[inline]
    pub fn for_each_in_box(&self, min: Vec2, max: Vec2, visit: impl FnMut(usize)) {
        self.grid.for_each_in_box(min, max, visit);
    }

    /// Bytes of heap the grid's buffers hold.
    pub fn heap_bytes(&self) -> usize {
        self.grid.heap_bytes() + self.changed.capacity() * std::mem::size_of::<u32>()
    }
}

/// What sensors read: positions of robots and pucks, with grids built over them. Robot
/// positions may have moved up to `robot_drift_m` since `robot_grid` was built.
pub struct WorldView<'a> {
    pub body: &'a Body,
    pub robot_positions: &'a [Vec2],
    pub robot_grid: &'a Grid,
    pub robot_drift_m: f64,
    pub pucks: &'a [Puck],
    pub puck_grid: &'a PuckGrid,
}

/// Which sides' IR sensors fire. Each ray starts at the robot's rim and sees other robots'
/// bodies, the wall, and (when pucks are obstacles) pucks not of the robot's own task. A
/// reading is the distance to the nearest hit plus Gaussian noise; it fires when below range.
pub fn ir_sides(
    view: &WorldView<'_>,
    robot_idx: usize,
    heading_rad: f64,
    task: TaskIdx,
    rng: &mut Rng,
) -> (bool, bool) {
    ir_sides_dir(view, robot_idx, Vec2::from_angle(heading_rad), task, rng)
}

/// `ir_sides` with the heading given as its unit vector, which the caller computes once for
/// all of a robot's sensors.
pub fn ir_sides_dir(
    view: &WorldView<'_>,
    robot_idx: usize,
    heading_dir: Vec2,
    task: TaskIdx,
    rng: &mut Rng,
) -> (bool, bool) {
    let body = view.body;
    let position = view.robot_positions[robot_idx];
    let horizon_m = ir_horizon_m(body.ir_range_m, body.ir_noise_sd_m);
    let reach_m = body.robot_radius_m + horizon_m;
    let mut rays = [(Vec2::ZERO, Vec2::ZERO); N_IR];
    let mut nearest_m = [f64::INFINITY; N_IR];
    // The rays are laid out only once something is within reach of them: most of the time
    // nothing is, and every ray then reads infinity, as it would have.
    let mut rays_ready = false;
    let lay_out = |rays: &mut [(Vec2, Vec2); N_IR]| {
        for (k, ray) in rays.iter_mut().enumerate() {
            let dir = body.ir_dirs[k].rotate(heading_dir);
            *ray = (position + dir * body.robot_radius_m, dir);
        }
    };
    // Far from the wall every ray's wall distance exceeds the horizon, so it cannot fire and
    // is not computed: the infinity read instead decides the same way.
    let sees_wall =
        body.ir_wall_free_m <= 0.0 || position.length_squared() >= body.ir_wall_free_m * body.ir_wall_free_m;
    if sees_wall {
        lay_out(&mut rays);
        rays_ready = true;
        for (nearest, &(origin, dir)) in nearest_m.iter_mut().zip(&rays) {
            *nearest = geometry::ray_wall_distance(origin, dir, body.arena_radius_m);
        }
    }
    // One neighbour query serves all eight rays.
    let mut hit = |centre: Vec2, radius_m: f64| {
        if !rays_ready {
            lay_out(&mut rays);
            rays_ready = true;
        }
        for (k, &(origin, dir)) in rays.iter().enumerate() {
            if let Some(d) = geometry::ray_disc_distance(origin, dir, centre, radius_m) {
                nearest_m[k] = nearest_m[k].min(d);
            }
        }
    };
    let robot_reach_m = reach_m + body.robot_radius_m + view.robot_drift_m;
    view.robot_grid.for_each_near(position, robot_reach_m, |other| {
        let centre = view.robot_positions[other];
        if other != robot_idx && centre.distance_squared(position) <= robot_reach_m * robot_reach_m {
            hit(centre, body.robot_radius_m);
        }
    });
    if let Some(puck_radius_m) = body.obstacle_puck_radius_m {
        view.puck_grid.for_each_near(position, reach_m + puck_radius_m, |puck_idx| {
            let puck = &view.pucks[puck_idx];
            if puck.present && puck.colour != task {
                hit(puck.position, puck_radius_m);
            }
        });
    }
    let mut right = false;
    let mut left = false;
    if !rays_ready {
        // Nothing within reach and no wall: every ray reads infinity, and none draws noise.
        return (right, left);
    }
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
    let mut min = Vec2::new(position.x.min(right.x).min(left.x), position.y.min(right.y).min(left.y));
    let mut max = Vec2::new(position.x.max(right.x).max(left.x), position.y.max(right.y).max(left.y));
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

/// The nearest present puck of `colour` within `radius_m` of `position` in any direction
/// (gripping), as (index, squared distance). Ties go to the lower index.
pub fn nearest_puck_within(
    view: &WorldView<'_>,
    position: Vec2,
    colour: TaskIdx,
    radius_m: f64,
) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    view.puck_grid.for_each_near(position, radius_m, |puck_idx| {
        let puck = &view.pucks[puck_idx];
        if puck.present && puck.colour == colour {
            let d2 = puck.position.distance_squared(position);
            if d2 < radius_m * radius_m && is_nearer(d2, puck_idx, best) {
                best = Some((puck_idx, d2));
            }
        }
    });
    best
}

/// The nearest present puck of `colour` in the camera sector, as (index, squared distance).
pub fn nearest_puck_in_view(
    view: &WorldView<'_>,
    position: Vec2,
    heading_rad: f64,
    colour: TaskIdx,
) -> Option<(usize, f64)> {
    nearest_puck_in_view_dir(view, position, Vec2::from_angle(heading_rad), colour)
}

/// `nearest_puck_in_view` with the heading given as its unit vector.
pub fn nearest_puck_in_view_dir(
    view: &WorldView<'_>,
    position: Vec2,
    heading_dir: Vec2,
    colour: TaskIdx,
) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    let (min, max) = camera_box(view.body, position, heading_dir, 0.0);
    view.puck_grid.for_each_in_box(min, max, |puck_idx| {
        let puck = &view.pucks[puck_idx];
        if puck.present && puck.colour == colour {
            let offset = puck.position - position;
            let d2 = offset.length_squared();
            if in_camera(view.body, heading_dir, offset) && is_nearer(d2, puck_idx, best) {
                best = Some((puck_idx, d2));
            }
        }
    });
    best
}

fn is_nearer(d2: f64, idx: usize, best: Option<(usize, f64)>) -> bool {
    match best {
        None => true,
        Some((best_idx, best_d2)) => d2 < best_d2 || (d2 == best_d2 && idx < best_idx),
    }
}

/// Everything in the camera sector, for an observation: pucks as (squared distance, index,
/// colour) and, when `with_robots`, other robots as (squared distance, index). The lists are
/// sorted farthest first, so that appending them in order puts the nearest last.
pub fn camera_view(
    view: &WorldView<'_>,
    robot_idx: usize,
    heading_dir: Vec2,
    with_robots: bool,
    pucks_out: &mut Vec<(f64, usize)>,
    robots_out: &mut Vec<(f64, usize)>,
) {
    pucks_out.clear();
    robots_out.clear();
    let position = view.robot_positions[robot_idx];
    let body = view.body;
    let (min, max) = camera_box(body, position, heading_dir, 0.0);
    view.puck_grid.for_each_in_box(min, max, |puck_idx| {
        let puck = &view.pucks[puck_idx];
        let offset = puck.position - position;
        if puck.present && in_camera(body, heading_dir, offset) {
            pucks_out.push((offset.length_squared(), puck_idx));
        }
    });
    if with_robots {
        let (min, max) = camera_box(body, position, heading_dir, view.robot_drift_m);
        view.robot_grid.for_each_in_box(min, max, |other| {
            let offset = view.robot_positions[other] - position;
            if other != robot_idx && in_camera(body, heading_dir, offset) {
                robots_out.push((offset.length_squared(), other));
            }
        });
    }
    let farthest_first = |a: &(f64, usize), b: &(f64, usize)| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1));
    pucks_out.sort_unstable_by(farthest_first);
    robots_out.sort_unstable_by(farthest_first);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;

    fn scene(robots: &[(f64, f64)], pucks: &[(f64, f64, TaskIdx)]) -> (Body, Vec<Vec2>, Grid, Vec<Puck>, PuckGrid) {
        let scenario = config::defaults();
        let body = Body::new(&scenario.world, &scenario.robot);
        let positions: Vec<Vec2> = robots.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let mut robot_grid = Grid::new(body.arena_radius_m, 1.0, 1000);
        robot_grid.rebuild(&positions, |_| true);
        let pucks: Vec<Puck> =
            pucks.iter().map(|&(x, y, colour)| Puck { position: Vec2::new(x, y), colour, present: true }).collect();
        let mut puck_grid = PuckGrid::new(body.arena_radius_m, 2.5, 1000);
        puck_grid.refresh(&pucks);
        (body, positions, robot_grid, pucks, puck_grid)
    }

    fn view<'a>(s: &'a (Body, Vec<Vec2>, Grid, Vec<Puck>, PuckGrid)) -> WorldView<'a> {
        WorldView {
            body: &s.0,
            robot_positions: &s.1,
            robot_grid: &s.2,
            robot_drift_m: 0.0,
            pucks: &s.3,
            puck_grid: &s.4,
        }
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
            let got = ir_sides(&view(&s), 0, heading, TaskIdx::RED, &mut rng);
            assert_eq!(got, want, "others {others:?}");
        }
    }

    #[test]
    fn ir_sees_the_wall_and_a_robot_dead_ahead() {
        // Directly ahead at 0.6 m centre to centre: the sensors at ±12.9° both hit it.
        let s = scene(&[(0.0, 0.0), (0.6, 0.0)], &[]);
        let mut rng = Rng::new(2);
        assert_eq!(ir_sides(&view(&s), 0, 0.0, TaskIdx::RED, &mut rng), (true, true));
        // Facing the wall from 0.4 m inside it: both sides fire.
        let r = s.0.arena_radius_m;
        let s = scene(&[(r - 0.4, 0.0)], &[]);
        assert_eq!(ir_sides(&view(&s), 0, 0.0, TaskIdx::RED, &mut rng), (true, true));
        // Facing the centre from the same place: nothing.
        assert_eq!(ir_sides(&view(&s), 0, std::f64::consts::PI, TaskIdx::RED, &mut rng), (false, false));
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
        wide.camera_cos_half = 180f64.to_radians().cos();
        assert!(in_camera(&wide, east, Vec2::new(-2.0, 0.1)));
        wide.camera_cos_half = 100f64.to_radians().cos();
        assert!(in_camera(&wide, east, Vec2::new(-0.1, 2.0)));
        assert!(!in_camera(&wide, east, Vec2::new(-2.0, 0.1)));
    }

    #[test]
    fn camera_view_orders_nearest_last_and_ignores_what_it_cannot_see() {
        let (r, g) = (TaskIdx::RED, TaskIdx::GREEN);
        let s = scene(&[(0.0, 0.0), (3.0, 0.2)], &[(1.0, 0.0, r), (4.0, 0.5, g), (2.0, 0.1, g), (-1.0, 0.0, r)]);
        let (mut pucks, mut robots) = (Vec::new(), Vec::new());
        camera_view(&view(&s), 0, Vec2::from_angle(0.0), true, &mut pucks, &mut robots);
        let order: Vec<usize> = pucks.iter().map(|p| p.1).collect();
        assert_eq!(order, vec![1, 2, 0]);
        assert_eq!(robots.iter().map(|r| r.1).collect::<Vec<_>>(), vec![1]);
        let nearest_green = nearest_puck_in_view(&view(&s), Vec2::ZERO, 0.0, g).map(|n| n.0);
        assert_eq!(nearest_green, Some(2));
        let grip = nearest_puck_within(&view(&s), Vec2::new(-0.8, 0.0), r, 0.3).map(|n| n.0);
        assert_eq!(grip, Some(3));
    }
}
