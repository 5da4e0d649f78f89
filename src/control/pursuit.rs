//! Regulated pure pursuit (Macenski, Singh, Martín, Ginés, "Regulated Pure Pursuit for Robot
//! Path Tracking", Autonomous Robots 2023): steer on the arc through a point of the path a
//! lookahead distance ahead, the distance growing with speed; slow down in tight turns, near the
//! goal and before obstacles; turn in place when the path lies far to the side.
//!
//! Each step: the path point nearest the robot, then the point `L` further along it
//! (`L = clamp(t_L |v|, L_min, L_max)`); in the robot's frame that point is at `(x, y)`, distance
//! `d`, angle `a`. With `|a|` above `rotate_threshold` the robot turns in place toward it
//! (`v = 0`). Otherwise the arc's curvature is `k = 2 y / d²`, the speed `v_max`, cut to
//! `v_max r / r_min` on arcs of radius `r < r_min`, to `v_max s / s_approach` within `s_approach`
//! of the path's end (but not below `v_approach_min`), and by the collision check: the arc is
//! followed ahead for `horizon` seconds on the known map and the speed halved until it stays
//! clear, down to a stop. Every command then passes the acceleration limits.

use super::{ControlInput, Controller, Limits};
use crate::geometry::{Point, Twist, angle_diff};
use serde::{Deserialize, Serialize};

/// Parameters, with Nav2's names where they have them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PursuitParams {
    /// Cruise speed, m/s (at most the limits' v_max).
    pub desired_linear_vel: f64,
    /// Lookahead time, s: L = t |v|.
    pub lookahead_time: f64,
    pub min_lookahead_dist: f64,
    pub max_lookahead_dist: f64,
    /// Turn in place above this heading error to the lookahead point, rad.
    pub rotate_to_heading_min_angle: f64,
    /// Turn rate when turning in place, rad/s.
    pub rotate_to_heading_angular_vel: f64,
    /// Arcs tighter than this radius are driven slower, m.
    pub regulated_linear_scaling_min_radius: f64,
    /// Slow down within this distance of the path's end, m.
    pub approach_velocity_scaling_dist: f64,
    /// The slowest approach speed, m/s.
    pub min_approach_linear_velocity: f64,
    /// How far ahead the arc is checked for obstacles, s.
    pub max_allowed_time_to_collision: f64,
}

impl Default for PursuitParams {
    fn default() -> Self {
        PursuitParams {
            desired_linear_vel: 0.4,
            lookahead_time: 1.5,
            min_lookahead_dist: 0.3,
            max_lookahead_dist: 0.9,
            rotate_to_heading_min_angle: 0.785,
            rotate_to_heading_angular_vel: 1.8,
            regulated_linear_scaling_min_radius: 0.9,
            approach_velocity_scaling_dist: 0.6,
            min_approach_linear_velocity: 0.05,
            max_allowed_time_to_collision: 1.0,
        }
    }
}

/// The regulated pure pursuit controller behind speed and acceleration limits.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PurePursuit {
    pub params: PursuitParams,
    pub limits: Limits,
}

