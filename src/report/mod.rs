//! The study as data: its cases run with the study's settings, and the figures made of them.
//!
//! [`offline_panel`] and [`online_panel`] turn one run into a figure panel; `gridnav plan --svg`
//! uses them for one case and [`write_study`] for the study's three-panel figures.

use crate::error::Result;
use crate::figure::{Figure, Panel, PathStyle};
use crate::grid::Cell;
use crate::output::{ensure_dir, write_atomic};
use crate::plan::online::{OnlineConfig, OnlineRun, Replanner, run_online};
use crate::plan::{AStar, CostModel, Heuristic, Plan, Planner};
use crate::world::{Case, Problem, World};
use std::path::{Path, PathBuf};

/// The planner settings of a study run.
#[derive(Debug, Clone, Copy)]
pub struct StudySettings {
    pub model: CostModel,
    pub heuristic: Heuristic,
    pub sense_radius: u32,
}

impl Default for StudySettings {
    /// The study's own: unit costs with costly obstacles, its euclidean / sqrt 2 heuristic, and
    /// sensing the 8 neighbours.
    fn default() -> Self {
        StudySettings {
            model: CostModel::default(),
            heuristic: Heuristic::Study,
            sense_radius: 1,
        }
    }
}

fn fmt_cost(c: f64) -> String {
    if c.fract() == 0.0 {
        format!("{c:.0}")
    } else {
        format!("{c:.3}")
    }
}

/// A panel of a plan made with full knowledge of the map.
pub fn offline_panel(world: &World, case: &Case, problem: &Problem, plan: &Plan) -> Panel {
    let spec = problem.grid.spec();
    let title = format!(
        "{}: ({}, {}) to ({}, {})\ncost {}, {:.2} m, {} cells, {} expanded",
        case.name,
        case.start.x,
        case.start.y,
        case.goal.x,
        case.goal.y,
        fmt_cost(plan.cost),
        plan.length_m(spec),
        plan.cells.len(),
        plan.expanded
    );
    Panel::new(title, problem.grid.clone())
        .with_landmarks(world.landmark_points())
        .with_endpoints(case.start, case.goal)
        .with_path("planned path", plan.waypoints(spec), PathStyle::Planned)
}

/// A panel of an online run: what was sensed, the first plan and the cells traversed.
pub fn online_panel(
    world: &World,
    case: &Case,
    problem: &Problem,
    run: &OnlineRun,
    first: Option<&Plan>,
) -> Panel {
    let spec = problem.grid.spec();
    let centres = |cells: &[Cell]| {
        cells
            .iter()
            .map(|&c| spec.cell_to_world(c))
            .collect::<Vec<_>>()
    };
    let length: f64 = centres(&run.cells)
        .windows(2)
        .map(|w| w[0].distance(w[1]))
        .sum();
    let outcome = match &run.failure {
        None => format!("{} moves, {:.2} m", run.cells.len() - 1, length),
        Some(e) => format!("FAILED: {e}"),
    };
    let title = format!(
        "{} online: {}\n{} replans, {} expanded, {} obstacle cells found",
        case.name,
        outcome,
        run.replans(),
        run.expanded(),
        run.discovered()
    );
    let mut panel = Panel::new(title, problem.grid.clone())
        .with_known(run.known.clone())
        .with_landmarks(world.landmark_points())
        .with_endpoints(case.start, case.goal);
    if let Some(first) = first {
        panel = panel.with_path(
            "first plan (nothing known)",
            first.waypoints(spec),
            PathStyle::FirstPlan,
        );
    }
    panel.with_path("traversed cells", centres(&run.cells), PathStyle::Traversed)
}

/// One case planned offline and online with the given settings.
pub struct CaseRun {
    pub case: Case,
    pub problem: Problem,
    pub offline: Result<Plan, crate::error::PlanError>,
    pub online: OnlineRun,
}

