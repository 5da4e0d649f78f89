//! Q12, terrain: the study's world with a band of mud across the way, driven while planning with
//! the costmap model under each kind of terrain knowledge, and once blind to it.

use super::StudySettings;
use crate::error::Result;
use crate::figure::{Figure, Panel, PathStyle};
use crate::geometry::Point;
use crate::grid::{Bounds, InflationShape};
use crate::plan::CostModel;
use crate::plan::online::PlannerPool;
use crate::sim::{
    BatchStart, DriveConfig, DriveMode, NoiseLevels, TerrainKnowledge, drive, monte_carlo, summarise,
};
use crate::world::{Case, Region, Terrain, World};
use serde::Serialize;

/// The costmap model's penalty in this section: a mud cell (180) then costs 1 + 2 x 180 / 252
/// = 2.43 times its length, against the 3.4 times the speed law makes it take.
pub const PENALTY: f64 = crate::plan::cost::DEFAULT_PENALTY;
/// Noise on the executed speeds, m/s and rad/s.
pub const NOISE: f64 = 0.05;

/// One kind of knowledge over the seeds.
#[derive(Debug, Clone, Serialize)]
pub struct TerrainRow {
    pub knowledge: &'static str,
    pub sense_radius_cells: u32,
    pub runs: usize,
    pub reached: usize,
    pub mean_time_s: Option<f64>,
    pub sd_time_s: Option<f64>,
    pub mean_distance_m: Option<f64>,
    pub mean_time_on_terrain_s: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct TerrainStudy {
    pub case: String,
    pub start: [f64; 2],
    pub goal: [f64; 2],
    pub terrain: String,
    pub penalty: f64,
    pub noise: f64,
    pub rows: Vec<TerrainRow>,
}

/// The study's world with a band of mud (cost 180) from the west edge to x = 2.6 m between
/// y = -1.8 and -0.2 m, and the case that must cross or go round it.
pub fn terrain_world(base: &World, s: &StudySettings) -> Result<(World, Case)> {
    let mut world = base.clone();
    world.terrain.push(Terrain {
        class: "mud".into(),
        cost: 180,
        region: Region::Rect(Bounds::new(-2.0, 2.6, -1.8, -0.2)?),
    });
    let case = Case {
        name: "T1".into(),
        start: Point::new(1.0, -4.0),
        goal: Point::new(1.5, 4.0),
        cell_m: s.fine_cell_m,
        inflation_m: s.fine_inflation_m,
        shape: InflationShape::Square,
    };
    Ok((world, case))
}

/// Drives the terrain case under each knowledge; returns the rows and a figure of one seed
/// driven knowing the terrain and blind to it.
pub fn terrain_study(base: &World, s: &StudySettings, runs: u64) -> Result<(TerrainStudy, Figure)> {
    let (world, case) = terrain_world(base, s)?;
    let problem = case.problem(&world)?;
    let model = CostModel::Costmap { corner_cutting: true, penalty: PENALTY };
    let heuristic = crate::plan::Heuristic::tightest(&model);
    let config = |knowledge: TerrainKnowledge, radius: u32, seed: u64| DriveConfig {
        mode: DriveMode::PlanWhileDriving,
        noise: NoiseLevels::speeds(NOISE, NOISE),
        seed,
        sense_radius: radius,
        terrain: knowledge,
        max_time_s: Some(crate::sim::DEFAULT_MAX_TIME_S),
        ..s.drive
    };
    // A batch's seeds begin alike: its first drive's start serves them all.
    let one = |pool: &mut PlannerPool, batch: Option<&BatchStart>, knowledge, radius, seed| {
        let planner =
            pool.planner(s.online_planner, model, heuristic, *problem.grid.spec(), problem.goal, false);
        let config = config(knowledge, radius, seed);
        match batch {
            Some(begun) => begun.drive(&world, &problem, case.start, planner, s.controller, &config),
            None => drive(&world, &problem, case.start, planner, s.controller, &config),
        }
    };
    let settings = [
        (TerrainKnowledge::Known, s.sense_radius),
        (TerrainKnowledge::Sensed, 20),
        (TerrainKnowledge::Sensed, s.sense_radius),
        (TerrainKnowledge::Driven, s.sense_radius),
        (TerrainKnowledge::Blind, s.sense_radius),
    ];
    let rows = settings
        .iter()
        .map(|&(knowledge, radius)| {
            let begun = BatchStart::new();
            let drives = monte_carlo(s.seed..s.seed + runs, |pool, seed| {
                one(pool, Some(&begun), knowledge, radius, seed)
            });
            let m = summarise(&drives);
            TerrainRow {
                knowledge: knowledge.name(),
                sense_radius_cells: radius,
                runs: m.runs,
                reached: m.reached,
                mean_time_s: m.time_s.map(|t| t.mean),
                sd_time_s: m.time_s.map(|t| t.sd),
                mean_distance_m: m.distance_m.map(|t| t.mean),
                mean_time_on_terrain_s: drives.iter().map(|d| d.time_on_terrain_s).sum::<f64>()
                    / drives.len().max(1) as f64,
            }
        })
        .collect();
    let panel = |knowledge: TerrainKnowledge| {
        let run = one(&mut PlannerPool::default(), None, knowledge, s.sense_radius, s.seed);
        let title = format!(
            "terrain {}: {:.1} s, {:.2} m\n{:.1} s on mud",
            knowledge.name(),
            run.time_s(),
            run.distance_m,
            run.time_on_terrain_s
        );
        let spec = *problem.grid.spec();
        Panel::new(title, problem.grid.clone())
            .with_known(run.known.clone())
            .with_landmarks(world.landmark_points())
            .with_endpoints(case.start, case.goal)
            .with_path(
                "first plan",
                run.planned.iter().map(|&c| spec.cell_to_world(c)).collect(),
                PathStyle::FirstPlan,
            )
            .with_trajectory(super::panels::trajectory_layer(
                "robot: position and heading tick every step, arrows spaced",
                &run,
                super::panels::TRAJECTORY_COLOUR,
            ))
    };
    let figure = Figure::new(
        format!("Q12: mud (cost 180) known against never learned, costmap model, seed {}", s.seed),
        vec![panel(TerrainKnowledge::Known), panel(TerrainKnowledge::Blind)],
    )
    .with_caption(format!("Landmarks: {}. On mud the robot moves at 29 % of its command.", base.source));
    let study = TerrainStudy {
        case: case.name.clone(),
        start: [case.start.x, case.start.y],
        goal: [case.goal.x, case.goal.y],
        terrain: "mud (180), x [-2, 2.6] m, y [-1.8, -0.2] m".into(),
        penalty: PENALTY,
        noise: NOISE,
        rows,
    };
    Ok((study, figure))
}
