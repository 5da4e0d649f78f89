//! The plan stage: where the robot steers next, chosen from where it believes it is. Following
//! a plan made before it moved, it passes the plan's waypoints in turn; planning while it
//! drives, it senses and replans on entering a new cell or passing the waypoint, and drives out
//! of the robot-radius zone where noise pushed it in.

use super::waypoint::passed;
use super::{DriveConfig, DriveFailure, PlanEvent, TerrainKnowledge};
use crate::error::PlanError;
use crate::geometry::Point;
use crate::grid::{Cell, CellState, GridSpec, OccupancyGrid};
use crate::plan::Plan;
use crate::plan::online::sensing::Sensed;
use crate::plan::online::{OnlinePlanner, OnlineRun, OnlineSession, OnlineStep};

pub(super) struct Guide<'a, P> {
    /// The waypoint being steered to.
    pub target: Point,
    way: Way<'a, P>,
    spec: GridSpec,
    reach_m: f64,
    thinned: bool,
    record: bool,
    pub replans: usize,
    pub expanded: usize,
    pub recoveries: usize,
    pub log: Vec<PlanEvent>,
}

enum Way<'a, P> {
    Follow {
        waypoints: Vec<Point>,
        next: usize,
        known: OccupancyGrid,
    },
    /// `escape`: the way out of the robot-radius zone, driven before the first replan; `path`:
    /// the last plan's waypoints after the robot's cell.
    Plan {
        session: OnlineSession<'a, P>,
        goal: Cell,
        learns_by_driving: bool,
        replanned_here: bool,
        escape: Vec<Point>,
        next_escape: usize,
        path: Vec<Point>,
    },
}

/// How far a thinned path's waypoints move off the obstacles beside them, in cells.
const WAYPOINT_MARGIN: f64 = 0.45;

/// A plan's waypoints, its first cell (where the robot is) included: every cell centre, or (for
/// a controller that wants them) the cells that line of sight on `known` keeps of the path, moved
/// off the obstacles beside them, with a point past each obstacle corner a diagonal step grazes.
fn waypoints_of(cells: &[Cell], known: &OccupancyGrid, thinned: bool) -> Vec<Point> {
    if thinned {
        let kept = crate::plan::smooth::thin(known, cells);
        crate::plan::smooth::waypoints_past_corners(known, &kept, WAYPOINT_MARGIN)
    } else {
        cells.iter().map(|&c| known.spec().cell_to_world(c)).collect()
    }
}

/// The length of a polyline, m.
pub(super) fn polyline_length(points: impl Iterator<Item = Point>) -> f64 {
    let mut points = points;
    let first = points.next();
    points.fold((0.0, first), |(sum, prev), p| (sum + prev.map_or(0.0, |q| q.distance(p)), Some(p))).0
}

/// Where a drive starts and how it steers, whatever the way.
pub(super) struct Setting<'s> {
    pub spec: GridSpec,
    pub start: Point,
    /// The escape from the robot-radius zone: its cells but its end, and their waypoints.
    pub escape_cells: &'s [Cell],
    pub escape: Vec<Point>,
    pub reach_m: f64,
    pub thinned: bool,
}

impl<'a, P: OnlinePlanner> Guide<'a, P> {
    fn empty(way: Way<'a, P>, setting: &Setting, config: &DriveConfig) -> Self {
        Guide {
            target: setting.start,
            way,
            spec: setting.spec,
            reach_m: setting.reach_m,
            thinned: setting.thinned,
            record: config.record,
            replans: 0,
            expanded: 0,
            recoveries: 0,
            log: Vec::new(),
        }
    }

