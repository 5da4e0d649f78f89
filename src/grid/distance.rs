//! The distance field: for every cell, the exact Euclidean distance from its centre to the centre
//! of the nearest occupied cell, and which cell that is.
//!
//! Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled Functions" (Theory of Computing
//! 8, 2012): a pass down and up the columns finds the nearest occupied cell in each column, then
//! a pass along each row takes the lower envelope of the parabolas `(col - c')² + d_col(c')²`.
//! Both passes walk memory in order (the column pass a whole row at a time). Both passes
//! are linear, so the field costs a few nanoseconds per cell whatever the radius asked of it
//! later (the robot radius, a costmap's inflation, clearance along a drive). Distances are kept
//! squared, in cells, as integers: exact, and compared without rounding.
//!
//! ```
//! use gridnav::grid::{Cell, CellState, DistanceField, GridSpec, OccupancyGrid};
//! let mut grid = OccupancyGrid::filled(GridSpec::with_size(5, 5, 0.1)?, CellState::Free);
//! grid.set(Cell::new(1, 1), CellState::Occupied);
//! let field = DistanceField::new(&grid);
//! assert_eq!(field.squared_cells(grid.spec().index(Cell::new(4, 3))), 9 + 4);
//! assert!((field.metres(grid.spec().index(Cell::new(4, 1))) - 0.3).abs() < 1e-12);
//! # Ok::<(), gridnav::error::GridError>(())
//! ```

use super::{Cell, GridSpec, OccupancyGrid};
use crate::geometry::Point;

/// Squared distance of a cell with no occupied cell anywhere on the grid.
pub const FAR: u32 = u32::MAX;

/// Distances to the nearest occupied cell, one entry per cell in flat-index order.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    spec: GridSpec,
    /// Squared distance in cells between centres; [`FAR`] when the grid has no occupied cell.
    squared: Vec<u32>,
    /// The flat index of the nearest occupied cell; `u32::MAX` when there is none.
    nearest: Vec<u32>,
}

/// The largest squared distance in cells of `cell_m` metres that lies within `radius_m` (snapped,
/// so that a radius of exactly k cells keeps the cells k cells away).
pub(crate) fn squared_cells_within(radius_m: f64, cell_m: f64) -> u32 {
    let cells = super::snap((radius_m / cell_m).powi(2));
    if cells.is_nan() || cells < 0.0 {
        return 0;
    }
    cells.floor().min((FAR - 1) as f64) as u32
}

impl DistanceField {
    /// The field of `grid`'s [`CellState::Occupied`](super::CellState::Occupied) cells (inflated, unknown and unmapped cells
    /// are not sources: a robot radius grows walls, not what nobody has seen).
    pub fn new(grid: &OccupancyGrid) -> Self {
        use rayon::prelude::*;
        let spec = *grid.spec();
        let (cols, rows) = (spec.cols() as usize, spec.rows() as usize);
        let costs = grid.costs();
        // Pass 1, down and up each column, a whole row at a time (contiguous memory): the signed
        // row offset to the nearest occupied cell in the same column (NONE where there is none).
        const NONE: i32 = i32::MIN;
        let mut column = vec![NONE; spec.len()];
        for r in 0..rows {
            let (above, here) = column.split_at_mut(r * cols);
            let here = &mut here[..cols];
            let prev = if r > 0 { &above[(r - 1) * cols..] } else { &[][..] };
            for c in 0..cols {
                here[c] = if costs[r * cols + c] == super::cost::LETHAL {
                    0
                } else if r > 0 && prev[c] != NONE {
                    prev[c] - 1
                } else {
                    NONE
                };
            }
        }
        for r in (0..rows.saturating_sub(1)).rev() {
            let (here, below) = column.split_at_mut((r + 1) * cols);
            let here = &mut here[r * cols..];
            for c in 0..cols {
                let (h, b) = (here[c], below[c]);
                if b != NONE && (h == NONE || b + 1 < -h) {
                    here[c] = b + 1;
                }
            }
        }
        // Pass 2, along each row (rows in parallel): the lower envelope of the parabolas
        // (c - c')² + column(c')².
        let mut squared = vec![FAR; spec.len()];
        let mut nearest = vec![u32::MAX; spec.len()];
        let scratch = || (vec![0u64; cols], Vec::with_capacity(cols), Vec::with_capacity(cols));
        squared.par_chunks_mut(cols).zip(nearest.par_chunks_mut(cols)).enumerate().for_each_init(
            scratch,
            |(f, hull, from): &mut (Vec<u64>, Vec<usize>, Vec<f64>), (r, (sq_row, near_row))| {
                let offsets = &column[r * cols..(r + 1) * cols];
                for (fc, &o) in f.iter_mut().zip(offsets) {
                    *fc =
                        if o == NONE { u64::MAX } else { o.unsigned_abs() as u64 * o.unsigned_abs() as u64 };
                }
                hull.clear();
                from.clear();
                // Where the parabola of column q overtakes that of column v (q > v).
                let meet = |q: usize, v: usize| -> f64 {
                    let (fq, fv) = (f[q] as f64 + (q * q) as f64, f[v] as f64 + (v * v) as f64);
                    (fq - fv) / (2.0 * (q - v) as f64)
                };
                for q in (0..cols).filter(|&q| f[q] != u64::MAX) {
                    while let (Some(&v), Some(&z)) = (hull.last(), from.last()) {
                        if meet(q, v) <= z {
                            hull.pop();
                            from.pop();
                        } else {
                            break;
                        }
                    }
                    from.push(hull.last().map_or(f64::NEG_INFINITY, |&v| meet(q, v)));
                    hull.push(q);
                }
                if hull.is_empty() {
                    return;
                }
                let mut k = 0;
                for c in 0..cols {
                    while k + 1 < hull.len() && from[k + 1] <= c as f64 {
                        k += 1;
                    }
                    let q = hull[k];
                    let d2 = (c.abs_diff(q) * c.abs_diff(q)) as u64 + f[q];
                    sq_row[c] = d2.min(FAR as u64 - 1) as u32;
                    let site_row = (r as i64 + offsets[q] as i64) as usize;
                    near_row[c] = (site_row * cols + q) as u32;
                }
            },
        );
        DistanceField { spec, squared, nearest }
    }

    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Squared distances in cells, in flat-index order.
    pub fn squared(&self) -> &[u32] {
        &self.squared
    }

