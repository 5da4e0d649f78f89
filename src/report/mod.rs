//! The study as data: its cases run with the study's settings, and the figures and tables made
//! of them.
//!
//! [`run_study`] runs everything once; [`write_study`] writes its figures (`q3` ... `q11`, SVG
//! and PNG) and the coarse-versus-fine table (`q11.csv`). The panel builders in [`panels`] are
//! shared with `gridnav plan` and `gridnav drive`.

mod driving;
pub mod panels;
mod planning;

pub use driving::{ComparisonRow, comparison_csv, driving_figures, grid_comparison};
pub use panels::{drive_panel, offline_panel, online_panel, trajectory_layer};
pub use planning::{CaseRun, first_online_plan, planning_figures, run_case};

use crate::control::StudyController;
use crate::error::Result;
use crate::figure::Figure;
use crate::output::{ensure_dir, write_atomic};
use crate::plan::online::OnlinePlannerKind;
use crate::plan::{CostModel, Heuristic};
use crate::sim::{DriveConfig, NoiseLevels};
use crate::world::World;
use std::path::{Path, PathBuf};

/// Everything a study run is set up with.
#[derive(Debug, Clone, Copy)]
pub struct StudySettings {
    pub model: CostModel,
    pub heuristic: Heuristic,
    pub sense_radius: u32,
    /// The planner of the drives (Q9-Q11); Q5 and Q7 show the study's replanning A*.
    pub online_planner: OnlinePlannerKind,
    pub controller: StudyController,
    /// dt, time limit, waypoint radius; its mode, noise and seed are set per question.
    pub drive: DriveConfig,
    /// Noise of the follow drives (Q9): the study's 0.02.
    pub follow_noise: NoiseLevels,
    /// Noise of the plan-while-driving drives (Q10, Q11): the study's 0.2.
    pub drive_noise: NoiseLevels,
    /// The seed of the single runs shown in figures; batches use `seed .. seed + runs`.
    pub seed: u64,
    /// Seeds per case and grid in the coarse-versus-fine table.
    pub runs: u64,
    /// The fine grid of Q11 for set A: the set-B cell size and inflation.
    pub fine_cell_m: f64,
    pub fine_inflation_m: f64,
}

impl Default for StudySettings {
    /// The study's own: unit costs with costly obstacles, its euclidean / sqrt 2 heuristic,
    /// sensing the 8 neighbours, its noise levels; gridnav's default controller; 50 seeds.
    fn default() -> Self {
        StudySettings {
            model: CostModel::default(),
            heuristic: Heuristic::Study,
            sense_radius: 1,
            online_planner: OnlinePlannerKind::DStarLite,
            controller: StudyController::default(),
            drive: DriveConfig::default(),
            follow_noise: NoiseLevels::speeds(0.02, 0.02),
            drive_noise: NoiseLevels::speeds(0.2, 0.2),
            seed: 1,
            runs: 50,
            fine_cell_m: 0.1,
            fine_inflation_m: 0.3,
        }
    }
}

/// The study's results: its figures by name, and the Q11 table.
pub struct Study {
    pub figures: Vec<(String, Figure)>,
    pub comparison: Vec<ComparisonRow>,
}

/// Runs every question of the study on `world`.
pub fn run_study(world: &World, settings: StudySettings, progress: &dyn Fn(&str)) -> Result<Study> {
    progress("Q3-Q7: planning offline and online");
    let mut figures = planning_figures(world, settings)?;
    progress("Q8-Q11: driving");
    figures.extend(driving_figures(world, settings)?);
    progress(&format!(
        "Q11: coarse versus fine over {} seeds",
        settings.runs
    ));
    let comparison = grid_comparison(world, settings)?;
    Ok(Study {
        figures,
        comparison,
    })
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

/// Runs the study on `world` and writes its figures and `q11.csv` into `dir`.
pub fn write_study(
    world: &World,
    settings: StudySettings,
    dir: &Path,
    progress: &dyn Fn(&str),
) -> Result<Vec<PathBuf>> {
    let study = run_study(world, settings, progress)?;
    progress("writing figures");
    let mut written = write_figures(dir, &study.figures)?;
    let csv = dir.join("q11.csv");
    write_atomic(&csv, comparison_csv(&study.comparison).as_bytes())?;
    written.push(csv);
    Ok(written)
}
