//! Replays: one self-contained HTML page (inline script and data, nothing fetched) that plays an
//! online plan or a drive back step by step on a canvas: the true map, what the robot knew at
//! each step, the plan it had, its pose and trajectory, and the step's numbers.
//!
//! The data are deltas: the true map once (run-length coded), then per plan only the cells first
//! sensed and the plan as the part that changed (a new head on the kept tail of the previous
//! plan), so a long online run on a 512 x 512 map stays a few megabytes.

use crate::geometry::{Point, Pose};
use crate::grid::{Cell, OccupancyGrid};
use crate::plan::online::OnlineRun;
use crate::sim::{DriveRun, PlanEvent};
use crate::world::{Problem, World};
use serde_json::{Value, json};

/// A run to replay: the true map, the robot's pose at every frame (with the command that got it
/// there), and its plans.
#[derive(Debug, Clone)]
pub struct Replay {
    pub title: String,
    pub caption: String,
    pub truth: OccupancyGrid,
    pub landmarks: Vec<Point>,
    pub start: Point,
    pub goal: Point,
    /// Seconds per frame (0: frames are planning steps, not time).
    pub dt: f64,
    /// The pose at each frame, from frame 0, with the (v, omega) commanded to reach it.
    pub poses: Vec<(Pose, f64, f64)>,
    /// Each plan from the frame (`step`) it holds from: what was sensed just before, what it made.
    pub plans: Vec<PlanEvent>,
    /// A drive that steered by an estimate: the belief at each frame (empty otherwise).
    pub beliefs: Vec<crate::estimate::Estimate>,
}

impl Replay {
    /// A recorded drive (`DriveConfig::record`): a frame per control step.
    pub fn of_drive(world: &World, problem: &Problem, run: &DriveRun, title: String) -> Replay {
        let spec = problem.grid.spec();
        let mut poses = vec![(run.start, 0.0, 0.0)];
        poses.extend(run.trajectory.iter().map(|r| (r.pose, r.command.v, r.command.omega)));
        let follow = run.mode == crate::sim::DriveMode::Follow;
        // Following, the robot drives the path its planning run made, knowing what that sensed:
        // one plan at frame 0 with everything sensed, the path driven.
        let plans = if follow {
            let steps: Vec<_> = run.log.iter().map(|e| &e.made).collect();
            let made = crate::plan::online::OnlineStep {
                cell: steps.first().map_or(problem.start, |s| s.cell),
                plan_cost: steps.first().map_or(f64::INFINITY, |s| s.plan_cost),
                expanded: steps.iter().map(|s| s.expanded).sum(),
                discovered: steps.iter().map(|s| s.discovered).sum(),
                sensed: steps.iter().flat_map(|s| s.sensed.iter().copied()).collect(),
                plan: run.planned.clone(),
            };
            vec![PlanEvent { step: 0, made }]
        } else {
            run.log.clone()
        };
        Replay {
            title,
            caption: world.citation(),
            truth: problem.grid.clone(),
            landmarks: world.landmark_points(),
            start: spec.cell_to_world(problem.start_cell()),
            goal: spec.cell_to_world(problem.goal),
            dt: run.trajectory.first().map_or(0.0, |r| r.t),
            poses,
            plans,
            beliefs: run.estimate_start.into_iter().chain(run.estimates.iter().copied()).collect(),
        }
    }

