//! Regulated pure pursuit (Macenski, Singh, Martín, Ginés, "Regulated Pure Pursuit for Robot
//! Path Tracking", Autonomous Robots 2023): steer on the arc through a point of the path a
//! lookahead distance ahead, the distance growing with speed; slow down in tight turns, near the
//! goal and before obstacles; turn in place when the path lies far to the side.
//!
//! Each step: the path point nearest the robot, then the point `L` further along it
//! (`L = clamp(t_L |v|, L_min, L_max)`, halved while the chord to it crosses a cell not sensed
//! free); in the robot's frame that point is at `(x, y)`, distance `d`, angle `a`. With `|a|`
//! above `rotate_threshold` the robot turns in place toward it (`v = 0`); close behind it, it
//! backs up to it. Otherwise the arc's curvature is `k = 2 y / d²`, the speed `v_max`, cut to
//! `v_max r / r_min` on arcs of radius `r < r_min`, to `v_max s / s_approach` within `s_approach`
//! of the path's end (but not below `v_approach_min`), to what stops it half a cell short of the
//! first cell not sensed free along the arc asked for and the arc it is on, and by the collision
//! check: the arc is followed ahead for `horizon` seconds on the known map and the speed halved
//! until it stays clear. Every command then passes the acceleration limits.

use super::{ControlInput, Controller, Limits};
use crate::geometry::{Point, Twist, angle_diff, could_be_nearer};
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
    /// Within this distance of a known obstacle cell the speed falls in proportion, m (0: off,
    /// the default: under the study's noise, which does not shrink with the speed, a slower
    /// robot only spends longer near the obstacle; measured with `gridnav eval`, 0.3 m with a
    /// floor of 0.5 more than doubled the time in inflated cells of every following group).
    pub cost_scaling_dist: f64,
    /// ... but not below this share of it.
    pub cost_scaling_min_factor: f64,
    /// Room kept beyond the stopping distance before a cell not sensed free, m.
    pub stop_margin: f64,
    /// Turn in place rather than creep where the arc has no room and the lookahead point lies
    /// more than this far to the side, rad.
    pub rotate_when_blocked_angle: f64,
    /// Back up to a lookahead point behind the robot (beyond `reverse_min_angle`) and closer
    /// than `max_reverse_dist`, at most at `max_reverse_vel`.
    pub allow_reversing: bool,
    pub reverse_min_angle: f64,
    pub max_reverse_dist: f64,
    pub max_reverse_vel: f64,
}

impl Default for PursuitParams {
    fn default() -> Self {
        PursuitParams {
            desired_linear_vel: 0.5,
            lookahead_time: 1.5,
            min_lookahead_dist: 0.3,
            max_lookahead_dist: 0.9,
            rotate_to_heading_min_angle: 0.785,
            rotate_to_heading_angular_vel: 1.8,
            regulated_linear_scaling_min_radius: 0.9,
            approach_velocity_scaling_dist: 0.6,
            min_approach_linear_velocity: 0.1,
            max_allowed_time_to_collision: 1.0,
            cost_scaling_dist: 0.0,
            cost_scaling_min_factor: 0.5,
            stop_margin: 0.1,
            rotate_when_blocked_angle: 0.2,
            allow_reversing: true,
            reverse_min_angle: 2.3,
            max_reverse_dist: 0.25,
            max_reverse_vel: 0.15,
        }
    }
}

/// The regulated pure pursuit controller behind speed and acceleration limits.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PurePursuit {
    pub params: PursuitParams,
    pub limits: Limits,
}

