//! The drive loop shared by both modes, a short loop over its stages, and the controller alone
//! on a list of points (Q8).
//!
//! Each control period: **control** (the controller's command from the pose the robot
//! believes and the path ahead), **move** (the true pose, by what the wheels execute of it),
//! **score** (what the true pose did: collisions, clearance, leaving the map), **sense** (the
//! landmarks in view of the true pose), **estimate** (the believed pose from the command and the
//! sightings) and **plan** (the next waypoint, or a new plan, from the believed cell). The drive
//! ends when the robot believes it stands in the goal cell, and has reached it only if it truly
//! does.

use super::belief::Belief;
use super::body::Body;
use super::guide::{Guide, Setting, learns_by_driving, polyline_length};
use super::score::Score;
use super::waypoint::passed;
use super::{DriveConfig, DriveFailure, DriveMode, DriveRun, TerrainKnowledge, TrajectoryRow};
use crate::control::{ControlInput, Controller};
use crate::error::PlanError;
use crate::geometry::{Point, Pose, Twist};
use crate::grid::{Cell, OccupancyGrid};
use crate::plan::Plan;
use crate::plan::online::sensing::Sensed;
use crate::plan::online::{
    OnlineConfig, OnlinePlanner, OnlineRun, OnlineSession, Snapshot, run_online_with_prior,
};
use crate::world::{Problem, World};

