//! Binary planning against costmap planning on ROS maps: the same random queries planned by A*
//! on the robot-radius zone alone (octile costs) and on Nav2's inflation costs (the costmap
//! model), measured by path length, the smallest clearance along the path (metres from the
//! nearest occupied cell's centre, at each cell of the path) and planning time, each model in
//! its own pass.

use super::movingai::median;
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
    /// FNV-1a over every query's answer (its cost's bits and cells, or none), in hex: two
    /// builds planned the same paths when their digests agree.
    pub digest: String,
}

/// [`ModelResult::digest`] of some answers.
pub fn digest(plans: &[Option<Plan>]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for p in plans {
        match p {
            None => eat(u64::MAX),
            Some(p) => {
                eat(p.cost.to_bits());
                eat(p.cells.len() as u64);
                p.cells.iter().for_each(|c| eat((c.col as u64) << 32 | c.row as u64));
            }
        }
    }
    format!("{h:016x}")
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
    /// Costmap A*'s time over binary A*'s: the median of the rounds' ratios.
    pub time_ratio: f64,
    pub rounds: usize,
}

/// The smallest clearance along a path: the field's distance at each of its cells.
pub fn path_clearance(field: &DistanceField, cells: &[Cell]) -> f64 {
    cells.iter().map(|&c| field.metres(field.spec().index(c))).fold(f64::INFINITY, f64::min)
}

/// The same queries planned on `binary` and on `costmap` (the costmap model), each in its own
/// pass, in `rounds` rounds (the order alternating); a model's time is the median of its rounds'
/// and the ratio the median of theirs, so that a pause of the machine moves one round only.
fn compare(
    binary: &OccupancyGrid,
    costmap: &OccupancyGrid,
    field: &DistanceField,
    pairs: &[(Cell, Cell)],
    penalty: f64,
    rounds: usize,
) -> (ModelResult, ModelResult, usize, f64) {
    let models =
        [CostModel::Octile { corner_cutting: false }, CostModel::Costmap { corner_cutting: false, penalty }];
    let mut planners = models.map(|m| AStar::new(m, Heuristic::Octile));
    let grids = [binary, costmap];
    let mut answers: [Vec<Option<Plan>>; 2] = Default::default();
    let mut times: [Vec<f64>; 2] = Default::default();
    for r in 0..rounds.max(1) {
        for m in if r % 2 == 0 { [0, 1] } else { [1, 0] } {
            let t = Instant::now();
            let plans: Vec<Option<Plan>> =
                pairs.iter().map(|&(s, g)| planners[m].plan(grids[m], s, g).ok()).collect();
            times[m].push(t.elapsed().as_secs_f64() * 1e6 / pairs.len().max(1) as f64);
            if r == 0 {
                answers[m] = plans;
            }
        }
    }
    let ratio = median(times[1].iter().zip(&times[0]).map(|(c, b)| c / b).collect());
    let [b_us, c_us] = times.map(median);
    let [b, c] = answers;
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
            digest: digest(plans),
        }
    };
    (summary("binary (octile)", &b, b_us), summary("costmap", &c, c_us), both.len(), ratio)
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

/// [`prepare`]s `yaml` and compares the two models on its queries, in `rounds` rounds.
pub fn run_map(
    yaml: &Path,
    layer: InflationLayer,
    penalty: f64,
    queries: usize,
    seed: u64,
    rounds: usize,
) -> Result<CostmapReport> {
    let p = prepare(yaml, layer, queries, seed)?;
    let (b, c, found, time_ratio) = compare(&p.binary, &p.costmap, &p.field, &p.pairs, penalty, rounds);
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
        rounds,
    })
}
