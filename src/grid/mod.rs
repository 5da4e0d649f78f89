//! The occupancy grid: cells over rectangular bounds, and the only ways between metres and cells.
//!
//! Column `col` covers `[xmin + col r, xmin + (col + 1) r)`, row `row` covers
//! `[ymin + row r, ymin + (row + 1) r)`; the upper bound belongs to the last cell. Rows count up
//! along y (the world frame), so row 0 is at the bottom of a figure.
//!
//! A grid may be turned by a yaw about its lower-left corner (a ROS map's `origin: [x, y, yaw]`):
//! the bounds are then those of the grid's own frame, and [`GridSpec::world_to_cell`] and
//! [`GridSpec::cell_to_world`] rotate between it and the world.
//!
//! ```
//! use gridnav::grid::{Bounds, GridSpec, Cell};
//! use gridnav::geometry::Point;
//! let spec = GridSpec::new(Bounds::new(-2.0, 5.0, -6.0, 6.0)?, 1.0)?;
//! assert_eq!((spec.cols(), spec.rows()), (7, 12));
//! assert_eq!(spec.world_to_cell(Point::new(0.5, -1.5)), Some(Cell::new(2, 4)));
//! assert_eq!(spec.cell_to_world(Cell::new(2, 4)), Point::new(0.5, -1.5));
//! # Ok::<(), gridnav::error::GridError>(())
//! ```

mod costmap;
mod distance;
mod inflation;

pub use costmap::InflationLayer;
pub use distance::DistanceField;
pub use inflation::{Inflation, InflationShape};

use crate::error::GridError;
use crate::geometry::Point;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A grid index: `col` along x, `row` along y from `ymin`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    pub col: u32,
    pub row: u32,
}

impl Cell {
    pub const fn new(col: u32, row: u32) -> Self {
        Cell { col, row }
    }

    /// Moves needed on an 8-connected grid, ignoring obstacles.
    pub fn chebyshev(self, other: Cell) -> u32 {
        self.col.abs_diff(other.col).max(self.row.abs_diff(other.row))
    }
}

/// An axis-aligned rectangle in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    pub xmin: f64,
    pub xmax: f64,
    pub ymin: f64,
    pub ymax: f64,
}

impl Bounds {
    pub fn new(xmin: f64, xmax: f64, ymin: f64, ymax: f64) -> Result<Self, GridError> {
        for (axis, min, max) in [('x', xmin, xmax), ('y', ymin, ymax)] {
            if !(min.is_finite() && max.is_finite() && min < max) {
                return Err(GridError::EmptyBounds { axis, min, max });
            }
        }
        Ok(Bounds { xmin, xmax, ymin, ymax })
    }

    /// Closed containment: the upper bounds belong to the grid.
    pub fn contains(&self, p: Point) -> bool {
        (self.xmin..=self.xmax).contains(&p.x) && (self.ymin..=self.ymax).contains(&p.y)
    }

    pub fn width(&self) -> f64 {
        self.xmax - self.xmin
    }

    pub fn height(&self) -> f64 {
        self.ymax - self.ymin
    }
}

/// The most cells a grid may have. A* keeps about [`SEARCH_BYTES_PER_CELL`] bytes per cell, so
/// this keeps a plan well inside a 24 GiB machine; above it a grid is refused before allocating.
pub const MAX_CELLS: u64 = 1 << 28;

/// Bytes of state per cell: the occupancy byte plus A*'s g (8), parent (4) and stamp (4).
pub const SEARCH_BYTES_PER_CELL: u64 = 1 + 8 + 4 + 4;

/// Ratios this close to an integer are that integer: `2.3 / 0.1` must be 23, not 22.999...
const SNAP: f64 = 1e-9;

/// A ratio of lengths as a whole number when it is one but for rounding (`0.3 / 0.1` is 3).
pub fn snap_ratio(t: f64) -> f64 {
    snap(t)
}

pub(crate) fn snap(t: f64) -> f64 {
    // Beyond 2^52 every f64 is whole (and NaN and the infinities stay as they are).
    if t.is_nan() || t.abs() >= 4_503_599_627_370_496.0 {
        return t;
    }
    // `t.round()` by truncation: on x86-64's baseline `round` is a call into libm, and every
    // point located on a grid (the controllers' arc checks, many times a step) comes here. Where
    // `t + 0.5` rounds across a whole number, `t` lies half a cell from any, and is kept below.
    let r = ((t + 0.5f64.copysign(t)) as i64 as f64).copysign(t);
    if (t - r).abs() < SNAP * t.abs().max(1.0) { r } else { t }
}

