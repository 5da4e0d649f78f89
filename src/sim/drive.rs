//! The drive loop shared by both modes, and the controller alone on a list of points (Q8).

use super::waypoint::passed;
use super::{DriveConfig, DriveFailure, DriveMode, DriveRun, Noise, TerrainKnowledge, TrajectoryRow};
use crate::control::{ControlInput, Controller, motion_model};
use crate::error::PlanError;
use crate::geometry::{Point, Pose, Twist};
use crate::grid::{Cell, CellState, DistanceField, OccupancyGrid};
use crate::plan::Plan;
use crate::plan::online::sensing::Sensed;
use crate::plan::online::{
    OnlineConfig, OnlinePlanner, OnlineRun, OnlineSession, Snapshot, run_online_with_prior,
};
use crate::world::{Problem, World};

/// The robot: its pose, the command it is executing, the noise on it, and its record.
struct Robot<C> {
    controller: C,
    noise: Noise,
    pose: Pose,
    twist: Twist,
    t: f64,
    dt: f64,
    trajectory: Vec<TrajectoryRow>,
    distance_m: f64,
}

impl<C: Controller> Robot<C> {
    fn new(controller: C, config: &DriveConfig, start: Pose) -> Self {
        Robot {
            controller,
            noise: Noise::new(config.noise, config.seed),
            pose: start,
            twist: Twist::ZERO,
            t: 0.0,
            dt: config.dt,
            trajectory: Vec::new(),
            distance_m: 0.0,
        }
    }

    /// One control period toward `target` (and along `path`, which starts with it), on ground
    /// that lets the robot move at `speed` of what it commands (1 off terrain).
    fn step(&mut self, target: Point, path: &[Point], known: Option<&OccupancyGrid>, speed: f64) {
        let input = ControlInput { pose: self.pose, previous: self.twist, target, path, known, dt: self.dt };
        let command = self.controller.command(&input);
        let mut executed = self.noise.executed(command);
        executed.v *= speed;
        let next = self.noise.disturb(motion_model::step(self.pose, executed, self.dt));
        self.distance_m += next.position().distance(self.pose.position());
        self.pose = next;
        self.twist = command;
        // Time as a product, not a running sum, so it does not drift over long drives; rounded to
        // the nanosecond so that 87 steps of 0.1 s read 8.7 s, not 8.700000000000001.
        self.t = ((self.trajectory.len() + 1) as f64 * self.dt * 1e9).round() / 1e9;
        self.trajectory.push(TrajectoryRow { t: self.t, pose: next, command });
    }
}

/// The starting pose: at the start point, facing `first_target` unless a heading is given.
fn start_pose(start: Point, first_target: Point, theta0: Option<f64>) -> Pose {
    let theta = theta0.unwrap_or_else(|| (first_target.y - start.y).atan2(first_target.x - start.x));
    Pose::new(start.x, start.y, theta)
}

/// Where the robot is steering, and how the next target is chosen.
enum Guide<'a, P> {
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
        replanned_here: bool,
        escape: Vec<Point>,
        next_escape: usize,
        path: Vec<Point>,
    },
}

impl<P: OnlinePlanner> Guide<'_, P> {
    /// The path ahead and the map known, for the controller.
    fn ahead(&self) -> (&[Point], &OccupancyGrid) {
        match self {
            // From the waypoint passed last: the segment the robot is on is part of the path.
            Guide::Follow { waypoints, next, known } => {
                (&waypoints[(*next).saturating_sub(1).min(waypoints.len())..], known)
            }
            Guide::Plan { session, escape, next_escape, path, .. } => {
                if *next_escape < escape.len() {
                    (&escape[*next_escape..], session.known())
                } else {
                    (path, session.known())
                }
            }
        }
    }
}

/// How far a thinned path's waypoints move off the obstacles beside them, in cells.
const WAYPOINT_MARGIN: f64 = 0.45;

/// A plan's waypoints, its first cell (where the robot is) included: every cell centre, or (for
/// a controller that wants them) the cells that line of sight on `known` keeps of the path with
/// its corners rounded, moved off the obstacles beside them.
fn waypoints_of(cells: &[Cell], known: &OccupancyGrid, thinned: bool) -> Vec<Point> {
    if thinned {
        let rounded = crate::plan::smooth::round_corners(known, cells);
        let kept = crate::plan::smooth::thin(known, &rounded);
        crate::plan::smooth::waypoints(known, &kept, WAYPOINT_MARGIN)
    } else {
        cells.iter().map(|&c| known.spec().cell_to_world(c)).collect()
    }
}

