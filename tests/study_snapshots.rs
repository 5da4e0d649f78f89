//! The study's plans and drives, pinned: a change that moves a plan or a drive fails here and
//! shows the difference (`cargo insta review` accepts it once it is understood and said).
//!
//! Plans: every case on its own grid and set A on the 0.1 m grid with 0.3 m inflation, under
//! the study's cost model, offline (A*) and online (A* replanned, D* Lite), with the study's
//! heuristic, the tightest (chebyshev) and none. Drives: the same nine case-grids in both modes
//! with both controllers, at zero noise and over 20 seeds at the study's noise of 0.2.

use gridnav::control::{AnyController, Controller, PurePursuit, StudyController};
use gridnav::grid::Cell;
use gridnav::plan::online::{DStarLite, OnlineConfig, OnlinePlanner, Replanner, run_online};
use gridnav::plan::{AStar, CostModel, Heuristic, Plan, Planner};
use gridnav::sim::{DriveConfig, DriveMode, NoiseLevels, drive};
use std::fmt::Write;

mod common;

fn cells(cells: &[Cell]) -> String {
    cells.iter().map(|c| format!("{},{}", c.col, c.row)).collect::<Vec<_>>().join(" ")
}

fn plan_line(name: &str, plan: &Plan, spec: &gridnav::grid::GridSpec) -> String {
    format!(
        "{name}: cost {} length {:.4} m, {} expanded\n  {}\n",
        plan.cost,
        plan.length_m(spec),
        plan.expanded,
        cells(&plan.cells)
    )
}

#[test]
fn the_study_plans() {
    let world = gridnav::world::builtin();
    let model = CostModel::default();
    let mut out = String::new();
    for case in common::study_case_grids(&world) {
        let problem = case.problem(&world).unwrap();
        let (spec, start, goal) = (*problem.grid.spec(), problem.start_cell(), problem.goal);
        for h in [Heuristic::Study, Heuristic::Chebyshev, Heuristic::Zero] {
            let plan = AStar::new(model, h).plan(&problem.grid, start, goal).unwrap();
            out.push_str(&plan_line(&format!("{} A* {}", case.name, h.name()), &plan, &spec));
            for online in ["replan", "dstar-lite"] {
                let planner: Box<dyn OnlinePlanner> = match online {
                    "replan" => Box::new(Replanner::new(AStar::new(model, h), goal)),
                    _ => Box::new(DStarLite::new(model, h, spec, goal)),
                };
                let run =
                    run_online(&problem.grid, start, goal, planner, OnlineConfig::for_grid(&problem.grid));
                let length: f64 = run
                    .cells
                    .windows(2)
                    .map(|w| spec.cell_to_world(w[0]).distance(spec.cell_to_world(w[1])))
                    .sum();
                let _ = writeln!(
                    out,
                    "{} online {online} {}: {} moves, length {length:.4} m, {} expanded, {:?}\n  {}",
                    case.name,
                    h.name(),
                    run.cells.len() - 1,
                    run.expanded(),
                    run.failure,
                    cells(&run.cells)
                );
            }
        }
    }
    insta::assert_snapshot!(out);
}

#[test]
fn the_study_drives() {
    let world = gridnav::world::builtin();
    let model = CostModel::default();
    let heuristic = Heuristic::tightest(&model);
    let controllers =
        [AnyController::Study(StudyController::default()), AnyController::Pursuit(PurePursuit::default())];
    let noisy = NoiseLevels { v: 0.2, omega: 0.2, ..NoiseLevels::default() };
    let mut out = String::new();
    for case in common::study_case_grids(&world) {
        let problem = case.problem(&world).unwrap();
        let spec = *problem.grid.spec();
        for mode in [DriveMode::Follow, DriveMode::PlanWhileDriving] {
            for controller in controllers {
                let run = |noise: NoiseLevels, seed: u64| {
                    let planner = DStarLite::new(model, heuristic, spec, problem.goal);
                    let config = DriveConfig { mode, noise, seed, ..DriveConfig::default() };
                    drive(&world, &problem, case.start, planner, controller, &config)
                };
                let calm = run(NoiseLevels::default(), 0);
                let runs: Vec<_> = (0..20).map(|seed| run(noisy, seed)).collect();
                let n = runs.len() as f64;
                let count =
                    |f: &dyn Fn(&gridnav::sim::DriveRun) -> bool| runs.iter().filter(|r| f(r)).count();
                let _ = writeln!(
                    out,
                    "{} {} {}: calm {} {:.1} s {:.3} m; noise 0.2 x 20: reached {}, left the map {}, in the zone {}, mean {:.2} s {:.3} m",
                    case.name,
                    mode.name(),
                    controller.name(),
                    if calm.reached() { "reached" } else { "FAILED" },
                    calm.time_s(),
                    calm.distance_m,
                    count(&|r| r.reached()),
                    count(&|r| matches!(r.failure, Some(gridnav::sim::DriveFailure::LeftMap(_)))),
                    count(&|r| r.time_in_occupied_s > 0.0),
                    runs.iter().map(|r| r.time_s()).sum::<f64>() / n,
                    runs.iter().map(|r| r.distance_m).sum::<f64>() / n,
                );
            }
        }
    }
    insta::assert_snapshot!(out);
}
