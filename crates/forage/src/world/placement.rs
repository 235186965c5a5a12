//! Random placement: robots at non-overlapping uniform positions, pucks uniform by area in
//! the puck zone, and the shuffles used to pick random subsets.

use std::f64::consts::{PI, TAU};

use crate::rng::{self, Rng};
use crate::world::geometry::Vec2;

/// Tries per robot before rejection sampling gives way to the lattice.
const TRIES_PER_ROBOT: usize = 1000;

/// A uniform point (by area) in the disc of `radius_m` about the arena's centre.
pub fn puck_position(rng: &mut Rng, radius_m: f64) -> Vec2 {
    let r = radius_m * rng::uniform(rng).sqrt();
    let angle = rng::uniform(rng) * TAU - PI;
    Vec2::from_angle(angle) * r
}

/// Fisher–Yates shuffle.
pub fn shuffle<T>(rng: &mut Rng, items: &mut [T]) {
    let n = items.len();
    partial_shuffle(rng, items, n);
}

/// Moves a uniform random choice of `k` items to the front of `items`, in random order.
/// Invariant: k ≤ items.len().
pub fn partial_shuffle<T>(rng: &mut Rng, items: &mut [T], k: usize) {
    assert!(k <= items.len(), "cannot choose {k} of {}", items.len());
    for i in 0..k.min(items.len().saturating_sub(1)) {
        let j = i + rng::index(rng, items.len() - i);
        items.swap(i, j);
    }
}

/// Visits the sites of a hexagonal lattice with the given spacing whose points lie within
/// `radius_m` of the origin, row by row. Returns how many there are.
pub fn hex_sites(radius_m: f64, spacing_m: f64, mut visit: impl FnMut(Vec2)) -> usize {
    let row_step = spacing_m * 3f64.sqrt() / 2.0;
    let rows = (radius_m / row_step).floor() as i64;
    let mut count = 0;
    for row in -rows..=rows {
        let y = row as f64 * row_step;
        let half_chord = (radius_m * radius_m - y * y).max(0.0).sqrt();
        let offset = if row.rem_euclid(2) == 1 { spacing_m / 2.0 } else { 0.0 };
        let first = ((-half_chord - offset) / spacing_m).ceil() as i64;
        let last = ((half_chord - offset) / spacing_m).floor() as i64;
        for col in first..=last {
            let site = Vec2::new(col as f64 * spacing_m + offset, y);
            if site.length_squared() <= radius_m * radius_m {
                visit(site);
                count += 1;
            }
        }
    }
    count
}

/// The lattice spacing used when robots are packed: a hair over one diameter apart.
pub fn lattice_spacing_m(robot_radius_m: f64) -> f64 {
    2.0 * robot_radius_m * (1.0 + 1e-6)
}

/// How many robots of `robot_radius_m` the arena can hold with centres within
/// `centre_limit_m` of its centre: the placement below always succeeds up to this number.
pub fn robot_capacity(centre_limit_m: f64, robot_radius_m: f64) -> usize {
    if centre_limit_m < 0.0 {
        return 0;
    }
    hex_sites(centre_limit_m, lattice_spacing_m(robot_radius_m), |_| {})
}

