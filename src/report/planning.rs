//! The study's planning questions: offline A* (Q3), online A* on the coarse (Q5) and the fine,
//! inflated grid (Q7).

use super::StudySettings;
use super::panels::{offline_panel, online_panel};
use crate::error::Result;
use crate::figure::{Figure, Panel};
use crate::plan::online::{OnlineConfig, OnlineRun, Replanner, run_online};
use crate::plan::{AStar, Plan, Planner};
use crate::world::{Case, Problem, World};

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
pub fn planning_figures(world: &World, settings: StudySettings) -> Result<Vec<(String, Figure)>> {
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
