//! The study as data: its cases run with the study's settings, and the figures and tables made
//! of them.
//!
//! [`run_study`] runs everything once; [`write_study`] writes its figures (`q3` ... `q11`, SVG
//! and PNG) and the coarse-versus-fine table (`q11.csv`). The panel builders in [`panels`] are
//! shared with `gridnav plan` and `gridnav drive`.

pub mod controllers;
mod driving;
mod html;
pub mod localisation;
pub mod panels;
mod planning;
pub mod robustness;
pub mod terrain;

pub use driving::{ComparisonRow, DriveRow, Driving, comparison_csv, driving, grid_comparison};
pub use panels::{
    ESTIMATE_COLOUR, SECOND_TRAJECTORY_COLOUR, TRAJECTORY_COLOUR, drive_panel, ellipse_layer, offline_panel,
    online_panel, trajectory_layer,
};
pub use planning::{CaseRun, HeuristicRow, Planning, PlanningRow, first_online_plan, planning, run_case};
pub use robustness::Robustness;

use crate::control::StudyController;
use crate::error::Result;
use crate::figure::Figure;
use crate::output::ensure_dir;
use crate::plan::online::OnlinePlannerKind;
use crate::plan::{CostModel, Heuristic};
use crate::sim::{DriveConfig, NoiseLevels};
use crate::world::World;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Everything a study run is set up with.
#[derive(Debug, Clone, Copy, Serialize)]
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
    /// Seeds per setting in the Q12 batches.
    pub q12_runs: u64,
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
            // The study's 300 s, stated: its paths are short enough for the default's floor.
            drive: DriveConfig { max_time_s: Some(crate::sim::DEFAULT_MAX_TIME_S), ..DriveConfig::default() },
            follow_noise: NoiseLevels::speeds(0.02, 0.02),
            drive_noise: NoiseLevels::speeds(0.2, 0.2),
            seed: 1,
            runs: 50,
            q12_runs: 20,
            fine_cell_m: 0.1,
            fine_inflation_m: 0.3,
        }
    }
}

/// The study's results: its figures by name and every number the page quotes.
#[derive(Serialize)]
pub struct Study {
    pub world: String,
    pub source: String,
    pub landmarks: usize,
    pub settings: StudySettings,
    #[serde(skip)]
    pub figures: Vec<(String, Figure)>,
    pub grids: Vec<GridRow>,
    pub planning: Vec<PlanningRow>,
    pub heuristics: Vec<HeuristicRow>,
    pub drives: Vec<DriveRow>,
    pub comparison: Vec<ComparisonRow>,
    pub robustness: Robustness,
    pub terrain: terrain::TerrainStudy,
    /// Q12: the study's controller against pursuit, group by group.
    pub controllers: Vec<crate::eval::GroupSummary>,
    /// Q12: steering by an estimate, and (given the recorded log) the estimators over ds1.
    pub localisation: localisation::LocalisationStudy,
    /// Replay pages (Q5, Q7, Q10, Q11), by file name.
    #[serde(skip)]
    pub replays: Vec<NamedFile>,
}

/// A grid of the study and what it holds.
#[derive(Debug, Clone, Serialize)]
pub struct GridRow {
    pub name: String,
    pub cols: u32,
    pub rows: u32,
    pub cell_m: f64,
    pub inflation_m: f64,
    pub occupied: usize,
    pub inflated: usize,
}

fn grid_rows(world: &World, s: &StudySettings) -> Result<Vec<GridRow>> {
    let mut rows = Vec::new();
    for (name, cell, rho) in
        [("set A (coarse)", 1.0, 0.0), ("set B (fine)", s.fine_cell_m, s.fine_inflation_m)]
    {
        let g = world.grid(cell, crate::grid::Inflation::new(rho, crate::grid::InflationShape::Square)?)?;
        rows.push(GridRow {
            name: name.into(),
            cols: g.spec().cols(),
            rows: g.spec().rows(),
            cell_m: cell,
            inflation_m: rho,
            occupied: g.count(crate::grid::CellState::Occupied),
            inflated: g.count(crate::grid::CellState::Inflated),
        });
    }
    Ok(rows)
}

/// Runs every question of the study on `world`.
pub fn run_study(world: &World, settings: StudySettings, progress: &Progress) -> Result<Study> {
    Ok(run_study_alongside(world, settings, None, progress, |_| ())?.0)
}

/// A sink for progress messages, callable from any thread.
pub type Progress = dyn Fn(&str) + Sync;

