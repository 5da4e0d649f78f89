//! ROS maps: loading a map_server map, its robot-radius zone (the distance field and the
//! inscribed rule), and random free start/goal pairs planned by gridnav's A* and JPS (octile, no
//! corner cutting) against the `pathfinding` crate's `astar`, every cost checked against the
//! peer's. Each planner runs in its own pass over the queries, so none evicts another's search
//! state from the cache.

use super::movingai::peer_astar;
use crate::error::Result;
use crate::grid::DistanceField;
use crate::plan::{AStar, CostModel, Heuristic, Jps, Planner, Precompute};
use crate::world::ros_map::{RosMap, UnknownSpace};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One map's results.
#[derive(Debug, Clone, Serialize)]
pub struct RosReport {
    pub map: String,
    pub cells: usize,
    /// Reading the YAML and decoding the image into occupancy values and a grid.
    pub load_ms: f64,
    /// The distance field and the robot-radius zone marked from it.
    pub zone_ms: f64,
    pub queries: usize,
    /// Queries with a path (random free pairs may lie in parts the zone cuts apart).
    pub found: usize,
    /// Queries where A*, JPS and the peer do not all give the same cost.
    pub mismatches: usize,
    /// Mean microseconds per query. JPS runs as `gridnav plan` has it: scanning the first query,
    /// then building its jump table where that pays (its build is inside the pass's time).
    pub astar_us: f64,
    pub jps_us: f64,
    /// JPS without a table, scanning bit rows.
    pub jps_scan_us: f64,
    /// Whether JPS kept a jump table for the map.
    pub jps_table: bool,
    pub peer_us: f64,
    pub ratio_astar: f64,
    pub ratio_jps: f64,
    pub ratio_jps_scan: f64,
}

/// Loads `yaml`, marks the zone of `radius_m`, and plans `queries` random pairs of free cells
/// (seeded) with each planner.
pub fn run_map(yaml: &Path, radius_m: f64, queries: usize, seed: u64) -> Result<RosReport> {
    let t = Instant::now();
    let map = RosMap::load(yaml)?;
    let mut grid = map.grid(UnknownSpace::Blocked);
    let load = t.elapsed();
    let t = Instant::now();
    let field = DistanceField::new(&grid);
    grid.inflate_cells(&field, radius_m);
    let zone = t.elapsed();
    let spec = *grid.spec();
    let pairs = super::random_free_pairs(&grid, queries, seed);
    let model = CostModel::Octile { corner_cutting: false };
    let mut astar = AStar::new(model, Heuristic::Octile);
    let t = Instant::now();
    let a: Vec<Option<f64>> =
        pairs.iter().map(|&(s, g)| astar.plan(&grid, s, g).ok().map(|p| p.cost)).collect();
    let t_astar = t.elapsed();
    let mut jps = Jps::new();
    let t = Instant::now();
    let j: Vec<Option<f64>> =
        pairs.iter().map(|&(s, g)| jps.plan(&grid, s, g).ok().map(|p| p.cost)).collect();
    let t_jps = t.elapsed();
    let mut scan = Jps::with_precompute(Precompute::Never);
    let t = Instant::now();
    let b: Vec<Option<f64>> =
        pairs.iter().map(|&(s, g)| scan.plan(&grid, s, g).ok().map(|p| p.cost)).collect();
    let t_scan = t.elapsed();
    let t = Instant::now();
    // The peer counts straight moves; ours are metres.
    let r = spec.cell_m();
    let p: Vec<Option<f64>> = pairs.iter().map(|&(s, g)| peer_astar(&grid, s, g).map(|c| c * r)).collect();
    let t_peer = t.elapsed();
    let same = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (None, None) => true,
        (Some(x), Some(y)) => (x - y).abs() <= 1e-5 * x.max(1.0),
        _ => false,
    };
    let mismatches =
        (0..pairs.len()).filter(|&k| !(same(a[k], p[k]) && same(j[k], p[k]) && same(b[k], p[k]))).count();
    let n = pairs.len().max(1) as f64;
    let us = |d: std::time::Duration| d.as_secs_f64() * 1e6 / n;
    let (astar_us, jps_us, jps_scan_us, peer_us) = (us(t_astar), us(t_jps), us(t_scan), us(t_peer));
    Ok(RosReport {
        map: yaml.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        cells: spec.len(),
        load_ms: load.as_secs_f64() * 1e3,
        zone_ms: zone.as_secs_f64() * 1e3,
        queries: pairs.len(),
        found: a.iter().filter(|c| c.is_some()).count(),
        mismatches,
        astar_us,
        jps_us,
        jps_scan_us,
        jps_table: jps.has_table(),
        peer_us,
        ratio_astar: peer_us / astar_us,
        ratio_jps: peer_us / jps_us,
        ratio_jps_scan: peer_us / jps_scan_us,
    })
}
