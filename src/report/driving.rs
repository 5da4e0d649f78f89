//! The study's driving questions: the controller alone (Q8), following a planned path (Q9),
//! planning while driving (Q10), and the coarse grid against the fine one (Q11).

use super::StudySettings;
use super::panels::{SECOND_TRAJECTORY_COLOUR, TRAJECTORY_COLOUR, drive_panel, even_views};
use crate::error::Result;
use crate::figure::{Figure, Panel, PathStyle, TrajectoryLayer};
use crate::geometry::Point;
use crate::grid::{CellState, GridSpec, OccupancyGrid};
use crate::sim::{DriveConfig, DriveMode, DriveRun, NoiseLevels, drive, drive_points};
use crate::world::{Case, Problem, World};
use serde::Serialize;

/// The waypoints of the study's controller test (Q8).
pub const Q8_WAYPOINTS: [(f64, f64); 5] = [(0.0, 0.0), (5.0, 5.0), (10.0, 0.0), (12.0, 9.0), (0.0, 3.0)];

/// Reach radius of the Q8 waypoints, m.
pub const Q8_REACH_M: f64 = 0.25;

pub(crate) fn cases(world: &World, prefix: char) -> impl Iterator<Item = &Case> {
    world.cases.iter().filter(move |c| c.name.starts_with(prefix))
}

/// One drive of `case` with the study's planner and controller.
fn drive_case(
    world: &World,
    case: &Case,
    problem: &Problem,
    s: &StudySettings,
    config: DriveConfig,
) -> DriveRun {
    let planner = s.online_planner.build(s.model, s.heuristic, *problem.grid.spec(), problem.goal, false);
    drive(world, problem, case.start, planner, s.controller, &config)
}

/// The single drives the figures show, recorded for their replays.
fn config(s: &StudySettings, mode: DriveMode, noise: NoiseLevels, seed: u64) -> DriveConfig {
    DriveConfig { mode, noise, seed, sense_radius: s.sense_radius, record: true, ..s.drive }
}

/// A drive's replay page, named `{question}-{case}[-{grid}].html`.
fn replay(world: &World, problem: &Problem, run: &DriveRun, name: String, title: String) -> super::NamedFile {
    let page = crate::figure::replay::Replay::of_drive(world, problem, run, title).to_html();
    (format!("{name}.html"), page.into_bytes())
}

fn noise_text(n: &NoiseLevels) -> String {
    format!("noise sd v {} m/s, w {} rad/s", n.v, n.omega)
}

/// Q8: the controller alone through the study's waypoints at no noise and the study's levels.
fn q8(s: &StudySettings) -> Result<Figure> {
    let points: Vec<Point> = Q8_WAYPOINTS.iter().map(|&(x, y)| Point::new(x, y)).collect();
    let spec = GridSpec::new(crate::grid::Bounds::new(-1.0, 13.0, -1.0, 10.0)?, 1.0)?;
    let free = OccupancyGrid::filled(spec, CellState::Free);
    let levels = [NoiseLevels::default(), s.follow_noise, s.drive_noise];
    let mut panels = Vec::new();
    for noise in levels {
        let c = DriveConfig { noise, seed: s.seed, max_time_s: Some(600.0), ..s.drive };
        let (start, trajectory, reached) = drive_points(&points, Q8_REACH_M, s.controller, &c);
        let poses: Vec<(Point, f64)> = std::iter::once(start)
            .chain(trajectory.iter().map(|r| r.pose))
            .map(|p| (p.position(), p.theta))
            .collect();
        let distance: f64 = poses.windows(2).map(|w| w[0].0.distance(w[1].0)).sum();
        let time = trajectory.last().map_or(0.0, |r| r.t);
        let outcome = if reached { "all reached" } else { "NOT all reached" };
        let title = format!(
            "{}\n{outcome}: {time:.1} s, {distance:.2} m, {} steps",
            noise_text(&noise),
            trajectory.len()
        );
        let mut panel = Panel::new(title, free.clone())
            .with_path("waypoints", points.clone(), PathStyle::Planned)
            .with_trajectory(TrajectoryLayer {
                label: "robot: position and heading tick every step, arrows spaced".into(),
                poses,
                colour: TRAJECTORY_COLOUR,
            });
        panel.start = points.first().copied();
        panel.goal = points.last().copied();
        panels.push(panel);
    }
    let g = s.controller.gains;
    let l = s.controller.limits;
    Ok(Figure::new("Q8: the controller alone on (0,0) (5,5) (10,0) (12,9) (0,3)", panels).with_caption(format!(
        "Kv {} v0 {} Kw {} w0 {}; |dv/dt| <= {} m/s², |dw/dt| <= {} rad/s², |v| <= {} m/s, |w| <= {} rad/s; dt {} s; waypoint reached within {Q8_REACH_M} m; seed {}.",
        g.kv, g.v0, g.kw, g.w0, l.dv_max, l.domega_max, l.v_max, l.omega_max, s.drive.dt, s.seed
    )))
}

