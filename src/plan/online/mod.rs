//! Online planning: the robot starts knowing no obstacle, senses around the cell it stands in,
//! replans to the goal on what it knows (unknown cells count as free) and moves one cell.
//!
//! An [`OnlinePlanner`] keeps its goal and hears which cells changed; [`Replanner`] (the study's)
//! ignores that and searches from scratch, an incremental planner repairs its last search.
//! [`OnlineSession`] holds the known map and is shared by [`run_online`] (one cell per step, as in
//! the study) and by driving a robot that plans as it goes; a [`PlannerPool`] keeps planners
//! between a batch's runs.

mod dstar_lite;
mod pool;
mod replan;
pub mod sensing;
mod verify;

pub use dstar_lite::DStarLite;
pub use pool::PlannerPool;
pub use replan::Replanner;
pub use verify::Verified;

use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};
use crate::plan::Plan;

/// A planner for a map that grows: one goal at a time, many starts.
pub trait OnlinePlanner {
    /// Plans toward `goal` from now on, on a known map that starts afresh, as a new planner
    /// would; what it keeps is its storage, so that a robot given goal after goal on one map
    /// pays once for per-cell state.
    fn retarget(&mut self, goal: Cell);
    /// Cells of `known` whose cost just changed: obstacles found, or (planned with a prior cost)
    /// cells found dearer or cheaper than the prior.
    fn observe(&mut self, known: &OccupancyGrid, changed: &[Cell]);
    /// A plan from `from` to the goal on `known`.
    fn plan_from(&mut self, known: &OccupancyGrid, from: Cell) -> Result<Plan, PlanError>;
    fn name(&self) -> &'static str;
    /// A copy of the planner's state, for [`restore`](Self::restore); `None` (the default) for a
    /// planner that cannot be copied.
    fn snapshot(&self) -> Option<Snapshot> {
        None
    }
    /// Becomes the planner `snapshot` was made from, keeping its own storage: it then plans as
    /// that planner would. A batch of drives that start alike plans their start once and hands
    /// it to each drive's planner. False, and nothing changed, for a snapshot of another kind of
    /// planner, cost model, heuristic or grid shape.
    fn restore(&mut self, _snapshot: &Snapshot) -> bool {
        false
    }
}

/// An online planner's state, as [`OnlinePlanner::snapshot`] made it: opaque, shared between
/// threads, read only by a planner of the kind that made it.
#[derive(Clone)]
pub struct Snapshot(std::sync::Arc<dyn std::any::Any + Send + Sync>);

impl std::fmt::Debug for Snapshot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Snapshot")
    }
}

impl Snapshot {
    fn of<T: std::any::Any + Send + Sync>(state: T) -> Self {
        Snapshot(std::sync::Arc::new(state))
    }

    fn get<T: std::any::Any>(&self) -> Option<&T> {
        self.0.downcast_ref()
    }
}

/// A boxed planner, and one lent to a run (or a session) and kept for the next goal, plan as the
/// planner they hold.
macro_rules! forward_online_planner {
    ($($holder:ty),*) => {$(
        impl<P: OnlinePlanner + ?Sized> OnlinePlanner for $holder {
            fn retarget(&mut self, goal: Cell) {
                (**self).retarget(goal)
            }

            fn observe(&mut self, known: &OccupancyGrid, changed: &[Cell]) {
                (**self).observe(known, changed)
            }

            fn plan_from(&mut self, known: &OccupancyGrid, from: Cell) -> Result<Plan, PlanError> {
                (**self).plan_from(known, from)
            }

            fn name(&self) -> &'static str {
                (**self).name()
            }

            fn snapshot(&self) -> Option<Snapshot> {
                (**self).snapshot()
            }

            fn restore(&mut self, snapshot: &Snapshot) -> bool {
                (**self).restore(snapshot)
            }
        }
    )*};
}

forward_online_planner!(Box<P>, &mut P);

/// The online planners gridnav offers, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnlinePlannerKind {
    /// A* from scratch at every step (the study's).
    Replan,
    /// D* Lite: the same plans, repaired incrementally.
    #[default]
    #[serde(rename = "dstar-lite")]
    DStarLite,
}

impl OnlinePlannerKind {
    /// A planner toward `goal` on grids shaped like `spec`; with `verify`, every plan is checked
    /// against A* from scratch and the first disagreement stops the run.
    pub fn build(
        self,
        model: crate::plan::CostModel,
        heuristic: crate::plan::Heuristic,
        spec: crate::grid::GridSpec,
        goal: Cell,
        verify: bool,
    ) -> Box<dyn OnlinePlanner + Send> {
        let astar = || crate::plan::AStar::new(model, heuristic);
        let planner: Box<dyn OnlinePlanner + Send> = match self {
            OnlinePlannerKind::Replan => Box::new(Replanner::new(astar(), goal)),
            OnlinePlannerKind::DStarLite => Box::new(DStarLite::new(model, heuristic, spec, goal)),
        };
        if verify { Box::new(Verified::new(planner, astar(), goal)) } else { planner }
    }