    /// Following `run`, planned before moving from the start cell `at`. Returns the guide, the cells planned (escape
    /// first) and the failure of a run that found no way.
    pub fn follow(
        run: &OnlineRun,
        (at, goal): (Cell, Cell),
        setting: Setting,
        config: &DriveConfig,
    ) -> (Self, Vec<Cell>, Option<DriveFailure>) {
        let thinned = waypoints_of(&run.cells, &run.known, setting.thinned).into_iter().skip(1);
        // The start first, so that the segment to the first waypoint is on the path too.
        let waypoints: Vec<Point> =
            std::iter::once(setting.start).chain(setting.escape.iter().copied()).chain(thinned).collect();
        let target = waypoints.get(1).copied().unwrap_or(setting.spec.cell_to_world(goal));
        let planned = setting.escape_cells.iter().chain(&run.cells).copied().collect();
        let failure = run
            .failure
            .clone()
            .map(|reason| DriveFailure::NoPath { cell: *run.cells.last().unwrap_or(&at), reason });
        let way = Way::Follow { waypoints, next: 1, known: run.known.clone() };
        let mut guide = Guide::empty(way, &setting, config);
        if config.record {
            guide.log.extend(run.steps.iter().map(|s| PlanEvent { step: 0, made: s.clone() }));
        }
        guide.replans = run.replans();
        guide.expanded = run.expanded();
        guide.target = target;
        (guide, planned, failure)
    }

    /// Planning while driving, from `session` after its first look (`seen`) and plan (`first`)
    /// at the start cell `at` (planning from `from`).
    #[allow(clippy::too_many_arguments)]
    pub fn plan(
        session: OnlineSession<'a, P>,
        seen: Sensed,
        first: Result<Plan, PlanError>,
        (at, from, goal): (Cell, Cell, Cell),
        learns_by_driving: bool,
        setting: Setting,
        config: &DriveConfig,
    ) -> (Self, Vec<Cell>, Option<DriveFailure>) {
        let goal_point = setting.spec.cell_to_world(goal);
        let log = if config.record { vec![event(0, at, seen, first.as_ref().ok())] } else { Vec::new() };
        let (planned, target, path, failure, made) = match first {
            Ok(plan) => {
                let path = waypoints_of(&plan.cells, session.known(), setting.thinned);
                let next = path.get(1).or(path.first()).copied().unwrap_or(goal_point);
                let target = setting.escape.first().copied().unwrap_or(next);
                let planned = setting.escape_cells.iter().chain(&plan.cells).copied().collect();
                (planned, target, path, None, Some(plan.expanded))
            }
            Err(reason) => (
                vec![at],
                goal_point,
                vec![goal_point],
                Some(DriveFailure::NoPath { cell: from, reason }),
                None,
            ),
        };
        let escape = setting.escape.clone();
        let way = Way::Plan {
            session,
            goal,
            learns_by_driving,
            replanned_here: false,
            escape,
            next_escape: 0,
            path,
        };
        let mut guide = Guide::empty(way, &setting, config);
        guide.log = log;
        if let Some(expanded) = made {
            guide.replans = 1;
            guide.expanded = expanded;
        }
        guide.target = target;
        (guide, planned, failure)
    }

    /// The path ahead and the map known, for the controller.
    pub fn ahead(&self) -> (&[Point], &OccupancyGrid) {
        match &self.way {
            // From the waypoint passed last: the segment the robot is on is part of the path.
            Way::Follow { waypoints, next, known } => {
                (&waypoints[(*next).saturating_sub(1).min(waypoints.len())..], known)
            }
            Way::Plan { session, escape, next_escape, path, .. } => {
                if *next_escape < escape.len() {
                    (&escape[*next_escape..], session.known())
                } else {
                    (path, session.known())
                }
            }
        }
    }