/// Drives `problem` from its start point (`start`, in metres) to its goal cell.
pub fn drive<P: OnlinePlanner, C: Controller>(
    world: &World,
    problem: &Problem,
    start: Point,
    planner: P,
    controller: C,
    config: &DriveConfig,
) -> DriveRun {
    match config.mode {
        DriveMode::Follow => {
            drive_planned(world, problem, start, &follow_plan(problem, planner, config), controller, config)
        }
        DriveMode::PlanWhileDriving => {
            drive_from(world, problem, start, Planning::WhileDriving(planner, None), controller, config)
        }
    }
}

/// How a drive that plans while driving ([`DriveMode::PlanWhileDriving`]) begins, before any
/// seed enters it: the look around the start cell, the first plan, and the planner's state
/// after it. A batch of such drives makes it once ([`depart`]) and hands it to each seed's
/// [`drive_departed`], whose planner is restored to it ([`OnlinePlanner::restore`]) instead
/// of planning the start again.
#[derive(Debug, Clone)]
pub(super) struct Departure {
    known: OccupancyGrid,
    seen: Sensed,
    first: Result<Plan, PlanError>,
    /// `None` for a planner that cannot be copied: each drive then plans its own start.
    planner: Option<Snapshot>,
}

/// What the way a drive begins ([`Departure`], [`follow_plan`]) depends on, apart from the true
/// map: a drive that differs in any of it plans its own start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Start {
    cell: Cell,
    plan_from: Cell,
    goal: Cell,
    sense_radius: u32,
    terrain: TerrainKnowledge,
    record: bool,
}

impl Start {
    pub(super) fn of(problem: &Problem, config: &DriveConfig) -> Self {
        Start {
            cell: problem.start_cell(),
            plan_from: problem.start,
            goal: problem.goal,
            sense_radius: config.sense_radius,
            terrain: config.terrain,
            record: config.record,
        }
    }
}

/// The start of every drive on `problem` that plans while driving under `config` (its seed and
/// noise aside), planned with `planner`.
pub(super) fn depart<P: OnlinePlanner>(problem: &Problem, planner: P, config: &DriveConfig) -> Departure {
    let (session, seen, first) = begin(problem, planner, config, None);
    Departure { known: session.known().clone(), seen, first, planner: session.planner().snapshot() }
}

/// A drive that plans while driving, begun from `departure` ([`depart`], for the same problem
/// and configuration: [`BatchStart`](super::BatchStart) checks): the same run as [`drive`] makes.
pub(super) fn drive_departed<P: OnlinePlanner, C: Controller>(
    world: &World,
    problem: &Problem,
    start: Point,
    departure: &Departure,
    planner: P,
    controller: C,
    config: &DriveConfig,
) -> DriveRun {
    let config = DriveConfig { mode: DriveMode::PlanWhileDriving, ..*config };
    drive_from(world, problem, start, Planning::WhileDriving(planner, Some(departure)), controller, &config)
}

/// A session on what the robot senses, and its first look and plan: taken from `departure`
/// where the planner can be restored to it, made here otherwise.
fn begin<'a, P: OnlinePlanner>(
    problem: &'a Problem,
    mut planner: P,
    config: &DriveConfig,
    departure: Option<&Departure>,
) -> (OnlineSession<'a, P>, Sensed, Result<Plan, PlanError>) {
    let (sensed, prior) = sensed_and_prior(problem, config);
    if let Some(d) = departure
        && let Some(snapshot) = &d.planner
        && planner.restore(snapshot)
    {
        let session = OnlineSession::resume(sensed, planner, config.sense_radius, d.known.clone());
        return (session, d.seen.clone(), d.first.clone());
    }
    let mut session = OnlineSession::with_prior_costs(sensed, planner, config.sense_radius, prior);
    let seen = session.sense(problem.start_cell());
    let first = session.plan_from(problem.start);
    (session, seen, first)
}

/// The plan a follow drive ([`DriveMode::Follow`]) follows: the online run from the start to the
/// goal on what the robot senses, made before it moves. No seed enters it, so a batch of drives
/// makes it once ([`BatchStart`](super::BatchStart)) and drives each seed along it with
/// [`drive_planned`].
pub(super) fn follow_plan<P: OnlinePlanner>(
    problem: &Problem,
    planner: P,
    config: &DriveConfig,
) -> OnlineRun {
    let (sensed, prior) = sensed_and_prior(problem, config);
    let online = OnlineConfig {
        sense_radius: config.sense_radius,
        record_plans: config.record,
        ..OnlineConfig::for_grid(&problem.grid)
    };
    run_online_with_prior(sensed, problem.start, problem.goal, planner, online, prior)
}

