//! The study's planning questions: offline A* (Q3), online A* on the coarse (Q5) and the fine,
//! inflated grid (Q7).

use super::StudySettings;
use super::panels::{offline_panel, online_panel};
use crate::error::Result;
use crate::figure::{Figure, Panel};
use crate::plan::online::{OnlineConfig, OnlineRun, Replanner, run_online};
use crate::plan::{AStar, CostModel, Heuristic, Plan, Planner, path_cost};
use crate::world::{Case, Problem, World};
use serde::Serialize;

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
        record_plans: true,
        ..OnlineConfig::for_grid(&problem.grid)
    };
    let replanner = Replanner::new(AStar::new(settings.model, settings.heuristic), problem.goal);
    let online = run_online(&problem.grid, problem.start, problem.goal, replanner, config);
    Ok(CaseRun { case: case.clone(), problem, offline, online })
}

/// The first plan of an online run: the plan on a map with nothing known yet.
pub fn first_online_plan(problem: &Problem, model: CostModel, heuristic: Heuristic) -> Option<Plan> {
    let empty = crate::grid::OccupancyGrid::filled(*problem.grid.spec(), crate::grid::CellState::Unknown);
    AStar::new(model, heuristic).plan(&empty, problem.start, problem.goal).ok()
}

/// One case offline and online, as the report's table shows it.
#[derive(Debug, Clone, Serialize)]
pub struct PlanningRow {
    pub case: String,
    pub cell_m: f64,
    pub inflation_m: f64,
    pub offline_cost: Option<f64>,
    pub offline_length_m: Option<f64>,
    pub offline_expanded: Option<usize>,
    pub online_reached: bool,
    /// The traversed path's cost on the true map.
    pub online_cost: Option<f64>,
    pub online_length_m: f64,
    pub online_moves: usize,
    pub replans: usize,
    pub online_expanded: usize,
    pub discovered: usize,
}

/// Nodes expanded by one heuristic on one case.
#[derive(Debug, Clone, Serialize)]
pub struct HeuristicRow {
    pub case: String,
    pub model: &'static str,
    pub heuristic: &'static str,
    pub admissible: bool,
    pub cost: Option<f64>,
    pub expanded: Option<usize>,
}

/// The planning questions: figures Q1, Q3, Q5, Q7 and their tables.
pub struct Planning {
    pub figures: Vec<(String, Figure)>,
    pub rows: Vec<PlanningRow>,
    pub heuristics: Vec<HeuristicRow>,
    /// Replay pages of the Q5 and Q7 online runs.
    pub replays: Vec<super::NamedFile>,
}

fn row(r: &CaseRun, settings: &StudySettings) -> PlanningRow {
    let spec = r.problem.grid.spec();
    PlanningRow {
        case: r.case.name.clone(),
        cell_m: r.case.cell_m,
        inflation_m: r.case.inflation_m,
        offline_cost: r.offline.as_ref().ok().map(|p| p.cost),
        offline_length_m: r.offline.as_ref().ok().map(|p| p.length_m(spec)),
        offline_expanded: r.offline.as_ref().ok().map(|p| p.expanded),
        online_reached: r.online.reached(),
        online_cost: path_cost(&settings.model, &r.problem.grid, &r.online.cells),
        online_length_m: r.online.length_m(),
        online_moves: r.online.cells.len() - 1,
        replans: r.online.replans(),
        online_expanded: r.online.expanded(),
        discovered: r.online.discovered(),
    }
}

/// Every heuristic on every case, under the study's model and under the octile model.
fn heuristic_rows(world: &World) -> Result<Vec<HeuristicRow>> {
    let models = [CostModel::default(), CostModel::Octile { corner_cutting: false }];
    let mut rows = Vec::new();
    for case in &world.cases {
        let p = case.problem(world)?;
        for model in models {
            for h in Heuristic::ALL {
                let plan = AStar::new(model, h).plan(&p.grid, p.start, p.goal).ok();
                rows.push(HeuristicRow {
                    case: case.name.clone(),
                    model: model.name(),
                    heuristic: h.name(),
                    admissible: h.is_admissible_for(&model),
                    cost: plan.as_ref().map(|p| p.cost),
                    expanded: plan.as_ref().map(|p| p.expanded),
                });
            }
        }
    }
    Ok(rows)
}