/// The geometry of a grid: bounds, cell size, and the conversions between metres and cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// In the grid's own frame: the world frame turned by `yaw` about `(xmin, ymin)`.
    bounds: Bounds,
    cell_m: f64,
    /// `1 / cell_m`, for locating points without a division (see [`GridSpec::axis_cell`]).
    cells_per_m: f64,
    cols: u32,
    rows: u32,
    /// Radians; 0 for every world but a ROS map whose origin says otherwise.
    yaw: f64,
}

impl GridSpec {
    /// Fails when the bounds are not a whole number of cells (never rounds silently) or when the
    /// grid would be larger than [`MAX_CELLS`].
    pub fn new(bounds: Bounds, cell_m: f64) -> Result<Self, GridError> {
        if !(cell_m.is_finite() && cell_m > 0.0) {
            return Err(GridError::BadCellSize(cell_m));
        }
        let count = |axis, extent: f64| {
            let cells = snap(extent / cell_m);
            if cells.fract() != 0.0 || cells < 1.0 {
                return Err(GridError::NotWholeCells { axis, extent, cell: cell_m, cells });
            }
            Ok(cells)
        };
        let cols = count('x', bounds.width())?;
        let rows = count('y', bounds.height())?;
        let cells = cols * rows;
        if cells > MAX_CELLS as f64 {
            return Err(GridError::TooLarge {
                cols: cols as u64,
                rows: rows as u64,
                bytes: (cells as u64).saturating_mul(SEARCH_BYTES_PER_CELL),
                limit: MAX_CELLS * SEARCH_BYTES_PER_CELL,
            });
        }
        Ok(GridSpec {
            bounds,
            cell_m,
            cells_per_m: 1.0 / cell_m,
            cols: cols as u32,
            rows: rows as u32,
            yaw: 0.0,
        })
    }

    /// The same grid turned by `yaw` radians (counter-clockwise) about its lower-left corner.
    pub fn with_yaw(mut self, yaw: f64) -> Self {
        self.yaw = if yaw.is_finite() { yaw } else { 0.0 };
        self
    }

    pub fn yaw(&self) -> f64 {
        self.yaw
    }

    /// The grid's lower-left corner in the world (a ROS map's origin).
    pub fn origin(&self) -> Point {
        Point::new(self.bounds.xmin, self.bounds.ymin)
    }

    /// A world point in the grid's own frame (the identity when the yaw is 0).
    pub fn to_grid_frame(&self, p: Point) -> Point {
        if self.yaw == 0.0 {
            return p;
        }
        let o = self.origin();
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (p.x - o.x, p.y - o.y);
        Point::new(o.x + c * dx + s * dy, o.y - s * dx + c * dy)
    }

    /// A point of the grid's own frame in the world.
    pub fn to_world_frame(&self, q: Point) -> Point {
        if self.yaw == 0.0 {
            return q;
        }
        let o = self.origin();
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (q.x - o.x, q.y - o.y);
        Point::new(o.x + c * dx - s * dy, o.y + s * dx + c * dy)
    }

    /// The smallest world-frame rectangle holding the whole grid (its bounds when the yaw is 0).
    pub fn world_bounds(&self) -> Bounds {
        if self.yaw == 0.0 {
            return self.bounds;
        }
        let b = self.bounds;
        let corners = [(b.xmin, b.ymin), (b.xmax, b.ymin), (b.xmin, b.ymax), (b.xmax, b.ymax)]
            .map(|(x, y)| self.to_world_frame(Point::new(x, y)));
        let fold = |f: fn(&Point) -> f64, pick: fn(f64, f64) -> f64, start: f64| {
            corners.iter().map(f).fold(start, pick)
        };
        Bounds {
            xmin: fold(|p| p.x, f64::min, f64::INFINITY),
            xmax: fold(|p| p.x, f64::max, f64::NEG_INFINITY),
            ymin: fold(|p| p.y, f64::min, f64::INFINITY),
            ymax: fold(|p| p.y, f64::max, f64::NEG_INFINITY),
        }
    }

