//! Q12, measured where gridnav can: what noise, localisation error, short-range sensing and the
//! inflation shape do to the study's cases.

use super::StudySettings;
use crate::error::Result;
use crate::grid::{CellState, Inflation, InflationShape};
use crate::plan::online::{OnlineConfig, run_online};
use crate::world::World;
use serde::Serialize;

/// A batch of drives of one case at one setting.
#[derive(Debug, Clone, Serialize)]
pub struct BatchRow {
    /// What was varied, e.g. `speed noise sd 0.2`.
    pub setting: String,
    pub value: f64,
    pub case: String,
    pub runs: usize,
    pub reached: usize,
    /// Drives that failed by leaving the map.
    pub left_map: usize,
    pub success_rate: f64,
    pub mean_time_s: Option<f64>,
    pub mean_time_in_occupied_s: f64,
    pub mean_time_near_landmarks_s: f64,
}

/// An online run (no driving) at one sensing radius.
#[derive(Debug, Clone, Serialize)]
pub struct SensingRow {
    pub radius: u32,
    pub case: String,
    pub moves: usize,
    pub replans: usize,
    pub expanded: usize,
    pub discovered: usize,
}

/// Obstacle cells on the fine grid for each inflation shape.
#[derive(Debug, Clone, Serialize)]
pub struct ShapeRow {
    pub shape: &'static str,
    pub obstacle_cells: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct Robustness {
    pub speed_noise: Vec<BatchRow>,
    pub pose_noise: Vec<BatchRow>,
    pub sensing: Vec<SensingRow>,
    pub shapes: Vec<ShapeRow>,
    /// The tightest turn the controller can make: v0 / w_max (it never stops to turn in place).
    pub min_turn_radius_m: f64,
    pub runs_per_setting: u64,
}

/// Speed-noise levels of the sweep, m/s and rad/s.
pub const SPEED_NOISE: [f64; 5] = [0.0, 0.1, 0.2, 0.3, 0.5];
/// Pose-noise levels (per step, m), at the study's speed noise.
pub const POSE_NOISE: [f64; 3] = [0.0, 0.01, 0.03];

pub fn robustness(world: &World, s: StudySettings, runs: u64) -> Result<Robustness> {
    let set_b: Vec<String> =
        world.cases.iter().filter(|c| c.name.starts_with('B')).map(|c| c.name.clone()).collect();
    // Each batch is a `gridnav eval` experiment on set B: the same runs and statistics.
    let batch = |setting: &str,
                 e: crate::eval::Experiment,
                 value: fn(&crate::eval::Group) -> f64|
     -> Result<Vec<BatchRow>> {
        let plan = e.plan(world.clone(), "the study")?;
        Ok(plan
            .summaries()?
            .into_iter()
            .map(|m| BatchRow {
                setting: setting.to_string(),
                value: value(&m.group),
                case: m.group.case.clone(),
                runs: m.n,
                reached: m.reached,
                left_map: m.left_map,
                success_rate: m.success_rate,
                mean_time_s: m.time_s.map(|t| t.mean),
                mean_time_in_occupied_s: m.time_in_occupied_s.map_or(0.0, |t| t.mean),
                mean_time_near_landmarks_s: m.time_near_obstacles_s.map_or(0.0, |t| t.mean),
            })
            .collect())
    };
    let base = |name: &str| {
        let mut e = super::driving::study_experiment(&s, name, set_b.clone());
        e.seeds = runs;
        e
    };
    let mut e = base("Q12: speed noise");
    e.noise = SPEED_NOISE.to_vec();
    let mut speed_noise = batch("speed noise sd", e, |g| g.noise)?;
    // Set B case by case, as the page lists it: the experiment's order is case, then noise.
    speed_noise.sort_by(|a, b| a.value.total_cmp(&b.value).then(a.case.cmp(&b.case)));
    let mut e = base("Q12: pose noise");
    e.pose_noise = POSE_NOISE.to_vec();
    let mut pose_noise = batch("position noise sd per step", e, |g| g.pose_noise)?;
    pose_noise.sort_by(|a, b| a.value.total_cmp(&b.value).then(a.case.cmp(&b.case)));
    let mut sensing = Vec::new();
    let set_b_cases: Vec<_> = world.cases.iter().filter(|c| c.name.starts_with('B')).collect();
    for radius in [1, 3, 5] {
        for case in &set_b_cases {
            let p = case.problem(world)?;
            let planner = s.online_planner.build(s.model, s.heuristic, *p.grid.spec(), p.goal, false);
            let config = OnlineConfig { sense_radius: radius, ..OnlineConfig::for_grid(&p.grid) };
            let run = run_online(&p.grid, p.start, p.goal, planner, config);
            sensing.push(SensingRow {
                radius,
                case: case.name.clone(),
                moves: run.cells.len() - 1,
                replans: run.replans(),
                expanded: run.expanded(),
                discovered: run.discovered(),
            });
        }
    }
    let mut shapes = Vec::new();
    for (shape, name) in [(InflationShape::Square, "square"), (InflationShape::Disc, "disc")] {
        let g = world.grid(s.fine_cell_m, Inflation::new(s.fine_inflation_m, shape)?)?;
        shapes.push(ShapeRow {
            shape: name,
            obstacle_cells: g.count(CellState::Occupied) + g.count(CellState::Inflated),
        });
    }
    Ok(Robustness {
        speed_noise,
        pose_noise,
        sensing,
        shapes,
        min_turn_radius_m: s.controller.gains.v0 / s.controller.limits.omega_max,
        runs_per_setting: runs,
    })
}
