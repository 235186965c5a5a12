//! Plane geometry the simulator needs: a 2-D vector, angle wrapping, and the two
//! intersection tests everything else is built from (a ray against a disc, a moving
//! disc against a static disc or the arena wall).
//!
//! Everything here is a pure function of its arguments.

use std::f64::consts::{PI, TAU};
use std::ops::{Add, Mul, Sub};

/// A point or displacement in metres, in the arena frame (origin at the arena's centre).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec2 {
    /// East of the centre, in metres.
    pub x: f64,
    /// North of the centre, in metres.
    pub y: f64,
}

impl Vec2 {
    /// The origin (the arena's centre), or no displacement.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// The point or displacement (x, y).
    pub const fn new(x: f64, y: f64) -> Vec2 {
        Vec2 { x, y }
    }

    /// The unit vector at `angle_rad` counter-clockwise from the x axis.
    pub fn from_angle(angle_rad: f64) -> Vec2 {
        let (sin, cos) = crate::math::sin_cos(angle_rad);
        Vec2 { x: cos, y: sin }
    }

    /// The dot product.
    pub fn dot(self, other: Vec2) -> f64 {
        self.x * other.x + self.y * other.y
    }

    /// The squared length (no square root).
    pub fn length_squared(self) -> f64 {
        self.dot(self)
    }

    /// The length.
    pub fn length(self) -> f64 {
        self.length_squared().sqrt()
    }

    /// The squared distance to `other`.
    pub fn distance_squared(self, other: Vec2) -> f64 {
        (self - other).length_squared()
    }

    /// The angle of this vector, in (−π, π].
    pub fn angle_rad(self) -> f64 {
        crate::math::atan2(self.y, self.x)
    }

    /// This vector rotated counter-clockwise by the angle whose unit vector is `by`.
    pub fn rotate(self, by: Vec2) -> Vec2 {
        Vec2::new(self.x * by.x - self.y * by.y, self.x * by.y + self.y * by.x)
    }

