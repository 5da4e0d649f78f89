//! Online planners in lockstep: the robot senses, both planners plan from the same cell on the
//! same known map, the robot takes the first planner's next cell. Expansions and planning time
//! are summed per planner, and every step's two costs are compared.

use crate::grid::{Cell, OccupancyGrid};
use crate::plan::online::{OnlinePlanner, sensing};
use std::time::{Duration, Instant};

/// Totals of one planner over a lockstep run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlannerTotals {
    pub expanded: usize,
    /// Time in `retarget`, `observe` and `plan_from`.
    pub time: Duration,
}

/// The outcome of a lockstep run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Lockstep {
    pub steps: usize,
    pub reached: bool,
    pub totals: [PlannerTotals; 2],
    /// Steps where the two plans' costs differ (relative tolerance 1e-9), or one found no path.
    pub mismatches: usize,
}

/// Runs two planners in lockstep from `start` to `goal` on `known` (sensed from `truth` as the
/// robot goes), walking the first one's plans, for at most `max_steps` steps. Each is first
/// retargeted to `goal`, timed, so that a caller may keep them over a map's queries, as a robot
/// given goal after goal keeps its planner (building them is the caller's to time).
pub fn lockstep(
    truth: &OccupancyGrid,
    mut known: OccupancyGrid,
    start: Cell,
    goal: Cell,
    mut planners: [&mut dyn OnlinePlanner; 2],
    sense_radius: u32,
    max_steps: usize,
) -> Lockstep {
    let mut out = Lockstep::default();
    for (k, p) in planners.iter_mut().enumerate() {
        let t = Instant::now();
        p.retarget(goal);
        out.totals[k].time += t.elapsed();
    }
    let mut at = start;
    while at != goal && out.steps < max_steps {
        let changed = sensing::sense(truth, &mut known, at, sense_radius).changed;
        let mut plans = Vec::with_capacity(2);
        for (k, p) in planners.iter_mut().enumerate() {
            let t = Instant::now();
            if !changed.is_empty() {
                p.observe(&known, &changed);
            }
            let plan = p.plan_from(&known, at);
            out.totals[k].time += t.elapsed();
            if let Ok(plan) = &plan {
                out.totals[k].expanded += plan.expanded;
            }
            plans.push(plan);
        }
        out.steps += 1;
        let agree = match (&plans[0], &plans[1]) {
            (Ok(x), Ok(y)) => (x.cost - y.cost).abs() <= 1e-9 * y.cost.abs().max(1.0),
            (Err(_), Err(_)) => true,
            _ => false,
        };
        if !agree {
            out.mismatches += 1;
        }
        match &plans[0] {
            Ok(plan) => at = plan.cells[1],
            Err(_) => break,
        }
    }
    out.reached = at == goal;
    out
}