/// A follow drive along `plan`, made by [`follow_plan`] for the same problem and configuration
/// (whose mode is taken to be [`DriveMode::Follow`]): the same run as [`drive`] makes.
pub(super) fn drive_planned<C: Controller>(
    world: &World,
    problem: &Problem,
    start: Point,
    plan: &OnlineRun,
    controller: C,
    config: &DriveConfig,
) -> DriveRun {
    let config = DriveConfig { mode: DriveMode::Follow, ..*config };
    drive_from::<Box<dyn OnlinePlanner + Send>, C>(
        world,
        problem,
        start,
        Planning::Made(plan),
        controller,
        &config,
    )
}

/// What a drive plans with: a follow drive's plan, made before it moves, or the planner that
/// plans while it drives (and how its drives begin, where a batch made that once).
enum Planning<'a, P> {
    Made(&'a OnlineRun),
    WhileDriving(P, Option<&'a Departure>),
}

/// The map the robot senses, and what it knows of the terrain before it starts.
fn sensed_and_prior<'a>(problem: &'a Problem, config: &DriveConfig) -> (&'a OccupancyGrid, Option<&'a [u8]>) {
    match (problem.terrain.as_deref(), config.terrain) {
        (Some(t), TerrainKnowledge::Known) => (&problem.grid, Some(&t.costs)),
        (Some(t), TerrainKnowledge::Driven | TerrainKnowledge::Blind) => (&t.base, None),
        _ => (&problem.grid, None),
    }
}