    /// A grid of `cols` x `rows` cells of size `cell_m` with its lower-left corner at the origin.
    pub fn with_size(cols: u32, rows: u32, cell_m: f64) -> Result<Self, GridError> {
        let bounds = Bounds::new(0.0, cols as f64 * cell_m, 0.0, rows as f64 * cell_m)?;
        GridSpec::new(bounds, cell_m)
    }

    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    pub fn cols(&self) -> u32 {
        self.cols
    }

    pub fn rows(&self) -> u32 {
        self.rows
    }

    pub fn len(&self) -> usize {
        self.cols as usize * self.rows as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The continuous column coordinate of `x`, snapped to integers when within rounding error.
    pub(crate) fn col_coord(&self, x: f64) -> f64 {
        snap((x - self.bounds.xmin) / self.cell_m)
    }

    pub(crate) fn row_coord(&self, y: f64) -> f64 {
        snap((y - self.bounds.ymin) / self.cell_m)
    }

    /// The cell containing `p`, or `None` outside the bounds. Inlined: the pursuit controller's arc
    /// and sight checks call it 3.6 million times in a report (7.16 -> 7.11 G instructions).
    #[inline(always)]
    pub fn world_to_cell(&self, p: Point) -> Option<Cell> {
        let p = self.to_grid_frame(p);
        if !self.bounds.contains(p) {
            return None;
        }
        let col = self.axis_cell(p.x - self.bounds.xmin, self.cols);
        let row = self.axis_cell(p.y - self.bounds.ymin, self.rows);
        Some(Cell { col, row })
    }

    /// The cell `d >= 0` metres along an axis of `n` cells: `floor(snap(d / cell_m))`, at most
    /// `n - 1`. Most points lie well inside a cell, and for them `d` times the reciprocal has
    /// the same whole part and is far from a whole number: the product differs from the
    /// quotient by 3 units in the last place at most (3.4e-16 of it), and the margin is
    /// 2e-9 of it, twice what [`snap`] moves. Only points near a cell's edge are divided, as
    /// the control loop's many arc checks would otherwise do twice per point.
    #[inline]
    fn axis_cell(&self, d: f64, n: u32) -> u32 {
        let q = d * self.cells_per_m;
        if q < n as f64 {
            let whole = q as u32;
            let frac = q - whole as f64;
            let margin = 2e-9 * q.max(1.0);
            if frac > margin && frac < 1.0 - margin {
                return whole;
            }
        }
        // At least 0, where a cast truncates as `floor` would (a libm call on x86-64's baseline).
        (snap(d / self.cell_m) as u32).min(n - 1)
    }

    /// The cell containing `p`, or outside the bounds the nearest cell on the map's edge: where
    /// a robot whose estimate has drifted off the map believes it is.
    pub fn nearest_cell(&self, p: Point) -> Cell {
        self.world_to_cell(p).unwrap_or_else(|| {
            let q = self.to_grid_frame(p);
            let axis = |d: f64, n: u32| (d / self.cell_m).floor().clamp(0.0, (n - 1) as f64) as u32;
            Cell {
                col: axis(q.x - self.bounds.xmin, self.cols),
                row: axis(q.y - self.bounds.ymin, self.rows),
            }
        })
    }

    /// [`world_to_cell`](Self::world_to_cell) for a point a user gave, naming it in the error.
    pub fn locate(&self, what: &str, p: Point) -> Result<Cell, GridError> {
        self.world_to_cell(p).ok_or_else(|| {
            let b = self.bounds;
            let turned = if self.yaw == 0.0 {
                String::new()
            } else {
                let q = self.to_grid_frame(p);
                format!(
                    " of the map's frame (turned {} rad; the point is ({}, {}) in it)",
                    self.yaw, q.x, q.y
                )
            };
            GridError::PointOutside {
                what: what.to_string(),
                x: p.x,
                y: p.y,
                xmin: b.xmin,
                xmax: b.xmax,
                ymin: b.ymin,
                ymax: b.ymax,
                turned,
            }
        })
    }

    /// The centre of a cell, in the world.
    pub fn cell_to_world(&self, c: Cell) -> Point {
        self.to_world_frame(Point::new(
            self.bounds.xmin + (c.col as f64 + 0.5) * self.cell_m,
            self.bounds.ymin + (c.row as f64 + 0.5) * self.cell_m,
        ))
    }

    pub fn contains(&self, c: Cell) -> bool {
        c.col < self.cols && c.row < self.rows
    }

    /// The flat index of a cell: row-major from the bottom row.
    #[inline]
    pub fn index(&self, c: Cell) -> usize {
        c.row as usize * self.cols as usize + c.col as usize
    }

    #[inline]
    pub fn cell(&self, index: usize) -> Cell {
        Cell { col: (index % self.cols as usize) as u32, row: (index / self.cols as usize) as u32 }
    }

    /// The cell `(dc, dr)` away from `c`, if it is on the grid.
    #[inline]
    pub fn offset(&self, c: Cell, dc: i32, dr: i32) -> Option<Cell> {
        let col = c.col.checked_add_signed(dc)?;
        let row = c.row.checked_add_signed(dr)?;
        (col < self.cols && row < self.rows).then_some(Cell { col, row })
    }
}

/// Cell costs on Nav2's costmap scale (`nav2_costmap_2d/cost_values.hpp`): every grid stores one
/// per cell, and a binary grid is the special case of costs 0, 253, 254 and 255 only.
pub mod cost {
    /// Nothing in the way.
    pub const FREE: u8 = 0;
    /// The dearest cost a cell can have and still be entered: 1..=252 are graded.
    pub const MAX_GRADED: u8 = 252;
    /// Within the robot radius of an obstacle (the inscribed zone, or a landmark's inflation).
    pub const INSCRIBED: u8 = 253;
    /// Holds an obstacle.
    pub const LETHAL: u8 = 254;
    /// Nobody has seen it (a map's unknown).
    pub const NO_INFORMATION: u8 = 255;