/// Q1: the coarse grid and the fine, inflated one, with nothing planned on them.
fn q1(world: &World, settings: &StudySettings) -> Result<Figure> {
    let coarse = world.grid(1.0, crate::grid::Inflation::NONE)?;
    let inflation =
        crate::grid::Inflation::new(settings.fine_inflation_m, crate::grid::InflationShape::Square)?;
    let fine = world.grid(settings.fine_cell_m, inflation)?;
    let title = |g: &crate::grid::OccupancyGrid, what: &str| {
        let s = g.spec();
        format!(
            "{what}\n{} x {} cells of {} m: {} occupied, {} inflated",
            s.cols(),
            s.rows(),
            s.cell_m(),
            g.count(crate::grid::CellState::Occupied),
            g.count(crate::grid::CellState::Inflated)
        )
    };
    let panels = vec![
        Panel::new(title(&coarse, "set A: 1 m cells, no inflation"), coarse.clone())
            .with_landmarks(world.landmark_points()),
        Panel::new(
            title(
                &fine,
                &format!(
                    "set B: {} m cells, {} m square inflation",
                    settings.fine_cell_m, settings.fine_inflation_m
                ),
            ),
            fine.clone(),
        )
        .with_landmarks(world.landmark_points()),
    ];
    Ok(Figure::new(format!("Q1: the grid over the {} landmarks", world.landmarks.len()), panels)
        .with_caption(format!("Landmarks: {}.", world.source)))
}

/// The planning questions (Q1, Q3, Q5, Q7) with the study's settings, on `world`'s cases.
pub fn planning(world: &World, settings: StudySettings) -> Result<Planning> {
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
        "Landmarks: {}. Planner: A*, {} cost, {} heuristic; online: replanning from scratch.",
        world.source,
        settings.model.name(),
        settings.heuristic.name()
    );
    let mut figures = vec![("q1".to_string(), q1(world, &settings)?)];
    let offline: Vec<Panel> = set_a
        .iter()
        .filter_map(|r| r.offline.as_ref().ok().map(|p| offline_panel(world, &r.case, &r.problem, p)))
        .collect();
    figures.push((
        "q3".to_string(),
        Figure::new("Q3: A* with the full map, set A (1 m cells)", offline).with_caption(cite.clone()),
    ));
    let online = |runs: &[CaseRun]| -> Vec<Panel> {
        runs.iter()
            .map(|r| {
                online_panel(
                    world,
                    &r.case,
                    &r.problem,
                    &r.online,
                    first_online_plan(&r.problem, settings.model, settings.heuristic).as_ref(),
                )
            })
            .collect()
    };
    let radius = settings.sense_radius;
    figures.push((
        "q5".to_string(),
        Figure::new(format!("Q5: online A* sensing radius {radius}, set A (1 m cells)"), online(&set_a))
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
    let rows = set_a.iter().chain(&set_b).map(|r| row(r, &settings)).collect();
    let replays = [("q5", &set_a), ("q7", &set_b)]
        .into_iter()
        .flat_map(|(q, runs)| runs.iter().map(move |r| (q, r)))
        .map(|(q, r)| {
            let title = format!(
                "{}: online A* ({} cost, {} heuristic), sensing radius {radius}, {} m cells",
                r.case.name,
                settings.model.name(),
                settings.heuristic.name(),
                r.case.cell_m
            );
            let page =
                crate::figure::replay::Replay::of_online(world, &r.problem, &r.online, title).to_html();
            (format!("{q}-{}.html", world.case_file_stem(&r.case.name)), page.into_bytes())
        })
        .collect();
    Ok(Planning { figures, rows, heuristics: heuristic_rows(world)?, replays })
}