    /// Whether both coordinates are finite numbers.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, other: Vec2) -> Vec2 {
        Vec2::new(self.x + other.x, self.y + other.y)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, other: Vec2) -> Vec2 {
        Vec2::new(self.x - other.x, self.y - other.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

/// Wraps an angle into [−π, π).
pub fn wrap_angle_rad(angle_rad: f64) -> f64 {
    let shifted = angle_rad + PI;
    // Within one turn of [0, τ), `rem_euclid` is one exact subtraction or addition (Sterbenz's
    // lemma for τ ≤ x < 2τ; for −τ < x < 0 it adds τ itself), done here without its `fmod`
    // call; the same bits (`wrap_matches_rem_euclid` checks it).
    let reduced = if (0.0..TAU).contains(&shifted) {
        shifted
    } else if shifted < 0.0 && shifted > -TAU {
        shifted + TAU
    } else if (TAU..2.0 * TAU).contains(&shifted) {
        shifted - TAU
    } else {
        shifted.rem_euclid(TAU)
    };
    let wrapped = reduced - PI;
    // rem_euclid can return TAU itself for inputs a hair below a multiple of TAU.
    if wrapped >= PI { wrapped - TAU } else { wrapped }
}

/// Distance along a ray (from `origin`, unit direction `dir`) to the first point of the disc
/// at `centre` with `radius`, or `None` when the ray misses it. An origin inside the disc
/// gives `Some(0.0)`: the sensor is touching the body.
pub fn ray_disc_distance(origin: Vec2, dir: Vec2, centre: Vec2, radius: f64) -> Option<f64> {
    let to_centre = centre - origin;
    let c = to_centre.length_squared() - radius * radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    let b = to_centre.dot(dir);
    if b <= 0.0 {
        return None; // The disc is behind the origin.
    }
    let discriminant = b * b - c;
    if discriminant < 0.0 {
        return None;
    }
    Some(b - discriminant.sqrt())
}

/// Distance along a ray from `origin` (inside the circle of `radius` about the origin of the
/// arena) to that circle.
pub fn ray_wall_distance(origin: Vec2, dir: Vec2, radius: f64) -> f64 {
    let b = origin.dot(dir);
    let c = origin.length_squared() - radius * radius;
    let discriminant = (b * b - c).max(0.0);
    (-b + discriminant.sqrt()).max(0.0)
}

/// The largest fraction `t` in [0, 1] of the displacement `delta` that a disc at `position`
/// can travel before its centre comes within `min_distance` of `obstacle`.
/// A disc that already overlaps may move only away from the obstacle.
pub fn move_fraction_disc(position: Vec2, delta: Vec2, obstacle: Vec2, min_distance: f64) -> f64 {
    let d = position - obstacle;
    let a = delta.length_squared();
    if a == 0.0 {
        return 1.0;
    }
    let b = 2.0 * d.dot(delta);
    if b >= 0.0 {
        return 1.0; // Moving away from (or tangent to) the obstacle.
    }
    let c = d.length_squared() - min_distance * min_distance;
    if c <= 0.0 {
        return 0.0; // Already touching and moving closer.
    }
    let discriminant = b * b - 4.0 * a * c;
    if discriminant < 0.0 {
        return 1.0;
    }
    let t = (-b - discriminant.sqrt()) / (2.0 * a);
    t.clamp(0.0, 1.0)
}

/// The largest fraction `t` in [0, 1] of `delta` that keeps a centre at `position` within
/// `max_radius` of the arena's centre.
pub fn move_fraction_wall(position: Vec2, delta: Vec2, max_radius: f64) -> f64 {
    let a = delta.length_squared();
    if a == 0.0 {
        return 1.0;
    }
    if (position + delta).length_squared() <= max_radius * max_radius {
        return 1.0;
    }
    let b = 2.0 * position.dot(delta);
    let c = position.length_squared() - max_radius * max_radius;
    if c >= 0.0 {
        // On or outside the boundary: only inward moves are allowed, and this one ends outside.
        return 0.0;
    }
    let discriminant = (b * b - 4.0 * a * c).max(0.0);
    ((-b + discriminant.sqrt()) / (2.0 * a)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    /// The shortcut of `wrap_angle_rad` gives the bits of the plain `rem_euclid` form, at the
    /// edges of each case and on a dense sweep of angles over several turns.
    #[test]
    fn wrap_matches_rem_euclid() {
        let reference = |a: f64| {
            let wrapped = (a + PI).rem_euclid(TAU) - PI;
            if wrapped >= PI { wrapped - TAU } else { wrapped }
        };
        let mut angles: Vec<f64> = (-40_000..=40_000).map(|i| f64::from(i) * 1e-4 * 3.7).collect();
        for edge in [-3.0 * PI, -PI, PI, 3.0 * PI, -TAU - PI, TAU - PI, 2.0 * TAU - PI, 0.0, -0.0] {
            let mut below = edge;
            let mut above = edge;
            for _ in 0..4 {
                angles.extend([below, above]);
                below = below.next_down();
                above = above.next_up();
            }
        }
        angles.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300, 123.456]);
        for a in angles {
            assert_eq!(wrap_angle_rad(a).to_bits(), reference(a).to_bits(), "angle {a:e}");
        }
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for (input, expected) in [
            (0.0, 0.0),
            (PI, -PI),
            (-PI, -PI),
            (3.0 * PI / 2.0, -PI / 2.0),
            (-3.0 * PI / 2.0, PI / 2.0),
            (10.0 * TAU + 0.5, 0.5),
        ] {
            let got = wrap_angle_rad(input);
            assert!(close(got, expected), "wrap({input}) = {got}, want {expected}");
            assert!((-PI..PI).contains(&got));
        }
    }

    #[test]
    fn ray_disc_cases() {
        let check = |origin: Vec2, dir: Vec2, centre: Vec2, r: f64, want: Option<f64>| {
            let got = ray_disc_distance(origin, dir, centre, r);
            match (got, want) {
                (Some(g), Some(w)) => assert!(close(g, w), "got {g}, want {w}"),
                (None, None) => {}
                _ => panic!("got {got:?}, want {want:?}"),
            }
        };
        let east = Vec2::new(1.0, 0.0);
        check(Vec2::ZERO, east, Vec2::new(1.0, 0.0), 0.15, Some(0.85));
        check(Vec2::ZERO, east, Vec2::new(-1.0, 0.0), 0.15, None);
        check(Vec2::ZERO, east, Vec2::new(1.0, 0.5), 0.15, None);
        check(Vec2::ZERO, east, Vec2::new(0.1, 0.0), 0.15, Some(0.0));
        // Grazing at exactly the radius.
        check(Vec2::ZERO, east, Vec2::new(1.0, 0.15), 0.15, Some(1.0));
    }

    #[test]
    fn ray_wall_from_centre_and_edge() {
        assert!(close(ray_wall_distance(Vec2::ZERO, Vec2::new(0.0, 1.0), 10.0), 10.0));
        let from = Vec2::new(9.0, 0.0);
        assert!(close(ray_wall_distance(from, Vec2::new(1.0, 0.0), 10.0), 1.0));
        assert!(close(ray_wall_distance(from, Vec2::new(-1.0, 0.0), 10.0), 19.0));
    }

    #[test]
    fn moving_disc_stops_at_contact() {
        let t = move_fraction_disc(Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(1.0, 0.0), 0.3);
        assert!(close(t, 0.7));
        // Moving away from an overlapping obstacle is allowed; towards it is not.
        assert_eq!(move_fraction_disc(Vec2::ZERO, Vec2::new(-1.0, 0.0), Vec2::new(0.1, 0.0), 0.3), 1.0);
        assert_eq!(move_fraction_disc(Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.1, 0.0), 0.3), 0.0);
        // Passing beside it.
        assert_eq!(move_fraction_disc(Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.5, 0.4), 0.3), 1.0);
    }

    #[test]
    fn moving_disc_stops_at_wall() {
        let t = move_fraction_wall(Vec2::new(9.0, 0.0), Vec2::new(2.0, 0.0), 9.5);
        assert!(close(t, 0.25));
        assert_eq!(move_fraction_wall(Vec2::new(9.0, 0.0), Vec2::new(-2.0, 0.0), 9.5), 1.0);
    }
}