/// [`run_study`], calling `early` on the figures of Q1-Q11 while the Q11 table and the Q12
/// batches run: writing the report renders them there, filling the cores those batches leave
/// idle at their ends.
fn run_study_alongside<T: Send>(
    world: &World,
    settings: StudySettings,
    log: Option<&crate::world::mrclam_log::Log>,
    progress: &Progress,
    early: impl FnOnce(&[(String, Figure)]) -> T + Send,
) -> Result<(Study, T)> {
    progress("Q1-Q7: grids, A*, heuristics, online A*");
    let planning = planning(world, settings)?;
    progress("Q8-Q11: the controller and the drives");
    let driving = driving(world, settings)?;
    let mut figures = planning.figures;
    figures.extend(driving.figures);
    let (done, rest) = rayon::join(
        || early(&figures),
        || -> Result<_> {
            progress(&format!("Q11: coarse versus fine over {} seeds", settings.runs));
            let comparison = grid_comparison(world, settings)?;
            progress(&format!(
                "Q12: noise, localisation error, sensing range ({} seeds per setting)",
                settings.q12_runs
            ));
            let robustness = robustness::robustness(world, settings, settings.q12_runs)?;
            progress(&format!("Q12: terrain learned while driving ({} seeds each)", settings.q12_runs));
            let (terrain, terrain_figure) = terrain::terrain_study(world, &settings, settings.q12_runs)?;
            progress(&format!(
                "Q12: the study's controller against pursuit ({} seeds per group)",
                settings.q12_runs
            ));
            let controllers = controllers::controller_comparison(world, &settings, settings.q12_runs)?;
            let controller_figure = controllers::controller_figure(world, &settings)?;
            progress(&format!(
                "Q12: steering by an estimate ({} seeds per group){}",
                settings.q12_runs,
                if log.is_some() { ", and the estimators over the ds1 log" } else { "" }
            ));
            let localisation = localisation::localisation_study(world, &settings, settings.q12_runs, log)?;
            Ok((
                comparison,
                robustness,
                terrain,
                terrain_figure,
                controllers,
                controller_figure,
                localisation,
            ))
        },
    );
    let (comparison, robustness, terrain, terrain_figure, controllers, controller_figure, localisation) =
        rest?;
    let (localisation, localisation_figures) = localisation;
    figures.push(("q12".to_string(), terrain_figure));
    figures.push(("q12-controllers".to_string(), controller_figure));
    figures.extend(localisation_figures);
    let replays = planning.replays.into_iter().chain(driving.replays).collect();
    let study = Study {
        world: world.name.clone(),
        source: world.source.clone(),
        landmarks: world.landmarks.len(),
        settings,
        figures,
        grids: grid_rows(world, &settings)?,
        planning: planning.rows,
        heuristics: planning.heuristics,
        drives: driving.runs,
        comparison,
        robustness,
        terrain,
        controllers,
        localisation,
        replays,
    };
    Ok((study, done))
}

/// The case a figure drives: `name`, or on a world without it the first case.
fn figure_case<'w>(world: &'w World, name: &str) -> Result<&'w crate::world::Case> {
    world
        .case(name)
        .or(world.cases.first())
        .ok_or_else(|| crate::error::Error::Figure(format!("{} has no case to drive", world.name)))
}

/// A file to write: its name and its bytes.
pub type NamedFile = (String, Vec<u8>);

/// Each figure as `NAME.svg` and `NAME.png` (rendered in parallel): file names and bytes.
pub fn render_figures(figures: &[(String, Figure)]) -> Result<Vec<NamedFile>> {
    use rayon::prelude::*;
    let rendered: Vec<Result<[NamedFile; 2]>> = figures
        .par_iter()
        .map(|(name, fig)| {
            let svg = fig.to_svg();
            let png = crate::figure::render_png(&svg)?;
            Ok([(format!("{name}.svg"), svg.into_bytes()), (format!("{name}.png"), png)])
        })
        .collect();
    let mut files = Vec::new();
    for r in rendered {
        files.extend(r?);
    }
    Ok(files)
}

/// Writes each figure as `NAME.svg` and `NAME.png` into `dir`, as one set; returns the files.
pub fn write_figures(dir: &Path, figures: &[(String, Figure)]) -> Result<Vec<PathBuf>> {
    ensure_dir(dir)?;
    write_set(dir, render_figures(figures)?)
}

/// Writes named files into `dir` as one set: all land, or the folder keeps what it held.
fn write_set(dir: &Path, files: Vec<NamedFile>) -> Result<Vec<PathBuf>> {
    let paths: Vec<PathBuf> = files.iter().map(|(n, _)| dir.join(n)).collect();
    let set: Vec<(&Path, &[u8])> =
        paths.iter().zip(&files).map(|(p, (_, b))| (p.as_path(), b.as_slice())).collect();
    crate::output::write_all_atomic(&set)?;
    Ok(paths)
}

/// Runs the study on `world` and writes into `dir`: the figures, `q11.csv`, `report.json` and
/// `index.html`, as one set (a failure part-way, a full disk say, leaves the folder as it was).
pub fn write_study(
    world: &World,
    settings: StudySettings,
    dir: &Path,
    progress: &Progress,
) -> Result<Vec<PathBuf>> {
    write_study_with_log(world, settings, None, dir, progress)
}

/// [`write_study`], with the estimators over a recorded ds1 `log` in Q12 when one is given.
pub fn write_study_with_log(
    world: &World,
    settings: StudySettings,
    log: Option<&crate::world::mrclam_log::Log>,
    dir: &Path,
    progress: &Progress,
) -> Result<Vec<PathBuf>> {
    let (study, (rendered, early)) = run_study_alongside(world, settings, log, progress, |figures| {
        (figures.len(), render_figures(figures))
    })?;
    let mut files = early?;
    progress("writing figures");
    files.extend(render_figures(&study.figures[rendered..])?);
    files.push(("q11.csv".into(), comparison_csv(&study.comparison).into_bytes()));
    let text =
        serde_json::to_string_pretty(&study).map_err(|e| crate::error::Error::Figure(e.to_string()))?;
    files.push(("report.json".into(), text.into_bytes()));
    files.push(("index.html".into(), html::render(&study).into_bytes()));
    files.extend(study.replays);
    ensure_dir(dir)?;
    write_set(dir, files)
}