/// Plans `case` offline (full map) and online (sensing) with `settings`.
pub fn run_case(world: &World, case: &Case, settings: StudySettings) -> Result<CaseRun> {
    let problem = case.problem(world)?;
    let mut astar = AStar::new(settings.model, settings.heuristic);
    let offline = astar.plan(&problem.grid, problem.start, problem.goal);
    let config = OnlineConfig {
        sense_radius: settings.sense_radius,
        ..OnlineConfig::for_grid(&problem.grid)
    };
    let replanner = Replanner::new(AStar::new(settings.model, settings.heuristic), problem.goal);
    let online = run_online(
        &problem.grid,
        problem.start,
        problem.goal,
        replanner,
        config,
    );
    Ok(CaseRun {
        case: case.clone(),
        problem,
        offline,
        online,
    })
}

/// The first plan of an online run: the plan on a map with nothing known yet.
pub fn first_online_plan(run: &CaseRun, settings: StudySettings) -> Option<Plan> {
    let empty = crate::grid::OccupancyGrid::filled(
        *run.problem.grid.spec(),
        crate::grid::CellState::Unknown,
    );
    AStar::new(settings.model, settings.heuristic)
        .plan(&empty, run.problem.start, run.problem.goal)
        .ok()
}

/// The figures of the study's planning questions (Q3, Q5, Q7), built from `world`'s cases.
pub fn study_figures(world: &World, settings: StudySettings) -> Result<Vec<(String, Figure)>> {
    let set = |prefix: char| -> Result<Vec<CaseRun>> {
        world
            .cases
            .iter()
            .filter(|c| c.name.starts_with(prefix))
            .map(|c| run_case(world, c, settings))
            .collect()
    };
    let set_a = set('A')?;
    let set_b = set('B')?;
    let cite = format!(
        "Landmarks: {}. Planner: A*, {} cost, {} heuristic.",
        world.source,
        settings.model.name(),
        settings.heuristic.name()
    );
    let mut figures = Vec::new();
    let offline: Vec<Panel> = set_a
        .iter()
        .filter_map(|r| {
            r.offline
                .as_ref()
                .ok()
                .map(|p| offline_panel(world, &r.case, &r.problem, p))
        })
        .collect();
    figures.push((
        "q3".to_string(),
        Figure::new("Q3: A* with the full map, set A (1 m cells)", offline)
            .with_caption(cite.clone()),
    ));
    let online = |runs: &[CaseRun]| -> Vec<Panel> {
        runs.iter()
            .map(|r| {
                online_panel(
                    world,
                    &r.case,
                    &r.problem,
                    &r.online,
                    first_online_plan(r, settings).as_ref(),
                )
            })
            .collect()
    };
    let radius = settings.sense_radius;
    figures.push((
        "q5".to_string(),
        Figure::new(
            format!("Q5: online A* sensing radius {radius}, set A (1 m cells)"),
            online(&set_a),
        )
        .with_caption(cite.clone()),
    ));
    let inflation = set_b.first().map(|r| r.case.inflation_m).unwrap_or(0.0);
    figures.push((
        "q7".to_string(),
        Figure::new(
            format!("Q7: online A* sensing radius {radius}, set B (0.1 m cells, landmarks inflated by {inflation} m)"),
            online(&set_b),
        )
        .with_caption(cite),
    ));
    Ok(figures)
}

/// Writes each figure as `NAME.svg` and `NAME.png` into `dir`; returns the files written.
pub fn write_figures(dir: &Path, figures: &[(String, Figure)]) -> Result<Vec<PathBuf>> {
    ensure_dir(dir)?;
    let mut written = Vec::new();
    for (name, fig) in figures {
        let svg = fig.to_svg();
        let png = crate::figure::render_png(&svg)?;
        for (ext, bytes) in [("svg", svg.as_bytes()), ("png", png.as_slice())] {
            let path = dir.join(format!("{name}.{ext}"));
            write_atomic(&path, bytes)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Runs the study on `world` and writes its figures into `dir`.
pub fn write_study(world: &World, settings: StudySettings, dir: &Path) -> Result<Vec<PathBuf>> {
    write_figures(dir, &study_figures(world, settings)?)
}