fn drive_from<P: OnlinePlanner, C: Controller>(
    world: &World,
    problem: &Problem,
    start: Point,
    planning: Planning<P>,
    controller: C,
    config: &DriveConfig,
) -> DriveRun {
    let truth = &problem.grid;
    let spec = *truth.spec();
    let reach = (config.waypoint_radius_cells * spec.cell_m()).max(config.min_waypoint_radius_m);
    let centre = |c: Cell| spec.cell_to_world(c);
    let mut replans = 0;
    let mut expanded = 0;
    let mut recoveries = 0;
    let mut log = Vec::new();
    let mut failure = None;
    let mut cell = problem.start_cell();
    // A start in the robot-radius zone drives its way out first: the escape's cells but its end,
    // where planning starts, and their centres as waypoints.
    let (escape_cells, escape): (&[Cell], Vec<Point>) = match &problem.escape {
        Some(e) => (&e.cells[..e.cells.len() - 1], e.cells[1..].iter().map(|&c| centre(c)).collect()),
        None => (&[], Vec::new()),
    };

    let terrain = problem.terrain.as_deref();
    let learns_by_driving = terrain.is_some() && config.terrain == TerrainKnowledge::Driven;
    let planner = match &planning {
        Planning::Made(run) => run.planner,
        Planning::WhileDriving(p, _) => p.name(),
    };
    let (mut guide, planned, mut target) = match planning {
        Planning::Made(run) => {
            if config.record {
                log.extend(run.steps.iter().map(|s| super::PlanEvent { step: 0, made: s.clone() }));
            }
            replans = run.replans();
            expanded = run.expanded();
            if let Some(reason) = run.failure.clone() {
                failure = Some(DriveFailure::NoPath { cell: *run.cells.last().unwrap_or(&cell), reason });
            }
            let thinned =
                waypoints_of(&run.cells, &run.known, controller.wants_thinned_path()).into_iter().skip(1);
            // The start first, so that the segment to the first waypoint is on the path too.
            let waypoints: Vec<Point> =
                std::iter::once(start).chain(escape.iter().copied()).chain(thinned).collect();
            let target = waypoints.get(1).copied().unwrap_or(centre(problem.goal));
            let planned = escape_cells.iter().chain(&run.cells).copied().collect();
            (Guide::Follow { waypoints, next: 1, known: run.known.clone() }, planned, target)
        }
        Planning::WhileDriving(planner, departure) => {
            let (session, seen, first) = begin(problem, planner, config, departure);
            if config.record {
                log.push(event(0, cell, seen, first.as_ref().ok()));
            }
            let (planned, target, path) = match first {
                Ok(plan) => {
                    replans += 1;
                    expanded += plan.expanded;
                    let path = waypoints_of(&plan.cells, session.known(), controller.wants_thinned_path());
                    let next = path.get(1).or(path.first()).copied().unwrap_or(centre(problem.goal));
                    let target = escape.first().copied().unwrap_or(next);
                    (escape_cells.iter().chain(&plan.cells).copied().collect(), target, path)
                }
                Err(reason) => {
                    failure = Some(DriveFailure::NoPath { cell: problem.start, reason });
                    (vec![cell], centre(problem.goal), vec![centre(problem.goal)])
                }
            };
            let guide = Guide::Plan {
                session,
                goal: problem.goal,
                replanned_here: false,
                escape,
                next_escape: 0,
                path,
            };
            (guide, planned, target)
        }
    };

    // The default limit follows the longest plan made: the first, and (planning while driving)
    // every replan, which grows as the robot finds the way blocked.
    let limit_for = |points: &mut dyn Iterator<Item = Point>| {
        let first = points.next();
        let (length, _) =
            points.fold((0.0, first), |(sum, prev), p| (sum + prev.map_or(0.0, |q| q.distance(p)), Some(p)));
        (super::TIME_PER_METRE_S * length)
            .max(super::DEFAULT_MAX_TIME_S)
            .min(super::MAX_DRIVE_STEPS as f64 * config.dt)
    };
    let mut max_time_s = config.max_time_s.unwrap_or_else(|| {
        limit_for(&mut std::iter::once(start).chain(planned.iter().skip(1).map(|&c| centre(c))))
    });
    // Clearance to the landmark points, or on a map to its occupied cells' centres.
    let field = world
        .landmarks
        .is_empty()
        .then(|| problem.distance.clone().unwrap_or_else(|| std::sync::Arc::new(DistanceField::new(truth))));
    let clearance = |p: Point| field.as_ref().map_or_else(|| world.clearance(p), |f| f.clearance_m(p));

    let start_pose = start_pose(start, target, config.theta0);
    let thins = controller.wants_thinned_path();
    let mut robot = Robot::new(controller, config, start_pose);
    let mut cells = vec![cell];
    let mut min_clearance = clearance(start);
    let (mut in_occupied, mut in_landmark, mut near, mut on_terrain) = (0usize, 0usize, 0usize, 0usize);

    while failure.is_none() && cell != problem.goal {
        if robot.t >= max_time_s - 1e-9 {
            failure = Some(DriveFailure::TimedOut(max_time_s));
            break;
        }
        let ground = terrain.map_or(0, |t| t.costs[spec.index(cell)]);
        if ground > 0 {
            on_terrain += 1;
        }
        let (path, known) = guide.ahead();
        robot.step(target, path, Some(known), super::terrain_speed_factor(ground));
        let p = robot.pose.position();
        let Some(now) = spec.world_to_cell(p) else {
            failure = Some(DriveFailure::LeftMap(p));
            break;
        };
        let c = clearance(p);
        min_clearance = min_clearance.min(c);
        if c < config.safety_radius_m {
            near += 1;
        }
        match truth.get(now) {
            CellState::Occupied => {
                in_occupied += 1;
                in_landmark += 1;
            }
            CellState::Inflated | CellState::Unmapped => in_occupied += 1,
            _ => {}
        }
        let entered = now != cell;
        if entered {
            cells.push(now);
        }
        cell = now;
        match &mut guide {
            Guide::Follow { waypoints, next, .. } => {
                while *next + 1 < waypoints.len()
                    && passed(p, waypoints.get(*next - 1).copied(), waypoints[*next], reach)
                {
                    *next += 1;
                }
                if let Some(&w) = waypoints.get(*next) {
                    target = w;
                }
            }
            Guide::Plan { session, goal, replanned_here, escape, next_escape, path } => {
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
                        target = w;
                    }
                }
                let escaped_now = escaping && *next_escape == escape.len();
                if entered && learns_by_driving {
                    session.learn(cell, truth.cost(cell));
                }
                if !escaping || escaped_now {
                    // The plan's first waypoint is the centre of the cell it was made from.
                    let from = (path.len() > 1 && path[1] == target).then(|| path[0]);
                    let reached = passed(p, from, target, reach) && !*replanned_here;
                    if (entered || reached || escaped_now) && cell != *goal {
                        let seen = session.sense(cell);
                        let made = session.plan_from(cell);
                        if config.record {
                            log.push(event(robot.trajectory.len(), cell, seen, made.as_ref().ok()));
                        }
                        match made {
                            Ok(plan) => {
                                replans += 1;
                                expanded += plan.expanded;
                                *path = waypoints_of(&plan.cells, session.known(), thins);
                                target =
                                    path.get(1).or(path.first()).copied().unwrap_or(centre(plan.cells[1]));
                                if config.max_time_s.is_none() {
                                    let remaining = &mut plan.cells.iter().map(|&c| centre(c));
                                    max_time_s = max_time_s.max(limit_for(remaining));
                                }
                            }
                            // Noise pushed the robot into the robot-radius zone, which a blocking
                            // model plans no way out of: drive out as a parked robot would.
                            Err(reason) => match recovery(session.known(), cell) {
                                Some(way) => {
                                    recoveries += 1;
                                    *escape = way.cells[1..].iter().map(|&c| centre(c)).collect();
                                    *next_escape = 0;
                                    target = escape[0];
                                }
                                None => failure = Some(DriveFailure::NoPath { cell, reason }),
                            },
                        }
                        *replanned_here = !entered;
                    }
                }
                if entered {
                    *replanned_here = false;
                }
            }
        }
    }

    let dt = config.dt;
    let (known, waypoints) = match guide {
        Guide::Follow { known, waypoints, .. } => (known, waypoints),
        Guide::Plan { session, .. } => (session.into_known(), Vec::new()),
    };
    DriveRun {
        mode: config.mode,
        planner,
        known,
        start: start_pose,
        trajectory: robot.trajectory,
        planned,
        waypoints,
        cells,
        failure,
        max_time_s,
        replans,
        recoveries,
        expanded,
        distance_m: robot.distance_m,
        min_clearance_m: min_clearance,
        time_in_occupied_s: in_occupied as f64 * dt,
        time_in_landmark_cells_s: in_landmark as f64 * dt,
        time_near_landmarks_s: near as f64 * dt,
        time_on_terrain_s: on_terrain as f64 * dt,
        log,
    }
}

