//! The velocity motion model (Thrun, Burgard & Fox, Probabilistic Robotics, 5.3): a unicycle
//! that holds `(v, omega)` for `dt` and moves along the exact arc.

use crate::geometry::{Pose, Twist};

/// Below this |omega| (rad/s) the arc is integrated as a straight line: the arc formula divides
/// by omega and loses precision long before it overflows.
pub const STRAIGHT_OMEGA: f64 = 1e-9;

/// The pose after driving `twist` for `dt` seconds from `pose`.
pub fn step(pose: Pose, twist: Twist, dt: f64) -> Pose {
    step_on(pose, pose.theta.sin_cos(), twist, dt).0
}

/// The poses after driving `twist` for `dt`, `2 dt`, ... from `pose`: [`step`] again and again,
/// the same poses to the bit, with one sine and cosine a step rather than two (a step ends at
/// the heading the next one starts from, but where it wraps).
pub fn steps(pose: Pose, twist: Twist, dt: f64) -> impl Iterator<Item = Pose> {
    let mut at = (pose, pose.theta.sin_cos());
    std::iter::repeat_with(move || {
        at = step_on(at.0, at.1, twist, dt);
        at.0
    })
}

/// [`step`] from a pose whose heading's sine and cosine are known; with the end heading's.
fn step_on(pose: Pose, (sin, cos): (f64, f64), twist: Twist, dt: f64) -> (Pose, (f64, f64)) {
    let Twist { v, omega } = twist;
    let th1 = pose.theta + omega * dt;
    let (sin1, cos1) = th1.sin_cos();
    let next = if omega.abs() < STRAIGHT_OMEGA {
        Pose::new(pose.x + v * cos * dt, pose.y + v * sin * dt, th1)
    } else {
        let r = v / omega;
        Pose::new(pose.x - r * sin + r * sin1, pose.y + r * cos - r * cos1, th1)
    };
    // A pose's heading is wrapped into (-pi, pi], and there the sine may differ in the last bit.
    let trig = if next.theta == th1 { (sin1, cos1) } else { next.theta.sin_cos() };
    (next, trig)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `step` as written first, a sine and a cosine of each heading.
    fn step_by_sin_and_cos(pose: Pose, twist: Twist, dt: f64) -> Pose {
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

    #[test]
    fn steps_are_step_repeated_to_the_bit() {
        for (v, omega) in [(0.3, 0.0), (0.5, 1e-10), (0.4, 0.8), (-0.2, -1.7), (0.0, 2.0)] {
            let mut p = Pose::new(-1.25, 0.75, 2.9);
            for (k, q) in steps(p, Twist::new(v, omega), 0.1).take(40).enumerate() {
                let one = step(p, Twist::new(v, omega), 0.1);
                p = step_by_sin_and_cos(p, Twist::new(v, omega), 0.1);
                let bits = |p: Pose| [p.x, p.y, p.theta].map(f64::to_bits);
                assert_eq!(bits(one), bits(p), "step {k} of ({v}, {omega})");
                assert_eq!(bits(q), bits(p), "steps {k} of ({v}, {omega})");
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