    /// The robot believes it is at `p`, in `cell` (just `entered`), after `step` control steps;
    /// `ground` is the cost of the ground it truly stands on, which a robot that learns the
    /// terrain by driving over it feels. Moves the target on, replanning where that is due.
    /// Returns the length of a new plan (m), for the time limit.
    pub fn advance(
        &mut self,
        p: Point,
        cell: Cell,
        entered: bool,
        ground: u8,
        step: usize,
    ) -> Result<Option<f64>, DriveFailure> {
        let (reach, spec) = (self.reach_m, self.spec);
        let centre = |c: Cell| spec.cell_to_world(c);
        match &mut self.way {
            Way::Follow { waypoints, next, .. } => {
                while *next + 1 < waypoints.len()
                    && passed(p, waypoints.get(*next - 1).copied(), waypoints[*next], reach)
                {
                    *next += 1;
                }
                if let Some(&w) = waypoints.get(*next) {
                    self.target = w;
                }
                Ok(None)
            }
            Way::Plan { session, goal, learns_by_driving, replanned_here, escape, next_escape, path } => {
                let mut replanned = None;
                let escaping = *next_escape < escape.len();
                if escaping {
                    while *next_escape < escape.len() {
                        let from = next_escape.checked_sub(1).map(|k| escape[k]);
                        if !passed(p, from, escape[*next_escape], reach) {
                            break;
                        }
                        *next_escape += 1;
                    }
                    if let Some(&w) = escape.get(*next_escape) {
                        self.target = w;
                    }
                }
                let escaped_now = escaping && *next_escape == escape.len();
                if entered && *learns_by_driving {
                    session.learn(cell, ground);
                }
                if !escaping || escaped_now {
                    // The plan's first waypoint is the centre of the cell it was made from.
                    let from = (path.len() > 1 && path[1] == self.target).then(|| path[0]);
                    let reached = passed(p, from, self.target, reach) && !*replanned_here;
                    if (entered || reached || escaped_now) && cell != *goal {
                        let seen = session.sense(cell);
                        let made = session.plan_from(cell);
                        if self.record {
                            self.log.push(event(step, cell, seen, made.as_ref().ok()));
                        }
                        match made {
                            Ok(plan) => {
                                self.replans += 1;
                                self.expanded += plan.expanded;
                                *path = waypoints_of(&plan.cells, session.known(), self.thinned);
                                self.target =
                                    path.get(1).or(path.first()).copied().unwrap_or(centre(plan.cells[1]));
                                replanned = Some(polyline_length(plan.cells.iter().map(|&c| centre(c))));
                            }
                            // Noise pushed the robot into the robot-radius zone, which a blocking
                            // model plans no way out of: drive out as a parked robot would.
                            Err(reason) => match recovery(session.known(), cell) {
                                Some(way) => {
                                    self.recoveries += 1;
                                    *escape = way.cells[1..].iter().map(|&c| centre(c)).collect();
                                    *next_escape = 0;
                                    self.target = escape[0];
                                }
                                None => return Err(DriveFailure::NoPath { cell, reason }),
                            },
                        }
                        *replanned_here = !entered;
                    }
                }
                if entered {
                    *replanned_here = false;
                }
                Ok(replanned)
            }
        }
    }

    /// The map known at the end, and a follow drive's waypoints.
    pub fn finish(self) -> (OccupancyGrid, Vec<Point>, Vec<PlanEvent>) {
        match self.way {
            Way::Follow { known, waypoints, .. } => (known, waypoints, self.log),
            Way::Plan { session, .. } => (session.into_known(), Vec::new(), self.log),
        }
    }
}

/// Whether the robot learns the terrain by driving over it.
pub(super) fn learns_by_driving(has_terrain: bool, config: &DriveConfig) -> bool {
    has_terrain && config.terrain == TerrainKnowledge::Driven
}

/// A plan made (or not) at `step`, for the log.
fn event(step: usize, cell: Cell, seen: Sensed, plan: Option<&Plan>) -> PlanEvent {
    let made = OnlineStep {
        cell,
        plan_cost: plan.map_or(f64::INFINITY, |p| p.cost),
        expanded: plan.map_or(0, |p| p.expanded),
        discovered: seen.changed.len(),
        sensed: seen.new,
        plan: plan.map_or_else(Vec::new, |p| p.cells.clone()),
    };
    PlanEvent { step, made }
}

/// The way out of the robot-radius zone for a robot that noise pushed into it, on the map it
/// knows: `None` unless it stands in an inflated cell and a free one can be reached.
fn recovery(known: &OccupancyGrid, at: Cell) -> Option<crate::plan::Escape> {
    if known.get(at) != CellState::Inflated {
        return None;
    }
    crate::plan::escape(known, at).filter(|way| way.cells.len() > 1)
}
