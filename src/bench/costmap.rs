//! Binary planning against costmap planning on ROS maps: the same random queries planned by A*
//! on the robot-radius zone alone (octile costs) and on Nav2's inflation costs (the costmap
//! model), measured by path length, the smallest clearance along the path (metres from the
//! nearest occupied cell's centre, at each cell of the path) and planning time, each model in
//! its own pass.

use crate::error::Result;
use crate::grid::{Cell, DistanceField, InflationLayer, OccupancyGrid};
use crate::plan::{AStar, CostModel, Heuristic, Plan, Planner};
use crate::world::ros_map::{RosMap, UnknownSpace};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One model's results over the queries both models found a path for.
#[derive(Debug, Clone, Serialize)]
pub struct ModelResult {
    pub model: String,
    pub mean_length_m: f64,
    /// The smallest clearance along each path: mean, median and the smallest of all, m.
    pub mean_min_clearance_m: f64,
    pub median_min_clearance_m: f64,
    pub min_clearance_m: f64,
    /// Queries whose path comes within 0.3 m of an occupied cell's centre.
    pub within_0_3_m: usize,
    /// Mean microseconds per query (every query, found or not).
    pub plan_us: f64,
    pub expanded: usize,
}

/// A map's comparison.
#[derive(Debug, Clone, Serialize)]
pub struct CostmapReport {
    pub map: String,
    pub cells: usize,
    pub layer: InflationLayer,
    pub penalty: f64,
    /// The distance field and the inflation layer over the loaded map, ms.
    pub build_ms: f64,
    pub queries: usize,
    /// Queries both models planned (the others have no path in either).
    pub found: usize,
    pub binary: ModelResult,
    pub costmap: ModelResult,
    /// Costmap A*'s time over binary A*'s.
    pub time_ratio: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// The smallest clearance along a path: the field's distance at each of its cells.
pub fn path_clearance(field: &DistanceField, cells: &[Cell]) -> f64 {
    cells.iter().map(|&c| field.metres(field.spec().index(c))).fold(f64::INFINITY, f64::min)
}

/// The same queries planned on `binary` and on `costmap` (the costmap model), each in its own pass.
fn compare(
    binary: &OccupancyGrid,
    costmap: &OccupancyGrid,
    field: &DistanceField,
    pairs: &[(Cell, Cell)],
    penalty: f64,
) -> (ModelResult, ModelResult, usize) {
    let run = |grid: &OccupancyGrid, model: CostModel| {
        let mut astar = AStar::new(model, Heuristic::Octile);
        let t = Instant::now();
        let plans: Vec<Option<Plan>> = pairs.iter().map(|&(s, g)| astar.plan(grid, s, g).ok()).collect();
        (plans, t.elapsed().as_secs_f64() * 1e6 / pairs.len().max(1) as f64)
    };
    let (b, b_us) = run(binary, CostModel::Octile { corner_cutting: false });
    let (c, c_us) = run(costmap, CostModel::Costmap { corner_cutting: false, penalty });
    let both: Vec<usize> = (0..pairs.len()).filter(|&k| b[k].is_some() && c[k].is_some()).collect();
    let spec = *binary.spec();
    let summary = |name: &str, plans: &[Option<Plan>], us: f64| {
        let found: Vec<&Plan> = both.iter().map(|&k| plans[k].as_ref().expect("found by both")).collect();
        let n = found.len().max(1) as f64;
        let clear: Vec<f64> = found.iter().map(|p| path_clearance(field, &p.cells)).collect();
        ModelResult {
            model: name.to_string(),
            mean_length_m: found.iter().map(|p| p.length_m(&spec)).sum::<f64>() / n,
            mean_min_clearance_m: clear.iter().sum::<f64>() / n,
            median_min_clearance_m: median(clear.clone()),
            min_clearance_m: clear.iter().copied().fold(f64::INFINITY, f64::min),
            within_0_3_m: clear.iter().filter(|&&c| c < 0.3).count(),
            plan_us: us,
            expanded: found.iter().map(|p| p.expanded).sum(),
        }
    };
    (summary("binary (octile)", &b, b_us), summary("costmap", &c, c_us), both.len())
}

/// A map made ready for the comparison: its binary zone, its costmap, the distance field and
/// the random queries (pairs of cells free in both).
pub struct Prepared {
    pub binary: OccupancyGrid,
    pub costmap: OccupancyGrid,
    pub field: DistanceField,
    pub pairs: Vec<(Cell, Cell)>,
    /// The distance field and the inflation layer over the loaded map, ms.
    pub build_ms: f64,
}

/// Loads `yaml`, builds its binary zone (`layer.robot_radius_m`) and its costmap (`layer`), and
/// draws `queries` random pairs of cells free in both (seeded).
pub fn prepare(yaml: &Path, layer: InflationLayer, queries: usize, seed: u64) -> Result<Prepared> {
    let map = RosMap::load(yaml)?;
    let loaded = map.grid(UnknownSpace::Blocked);
    let t = Instant::now();
    let field = DistanceField::new(&loaded);
    let mut costmap = loaded.clone();
    costmap.inflate(&field, &layer);
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut binary = loaded;
    binary.inflate_cells(&field, layer.robot_radius_m);
    let pairs = super::random_free_pairs(&costmap, queries, seed);
    Ok(Prepared { binary, costmap, field, pairs, build_ms })
}

/// [`prepare`]s `yaml` and compares the two models on its queries.
pub fn run_map(
    yaml: &Path,
    layer: InflationLayer,
    penalty: f64,
    queries: usize,
    seed: u64,
) -> Result<CostmapReport> {
    let p = prepare(yaml, layer, queries, seed)?;
    let (b, c, found) = compare(&p.binary, &p.costmap, &p.field, &p.pairs, penalty);
    let time_ratio = c.plan_us / b.plan_us;
    Ok(CostmapReport {
        map: yaml.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        cells: p.binary.spec().len(),
        layer,
        penalty,
        build_ms: p.build_ms,
        queries: p.pairs.len(),
        found,
        binary: b,
        costmap: c,
        time_ratio,
    })
}