/// The point of the segment from `a` to `b` nearest to `p`.
fn closest_on_segment(a: Point, b: Point, p: Point) -> Point {
    let (ux, uy) = (b.x - a.x, b.y - a.y);
    let len2 = ux * ux + uy * uy;
    let t = if len2 > 0.0 { (((p.x - a.x) * ux + (p.y - a.y) * uy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    Point::new(a.x + t * ux, a.y + t * uy)
}

/// The point of the polyline `path` nearest to `p`, as (segment, point): the first of equally
/// near ones by `hypot`, screened on squared distances ([`could_be_nearer`]).
fn nearest(path: &[Point], p: Point) -> (usize, Point) {
    let mut best = (0, path[0], f64::INFINITY);
    let mut best_d2 = f64::INFINITY;
    for (k, w) in path.windows(2).enumerate() {
        let q = closest_on_segment(w[0], w[1], p);
        let d2 = q.distance_squared(p);
        if !could_be_nearer(d2, best_d2) {
            continue;
        }
        let d = q.distance(p);
        if d < best.2 {
            best = (k, q, d);
            best_d2 = d2;
        }
    }
    (best.0, best.1)
}

/// The point `dist` metres along `path` from `from` (on segment `seg`), or the path's end; and
/// the length from `from` to the end, summed only until it passes `enough` (the callers compare
/// it with thresholds below that, and a sum of lengths only grows).
fn along(path: &[Point], seg: usize, from: Point, dist: f64, enough: f64) -> (Point, f64) {
    let mut left = dist;
    let mut at = from;
    let mut found = None;
    let mut remaining = 0.0;
    for &next in &path[(seg + 1).min(path.len())..] {
        if found.is_some() && remaining > enough {
            break;
        }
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

/// A point as the robot sees it: `(x, y)` in its frame (x ahead), the squared distance and the
/// bearing from its heading. The arc through it has curvature `2 y / d2`.
struct Seen {
    x: f64,
    y: f64,
    d2: f64,
    alpha: f64,
}

impl Seen {
    fn from(pose: crate::geometry::Pose, p: Point) -> Seen {
        let (dx, dy) = (p.x - pose.x, p.y - pose.y);
        let (s, c) = pose.theta.sin_cos();
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        Seen { x, y, d2: (x * x + y * y).max(1e-12), alpha: angle_diff(dy.atan2(dx), pose.theta) }
    }
}

impl PurePursuit {
    pub fn new(params: PursuitParams, limits: Limits) -> Self {
        PurePursuit { params, limits }
    }

    /// Whether following (v, omega) from `pose` for the horizon stays off obstacle cells.
    fn clear(&self, input: &ControlInput, v: f64, omega: f64) -> bool {
        let Some(known) = input.known else { return true };
        let steps = (self.params.max_allowed_time_to_collision / input.dt).ceil() as usize;
        let here = known.spec().world_to_cell(input.pose.position());
        // Inside an obstacle's zone already (noise put it there), every way out crosses the zone:
        // the planner's path is the way out, and the check would only hold the robot in place.
        if here.is_some_and(|c| known.is_obstacle(c)) {
            return true;
        }
        // Where the arc takes it every step, in closed form: stepping the motion model (its
        // headings wrapped) cost pursuit a fifth of its instructions in the Q12 controller
        // drives (950 -> 748 M). (Turning in place, it stays where it is.)
        let k = if v == 0.0 { 0.0 } else { omega / v };
        for at in super::motion_model::arc_points(input.pose, v * input.dt, k).take(steps) {
            match known.spec().world_to_cell(at) {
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
    fn known_free(&self, input: &ControlInput, sign: f64, k: f64, reach: f64) -> f64 {
        let Some(known) = input.known else { return reach };
        let here = known.spec().world_to_cell(input.pose.position());
        if here.is_some_and(|c| known.is_obstacle(c)) {
            return reach;
        }
        let step = known.spec().cell_m() / 4.0;
        let mut points = super::motion_model::arc_points(input.pose, sign * step, k);
        let mut gone = 0.0;
        while gone < reach
            && let Some(at) = points.next()
        {
            gone += step;
            match known.spec().world_to_cell(at) {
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
        // Pushed into an obstacle's zone, it takes the shortest way back to the path rather than
        // the long arc to a far lookahead point.
        let inside = input
            .known
            .is_some_and(|k| k.spec().world_to_cell(pose.position()).is_some_and(|c| k.is_obstacle(c)));
        let mut reach = if inside { p.min_lookahead_dist * 0.25 } else { lookahead };
        // `remaining` is compared with 0.05 m and the approach distance only.
        let enough = p.approach_velocity_scaling_dist.max(0.05);
        let (mut goal_point, mut remaining) = along(full, seg, from, reach, enough);
        while reach > 0.02 && !self.in_sight(input, goal_point) {
            reach *= 0.5;
            (goal_point, remaining) = along(full, seg, from, reach, enough);
        }
        if remaining < 1e-9 && from.distance(pose.position()) < 0.02 {
            return Twist::ZERO; // at the path's end
        }
        let Seen { x, y, d2, alpha } = Seen::from(pose, goal_point);
        // Behind and close (overshot, or pushed past it by noise): back up to it on the arc.
        let reversing = p.allow_reversing
            && x < 0.0
            && alpha.abs() > p.reverse_min_angle
            && d2.sqrt() < p.max_reverse_dist;
        if alpha.abs() > p.rotate_to_heading_min_angle && remaining > 0.05 && !reversing {
            return self.rotate_toward(alpha);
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
        // Cost-regulated: slower close to what it knows is an obstacle, where noise has the least
        // room.
        if p.cost_scaling_dist > 0.0
            && let Some(d) = self.obstacle_distance(input, p.cost_scaling_dist)
        {
            v *= (d / p.cost_scaling_dist).max(p.cost_scaling_min_factor);
        }
        if reversing {
            v = v.min(p.max_reverse_vel);
        }
        // No faster than it can stop, with a margin, within what it has seen to be free along
        // the arc: v^2 / (2 dv_max) <= free - margin. Where that leaves no room to roll, it turns
        // in place toward the lookahead point (the chord to it is in sight) instead of creeping
        // along an arc that bulges into the unknown or an obstacle.
        let sign = if reversing { -1.0 } else { 1.0 };
        let margin = if input.known.is_some() { p.stop_margin } else { 0.0 };
        let stop = v * v / (2.0 * self.limits.dv_max) + margin;
        // Both along the arc it is asked to take and along the one it is on: braking from the
        // speed it has, it keeps to the latter for a while.
        let now = input.previous;
        let k_now = if now.v.abs() > 1e-6 { now.omega / now.v } else { curvature };
        let free = self.known_free(input, sign, curvature, stop + 0.5).min(self.known_free(
            input,
            now.v.signum().max(sign.min(0.0)),
            k_now,
            stop + 0.5,
        ));
        let room = (free - margin).max(0.0);
        let v_room = (2.0 * self.limits.dv_max * room).sqrt();
        if v_room < p.min_approach_linear_velocity && alpha.abs() > p.rotate_when_blocked_angle && !reversing
        {
            return self.rotate_toward(alpha);
        }
        v = v.min(v_room.max(p.min_approach_linear_velocity));
        // Slower until the arc ahead stays clear of what the robot knows, down to a stop.
        for _ in 0..4 {
            if self.clear(input, sign * v, sign * v * curvature) {
                return Twist::new(sign * v, sign * v * curvature);
            }
            v *= 0.5;
        }
        // Every arc toward the lookahead point is blocked: a plan that cuts a corner of the zone
        // passes exactly through the corner point, and a robot a few millimetres off that line
        // finds no way on. Creep to the next waypoint as the study's controller would.
        self.creep_to(input, input.target)
    }

    /// Toward `to` at the slowest speed, turning in place first where it lies far to the side.
    fn creep_to(&self, input: &ControlInput, to: Point) -> Twist {
        let p = &self.params;
        let pose = input.pose;
        let Seen { y, d2, alpha, .. } = Seen::from(pose, to);
        if alpha.abs() > p.rotate_to_heading_min_angle {
            return self.rotate_toward(alpha);
        }
        let v = p.min_approach_linear_velocity;
        Twist::new(v, v * 2.0 * y / d2)
    }

    fn rotate_toward(&self, alpha: f64) -> Twist {
        Twist::new(0.0, self.params.rotate_to_heading_angular_vel.copysign(alpha))
    }

    /// The distance from the robot to the nearest known obstacle cell's boundary, if one lies
    /// within `within` metres. The cells beyond the map's edge count as obstacles: leaving the
    /// map is a failure, so the edge is a wall.
    fn obstacle_distance(&self, input: &ControlInput, within: f64) -> Option<f64> {
        let known = input.known?;
        let spec = known.spec();
        let (g, o) = (spec.to_grid_frame(input.pose.position()), spec.origin());
        let p = Point::new(g.x - o.x, g.y - o.y);
        let h = spec.cell_m();
        let reach = (within / h).ceil() as i64 + 1;
        let (ci, cj) = ((p.x / h).floor() as i64, (p.y / h).floor() as i64);
        let mut best = f64::INFINITY;
        for j in (cj - reach)..=(cj + reach) {
            for i in (ci - reach)..=(ci + reach) {
                if (i, j) == (ci, cj) || !known.is_wall(i, j) {
                    continue;
                }
                // Distance from p to the cell's square.
                let dx = (i as f64 * h - p.x).max(p.x - (i + 1) as f64 * h).max(0.0);
                let dy = (j as f64 * h - p.y).max(p.y - (j + 1) as f64 * h).max(0.0);
                best = best.min(dx.hypot(dy));
            }
        }
        (best <= within).then_some(best)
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

    /// The screened search and the shortened sum give what measuring every segment with `hypot`
    /// and summing the whole path give, on random polylines (repeated and collinear points
    /// among them) and points on, near and far from them.
    #[test]
    fn nearest_and_along_agree_with_measuring_the_whole_path() {
        fn nearest_all(path: &[Point], p: Point) -> (usize, Point) {
            let mut best = (0, path[0], f64::INFINITY);
            for (k, w) in path.windows(2).enumerate() {
                let q = closest_on_segment(w[0], w[1], p);
                if q.distance(p) < best.2 {
                    best = (k, q, q.distance(p));
                }
            }
            (best.0, best.1)
        }
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for round in 0..20_000 {
            let n = 2 + round % 9;
            let mut path: Vec<Point> = Vec::new();
            for k in 0..n {
                let p = match (k > 0, (next() * 4.0) as u32) {
                    (true, 0) => path[k - 1],
                    // On the cell lattice of a 0.1 m grid, as plans are.
                    (_, 1) => Point::new((next() * 20.0).round() * 0.1, (next() * 20.0).round() * 0.1),
                    _ => Point::new(next() * 2.0, next() * 2.0),
                };
                path.push(p);
            }
            let v = path[round % n];
            let p = match round % 3 {
                // At a vertex, or just off it, where two segments are nearly as close.
                0 => v,
                1 => Point::new(v.x + (next() - 0.5) * 1e-9, v.y + (next() - 0.5) * 1e-9),
                _ => Point::new(next() * 2.5 - 0.25, next() * 2.5 - 0.25),
            };
            let (seg, from) = nearest(&path, p);
            assert_eq!((seg, from), nearest_all(&path, p), "round {round}");
            let dist = next();
            let (point, whole) = along(&path, seg, from, dist, f64::INFINITY);
            for enough in [0.0, 0.05, 0.6] {
                let (at, remaining) = along(&path, seg, from, dist, enough);
                assert_eq!(at, point);
                // The same answer to every comparison with a threshold up to `enough`.
                assert!(remaining == whole || (remaining > enough && whole > enough), "round {round}");
            }
        }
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
        assert!((t.v - c.params.desired_linear_vel).abs() < 1e-12 && t.omega.abs() < 1e-9, "{t:?}");
    }

    #[test]
    fn backs_up_to_a_point_close_behind_and_turns_for_one_far_behind() {
        let c = PurePursuit::default();
        let close = [Point::new(-0.15, 0.02)];
        let t = c.desired(&input(Pose::new(0.0, 0.0, 0.0), Twist::ZERO, &close));
        assert!(t.v < 0.0, "{t:?}");
        let far = [Point::new(-0.15, 0.0), Point::new(-3.0, 0.0)];
        let t = c.desired(&input(Pose::new(0.0, 0.0, 0.0), Twist::ZERO, &far));
        assert!(t.v == 0.0 && t.omega.abs() > 1.0, "{t:?}");
        let no_reverse =
            PurePursuit { params: PursuitParams { allow_reversing: false, ..PursuitParams::default() }, ..c };
        let t = no_reverse.desired(&input(Pose::new(0.0, 0.0, 0.0), Twist::ZERO, &close));
        assert!(t.v == 0.0 && t.omega.abs() > 1.0, "{t:?}");
    }

    #[test]
    fn slows_and_turns_before_an_obstacle_it_knows() {
        use crate::grid::{Cell, CellState, GridSpec, OccupancyGrid};
        // A corridor along x at 0.1 m cells, all sensed free; a wall across it at x = 0.5 m.
        let spec = GridSpec::with_size(20, 5, 0.1).unwrap();
        let mut known = OccupancyGrid::filled(spec, CellState::Free);
        for r in 0..5 {
            known.set(Cell::new(5, r), CellState::Occupied);
        }
        let c = PurePursuit::default();
        let path = [Point::new(1.9, 0.25)];
        let fast = Twist::new(0.4, 0.0);
        let open = ControlInput { known: None, ..input(Pose::new(0.1, 0.25, 0.0), fast, &path) };
        let walled = ControlInput { known: Some(&known), ..open };
        let (v_open, v_walled) = (c.desired(&open).v, c.desired(&walled).v);
        assert!(v_walled < v_open, "{v_walled} against {v_open}");
        // Stopping from what it commands fits in the room before the wall.
        assert!(v_walled * v_walled / (2.0 * c.limits.dv_max) <= 0.4, "{v_walled}");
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