    /// Whether a cell of this cost is an obstacle to every planner that blocks them: inscribed,
    /// lethal or unmapped.
    #[inline(always)]
    pub const fn is_obstacle(cost: u8) -> bool {
        cost >= INSCRIBED
    }
}

/// What one cell holds. Planners treat `Occupied`, `Inflated` and `Unmapped` alike (blocked or
/// costly); figures tell them apart. `Unknown` is what online planning has not sensed yet, and is
/// planned through at its prior cost (free); `Unmapped` is what nobody has seen (a ROS map's
/// unknown, -1), which a robot should not plan through. A `Free` cell may carry a graded cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[repr(u8)]
#[serde(rename_all = "lowercase")]
pub enum CellState {
    #[default]
    Free = 0,
    Unknown = 1,
    /// Within the inflation radius of an obstacle, but holding none.
    Inflated = 2,
    /// Holds an obstacle (a landmark, a map's wall).
    Occupied = 3,
    /// Unknown in the map itself; blocked unless the map is read with unknown space as free.
    Unmapped = 4,
}

impl CellState {
    #[inline]
    pub fn is_obstacle(self) -> bool {
        matches!(self, CellState::Inflated | CellState::Occupied | CellState::Unmapped)
    }

    /// The state of a known cell of this cost.
    #[inline]
    pub fn of_cost(c: u8) -> CellState {
        match c {
            cost::INSCRIBED => CellState::Inflated,
            cost::LETHAL => CellState::Occupied,
            cost::NO_INFORMATION => CellState::Unmapped,
            _ => CellState::Free,
        }
    }

    /// The cost a cell in this state has (free and unknown cells: 0, the prior).
    #[inline]
    pub fn cost(self) -> u8 {
        match self {
            CellState::Free | CellState::Unknown => cost::FREE,
            CellState::Inflated => cost::INSCRIBED,
            CellState::Occupied => cost::LETHAL,
            CellState::Unmapped => cost::NO_INFORMATION,
        }
    }

