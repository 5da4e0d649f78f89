//! When the robot has passed a waypoint: inside its radius, or beyond the line through it
//! perpendicular to the segment that leads to it.
//!
//! The radius alone lets a robot that arrives wide of a waypoint (a sharp turn taken late, a
//! push of noise) circle back for it, and on a path of small cells it then orbits one waypoint
//! after another. Once past the perpendicular, turning back would only undo progress along the
//! path, so the waypoint counts as passed there too.

use crate::geometry::Point;

/// Whether the robot at `p` has passed `waypoint`, reached along the segment from `from`
/// (`None` when nothing leads to it, as for a drive's first target): within `reach_m` of it,
/// or on the far side of the line through it perpendicular to the segment.
pub fn passed(p: Point, from: Option<Point>, waypoint: Point, reach_m: f64) -> bool {
    if p.distance(waypoint) < reach_m {
        return true;
    }
    match from {
        Some(a) if a != waypoint => {
            let (ux, uy) = (waypoint.x - a.x, waypoint.y - a.y);
            (p.x - waypoint.x) * ux + (p.y - waypoint.y) * uy >= 0.0
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_waypoint_is_passed_inside_its_radius_or_beyond_its_perpendicular() {
        let (a, w) = (Point::new(0.0, 0.0), Point::new(1.0, 0.0));
        // Short of the line and outside the radius: not yet.
        assert!(!passed(Point::new(0.8, 0.5), Some(a), w, 0.05));
        // Inside the radius.
        assert!(passed(Point::new(0.97, 0.0), Some(a), w, 0.05));
        // Wide of the waypoint but beyond the line through it.
        assert!(passed(Point::new(1.01, 0.7), Some(a), w, 0.05));
        assert!(passed(Point::new(1.0, -2.0), Some(a), w, 0.05));
        // With nothing leading to it, only the radius counts.
        assert!(!passed(Point::new(3.0, 0.0), None, w, 0.05));
        assert!(!passed(Point::new(3.0, 0.0), Some(w), w, 0.05));
    }
}