/// Q9 and Q10: set B on the fine grid, in one mode at one noise level; panels zoomed on the run.
fn set_b(
    world: &World,
    s: &StudySettings,
    question: &'static str,
    mode: DriveMode,
    noise: NoiseLevels,
) -> Result<(Vec<Panel>, Vec<DriveRow>, Vec<super::NamedFile>)> {
    let mut panels = Vec::new();
    let mut rows = Vec::new();
    let mut replays = Vec::new();
    for case in cases(world, 'B') {
        let problem = case.problem(world)?;
        let run = drive_case(world, case, &problem, s, config(s, mode, noise, s.seed));
        panels.push(drive_panel(world, case, &problem, &run));
        rows.push(DriveRow::of(question, case, "fine", &run));
        let what =
            format!("{}: {} on set B, {}, seed {}", case.name, mode.name(), noise_text(&noise), s.seed);
        replays.push(replay(
            world,
            &problem,
            &run,
            format!("{question}-{}", world.case_file_stem(&case.name)),
            what,
        ));
    }
    if let Some(first) = panels.first() {
        let spec = *first.truth.spec();
        even_views(&spec, &mut panels);
    }
    Ok((panels, rows, replays))
}

/// One drive shown in a figure, as the report's tables quote it.
#[derive(Debug, Clone, Serialize)]
pub struct DriveRow {
    pub question: &'static str,
    pub case: String,
    pub grid: &'static str,
    pub mode: &'static str,
    pub reached: bool,
    pub failure: Option<String>,
    pub time_s: f64,
    pub distance_m: f64,
    pub steps: usize,
    pub replans: usize,
    pub min_clearance_m: f64,
    pub time_in_occupied_s: f64,
    pub time_near_landmarks_s: f64,
}

impl DriveRow {
    fn of(question: &'static str, case: &Case, grid: &'static str, r: &DriveRun) -> Self {
        DriveRow {
            question,
            case: case.name.clone(),
            grid,
            mode: r.mode.name(),
            reached: r.reached(),
            failure: r.failure.as_ref().map(|f| f.to_string()),
            time_s: r.time_s(),
            distance_m: r.distance_m,
            steps: r.steps(),
            replans: r.replans,
            min_clearance_m: r.min_clearance_m,
            time_in_occupied_s: r.time_in_occupied_s,
            time_near_landmarks_s: r.time_near_landmarks_s,
        }
    }
}

/// The case on the fine grid of Q11 (set-B cell size and inflation).
fn fine(case: &Case, s: &StudySettings) -> Case {
    Case { cell_m: s.fine_cell_m, inflation_m: s.fine_inflation_m, ..case.clone() }
}

/// Q11: each set-A case driven on the fine and on the coarse grid, both in one panel.
fn q11(world: &World, s: &StudySettings) -> Result<(Figure, Vec<DriveRow>, Vec<super::NamedFile>)> {
    let mut panels = Vec::new();
    let mut rows = Vec::new();
    let mut replays = Vec::new();
    for case in cases(world, 'A') {
        let fine_case = fine(case, s);
        let fine_problem = fine_case.problem(world)?;
        let coarse_problem = case.problem(world)?;
        let c = config(s, DriveMode::PlanWhileDriving, s.drive_noise, s.seed);
        let fine_run = drive_case(world, &fine_case, &fine_problem, s, c);
        let coarse_run = drive_case(world, case, &coarse_problem, s, c);
        let describe = |r: &DriveRun| match &r.failure {
            None => {
                format!("{:.1} s, {:.2} m, clearance {:.2} m", r.time_s(), r.distance_m, r.min_clearance_m)
            }
            Some(f) => format!("FAILED ({f})"),
        };
        let title =
            format!("{}\nfine: {}\ncoarse: {}", case.name, describe(&fine_run), describe(&coarse_run));
        let mut panel = Panel::new(title, fine_problem.grid.clone())
            .with_landmarks(world.landmark_points())
            .with_endpoints(case.start, case.goal)
            .with_trajectory(super::trajectory_layer(
                format!("fine grid ({} m cells, {} m inflation)", s.fine_cell_m, s.fine_inflation_m),
                &fine_run,
                TRAJECTORY_COLOUR,
            ))
            .with_trajectory(super::trajectory_layer(
                format!("coarse grid ({} m cells)", case.cell_m),
                &coarse_run,
                SECOND_TRAJECTORY_COLOUR,
            ));
        panel.overlay = Some(coarse_problem.grid.clone());
        panels.push(panel);
        rows.push(DriveRow::of("q11", case, "fine", &fine_run));
        rows.push(DriveRow::of("q11", case, "coarse", &coarse_run));
        for (grid, problem, run) in
            [("fine", &fine_problem, &fine_run), ("coarse", &coarse_problem, &coarse_run)]
        {
            let what = format!(
                "{}: planning while driving on the {grid} grid ({} m cells), {}, seed {}",
                case.name,
                problem.grid.spec().cell_m(),
                noise_text(&s.drive_noise),
                s.seed
            );
            replays.push(replay(
                world,
                problem,
                run,
                format!("q11-{}-{grid}", world.case_file_stem(&case.name)),
                what,
            ));
        }
    }
    let figure = Figure::new(
        format!("Q11: plan while driving, set A, fine and coarse grid ({})", noise_text(&s.drive_noise)),
        panels,
    )
    .with_caption(format!(
        "Landmarks: {}. Seed {}; both runs plan while driving ({}).",
        world.source,
        s.seed,
        s.online_planner.name()
    ));
    Ok((figure, rows, replays))
}

