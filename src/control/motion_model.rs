//! The velocity motion model (Thrun, Burgard & Fox, Probabilistic Robotics, 5.3): a unicycle
//! that holds `(v, omega)` for `dt` and moves along the exact arc.

use crate::geometry::{Point, Pose, Twist};

/// Below this |omega| (rad/s) the arc is integrated as a straight line: the arc formula divides
/// by omega and loses precision long before it overflows.
pub const STRAIGHT_OMEGA: f64 = 1e-9;

/// The pose after driving `twist` for `dt` seconds from `pose`.
pub fn step(pose: Pose, twist: Twist, dt: f64) -> Pose {
    let Twist { v, omega } = twist;
    let th = pose.theta;
    if omega.abs() < STRAIGHT_OMEGA {
        Pose::new(pose.x + v * th.cos() * dt, pose.y + v * th.sin() * dt, th + omega * dt)
    } else {
        let r = v / omega;
        let th1 = th + omega * dt;
        Pose::new(pose.x - r * th.sin() + r * th1.sin(), pose.y + r * th.cos() - r * th1.cos(), th1)
    }
}

/// Points every `ds` metres (backwards for `ds < 0`) along the arc of curvature `k` from `pose`,
/// for the controllers' look ahead: in closed form about the arc's centre, each turned from the
/// one before by `ds k`, with one sine and cosine for the whole arc (stepping the motion model,
/// its headings wrapped, takes three sines and cosines and an arctangent a point). The rotation's
/// rounding moves a point by about 1e-16 m; [`step`] repeated rounds differently, by as much.
pub fn arc_points(pose: Pose, ds: f64, k: f64) -> impl Iterator<Item = Point> {
    let turn = ds * k;
    let straight = turn.abs() < STRAIGHT_OMEGA;
    let (s0, c0) = pose.theta.sin_cos();
    let r = if straight { 0.0 } else { 1.0 / k };
    let (cx, cy) = (pose.x - r * s0, pose.y + r * c0);
    let (st, ct) = turn.sin_cos();
    let (mut s, mut c, mut n) = (s0, c0, 0.0);
    std::iter::repeat_with(move || {
        n += 1.0;
        if straight {
            Point::new(pose.x + n * ds * c0, pose.y + n * ds * s0)
        } else {
            (s, c) = (s * ct + c * st, c * ct - s * st);
            Point::new(cx + r * s, cy - r * c)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn arc_points_are_the_motion_models_poses_but_for_rounding() {
        for (v, omega) in [(0.3, 0.0), (0.5, 1e-10), (0.4, 0.8), (-0.2, -1.7), (0.15, 6.0)] {
            let mut p = Pose::new(-1.25, 0.75, 2.9);
            let k = omega / v;
            // Below 1e-9 rad a point the arc is a line, where the motion model still turns the
            // heading (by 1e-11 rad a step here, 4e-10 m over 40 steps).
            let tolerance = if (omega * 0.1f64).abs() < STRAIGHT_OMEGA { 1e-9 } else { 1e-14 };
            for (n, q) in arc_points(p, v * 0.1, k).take(40).enumerate() {
                p = step(p, Twist::new(v, omega), 0.1);
                assert!(
                    q.distance(p.position()) < tolerance,
                    "point {n} of ({v}, {omega}): {q:?} against {p:?}"
                );
            }
        }
    }

    #[test]
    fn straight_line_is_v_t_along_the_heading() {
        let mut p = Pose::new(1.0, 2.0, PI / 6.0);
        for _ in 0..100 {
            p = step(p, Twist::new(0.3, 0.0), 0.1);
        }
        assert!((p.x - (1.0 + 3.0 * (PI / 6.0).cos())).abs() < 1e-12);
        assert!((p.y - (2.0 + 3.0 * (PI / 6.0).sin())).abs() < 1e-12);
    }

    #[test]
    fn a_full_circle_returns_to_its_start() {
        // Radius |v / omega| = 0.5 m; one revolution takes 2 pi / omega.
        let (v, omega) = (0.4, 0.8);
        let n = 1000;
        let dt = 2.0 * PI / omega / n as f64;
        let start = Pose::new(-1.0, 0.5, 0.3);
        let mut p = start;
        let mut farthest: f64 = 0.0;
        for _ in 0..n {
            p = step(p, Twist::new(v, omega), dt);
            farthest = farthest.max(p.position().distance(start.position()));
        }
        assert!(p.position().distance(start.position()) < 1e-9, "{p:?}");
        assert!((crate::geometry::angle_diff(p.theta, start.theta)).abs() < 1e-9);
        assert!((farthest - 2.0 * v / omega).abs() < 1e-3, "diameter {farthest}");
    }

    #[test]
    fn one_arc_step_lands_on_the_circle() {
        let (v, omega, dt) = (1.0, 2.0, 0.7);
        let p = step(Pose::new(0.0, 0.0, 0.0), Twist::new(v, omega), dt);
        // Centre of the circle is (0, v/omega); the point stays at radius v/omega from it.
        let r = v / omega;
        assert!(((p.x).hypot(p.y - r) - r).abs() < 1e-12);
        assert!((p.theta - omega * dt).abs() < 1e-12);
    }
}
