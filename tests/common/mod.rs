//! An independent reference for the tests: the `pathfinding` crate's Dijkstra over a plain
//! `Vec<bool>` of blocked cells, with its own statement of the move rules, and the shortest in
//! metres of the least-cost paths, found by the same Dijkstra on (cost, length) pairs whose
//! lengths are compared exactly.

#![allow(dead_code)]

use gridnav::grid::{Cell, OccupancyGrid};
use gridnav::plan::{CostModel, Obstacles};
use gridnav::world::{Case, World};

/// Integer costs so that the peer is exact: a straight move is `SCALE`, a diagonal
/// `round(SCALE sqrt 2)`.
pub const SCALE: f64 = 1e9;

/// The optimal cost from `start` to `goal` per SPEC's move rules, or `None` when unreachable.
pub fn reference_cost(grid: &OccupancyGrid, model: CostModel, start: Cell, goal: Cell) -> Option<f64> {
    reference_plan(grid, model, start, goal).map(|(cost, _)| cost)
}

/// A path's cost, then its length as `straight + diagonal sqrt 2` moves, ordered
/// lexicographically with the lengths compared exactly (`a + b sqrt 2` against `c + d sqrt 2`
/// by the signs and squares of the differences): a least-cost path of least length is the
/// least of these.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lex {
    pub cost: u64,
    pub straight: u64,
    pub diagonal: u64,
}

impl Lex {
    /// The length in cells.
    pub fn length_cells(&self) -> f64 {
        self.straight as f64 + self.diagonal as f64 * std::f64::consts::SQRT_2
    }
}

impl std::ops::Add for Lex {
    type Output = Lex;
    fn add(self, o: Lex) -> Lex {
        Lex {
            cost: self.cost + o.cost,
            straight: self.straight + o.straight,
            diagonal: self.diagonal + o.diagonal,
        }
    }
}

impl pathfinding::num_traits::Zero for Lex {
    fn zero() -> Lex {
        Lex { cost: 0, straight: 0, diagonal: 0 }
    }
    fn is_zero(&self) -> bool {
        *self == Lex::zero()
    }
}

impl Ord for Lex {
    fn cmp(&self, o: &Lex) -> std::cmp::Ordering {
        use std::cmp::Ordering::*;
        self.cost.cmp(&o.cost).then_with(|| {
            // a + b sqrt 2 against c + d sqrt 2: x = a - c against y sqrt 2, y = d - b.
            let x = self.straight as i128 - o.straight as i128;
            let y = o.diagonal as i128 - self.diagonal as i128;
            match (x.signum(), y.signum()) {
                (0, 0) => Equal,
                (sx, sy) if sx <= 0 && sy >= 0 => Less,
                (sx, sy) if sx >= 0 && sy <= 0 => Greater,
                // Both positive: x < y sqrt 2 when x^2 < 2 y^2; both negative, the other way.
                (1, _) => (x * x).cmp(&(2 * y * y)),
                _ => (2 * y * y).cmp(&(x * x)),
            }
        })
    }
}