/// The figures Q8, Q9, Q10 and Q11.
/// The driving questions: figures Q8-Q11 and the drives they show.
pub struct Driving {
    pub figures: Vec<(String, Figure)>,
    pub runs: Vec<DriveRow>,
    /// Replay pages of the Q10 and Q11 drives.
    pub replays: Vec<super::NamedFile>,
}

/// The figures Q8, Q9, Q10 and Q11, and the drives they show.
pub fn driving(world: &World, s: StudySettings) -> Result<Driving> {
    let cite = |what: &str| {
        format!(
            "Landmarks: {}. {what}; online planner {}; seed {}.",
            world.source,
            s.online_planner.name(),
            s.seed
        )
    };
    let (q9_panels, mut runs, _) = set_b(world, &s, "q9", DriveMode::Follow, s.follow_noise)?;
    let planner = s.online_planner.title();
    let q9 = Figure::new(
        format!("Q9: following the path planned online ({planner}), set B ({})", noise_text(&s.follow_noise)),
        q9_panels,
    )
    .with_caption(cite(&format!(
        "Path planned first online ({planner}) under perfect motion, then driven; views zoomed on each run"
    )));
    let (q10_panels, q10_runs, mut replays) =
        set_b(world, &s, "q10", DriveMode::PlanWhileDriving, s.drive_noise)?;
    runs.extend(q10_runs);
    let q10 = Figure::new(format!("Q10: planning while driving, set B ({})", noise_text(&s.drive_noise)), q10_panels)
        .with_caption(cite(
            "Replanned from the cell the robot is in, on entering a cell or reaching the waypoint; views zoomed on each run",
        ));
    let (q11, q11_runs, q11_replays) = q11(world, &s)?;
    runs.extend(q11_runs);
    replays.extend(q11_replays);
    Ok(Driving {
        figures: vec![("q8".into(), q8(&s)?), ("q9".into(), q9), ("q10".into(), q10), ("q11".into(), q11)],
        runs,
        replays,
    })
}

/// One line of the coarse-versus-fine table: a case on a grid over many seeds.
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonRow {
    pub case: String,
    pub grid: &'static str,
    pub cell_m: f64,
    pub inflation_m: f64,
    pub summary: crate::eval::GroupSummary,
}

/// The study's settings as an experiment on `cases`: its heuristic, planner and seeds.
pub(crate) fn study_experiment(s: &StudySettings, name: &str, cases: Vec<String>) -> crate::eval::Experiment {
    crate::eval::Experiment {
        name: name.into(),
        scenario: None,
        cases,
        cells: Vec::new(),
        inflation: None,
        grids: Vec::new(),
        modes: vec![DriveMode::PlanWhileDriving],
        noise: vec![s.drive_noise.v],
        pose_noise: vec![0.0],
        planners: vec![s.online_planner],
        controllers: vec![crate::eval::ControllerKind::Study],
        localize: vec![crate::estimate::Localize::Truth],
        sensor_noise: vec![1.0],
        particles: 1000,
        heuristic: Some(s.heuristic),
        max_time_s: s.drive.max_time_s,
        seeds: s.runs,
        seed: s.seed,
        ..crate::eval::Experiment::default()
    }
}

/// Q11 as numbers: every set-A case on the fine and the coarse grid, `s.runs` seeds each, run as
/// a `gridnav eval` experiment (the same runs and statistics).
pub fn grid_comparison(world: &World, s: StudySettings) -> Result<Vec<ComparisonRow>> {
    let names: Vec<String> = cases(world, 'A').map(|c| c.name.clone()).collect();
    let coarse: Vec<(f64, f64)> = cases(world, 'A').map(|c| (c.cell_m, c.inflation_m)).collect();
    let mut e = study_experiment(&s, "Q11: coarse versus fine", names);
    // The set-A cases' own grid is the coarse one (1 m, no inflation).
    let (cell, inflation) = coarse.first().copied().unwrap_or((1.0, 0.0));
    e.grids = vec![[s.fine_cell_m, s.fine_inflation_m], [cell, inflation]];
    e.max_time_s = Some(600.0);
    let plan = e.plan(world.clone(), "the study")?;
    Ok(plan
        .summaries()?
        .into_iter()
        .map(|summary| ComparisonRow {
            case: summary.group.case.clone(),
            grid: if summary.group.cell_m == s.fine_cell_m { "fine" } else { "coarse" },
            cell_m: summary.group.cell_m,
            inflation_m: summary.group.inflation_m,
            summary,
        })
        .collect())
}

/// The table as CSV: `gridnav eval`'s summary, one row per case and grid.
pub fn comparison_csv(rows: &[ComparisonRow]) -> String {
    let summaries: Vec<_> = rows.iter().map(|r| r.summary.clone()).collect();
    crate::eval::summary_csv(&summaries)
}