    fn symbol(self) -> char {
        match self {
            CellState::Free => '.',
            CellState::Unknown => '?',
            CellState::Inflated => '+',
            CellState::Occupied => '#',
            CellState::Unmapped => '~',
        }
    }
}

/// A grid of cell costs (Nav2's scale, see [`cost`]), one byte per cell, and for a map that is
/// being learned (online planning) which cells are not sensed yet.
///
/// Each grid has an identity and a revision that every change bumps, so that a planner can keep
/// something it derived from a grid (JPS's bit rows) and know when it is stale.
#[derive(Debug)]
pub struct OccupancyGrid {
    spec: GridSpec,
    costs: Vec<u8>,
    /// `true` for cells not sensed yet; `None` when every cell is known.
    unsensed: Option<Vec<bool>>,
    id: u64,
    revision: u64,
}

fn next_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Clone for OccupancyGrid {
    /// A copy is a new grid: its own identity, so changes to either never look like the other's.
    fn clone(&self) -> Self {
        OccupancyGrid {
            spec: self.spec,
            costs: self.costs.clone(),
            unsensed: self.unsensed.clone(),
            id: next_id(),
            revision: 0,
        }
    }
}

impl PartialEq for OccupancyGrid {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec && self.costs == other.costs && self.unsensed == other.unsensed
    }
}

impl OccupancyGrid {
    /// (identity, revision): equal pairs mean the same cells.
    pub fn version(&self) -> (u64, u64) {
        (self.id, self.revision)
    }

    pub fn filled(spec: GridSpec, state: CellState) -> Self {
        let unsensed = (state == CellState::Unknown).then(|| vec![true; spec.len()]);
        OccupancyGrid { spec, costs: vec![state.cost(); spec.len()], unsensed, id: next_id(), revision: 0 }
    }

    /// A map nothing of which is sensed yet, every cell planned at `prior` (0: free).
    pub fn unsensed(spec: GridSpec, prior: u8) -> Self {
        OccupancyGrid {
            spec,
            costs: vec![prior; spec.len()],
            unsensed: Some(vec![true; spec.len()]),
            id: next_id(),
            revision: 0,
        }
    }

    /// Rasterises point obstacles (landmarks) with the given inflation (see [`Inflation`]).
    pub fn from_points(spec: GridSpec, points: &[Point], inflation: Inflation) -> Self {
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        for &p in points {
            inflation.mark(&mut grid, p);
        }
        grid
    }

    /// A grid of known cells from their costs in flat-index order; `None` when the count is not
    /// the spec's.
    pub fn from_costs(spec: GridSpec, costs: Vec<u8>) -> Option<Self> {
        (costs.len() == spec.len()).then(|| OccupancyGrid {
            spec,
            costs,
            unsensed: None,
            id: next_id(),
            revision: 0,
        })
    }

    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    #[inline]
    pub fn get(&self, c: Cell) -> CellState {
        self.at(self.spec.index(c))
    }

    #[inline]
    pub fn at(&self, index: usize) -> CellState {
        match &self.unsensed {
            Some(u) if u[index] => CellState::Unknown,
            _ => CellState::of_cost(self.costs[index]),
        }
    }

    /// The cell's cost (an unsensed cell's is its prior).
    #[inline]
    pub fn cost(&self, c: Cell) -> u8 {
        self.costs[self.spec.index(c)]
    }

    #[inline]
    pub fn cost_at(&self, index: usize) -> u8 {
        self.costs[index]
    }

    /// Blocked for every planner that blocks obstacles: inscribed, lethal or unmapped. An
    /// unsensed cell is not (it is planned through at its prior).
    #[inline]
    pub fn is_obstacle_at(&self, index: usize) -> bool {
        cost::is_obstacle(self.costs[index])
    }

    #[inline]
    pub fn is_obstacle(&self, c: Cell) -> bool {
        self.is_obstacle_at(self.spec.index(c))
    }

    /// Whether the cell at column `col`, row `row` stops a robot: an obstacle, or beyond the
    /// map's edge (leaving the map is a failure, so the edge is a wall).
    #[inline]
    pub fn is_wall(&self, col: i64, row: i64) -> bool {
        let inside = col >= 0 && row >= 0 && col < self.spec.cols() as i64 && row < self.spec.rows() as i64;
        !inside || self.is_obstacle(Cell::new(col as u32, row as u32))
    }

    /// Whether some cell is not sensed yet.
    pub fn is_sensed(&self, c: Cell) -> bool {
        self.unsensed.as_ref().is_none_or(|u| !u[self.spec.index(c)])
    }

    pub fn set(&mut self, c: Cell, state: CellState) {
        let i = self.spec.index(c);
        self.costs[i] = state.cost();
        if state == CellState::Unknown {
            self.unsensed.get_or_insert_with(|| vec![false; self.costs.len()])[i] = true;
        } else if let Some(u) = &mut self.unsensed {
            u[i] = false;
        }
        self.revision += 1;
    }