    pub fn name(self) -> &'static str {
        match self {
            OnlinePlannerKind::Replan => "replan",
            OnlinePlannerKind::DStarLite => "dstar-lite",
        }
    }

    /// The planner as a figure's legend names it.
    pub fn title(self) -> &'static str {
        match self {
            OnlinePlannerKind::Replan => "A* replanned from scratch",
            OnlinePlannerKind::DStarLite => "D* Lite",
        }
    }

    /// The kind whose [`name`](Self::name) (an [`OnlinePlanner::name`]) this is.
    pub fn from_name(name: &str) -> Option<Self> {
        [OnlinePlannerKind::Replan, OnlinePlannerKind::DStarLite].into_iter().find(|k| k.name() == name)
    }
}

/// A planner's name ([`OnlinePlanner::name`]) as a figure's legend gives it.
pub fn planner_title(name: &str) -> &str {
    OnlinePlannerKind::from_name(name).map_or(name, |k| k.title())
}

/// The known map, the true one it is sensed from, and the planner that uses it.
pub struct OnlineSession<'a, P> {
    truth: &'a OccupancyGrid,
    known: OccupancyGrid,
    planner: P,
    sense_radius: u32,
}

impl<'a, P: OnlinePlanner> OnlineSession<'a, P> {
    pub fn new(truth: &'a OccupancyGrid, planner: P, sense_radius: u32) -> Self {
        Self::with_prior(truth, planner, sense_radius, crate::grid::cost::FREE)
    }

    /// A session whose unsensed cells are planned at `prior` (a graded cost the costmap model
    /// prices; every other model plans through them as free): sensing then lowers costs as well
    /// as raising them.
    pub fn with_prior(truth: &'a OccupancyGrid, planner: P, sense_radius: u32, prior: u8) -> Self {
        let known = OccupancyGrid::unsensed(*truth.spec(), prior.min(crate::grid::cost::MAX_GRADED));
        OnlineSession { truth, known, planner, sense_radius }
    }

    /// A session whose unsensed cells are planned at their own prior costs (a known terrain;
    /// obstacles among them are still unknown), or at 0 without them.
    pub fn with_prior_costs(
        truth: &'a OccupancyGrid,
        planner: P,
        sense_radius: u32,
        prior: Option<&[u8]>,
    ) -> Self {
        let mut s = Self::new(truth, planner, sense_radius);
        if let Some(prior) = prior {
            s.known.set_priors(prior);
        }
        s
    }

    /// A session on a map known before: another session's, whose planner's state `planner` was
    /// restored to ([`OnlinePlanner::restore`]).
    pub fn resume(truth: &'a OccupancyGrid, planner: P, sense_radius: u32, known: OccupancyGrid) -> Self {
        OnlineSession { truth, known, planner, sense_radius }
    }

    /// Learns one cell's cost (the robot drove over it), and tells the planner if it changed.
    pub fn learn(&mut self, at: Cell, cost: u8) {
        if self.known.cost(at) != cost || !self.known.is_sensed(at) {
            let changed = self.known.cost(at) != cost;
            self.known.set_cost(at, cost);
            if changed {
                self.planner.observe(&self.known, &[at]);
            }
        }
    }

    /// Senses around `at`, tells the planner what changed, and returns what it saw.
    pub fn sense(&mut self, at: Cell) -> sensing::Sensed {
        let seen = sensing::sense(self.truth, &mut self.known, at, self.sense_radius);
        if !seen.changed.is_empty() {
            self.planner.observe(&self.known, &seen.changed);
        }
        seen
    }

    pub fn plan_from(&mut self, from: Cell) -> Result<Plan, PlanError> {
        self.planner.plan_from(&self.known, from)
    }

    pub fn known(&self) -> &OccupancyGrid {
        &self.known
    }

    pub fn truth(&self) -> &OccupancyGrid {
        self.truth
    }

    pub fn into_known(self) -> OccupancyGrid {
        self.known
    }

    pub fn planner(&self) -> &P {
        &self.planner
    }
}