    #[inline]
    pub fn squared_cells(&self, index: usize) -> u32 {
        self.squared[index]
    }

    /// Metres from the cell's centre to the nearest occupied cell's centre (infinite if none).
    pub fn metres(&self, index: usize) -> f64 {
        match self.squared[index] {
            FAR => f64::INFINITY,
            d2 => (d2 as f64).sqrt() * self.spec.cell_m(),
        }
    }

    /// The nearest occupied cell to a cell's centre.
    pub fn nearest(&self, index: usize) -> Option<Cell> {
        let n = self.nearest[index];
        (n != u32::MAX).then(|| self.spec.cell(n as usize))
    }

    /// The largest squared cell distance that lies within `radius_m` (snapped, so that a radius
    /// of exactly two cells keeps the cells two cells away).
    pub fn squared_cells_within(&self, radius_m: f64) -> u32 {
        squared_cells_within(radius_m, self.spec.cell_m())
    }

    /// Metres from a world point to the nearest occupied cell's centre: the nearest cells of the
    /// point's cell and its eight neighbours, measured from the point itself (infinite when the
    /// grid has no occupied cell, or the point is off it).
    pub fn clearance_m(&self, p: Point) -> f64 {
        let Some(at) = self.spec.world_to_cell(p) else {
            return f64::INFINITY;
        };
        let mut best = f64::INFINITY;
        for dr in -1..=1 {
            for dc in -1..=1 {
                if let Some(n) = self.spec.offset(at, dc, dr)
                    && let Some(site) = self.nearest(self.spec.index(n))
                {
                    best = best.min(p.distance(self.spec.cell_to_world(site)));
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::CellState;
    use proptest::prelude::*;

    fn brute(grid: &OccupancyGrid, i: usize) -> u32 {
        let spec = grid.spec();
        let c = spec.cell(i);
        grid.iter()
            .filter(|(_, s)| *s == CellState::Occupied)
            .map(|(o, _)| {
                let (dc, dr) = (o.col.abs_diff(c.col), o.row.abs_diff(c.row));
                dc * dc + dr * dr
            })
            .min()
            .unwrap_or(FAR)
    }

    proptest! {
        #[test]
        fn matches_brute_force(cols in 1u32..24, rows in 1u32..24, seeds in proptest::collection::vec(any::<u32>(), 0..12)) {
            let spec = GridSpec::with_size(cols, rows, 0.05).unwrap();
            let mut grid = OccupancyGrid::filled(spec, CellState::Free);
            for s in seeds {
                grid.set(spec.cell(s as usize % spec.len()), CellState::Occupied);
            }
            let field = DistanceField::new(&grid);
            for i in 0..spec.len() {
                prop_assert_eq!(field.squared_cells(i), brute(&grid, i), "cell {:?}\n{}", spec.cell(i), grid);
                if let Some(n) = field.nearest(i) {
                    let c = spec.cell(i);
                    let d2 = c.col.abs_diff(n.col).pow(2) + c.row.abs_diff(n.row).pow(2);
                    prop_assert_eq!(d2, field.squared_cells(i));
                    prop_assert_eq!(grid.get(n), CellState::Occupied);
                }
            }
        }
    }

    #[test]
    fn inflated_unknown_and_unmapped_cells_are_not_sources() {
        let spec = GridSpec::with_size(4, 1, 1.0).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set(Cell::new(0, 0), CellState::Unmapped);
        grid.set(Cell::new(1, 0), CellState::Inflated);
        grid.set(Cell::new(3, 0), CellState::Occupied);
        let field = DistanceField::new(&grid);
        assert_eq!(field.squared(), &[9, 4, 1, 0]);
        assert_eq!(
            DistanceField::new(&OccupancyGrid::filled(spec, CellState::Free)).metres(0),
            f64::INFINITY
        );
    }

    #[test]
    fn the_robot_radius_keeps_cells_exactly_on_it() {
        let spec = GridSpec::with_size(9, 9, 0.05).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set(Cell::new(4, 4), CellState::Occupied);
        let field = DistanceField::new(&grid);
        // 0.1 m is exactly two cells: (4, 6) is in, (5, 6) at sqrt 5 cells is out.
        assert_eq!(field.squared_cells_within(0.1), 4);
        let marked = grid.inflate_cells(&field, 0.1);
        assert_eq!(marked, 12, "\n{grid}");
        assert_eq!(grid.get(Cell::new(4, 6)), CellState::Inflated);
        assert_eq!(grid.get(Cell::new(5, 6)), CellState::Free);
    }

    #[test]
    fn clearance_is_measured_from_the_point() {
        let spec = GridSpec::with_size(10, 10, 0.1).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set(Cell::new(0, 0), CellState::Occupied);
        let field = DistanceField::new(&grid);
        let d = field.clearance_m(Point::new(0.35, 0.05));
        assert!((d - 0.3).abs() < 1e-12, "{d}");
    }
}