    /// Sets the cost of every unsensed cell to its prior (graded costs, at most 252), leaving the
    /// cells unsensed.
    pub fn set_priors(&mut self, prior: &[u8]) {
        if let Some(u) = &self.unsensed {
            for ((c, &p), &unsensed) in self.costs.iter_mut().zip(prior).zip(u) {
                if unsensed {
                    *c = p.min(cost::MAX_GRADED);
                }
            }
            self.revision += 1;
        }
    }

    /// Sets a cell's cost; the cell becomes known (sensed).
    pub fn set_cost(&mut self, c: Cell, value: u8) {
        let i = self.spec.index(c);
        self.costs[i] = value;
        if let Some(u) = &mut self.unsensed {
            u[i] = false;
        }
        self.revision += 1;
    }

    /// Cells in flat-index order with their states.
    pub fn iter(&self) -> impl Iterator<Item = (Cell, CellState)> + '_ {
        (0..self.costs.len()).map(|i| (self.spec.cell(i), self.at(i)))
    }

    pub fn count(&self, state: CellState) -> usize {
        (0..self.costs.len()).filter(|&i| self.at(i) == state).count()
    }

    /// Every cell's cost in flat-index order: row-major from the bottom row.
    pub fn costs(&self) -> &[u8] {
        &self.costs
    }

    /// Whether any known cell has a graded cost (1..=252).
    pub fn has_graded_costs(&self) -> bool {
        self.costs.iter().any(|&c| (1..=cost::MAX_GRADED).contains(&c))
    }

    /// Raises every cell's cost to at least `layer`'s (Nav2's layers combine by maximum); the
    /// layer has one cost per cell.
    pub fn raise_to(&mut self, layer: &[u8]) {
        for (c, &l) in self.costs.iter_mut().zip(layer) {
            *c = (*c).max(l);
        }
        self.revision += 1;
    }
}