/// A plan made (or not) at `step`, for the log.
fn event(
    step: usize,
    cell: Cell,
    seen: crate::plan::online::sensing::Sensed,
    plan: Option<&crate::plan::Plan>,
) -> super::PlanEvent {
    let made = crate::plan::online::OnlineStep {
        cell,
        plan_cost: plan.map_or(f64::INFINITY, |p| p.cost),
        expanded: plan.map_or(0, |p| p.expanded),
        discovered: seen.changed.len(),
        sensed: seen.new,
        plan: plan.map_or_else(Vec::new, |p| p.cells.clone()),
    };
    super::PlanEvent { step, made }
}

/// The way out of the robot-radius zone for a robot that noise pushed into it, on the map it
/// knows: `None` unless it stands in an inflated cell and a free one can be reached.
fn recovery(known: &OccupancyGrid, at: Cell) -> Option<crate::plan::Escape> {
    if known.get(at) != CellState::Inflated {
        return None;
    }
    crate::plan::escape(known, at).filter(|way| way.cells.len() > 1)
}

/// The controller alone: from the first point through the others in turn, each reached inside
/// `reach_m`. Returns the start pose, the trajectory, and whether the last point was reached.
pub fn drive_points<C: Controller>(
    points: &[Point],
    reach_m: f64,
    controller: C,
    config: &DriveConfig,
) -> (Pose, Vec<TrajectoryRow>, bool) {
    let Some((&first, rest)) = points.split_first() else {
        return (Pose::new(0.0, 0.0, 0.0), Vec::new(), true);
    };
    let start = start_pose(first, rest.first().copied().unwrap_or(first), config.theta0);
    let mut robot = Robot::new(controller, config, start);
    for (k, &target) in rest.iter().enumerate() {
        while !passed(robot.pose.position(), Some(points[k]), target, reach_m) {
            if robot.t >= config.max_time_s.unwrap_or(super::DEFAULT_MAX_TIME_S) - 1e-9 {
                return (start, robot.trajectory, false);
            }
            robot.step(target, std::slice::from_ref(&target), None, 1.0);
        }
    }
    (start, robot.trajectory, true)
}

/// Whether every command of a trajectory obeys `limits` relative to the one before it (the
/// first relative to standing still).
pub fn obeys_limits(trajectory: &[TrajectoryRow], limits: &crate::control::Limits, dt: f64) -> bool {
    let mut previous = Twist::ZERO;
    trajectory.iter().all(|row| {
        let ok = limits.allows(previous, row.command, dt);
        previous = row.command;
        ok
    })
}