/// The point of the polyline `path` nearest to `p`, as (segment, point), and the length from it
/// to the end of the path.
fn nearest(path: &[Point], p: Point) -> (usize, Point) {
    let mut best = (0, path[0], f64::INFINITY);
    for (k, w) in path.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let (ux, uy) = (b.x - a.x, b.y - a.y);
        let len2 = ux * ux + uy * uy;
        let t = if len2 > 0.0 { (((p.x - a.x) * ux + (p.y - a.y) * uy) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let q = Point::new(a.x + t * ux, a.y + t * uy);
        let d = q.distance(p);
        if d < best.2 {
            best = (k, q, d);
        }
    }
    (best.0, best.1)
}

/// The point `dist` metres along `path` from `from` (on segment `seg`), or the path's end; and
/// the length from `from` to the end.
fn along(path: &[Point], seg: usize, from: Point, dist: f64) -> (Point, f64) {
    let mut left = dist;
    let mut at = from;
    let mut found = None;
    let mut remaining = 0.0;
    for &next in &path[(seg + 1).min(path.len())..] {
        let step = at.distance(next);
        if found.is_none() {
            if step >= left && step > 0.0 {
                let t = left / step;
                found = Some(Point::new(at.x + t * (next.x - at.x), at.y + t * (next.y - at.y)));
            } else {
                left -= step;
            }
        }
        remaining += step;
        at = next;
    }
    (found.unwrap_or(*path.last().expect("a path has a point")), remaining)
}

impl PurePursuit {
    pub fn new(params: PursuitParams, limits: Limits) -> Self {
        PurePursuit { params, limits }
    }

    /// Whether following (v, omega) from `pose` for the horizon stays off obstacle cells.
    fn clear(&self, input: &ControlInput, v: f64, omega: f64) -> bool {
        let Some(known) = input.known else { return true };
        let steps = (self.params.max_allowed_time_to_collision / input.dt).ceil() as usize;
        let mut pose = input.pose;
        let here = known.spec().world_to_cell(pose.position());
        // Inside an obstacle's zone already (noise put it there), every way out crosses the zone:
        // the planner's path is the way out, and the check would only hold the robot in place.
        if here.is_some_and(|c| known.is_obstacle(c)) {
            return true;
        }
        for _ in 0..steps {
            pose = super::motion_model::step(pose, Twist::new(v, omega), input.dt);
            match known.spec().world_to_cell(pose.position()) {
                // Leaving the cell it stands in (if that is an obstacle already) is allowed.
                Some(c) if Some(c) != here && known.is_obstacle(c) => return false,
                None => return false,
                _ => {}
            }
        }
        true
    }

    /// Whether the straight line from the robot to `p` crosses only cells it has sensed and
    /// found free (its own cell aside): a chord through unseen space could cross anything.
    fn in_sight(&self, input: &ControlInput, p: Point) -> bool {
        let Some(known) = input.known else { return true };
        let spec = known.spec();
        let here = spec.world_to_cell(input.pose.position());
        let from = input.pose.position();
        let n = (from.distance(p) / (spec.cell_m() / 4.0)).ceil().max(1.0) as usize;
        (1..=n).all(|k| {
            let t = k as f64 / n as f64;
            let q = Point::new(from.x + t * (p.x - from.x), from.y + t * (p.y - from.y));
            match spec.world_to_cell(q) {
                Some(c) => Some(c) == here || (known.is_sensed(c) && !known.is_obstacle(c)),
                None => false,
            }
        })
    }

    /// How far the robot can go along the arc of curvature `k` (at most `reach` metres) through
    /// cells it has sensed and found free: beyond, it has seen nothing, and it must be able to
    /// stop before it gets there.
    fn known_free(&self, input: &ControlInput, k: f64, reach: f64) -> f64 {
        let Some(known) = input.known else { return reach };
        let here = known.spec().world_to_cell(input.pose.position());
        if here.is_some_and(|c| known.is_obstacle(c)) {
            return reach;
        }
        let step = known.spec().cell_m() / 4.0;
        let mut pose = input.pose;
        let mut gone = 0.0;
        while gone < reach {
            pose = super::motion_model::step(pose, Twist::new(step, step * k), 1.0);
            gone += step;
            match known.spec().world_to_cell(pose.position()) {
                Some(c) if Some(c) == here => {}
                Some(c) if known.is_sensed(c) && !known.is_obstacle(c) => {}
                _ => return gone - step,
            }
        }
        reach
    }

    /// The command before limits.
    pub fn desired(&self, input: &ControlInput) -> Twist {
        let p = &self.params;
        let pose = input.pose;
        let path = if input.path.is_empty() { std::slice::from_ref(&input.target) } else { input.path };
        // A path of one point is the segment from the robot to it.
        let single = [pose.position(), path[0]];
        let full: &[Point] = if path.len() == 1 { &single } else { path };
        let (seg, from) = nearest(full, pose.position());
        let lookahead =
            (p.lookahead_time * input.previous.v.abs()).clamp(p.min_lookahead_dist, p.max_lookahead_dist);
        // The lookahead point must be in sight: shorten the lookahead while the straight line to
        // it crosses a known obstacle (pure pursuit would otherwise cut the corner into it).
        let mut reach = lookahead;
        let (mut goal_point, mut remaining) = along(full, seg, from, reach);
        while reach > 0.02 && !self.in_sight(input, goal_point) {
            reach *= 0.5;
            (goal_point, remaining) = along(full, seg, from, reach);
        }
        if remaining < 1e-9 && from.distance(pose.position()) < 0.02 {
            return Twist::ZERO; // at the path's end
        }
        let (dx, dy) = (goal_point.x - pose.x, goal_point.y - pose.y);
        let (s, c) = pose.theta.sin_cos();
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        let d2 = (x * x + y * y).max(1e-12);
        let alpha = angle_diff(dy.atan2(dx), pose.theta);
        if alpha.abs() > p.rotate_to_heading_min_angle && remaining > 0.05 {
            return Twist::new(0.0, p.rotate_to_heading_angular_vel.copysign(alpha));
        }
        let curvature = 2.0 * y / d2;
        let mut v = p.desired_linear_vel.min(self.limits.v_max);
        let radius = 1.0 / curvature.abs().max(1e-9);
        if radius < p.regulated_linear_scaling_min_radius {
            v *= radius / p.regulated_linear_scaling_min_radius;
        }
        let to_end = remaining + from.distance(pose.position());
        if to_end < p.approach_velocity_scaling_dist {
            v = v.min((v * to_end / p.approach_velocity_scaling_dist).max(p.min_approach_linear_velocity));
        }
        // No faster than it can stop within what it has seen ahead: v² / (2 dv_max) <= free.
        let free = self.known_free(input, curvature, v * v / (2.0 * self.limits.dv_max) + 0.5);
        v = v.min((2.0 * self.limits.dv_max * free).sqrt().max(p.min_approach_linear_velocity));
        // Slower until the arc ahead stays clear of what the robot knows, down to a stop.
        for _ in 0..4 {
            if self.clear(input, v, v * curvature) {
                return Twist::new(v, v * curvature);
            }
            v *= 0.5;
        }
        if self.clear(input, 0.0, 0.0) {
            Twist::new(0.0, alpha.signum() * p.rotate_to_heading_angular_vel * 0.5)
        } else {
            Twist::new(0.0, 0.0)
        }
    }
}

impl Controller for PurePursuit {
    fn command(&mut self, input: &ControlInput) -> Twist {
        self.limits.apply(input.previous, self.desired(input), input.dt)
    }

    fn limits(&self) -> &Limits {
        &self.limits
    }

    fn wants_thinned_path(&self) -> bool {
        true
    }

    fn name(&self) -> &'static str {
        "pursuit"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose;

    fn input<'a>(pose: Pose, previous: Twist, path: &'a [Point]) -> ControlInput<'a> {
        ControlInput { pose, previous, target: path[0], path, known: None, dt: 0.1 }
    }

    #[test]
    fn turns_in_place_toward_a_path_behind_and_drives_a_straight_one() {
        let c = PurePursuit::default();
        let behind = [Point::new(-1.0, 0.0), Point::new(-2.0, 0.0)];
        let t = c.desired(&input(Pose::new(0.0, 0.0, 0.0), Twist::ZERO, &behind));
        assert_eq!(t.v, 0.0);
        assert!(t.omega.abs() > 1.0);
        let ahead = [Point::new(1.0, 0.0), Point::new(3.0, 0.0)];
        let t = c.desired(&input(Pose::new(0.0, 0.0, 0.0), Twist::new(0.3, 0.0), &ahead));
        assert!((t.v - 0.4).abs() < 1e-12 && t.omega.abs() < 1e-9, "{t:?}");
    }

    #[test]
    fn drives_to_the_end_of_a_bent_path_within_the_limits() {
        let mut c = PurePursuit::default();
        let path = [Point::new(1.0, 0.0), Point::new(1.0, 1.0), Point::new(2.0, 1.5)];
        let (mut pose, mut twist) = (Pose::new(0.0, 0.0, 0.0), Twist::ZERO);
        let mut arrived = false;
        for _ in 0..400 {
            let next = c.command(&input(pose, twist, &path));
            assert!(c.limits.allows(twist, next, 0.1));
            twist = next;
            pose = crate::control::motion_model::step(pose, twist, 0.1);
            // Near the path (from the start on) all the way.
            let (_, q) = nearest(&[Point::new(0.0, 0.0), path[0], path[1], path[2]], pose.position());
            assert!(q.distance(pose.position()) < 0.3, "{pose:?} strays from the path");
            if pose.position().distance(Point::new(2.0, 1.5)) < 0.05 {
                arrived = true;
                break;
            }
        }
        assert!(arrived, "{pose:?}");
    }
}