/// Prints the grid as ASCII, top row (largest y) first: `#` occupied, `+` inflated, `?` unknown,
/// `~` unmapped, `.` free. Tests use it to show maps.
impl fmt::Display for OccupancyGrid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for row in (0..self.spec.rows).rev() {
            for col in 0..self.spec.cols {
                write!(f, "{}", self.get(Cell::new(col, row)).symbol())?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study_fine() -> GridSpec {
        GridSpec::new(Bounds::new(-2.0, 5.0, -6.0, 6.0).unwrap(), 0.1).unwrap()
    }

    #[test]
    fn fine_grid_has_whole_cells_despite_rounding() {
        let s = study_fine();
        assert_eq!((s.cols(), s.rows()), (70, 120));
    }

    #[test]
    fn bounds_that_are_not_whole_cells_are_an_error() {
        let b = Bounds::new(0.0, 1.05, 0.0, 1.0).unwrap();
        assert!(matches!(GridSpec::new(b, 0.1), Err(GridError::NotWholeCells { axis: 'x', .. })));
    }

    /// `snap` as written first, on `f64::round`.
    fn snap_by_round(t: f64) -> f64 {
        let r = t.round();
        if (t - r).abs() < SNAP * t.abs().max(1.0) { r } else { t }
    }

    proptest::proptest! {
        #[test]
        fn snap_by_truncation_is_snap_by_round(
            bits in proptest::num::u64::ANY,
            n in -5_000_000i64..5_000_000,
            off in -2e-9f64..2e-9,
        ) {
            // Any f64 at all, whole numbers and half-integers and their neighbours.
            let near = [n as f64, n as f64 + 0.5, n as f64 + off, n as f64 + 0.5 + off, n as f64 * 1e-9];
            for t in std::iter::once(f64::from_bits(bits)).chain(near) {
                for t in [t, f64::from_bits(t.to_bits() + 1), f64::from_bits(t.to_bits().wrapping_sub(1))] {
                    let (got, want) = (snap(t), snap_by_round(t));
                    proptest::prop_assert!(got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()), "{t:e}: {got:e} against {want:e}");
                }
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn points_are_located_as_by_division(
            cell in proptest::sample::select(vec![0.1, 0.05, 0.025, 0.3, 1.0, 0.07, 0.2 / 3.0, 0.15, 0.5]),
            xmin in -50.0f64..50.0,
            (cols, rows) in (1u32..3000, 1u32..3000),
            (u, v) in (0.0f64..1.0, 0.0f64..1.0),
            (i, j) in (0u32..3000, 0u32..3000),
            wiggle in -3i64..=3,
        ) {
            let b = Bounds::new(xmin, xmin + cols as f64 * cell, -xmin, -xmin + rows as f64 * cell).unwrap();
            let Ok(spec) = GridSpec::new(b, cell) else { return Ok(()) };
            let by_division = |p: Point| {
                spec.bounds.contains(p).then(|| Cell {
                    col: (spec.col_coord(p.x).floor() as u32).min(spec.cols - 1),
                    row: (spec.row_coord(p.y).floor() as u32).min(spec.rows - 1),
                })
            };
            let nudge = |t: f64| f64::from_bits((t.to_bits() as i64 + wiggle) as u64);
            // Anywhere, and on cell edges give or take a few units in the last place.
            let edge = Point::new(nudge(b.xmin + (i % (cols + 1)) as f64 * cell), nudge(b.ymin + (j % (rows + 1)) as f64 * cell));
            for p in [Point::new(b.xmin + u * b.width(), b.ymin + v * b.height()), edge] {
                proptest::prop_assert_eq!(spec.world_to_cell(p), by_division(p), "{:?} on {:?}", p, spec);
            }
        }
    }

    #[test]
    fn snap_keeps_the_sign_and_the_edges() {
        for t in [
            -0.0,
            0.0,
            -1e-12,
            1e-12,
            0.49999999999999994,
            -0.49999999999999994,
            2.5,
            -2.5,
            4503599627370495.5,
            4503599627370497.0,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(snap(t).to_bits(), snap_by_round(t).to_bits(), "{t:e}");
        }
        assert!(snap(f64::NAN).is_nan());
    }

    #[test]
    fn cell_edges_snap_to_the_cell_above() {
        // 0.3 lies on an edge; (0.3 + 2) / 0.1 is 22.999999999999996 in floating point.
        let s = study_fine();
        assert_eq!(s.world_to_cell(Point::new(0.3, -6.0)), Some(Cell::new(23, 0)));
    }

    #[test]
    fn upper_bound_belongs_to_the_last_cell() {
        let s = study_fine();
        assert_eq!(s.world_to_cell(Point::new(5.0, 6.0)), Some(Cell::new(69, 119)));
        assert_eq!(s.world_to_cell(Point::new(5.0001, 0.0)), None);
        assert!(s.locate("start", Point::new(-2.1, 0.0)).is_err());
    }

    #[test]
    fn a_turned_grid_rotates_points_about_its_origin() {
        // A 10 x 10 grid of 0.1 m cells at (2, 3), turned 90 degrees: its x axis is the world's y.
        let s = GridSpec::new(Bounds::new(2.0, 3.0, 3.0, 4.0).unwrap(), 0.1)
            .unwrap()
            .with_yaw(std::f64::consts::FRAC_PI_2);
        let c = s.cell_to_world(Cell::new(0, 0));
        assert!((c.x - 1.95).abs() < 1e-12 && (c.y - 3.05).abs() < 1e-12, "{c:?}");
        assert_eq!(s.world_to_cell(Point::new(1.95, 3.05)), Some(Cell::new(0, 0)));
        assert_eq!(s.world_to_cell(Point::new(1.15, 3.95)), Some(Cell::new(9, 8)));
        assert_eq!(s.world_to_cell(Point::new(2.5, 3.5)), None, "unturned, this would be inside");
        let wb = s.world_bounds();
        assert!(
            (wb.xmin - 1.0).abs() < 1e-12 && (wb.xmax - 2.0).abs() < 1e-12 && (wb.ymax - 4.0).abs() < 1e-12
        );
        for i in 0..100 {
            let cell = s.cell(i);
            assert_eq!(s.world_to_cell(s.cell_to_world(cell)), Some(cell));
        }
    }

    #[test]
    fn huge_grids_are_refused_before_allocating() {
        let b = Bounds::new(0.0, 1e5, 0.0, 1e5).unwrap();
        assert!(matches!(GridSpec::new(b, 0.01), Err(GridError::TooLarge { .. })));
    }
}