/// The starting pose: at the start point, facing `first_target` unless a heading is given.
fn start_pose(start: Point, first_target: Point, theta0: Option<f64>) -> Pose {
    let theta = theta0.unwrap_or_else(|| (first_target.y - start.y).atan2(first_target.x - start.x));
    Pose::new(start.x, start.y, theta)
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

/// The deepest inside the goal cell a robot that steers by an estimate needs to believe it
/// stands, as a fraction of the cell: a quarter of a cell from its edges leaves the middle
/// half of it, which a robot steering for the centre crosses.
const MAX_ARRIVAL_DEPTH: f64 = 0.35;

/// How far `p` lies inside `cell` from its nearest edge, m (negative outside).
fn depth_in(spec: &crate::grid::GridSpec, cell: Cell, p: Point) -> f64 {
    let (q, c) = (spec.to_grid_frame(p), spec.to_grid_frame(spec.cell_to_world(cell)));
    spec.cell_m() / 2.0 - (q.x - c.x).abs().max((q.y - c.y).abs())
}

/// The time limit for a plan `length_m` long (see [`DriveConfig::max_time_s`]).
fn time_limit(length_m: f64, dt: f64) -> f64 {
    (super::TIME_PER_METRE_S * length_m)
        .max(super::DEFAULT_MAX_TIME_S)
        .min(super::MAX_DRIVE_STEPS as f64 * dt)
}

fn drive_from<P: OnlinePlanner, C: Controller>(
    world: &World,
    problem: &Problem,
    start: Point,
    planning: Planning<P>,
    mut controller: C,
    config: &DriveConfig,
) -> DriveRun {
    let spec = *problem.grid.spec();
    let centre = |c: Cell| spec.cell_to_world(c);
    let at = problem.start_cell();
    // A start in the robot-radius zone drives its way out first: the escape's cells but its end,
    // where planning starts, and their centres as waypoints.
    let (escape_cells, escape): (&[Cell], Vec<Point>) = match &problem.escape {
        Some(e) => (&e.cells[..e.cells.len() - 1], e.cells[1..].iter().map(|&c| centre(c)).collect()),
        None => (&[], Vec::new()),
    };
    let setting = Setting {
        spec,
        start,
        escape_cells,
        escape,
        reach_m: (config.waypoint_radius_cells * spec.cell_m()).max(config.min_waypoint_radius_m),
        thinned: controller.wants_thinned_path(),
    };
    let (planner, (mut guide, planned, mut failure)) = match planning {
        Planning::Made(run) => (run.planner, Guide::follow(run, (at, problem.goal), setting, config)),
        Planning::WhileDriving(planner, departure) => {
            let name = planner.name();
            let (session, seen, first) = begin(problem, planner, config, departure);
            let learns = learns_by_driving(problem.terrain.is_some(), config);
            let cells = (at, problem.start, problem.goal);
            (name, Guide::plan(session, seen, first, cells, learns, setting, config))
        }
    };
    // The default limit follows the longest plan made: the first, and (planning while driving)
    // every replan, which grows as the robot finds the way blocked.
    let mut max_time_s = config.max_time_s.unwrap_or_else(|| {
        time_limit(
            polyline_length(std::iter::once(start).chain(planned.iter().skip(1).map(|&c| centre(c)))),
            config.dt,
        )
    });

    let start_pose = start_pose(start, guide.target, config.theta0);
    let mut body = Body::new(config, start_pose);
    let mut belief = Belief::new(
        config,
        start_pose,
        if config.localize.sees_landmarks() { world.landmark_points() } else { Vec::new() },
    );
    let mut score = Score::new(world, problem, start, config.safety_radius_m);
    // The cell the robot believes it is in, and whether it believes it has arrived.
    let mut cell = at;
    let arrived = |cell: Cell, believed: Point, belief: &Belief| {
        let margin = belief.arrival_margin().min(MAX_ARRIVAL_DEPTH * spec.cell_m());
        cell == problem.goal && (margin == 0.0 || depth_in(&spec, cell, believed) >= margin)
    };
    let mut done = arrived(cell, start, &belief);

    while failure.is_none() && !done {
        if body.t >= max_time_s - 1e-9 {
            failure = Some(DriveFailure::TimedOut(max_time_s));
            break;
        }
        // Control, from the believed pose.
        let (path, known) = guide.ahead();
        let input = ControlInput {
            pose: belief.pose(body.pose),
            previous: body.twist,
            target: guide.target,
            path,
            known: Some(known),
            dt: config.dt,
        };
        let command = controller.command(&input);
        // Move, on the true ground.
        let ground = score.ground();
        body.drive(command, super::terrain_speed_factor(ground));
        // Score the true pose.
        if let Err(left) = score.score(body.pose.position()) {
            failure = Some(left);
            break;
        }
        // Sense and estimate.
        belief.sense(body.pose);
        belief.estimate(command, config.dt);
        // Plan, from the believed cell.
        let believed = belief.pose(body.pose).position();
        let now = spec.nearest_cell(believed);
        let entered = now != cell;
        cell = now;
        let felt = problem.grid.cost(score.cell);
        match guide.advance(believed, cell, entered, felt, body.trajectory.len()) {
            Ok(Some(length)) if config.max_time_s.is_none() => {
                max_time_s = max_time_s.max(time_limit(length, config.dt))
            }
            Ok(_) => {}
            Err(stuck) => failure = Some(stuck),
        }
        done = arrived(cell, believed, &belief);
    }
    if failure.is_none() && score.cell != problem.goal {
        failure = Some(DriveFailure::Mislocalised(body.pose.position()));
    }

    let dt = config.dt;
    let (replans, expanded, recoveries) = (guide.replans, guide.expanded, guide.recoveries);
    let (known, waypoints, log) = guide.finish();
    let (estimates, estimate_start, sightings, sightings_rejected) = match belief {
        Belief::Truth => (Vec::new(), None, 0, 0),
        Belief::Estimated(e) => (e.rows, Some(e.start), e.sightings, e.rejected),
    };
    DriveRun {
        mode: config.mode,
        planner,
        known,
        start: start_pose,
        trajectory: body.trajectory,
        planned,
        waypoints,
        cells: score.cells,
        failure,
        max_time_s,
        replans,
        recoveries,
        expanded,
        distance_m: body.distance_m,
        min_clearance_m: score.min_clearance_m,
        time_in_occupied_s: score.in_occupied as f64 * dt,
        time_in_landmark_cells_s: score.in_landmark as f64 * dt,
        time_near_landmarks_s: score.near as f64 * dt,
        time_on_terrain_s: score.on_terrain as f64 * dt,
        log,
        localize: config.localize,
        estimates,
        estimate_start,
        sightings,
        sightings_rejected,
    }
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
    let mut controller = controller;
    let mut body = Body::new(config, start);
    for (k, &target) in rest.iter().enumerate() {
        while !passed(body.pose.position(), Some(points[k]), target, reach_m) {
            if body.t >= config.max_time_s.unwrap_or(super::DEFAULT_MAX_TIME_S) - 1e-9 {
                return (start, body.trajectory, false);
            }
            let path = std::slice::from_ref(&target);
            let input = ControlInput {
                pose: body.pose,
                previous: body.twist,
                target,
                path,
                known: None,
                dt: config.dt,
            };
            body.drive(controller.command(&input), 1.0);
        }
    }
    (start, body.trajectory, true)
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