    /// A recorded online run (`OnlineConfig::record_plans`): a frame per planning step.
    pub fn of_online(world: &World, problem: &Problem, run: &OnlineRun, title: String) -> Replay {
        let spec = problem.grid.spec();
        let centre = |c: Cell| spec.cell_to_world(c);
        let poses = run
            .cells
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let (p, q) = match (k.checked_sub(1).map(|j| run.cells[j]), run.cells.get(k + 1)) {
                    (_, Some(&n)) => (centre(c), centre(n)),
                    (Some(b), None) => (centre(b), centre(c)),
                    (None, None) => (centre(c), centre(c)),
                };
                let theta = if p == q { 0.0 } else { (q.y - p.y).atan2(q.x - p.x) };
                let at = centre(c);
                (Pose::new(at.x, at.y, theta), 0.0, 0.0)
            })
            .collect();
        let plans =
            run.steps.iter().enumerate().map(|(k, s)| PlanEvent { step: k, made: s.clone() }).collect();
        Replay {
            title,
            caption: world.citation(),
            truth: problem.grid.clone(),
            landmarks: world.landmark_points(),
            start: centre(problem.start),
            goal: centre(problem.goal),
            dt: 0.0,
            poses,
            plans,
            beliefs: Vec::new(),
        }
    }

    /// The replay's data as JSON (what the page embeds).
    pub fn data(&self) -> Value {
        let spec = self.truth.spec();
        let index = |c: Cell| spec.index(c) as u32;
        let r3 = |v: f64| (v * 1000.0).round() / 1000.0;
        // The true costs, run-length coded as [cost, count, cost, count, ...].
        let mut rle: Vec<u32> = Vec::new();
        for &c in self.truth.costs() {
            match rle.len() {
                n if n >= 2 && rle[n - 2] == c as u32 => rle[n - 1] += 1,
                _ => rle.extend([c as u32, 1]),
            }
        }
        let mut previous: Vec<u32> = Vec::new();
        let plans: Vec<Value> = self
            .plans
            .iter()
            .map(|p| {
                let (step, p) = (p.step, &p.made);
                let cells: Vec<u32> = p.plan.iter().map(|&c| index(c)).collect();
                // The longest tail the new plan shares with the previous one is kept.
                let keep = cells.iter().rev().zip(previous.iter().rev()).take_while(|(a, b)| a == b).count();
                let head = &cells[..cells.len() - keep];
                let v = json!({
                    "f": step,
                    "c": index(p.cell),
                    "s": p.sensed.iter().map(|&c| index(c)).collect::<Vec<_>>(),
                    "h": head,
                    "k": keep,
                    "cost": if p.plan_cost.is_finite() { json!(r3(p.plan_cost)) } else { Value::Null },
                    "e": p.expanded,
                });
                previous = cells;
                v
            })
            .collect();
        let poses: Vec<Value> = self
            .poses
            .iter()
            .map(|(p, v, w)| json!([r3(p.x), r3(p.y), r3(p.theta), r3(*v), r3(*w)]))
            .collect();
        let o = spec.origin();
        json!({
            "title": self.title,
            "caption": self.caption,
            "grid": { "cols": spec.cols(), "rows": spec.rows(), "cell": spec.cell_m(), "x0": o.x, "y0": o.y, "yaw": spec.yaw() },
            "truth": rle,
            "landmarks": self.landmarks.iter().map(|p| [r3(p.x), r3(p.y)]).collect::<Vec<_>>(),
            "start": [r3(self.start.x), r3(self.start.y)],
            "goal": [r3(self.goal.x), r3(self.goal.y)],
            "dt": self.dt,
            "poses": poses,
            "plans": plans,
            // [x, y, theta, var x, cov xy, var y] a frame, or null.
            "beliefs": (!self.beliefs.is_empty()).then(|| self.beliefs.iter().map(|e| {
                let c = &e.covariance;
                json!([r3(e.pose.x), r3(e.pose.y), r3(e.pose.theta), c[0][0], c[0][1], c[1][1]])
            }).collect::<Vec<_>>()),
        })
    }

    /// The page: the data inline in a JSON script element, the player inline; no network.
    pub fn to_html(&self) -> String {
        let data = self.data().to_string().replace("</", "<\\/");
        let title = self.title.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        PAGE.replace("{{TITLE}}", &title).replace("{{DATA}}", &data)
    }
}

const PAGE: &str = include_str!("replay.html");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::online::{OnlineConfig, OnlinePlannerKind, run_online};
    use crate::plan::{CostModel, Heuristic};

    #[test]
    fn the_deltas_give_back_the_true_map_every_plan_and_what_was_known() {
        let world = crate::world::builtin();
        let case = world.case("B1").unwrap();
        let problem = case.problem(&world).unwrap();
        let spec = *problem.grid.spec();
        let model = CostModel::default();
        let planner =
            OnlinePlannerKind::DStarLite.build(model, Heuristic::Chebyshev, spec, problem.goal, false);
        let config = OnlineConfig { record_plans: true, ..OnlineConfig::for_grid(&problem.grid) };
        let run = run_online(&problem.grid, problem.start, problem.goal, planner, config);
        assert!(run.reached());
        let replay = Replay::of_online(&world, &problem, &run, "B1".into());
        let data = replay.data();
        let mut truth = Vec::new();
        for pair in data["truth"].as_array().unwrap().chunks(2) {
            let (c, n) = (pair[0].as_u64().unwrap() as u8, pair[1].as_u64().unwrap() as usize);
            truth.extend(std::iter::repeat_n(c, n));
        }
        assert_eq!(truth, problem.grid.costs());
        let plans = data["plans"].as_array().unwrap();
        assert_eq!(plans.len(), run.steps.len());
        let mut previous: Vec<u64> = Vec::new();
        let mut known = 0;
        for (p, step) in plans.iter().zip(&run.steps) {
            let head: Vec<u64> = p["h"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
            let keep = p["k"].as_u64().unwrap() as usize;
            let cells: Vec<u64> =
                head.iter().copied().chain(previous[previous.len() - keep..].iter().copied()).collect();
            let expected: Vec<u64> = step.plan.iter().map(|&c| spec.index(c) as u64).collect();
            assert_eq!(cells, expected);
            known += p["s"].as_array().unwrap().len();
            previous = cells;
        }
        assert_eq!(known, run.steps.iter().map(|s| s.sensed.len()).sum::<usize>());
        // Most steps keep the previous plan's tail: the deltas are small.
        let heads: usize = plans.iter().map(|p| p["h"].as_array().unwrap().len()).sum();
        let full: usize = run.steps.iter().map(|s| s.plan.len()).sum();
        assert!(heads * 4 < full, "{heads} head cells for {full} plan cells");
        let html = replay.to_html();
        assert!(html.contains("<canvas") && !html.contains("{{"), "the template is filled");
    }
}
