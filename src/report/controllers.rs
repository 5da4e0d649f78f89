//! Q12, controllers: the study's P-controller against regulated pure pursuit on the same runs
//! (same cases, grids, modes, noise and seeds), as one `gridnav eval` experiment; and a figure of
//! one seed driven by both.

use super::StudySettings;
use crate::error::Result;
use crate::eval::{ControllerKind, GroupSummary};
use crate::figure::Figure;
use crate::sim::{DriveConfig, DriveMode, drive};
use crate::world::World;

/// The case of the figure (followed along the path planned first).
pub const FIGURE_CASE: &str = "B2";

/// Every case on its own grid and set A on set B's grid, both modes, both controllers, `runs`
/// seeds per group at the study's plan-while-driving noise.
pub fn controller_comparison(world: &World, s: &StudySettings, runs: u64) -> Result<Vec<GroupSummary>> {
    let all: Vec<String> = world.cases.iter().map(|c| c.name.clone()).collect();
    let set_a: Vec<String> = super::driving::cases(world, 'A').map(|c| c.name.clone()).collect();
    let mut rows = Vec::new();
    for (cases, fine) in [(all, false), (set_a, true)] {
        if cases.is_empty() {
            continue;
        }
        let mut e = super::driving::study_experiment(s, "Q12: controllers", cases);
        if fine {
            e.grids = vec![[s.fine_cell_m, s.fine_inflation_m]];
        }
        e.modes = vec![DriveMode::Follow, DriveMode::PlanWhileDriving];
        e.controllers = vec![ControllerKind::Study, ControllerKind::Pursuit];
        e.seeds = runs;
        rows.extend(e.plan(world.clone(), "the study")?.summaries()?);
    }
    Ok(rows)
}

/// One seed of [`FIGURE_CASE`] followed (the plan made first) by each controller.
pub fn controller_figure(world: &World, s: &StudySettings) -> Result<Figure> {
    let case = super::figure_case(world, FIGURE_CASE)?;
    let problem = case.problem(world)?;
    let spec = *problem.grid.spec();
    let config = DriveConfig { mode: DriveMode::Follow, noise: s.drive_noise, seed: s.seed, ..s.drive };
    let runs: Vec<(String, crate::sim::DriveRun)> = [ControllerKind::Study, ControllerKind::Pursuit]
        .into_iter()
        .map(|kind| {
            let planner = s.online_planner.build(s.model, s.heuristic, spec, problem.goal, false);
            (
                format!("{} controller", kind.name()),
                drive(world, &problem, case.start, planner, kind.build(), &config),
            )
        })
        .collect();
    let panels = super::panels::side_by_side(world, case, &problem, &runs, 0.6);
    Ok(Figure::new(
        format!(
            "Q12: {} followed by the study's controller and by pursuit, noise sd {} m/s and rad/s, seed {}",
            case.name, s.drive_noise.v, s.seed
        ),
        panels,
    )
    .with_caption(format!("Landmarks: {}.", world.source)))
}
