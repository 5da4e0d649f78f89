//! Points and angles in the world frame (metres, y up, radians).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A position in the world frame, in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

impl Point {
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }

    pub fn distance(self, other: Point) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    pub fn distance_squared(self, other: Point) -> f64 {
        (self.x - other.x) * (self.x - other.x) + (self.y - other.y) * (self.y - other.y)
    }
}

/// Whether a candidate at squared distance `d2` could be nearer than the best so far, at
/// `best_d2`, when [`Point::distance`] decides: both are within a few ulps of the true value, so
/// a margin of 1e-9 keeps every candidate that `hypot` could rank first. Searches for the
/// nearest of many screen on this and call `hypot` for the few that pass, getting the answer
/// measuring every candidate gets.
#[inline]
pub fn could_be_nearer(d2: f64, best_d2: f64) -> bool {
    d2 <= best_d2 * (1.0 + 1e-9)
}

/// A robot's position and heading: metres and radians, theta wrapped to (-pi, pi].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose { x, y, theta: wrap_angle(theta) }
    }

    pub fn position(&self) -> Point {
        Point::new(self.x, self.y)
    }
}

/// A velocity command: translational `v` (m/s) and rotational `omega` (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    pub v: f64,
    pub omega: f64,
}

impl Twist {
    pub const ZERO: Twist = Twist { v: 0.0, omega: 0.0 };

    pub fn new(v: f64, omega: f64) -> Self {
        Twist { v, omega }
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.sin().atan2(a.cos());
    // atan2 returns [-pi, pi]; -pi is the same heading as pi, and the interval is half-open.
    if w <= -PI { w + 2.0 * PI } else { w }
}

/// The signed difference `a - b`, wrapped to (-pi, pi] (the study's `angle_diff`).
pub fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_angle(a - b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 + 4.0 * PI) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn angle_diff_takes_the_short_way() {
        assert!((angle_diff(PI - 0.1, -PI + 0.1) + 0.2).abs() < 1e-12);
    }
}