/// One look-plan-move cycle of an online run.
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineStep {
    /// Where the robot stood when it planned.
    pub cell: Cell,
    /// The cost of the plan made there, on the map known then.
    pub plan_cost: f64,
    pub expanded: usize,
    /// Obstacle cells first seen at this step.
    pub discovered: usize,
    /// Every cell first seen at this step, before the plan: the known map of any step is the
    /// prior with the true costs of the cells sensed up to it.
    pub sensed: Vec<Cell>,
    /// The plan made, start to goal, when the run records plans ([`OnlineConfig::record_plans`]).
    pub plan: Vec<Cell>,
}

/// The record of an online run.
#[derive(Debug, Clone)]
pub struct OnlineRun {
    /// The cells the robot stood in, from the start to where it stopped.
    pub cells: Vec<Cell>,
    pub steps: Vec<OnlineStep>,
    /// The map known at the end.
    pub known: OccupancyGrid,
    /// Moves into cells that are obstacles in the true map.
    pub entered_occupied: usize,
    /// Why the run stopped short of the goal, if it did.
    pub failure: Option<PlanError>,
    /// The planner's [`OnlinePlanner::name`].
    pub planner: &'static str,
}

impl OnlineRun {
    pub fn reached(&self) -> bool {
        self.failure.is_none()
    }

    /// Plans made, the first one included.
    pub fn replans(&self) -> usize {
        self.steps.len()
    }

    pub fn expanded(&self) -> usize {
        self.steps.iter().map(|s| s.expanded).sum()
    }

    /// The length in metres of the polyline through the centres of the cells traversed.
    pub fn length_m(&self) -> f64 {
        let spec = self.known.spec();
        let centres: Vec<_> = self.cells.iter().map(|&c| spec.cell_to_world(c)).collect();
        centres.windows(2).map(|w| w[0].distance(w[1])).sum()
    }

    /// Obstacle cells known at the end.
    pub fn discovered(&self) -> usize {
        self.known.iter().filter(|(_, s)| s.is_obstacle()).count()
    }
}

/// Limits of an online run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OnlineConfig {
    /// Cells sensed around the robot (Chebyshev radius); 1 means its 8 neighbours.
    pub sense_radius: u32,
    /// Steps before the run gives up with [`PlanError::StepLimit`].
    pub max_steps: usize,
    /// The cost unsensed cells are planned at (0: free; at most 252).
    pub prior_cost: u8,
    /// Keep every step's plan (for a replay); off, `OnlineStep::plan` stays empty.
    pub record_plans: bool,
}

impl OnlineConfig {
    /// Radius 1 and a step limit generous for any grid: every cell four times over.
    pub fn for_grid(grid: &OccupancyGrid) -> Self {
        OnlineConfig {
            sense_radius: 1,
            max_steps: 4 * grid.spec().len() + 16,
            prior_cost: 0,
            record_plans: false,
        }
    }
}

/// Runs online planning from `start` to `goal`: sense, plan from the current cell, take one step
/// along the plan, until the robot stands in the goal cell.
pub fn run_online<P: OnlinePlanner>(
    truth: &OccupancyGrid,
    start: Cell,
    goal: Cell,
    planner: P,
    config: OnlineConfig,
) -> OnlineRun {
    run_online_with_prior(truth, start, goal, planner, config, None)
}

/// [`run_online`] with the unsensed cells planned at per-cell prior costs (a known terrain)
/// instead of `config.prior_cost`.
pub fn run_online_with_prior<P: OnlinePlanner>(
    truth: &OccupancyGrid,
    start: Cell,
    goal: Cell,
    planner: P,
    config: OnlineConfig,
    prior: Option<&[u8]>,
) -> OnlineRun {
    let name = planner.name();
    let mut session = OnlineSession::with_prior(truth, planner, config.sense_radius, config.prior_cost);
    if let Some(prior) = prior {
        session.known.set_priors(prior);
    }
    let mut cells = vec![start];
    let mut steps = Vec::new();
    let mut entered_occupied = 0;
    let mut at = start;
    let failure = loop {
        let seen = session.sense(at);
        if at == goal {
            break None;
        }
        if steps.len() >= config.max_steps {
            break Some(PlanError::StepLimit(steps.len()));
        }
        let plan = match session.plan_from(at) {
            Ok(plan) => plan,
            Err(e) => break Some(e),
        };
        steps.push(OnlineStep {
            cell: at,
            plan_cost: plan.cost,
            expanded: plan.expanded,
            discovered: seen.changed.len(),
            sensed: seen.new,
            plan: if config.record_plans { plan.cells.clone() } else { Vec::new() },
        });
        at = plan.cells[1];
        if truth.is_obstacle(at) {
            entered_occupied += 1;
        }
        cells.push(at);
    };
    OnlineRun { cells, steps, known: session.known, entered_occupied, failure, planner: name }
}
