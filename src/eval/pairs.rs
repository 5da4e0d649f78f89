//! Start/goal pairs on a map: listed, or drawn at random from the cells every group's robot can
//! stand on, each goal reachable from its start (the same 4-connected free region) and at least
//! a given distance away. The draw depends only on the experiment's seed and the map, never on
//! the shard, and is recorded in `experiment.json`.

use crate::geometry::Point;
use crate::grid::{Cell, OccupancyGrid};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// How many pairs to draw and how far apart their ends must be.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawPairs {
    pub count: usize,
    /// The least straight-line distance from start to goal, m.
    pub min_distance_m: f64,
}

/// One start/goal pair, as a case of the map: `p1`, `p2`, ...
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    pub start: Point,
    pub goal: Point,
}

impl Pair {
    pub fn name(index: usize) -> String {
        format!("p{}", index + 1)
    }
}

/// Why no pair could be drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum DrawError {
    NoFreeCell,
    /// The farthest two cells of one free region are this far apart, m.
    TooClose {
        widest_m: f64,
    },
}

/// Tries per pair before the draw gives up on a map whose far-apart cells are rare.
const TRIES_PER_PAIR: usize = 10_000;

/// Draws `draw.count` pairs from the cells free on every one of `grids` (one per robot radius
/// and cost model of the experiment: all share one map's cells), seeded by `seed`.
pub fn draw(grids: &[&OccupancyGrid], draw: DrawPairs, seed: u64) -> Result<Vec<Pair>, DrawError> {
    let spec = *grids[0].spec();
    let n = spec.len();
    let free: Vec<bool> = (0..n).map(|i| grids.iter().all(|g| !g.get(spec.cell(i)).is_obstacle())).collect();
    let (region, sizes) = regions(&spec, &free);
    let cells: Vec<usize> = (0..n).filter(|&i| free[i]).collect();
    if cells.is_empty() {
        return Err(DrawError::NoFreeCell);
    }
    // Each region's cells, to draw a goal from the start's own.
    let mut members: Vec<Vec<usize>> = sizes.iter().map(|&s| Vec::with_capacity(s)).collect();
    for &i in &cells {
        members[region[i] as usize].push(i);
    }
    // No pair can exist when no region's bounding box is as wide as the distance asked.
    let widest_m = members
        .iter()
        .map(|m| {
            let (mut lo, mut hi) = (Cell { col: u32::MAX, row: u32::MAX }, Cell { col: 0, row: 0 });
            for &i in m {
                let c = spec.cell(i);
                lo = Cell { col: lo.col.min(c.col), row: lo.row.min(c.row) };
                hi = Cell { col: hi.col.max(c.col), row: hi.row.max(c.row) };
            }
            spec.cell_to_world(lo).distance(spec.cell_to_world(hi))
        })
        .fold(0.0, f64::max);
    if widest_m < draw.min_distance_m {
        return Err(DrawError::TooClose { widest_m });
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut pairs = Vec::with_capacity(draw.count);
    let mut tries = 0usize;
    while pairs.len() < draw.count {
        if tries == TRIES_PER_PAIR * draw.count.max(1) {
            return Err(DrawError::TooClose { widest_m });
        }
        tries += 1;
        let s = cells[rng.random_range(0..cells.len())];
        let own = &members[region[s] as usize];
        let g = own[rng.random_range(0..own.len())];
        let (start, goal) = (centre(&spec, s), centre(&spec, g));
        if start.distance(goal) >= draw.min_distance_m && s != g {
            pairs.push(Pair { start, goal });
        }
    }
    Ok(pairs)
}

/// A cell's centre to the micrometre: the same cell, and short to write in a replay command.
fn centre(spec: &crate::grid::GridSpec, i: usize) -> Point {
    let p = spec.cell_to_world(spec.cell(i));
    let round = |v: f64| (v * 1e6).round() / 1e6;
    Point::new(round(p.x), round(p.y))
}

/// The 4-connected regions of `free` cells: each cell's region number (free cells only) and
/// each region's size.
fn regions(spec: &crate::grid::GridSpec, free: &[bool]) -> (Vec<u32>, Vec<usize>) {
    let (w, h) = (spec.cols() as usize, spec.rows() as usize);
    let mut region = vec![u32::MAX; free.len()];
    let mut sizes = Vec::new();
    let mut stack = Vec::new();
    for first in 0..free.len() {
        if !free[first] || region[first] != u32::MAX {
            continue;
        }
        let id = sizes.len() as u32;
        let mut size = 0;
        region[first] = id;
        stack.push(first);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % w, i / w);
            let mut visit = |j: usize| {
                if free[j] && region[j] == u32::MAX {
                    region[j] = id;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < w {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - w);
            }
            if y + 1 < h {
                visit(i + w);
            }
        }
        sizes.push(size);
    }
    (region, sizes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Bounds, CellState, GridSpec};

    /// Two rooms apart: every drawn goal lies in its start's room, far enough, on a free cell,
    /// and the same seed draws the same pairs.
    #[test]
    fn pairs_are_free_far_apart_and_in_one_region() {
        let spec = GridSpec::new(Bounds::new(0.0, 20.0, 0.0, 10.0).unwrap(), 1.0).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        for row in 0..10 {
            grid.set(Cell { col: 10, row }, CellState::Occupied);
        }
        let d = DrawPairs { count: 50, min_distance_m: 6.0 };
        let pairs = draw(&[&grid], d, 3).unwrap();
        assert_eq!(pairs, draw(&[&grid], d, 3).unwrap());
        assert_ne!(pairs, draw(&[&grid], d, 4).unwrap());
        for p in &pairs {
            assert!(p.start.distance(p.goal) >= 6.0);
            assert_eq!(p.start.x < 10.0, p.goal.x < 10.0, "{p:?} crosses the wall");
            for q in [p.start, p.goal] {
                let c = spec.world_to_cell(q).unwrap();
                assert_eq!(grid.get(c), CellState::Free);
                assert!(q.distance(spec.cell_to_world(c)) < 1e-6, "{q:?} is not its cell's centre");
            }
        }
        // Each room is 10 x 10 cells: no two cells of one are 13 m apart.
        assert!(matches!(
            draw(&[&grid], DrawPairs { count: 1, min_distance_m: 13.0 }, 3),
            Err(DrawError::TooClose { .. })
        ));
    }
}