/// `n` non-overlapping robot centres, uniform within `centre_limit_m`, by rejection sampling;
/// a crowd too dense for that is placed on a random subset of a hexagonal lattice instead.
/// Invariant: n ≤ robot_capacity(centre_limit_m, robot_radius_m).
pub fn place_robots(rng: &mut Rng, n: usize, centre_limit_m: f64, robot_radius_m: f64) -> Vec<Vec2> {
    let min_gap = 2.0 * robot_radius_m;
    let cell_m = min_gap.max(2.0 * centre_limit_m / ((4 * n.max(1)) as f64).sqrt());
    let mut cells = CellList::new(centre_limit_m, cell_m, n);
    let mut positions = Vec::with_capacity(n);
    let mut tries = 0;
    while positions.len() < n && tries < TRIES_PER_ROBOT * n.max(1) {
        tries += 1;
        let candidate = puck_position(rng, centre_limit_m);
        if cells.is_clear(&positions, candidate, min_gap) {
            cells.insert(positions.len(), candidate);
            positions.push(candidate);
        }
    }
    if positions.len() == n {
        return positions;
    }
    let mut sites = Vec::new();
    let capacity = hex_sites(centre_limit_m, lattice_spacing_m(robot_radius_m), |site| sites.push(site));
    assert!(n <= capacity, "validation lets through {n} robots where {capacity} fit");
    partial_shuffle(rng, &mut sites, n);
    sites.truncate(n);
    sites
}

/// A grid of singly-linked cell lists for incremental insertion during placement.
struct CellList {
    origin_m: f64,
    cell_m: f64,
    cols: usize,
    head: Vec<u32>,
    next: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl CellList {
    fn new(radius_m: f64, cell_m: f64, capacity: usize) -> CellList {
        let cols = ((2.0 * radius_m / cell_m).ceil() as usize).max(1);
        CellList {
            origin_m: -radius_m,
            cell_m,
            cols,
            head: vec![NONE; cols * cols],
            next: Vec::with_capacity(capacity),
        }
    }

    fn coord(&self, v: f64) -> usize {
        (((v - self.origin_m) / self.cell_m).floor().max(0.0) as usize).min(self.cols - 1)
    }

    fn insert(&mut self, idx: usize, p: Vec2) {
        let cell = self.coord(p.y) * self.cols + self.coord(p.x);
        debug_assert_eq!(self.next.len(), idx);
        self.next.push(self.head[cell]);
        self.head[cell] = idx as u32;
    }

    fn is_clear(&self, positions: &[Vec2], p: Vec2, min_gap: f64) -> bool {
        let (x0, x1) = (self.coord(p.x - min_gap), self.coord(p.x + min_gap));
        let (y0, y1) = (self.coord(p.y - min_gap), self.coord(p.y + min_gap));
        for row in y0..=y1 {
            for col in x0..=x1 {
                let mut idx = self.head[row * self.cols + col];
                while idx != NONE {
                    if positions[idx as usize].distance_squared(p) < min_gap * min_gap {
                        return false;
                    }
                    idx = self.next[idx as usize];
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placed_robots_never_overlap_and_stay_inside() {
        for (n, limit) in [(20, 9.86), (300, 5.0), (1, 0.1)] {
            let mut rng = Rng::new(n as u128);
            let positions = place_robots(&mut rng, n, limit, 0.15);
            assert_eq!(positions.len(), n);
            for (i, a) in positions.iter().enumerate() {
                assert!(a.length() <= limit + 1e-12);
                for b in &positions[i + 1..] {
                    assert!(a.distance_squared(*b) >= 0.3 * 0.3 - 1e-12);
                }
            }
        }
    }

    #[test]
    fn a_packed_arena_falls_back_to_the_lattice() {
        let capacity = robot_capacity(3.0, 0.15);
        assert!(capacity > 300, "capacity {capacity}");
        let mut rng = Rng::new(4);
        let positions = place_robots(&mut rng, capacity, 3.0, 0.15);
        assert_eq!(positions.len(), capacity);
        for (i, a) in positions.iter().enumerate() {
            for b in &positions[i + 1..] {
                assert!(a.distance_squared(*b) >= 0.3 * 0.3);
            }
        }
    }

    #[test]
    fn puck_positions_are_uniform_by_area() {
        let mut rng = Rng::new(8);
        let n = 100_000;
        let inner = (0..n).filter(|_| puck_position(&mut rng, 10.0).length() < 10.0 / 2f64.sqrt()).count();
        // Half the area lies within r/√2.
        assert!((inner as f64 / n as f64 - 0.5).abs() < 0.01);
    }
}