impl PartialOrd for Lex {
    fn partial_cmp(&self, o: &Lex) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

/// The optimal cost from `start` to `goal` and, among the paths of that cost, the least length
/// in metres, or `None` when unreachable.
pub fn reference_plan(grid: &OccupancyGrid, model: CostModel, start: Cell, goal: Cell) -> Option<(f64, f64)> {
    let spec = *grid.spec();
    let (cols, rows) = (spec.cols() as i64, spec.rows() as i64);
    let blocked: Vec<bool> = (0..spec.len()).map(|i| grid.at(i).is_obstacle()).collect();
    let is_blocked = |c: i64, r: i64| blocked[(r * cols + c) as usize];
    let r = spec.cell_m();
    let successors = |&(c, rw): &(i64, i64)| {
        let mut out = Vec::new();
        for dc in -1..=1i64 {
            for dr in -1..=1i64 {
                if dc == 0 && dr == 0 {
                    continue;
                }
                let (nc, nr) = (c + dc, rw + dr);
                if nc < 0 || nr < 0 || nc >= cols || nr >= rows {
                    continue;
                }
                let diagonal = dc != 0 && dr != 0;
                let cost: Option<u64> = match model {
                    CostModel::Unit { obstacles } => {
                        if is_blocked(nc, nr) {
                            match obstacles {
                                Obstacles::Costly => Some(1000 * SCALE as u64),
                                Obstacles::Blocked => None,
                            }
                        } else {
                            Some(SCALE as u64)
                        }
                    }
                    CostModel::Octile { corner_cutting } | CostModel::Costmap { corner_cutting, .. } => {
                        let corner_ok =
                            !diagonal || corner_cutting || (!is_blocked(nc, rw) && !is_blocked(c, nr));
                        // The costmap rule restated: length x (1 + penalty cost / 252).
                        let penalty = match model {
                            CostModel::Costmap { penalty, .. } => penalty,
                            _ => 0.0,
                        };
                        let graded =
                            1.0 + penalty * grid.cost(Cell::new(nc as u32, nr as u32)) as f64 / 252.0;
                        let length = if diagonal { r * std::f64::consts::SQRT_2 } else { r };
                        if is_blocked(nc, nr) || !corner_ok {
                            None
                        } else {
                            Some((SCALE * length * graded).round() as u64)
                        }
                    }
                };
                if let Some(cost) = cost {
                    let (straight, diagonal) = if diagonal { (0, 1) } else { (1, 0) };
                    out.push(((nc, nr), Lex { cost, straight, diagonal }));
                }
            }
        }
        out
    };
    let goal = (goal.col as i64, goal.row as i64);
    pathfinding::prelude::dijkstra(&(start.col as i64, start.row as i64), successors, |&n| n == goal)
        .map(|(_, best)| (best.cost as f64 / SCALE, best.length_cells() * r))
}

/// Whether gridnav and the reference both break ties of cost by length exactly under `model`:
/// the unit model's costs count moves (exact integers in both) and the octile model's cost is
/// the length itself. The costmap model's costs are rounded differently in each (ticks of 2^-32
/// of a cell, and 1e-9 here), and two plans of equal cost in exact arithmetic (a detour through
/// free cells against a shorter way through cells of cost 126 at penalty 2, say) are then told
/// apart by rounding: the soak test met one (seed 16783, 2.62 m against the reference's 4.04 m
/// at the same cost, gridnav's the shorter).
pub fn ties_by_length(model: CostModel) -> bool {
    !matches!(model, CostModel::Costmap { .. })
}

/// Lengths in metres agree to within the rounding of a sum of moves.
pub fn same_length(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(1.0)
}

/// Costs agree to within floating-point rounding of a long sum.
pub fn same_cost(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(1.0)
}

pub const MODELS: [CostModel; 6] = [
    CostModel::Unit { obstacles: Obstacles::Costly },
    CostModel::Unit { obstacles: Obstacles::Blocked },
    CostModel::Octile { corner_cutting: true },
    CostModel::Octile { corner_cutting: false },
    CostModel::Costmap { corner_cutting: true, penalty: 2.0 },
    CostModel::Costmap { corner_cutting: false, penalty: 7.5 },
];

/// A graded cost (1..=252) from a number in [0, 1), for random worlds.
pub fn graded(v: f64) -> u8 {
    1 + ((v * 1e6) as u32 % 252) as u8
}

/// Property-test cases: `default`, or `PROPTEST_CASES` from the environment for longer runs.
pub fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// A file of ../shared/bench (outside the repository), or `None` with a line on stderr saying it is
/// absent, so that a test can skip plainly instead of failing.
pub fn shared_bench(rel: &str) -> Option<std::path::PathBuf> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/bench").join(rel);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipped: {} is absent (benchmark inputs live in ../shared, not in the repo)", p.display());
        None
    }
}

/// Every file of a folder, by name, with its bytes: two folders compare equal when they hold
/// the same files byte for byte.
pub fn snapshot(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// The study's six cases on their own grids, then set A on set B's grid and inflation ("A1
/// fine"): the nine case-grids of the study's drive groups.
pub fn study_case_grids(world: &World) -> Vec<Case> {
    let fine = world.cases.iter().find(|c| c.name.starts_with('B')).unwrap().clone();
    let set_a_fine = world.cases.iter().filter(|c| c.name.starts_with('A')).map(|c| Case {
        name: format!("{} fine", c.name),
        cell_m: fine.cell_m,
        inflation_m: fine.inflation_m,
        shape: fine.shape,
        ..c.clone()
    });
    world.cases.iter().cloned().chain(set_a_fine).collect()
}

/// Runs the built `gridnav` with `args` in `dir` and returns what it printed, after checking it
/// succeeded (its stderr in the failure).
pub fn gridnav_in(dir: &std::path::Path, args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gridnav"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "gridnav {}: {}", args.join(" "), String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}
