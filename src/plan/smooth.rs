//! Line-of-sight thinning: a grid path's cell centres with every cell dropped that a straight
//! segment can skip without crossing an obstacle cell (the any-angle post-process of Theta*-style
//! planners), so that a 0.1 m grid no longer means 0.1 m waypoints.
//!
//! ```
//! use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
//! use gridnav::plan::smooth::thin;
//! let grid = OccupancyGrid::filled(GridSpec::with_size(6, 3, 1.0)?, CellState::Free);
//! let path: Vec<Cell> = (0..6).map(|c| Cell::new(c, 1)).collect();
//! assert_eq!(thin(&grid, &path), [Cell::new(0, 1), Cell::new(5, 1)]);
//! # Ok::<(), gridnav::error::GridError>(())
//! ```

use crate::geometry::Point;
use crate::grid::{Cell, OccupancyGrid};

/// Whether the segment between two cell centres stays off obstacle cells: every cell whose
/// interior the segment crosses (a supercover walk, corners included) is free and sensed (a
/// straight line through space the robot has not seen yet could cross anything).
pub fn line_of_sight(grid: &OccupancyGrid, a: Cell, b: Cell) -> bool {
    let (mut x, mut y) = (a.col as i64, a.row as i64);
    let (x1, y1) = (b.col as i64, b.row as i64);
    let (dx, dy) = ((x1 - x).abs(), (y1 - y).abs());
    let (sx, sy) = ((x1 - x).signum(), (y1 - y).signum());
    let blocked = |x: i64, y: i64| {
        let c = Cell::new(x as u32, y as u32);
        grid.is_obstacle(c) || !grid.is_sensed(c)
    };
    // Edges crossed so far along x and y; the next one comes first whose crossing, at
    // (2 e + 1) / (2 d) of the way, is the nearer.
    let (mut ex, mut ey) = (0i64, 0i64);
    while (x, y) != (x1, y1) {
        if blocked(x, y) {
            return false;
        }
        let tx = (2 * ex + 1) * dy;
        let ty = (2 * ey + 1) * dx;
        if dy == 0 || (dx != 0 && tx < ty) {
            x += sx;
            ex += 1;
        } else if dx == 0 || ty < tx {
            y += sy;
            ey += 1;
        } else {
            // Through a corner exactly: both cells beside it must be free.
            if blocked(x + sx, y) || blocked(x, y + sy) {
                return false;
            }
            x += sx;
            y += sy;
            ex += 1;
            ey += 1;
        }
    }
    !blocked(x1, y1)
}

/// The path's cells with those dropped that line of sight skips: the first and the last are
/// kept, and a cell is kept where the segment from the last kept one to the cell after it would
/// cross an obstacle cell.
pub fn thin(grid: &OccupancyGrid, cells: &[Cell]) -> Vec<Cell> {
    let Some(&first) = cells.first() else { return Vec::new() };
    let mut kept = vec![first];
    let mut anchor = first;
    for k in 1..cells.len() {
        let next = cells.get(k + 1);
        if let Some(&n) = next
            && line_of_sight(grid, anchor, n)
        {
            continue;
        }
        anchor = cells[k];
        kept.push(anchor);
    }
    kept
}

/// The kept cells as waypoints, each but the last moved off its cell centre away from the
/// obstacle cells around it and from the map's edge (the sum of the unit vectors from their centres), by `margin` of a
/// cell. A path that turns round an obstacle's corner runs exactly through the corner point
/// between cell centres; moved so, it passes the corner at a distance, and a path along a wall
/// of the zone runs further from it. The last point (the goal) stays; a moved point goes back to
/// its centre where a segment to or from it would cross an obstacle.
pub fn waypoints(grid: &OccupancyGrid, kept: &[Cell], margin: f64) -> Vec<Point> {
    let spec = grid.spec();
    let h = spec.cell_m();
    let centres: Vec<Point> = kept.iter().map(|&c| spec.cell_to_world(c)).collect();
    let (s, c) = spec.yaw().sin_cos();
    let mut points = centres.clone();
    let last = kept.len().saturating_sub(1);
    for (k, &cell) in kept.iter().enumerate().take(last) {
        let (mut ux, mut uy) = (0.0, 0.0);
        for (dc, dr, _) in crate::plan::MOVES {
            let (i, j) = (cell.col as i64 + dc as i64, cell.row as i64 + dr as i64);
            if grid.is_wall(i, j) {
                let n = ((dc * dc + dr * dr) as f64).sqrt();
                ux -= dc as f64 / n;
                uy -= dr as f64 / n;
            }
        }
        let len = ux.hypot(uy);
        if len < 1e-9 {
            continue;
        }
        // In the grid's frame, then turned into the world's.
        let (gx, gy) = (margin * h * ux / len, margin * h * uy / len);
        points[k] = Point::new(centres[k].x + c * gx - s * gy, centres[k].y + s * gx + c * gy);
    }
    // A moved point whose segments would cross an obstacle cell goes back to its centre.
    for k in 0..last {
        if points[k] != centres[k]
            && ((k > 0 && crosses_obstacle(grid, points[k - 1], points[k]))
                || crosses_obstacle(grid, points[k], points[k + 1]))
        {
            points[k] = centres[k];
        }
    }
    points
}

/// [`waypoints`], with a point put in at every diagonal step between kept cells that passes an
/// obstacle's corner (its two cells meet only at that corner point, one cell beside it blocked):
/// the corner point moved into the free cell beside by `margin` of a cell, so that the way keeps
/// the diagonal and passes the corner at that distance. (Going round by the free cell's centre
/// instead made a diagonal through a one-cell gap between two obstacles, A3's, three right
/// angles: pursuit turned 4.4 rad there for a plan that turns 0.8.)
pub fn waypoints_past_corners(grid: &OccupancyGrid, kept: &[Cell], margin: f64) -> Vec<Point> {
    let points = waypoints(grid, kept, margin);
    let spec = grid.spec();
    let mut out = Vec::with_capacity(points.len() + 2);
    for (k, &p) in points.iter().enumerate() {
        if k > 0 {
            let (a, b) = (kept[k - 1], kept[k]);
            if a.col.abs_diff(b.col) == 1 && a.row.abs_diff(b.row) == 1 {
                let (s1, s2) = (Cell::new(b.col, a.row), Cell::new(a.col, b.row));
                let free = match (grid.is_obstacle(s1), grid.is_obstacle(s2)) {
                    (true, false) => Some(s2),
                    (false, true) => Some(s1),
                    _ => None,
                };
                if let Some(f) = free {
                    let (ca, cb, cf) = (spec.cell_to_world(a), spec.cell_to_world(b), spec.cell_to_world(f));
                    let corner = Point::new((ca.x + cb.x) / 2.0, (ca.y + cb.y) / 2.0);
                    let (dx, dy) = (cf.x - corner.x, cf.y - corner.y);
                    let len = dx.hypot(dy);
                    let m = margin * spec.cell_m() / len;
                    out.push(Point::new(corner.x + dx * m, corner.y + dy * m));
                }
            }
        }
        out.push(p);
    }
    out
}

/// Whether the segment from `a` to `b` passes through an obstacle cell (sampled every tenth of a
/// cell, its ends' cells aside).
fn crosses_obstacle(grid: &OccupancyGrid, a: Point, b: Point) -> bool {
    let spec = grid.spec();
    let ends = (spec.world_to_cell(a), spec.world_to_cell(b));
    let n = (a.distance(b) / (spec.cell_m() / 10.0)).ceil().max(1.0) as usize;
    (1..n).any(|k| {
        let t = k as f64 / n as f64;
        let q = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        match spec.world_to_cell(q) {
            Some(c) => Some(c) != ends.0 && Some(c) != ends.1 && grid.is_obstacle(c),
            None => true,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellState, GridSpec};

    #[test]
    fn a_wall_keeps_the_corner_of_the_way_round() {
        // A wall at column 2, rows 0-2: the path goes up, across above it, and down.
        let spec = GridSpec::with_size(5, 5, 1.0).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        for r in 0..3 {
            grid.set(Cell::new(2, r), CellState::Occupied);
        }
        let path = [(0, 0), (1, 1), (1, 2), (1, 3), (2, 3), (3, 3), (3, 2), (3, 1), (4, 0)]
            .map(|(c, r)| Cell::new(c, r));
        let thinned = thin(&grid, &path);
        assert_eq!(thinned.first(), Some(&Cell::new(0, 0)));
        assert_eq!(thinned.last(), Some(&Cell::new(4, 0)));
        assert!(thinned.len() < path.len(), "{thinned:?}");
        for w in thinned.windows(2) {
            assert!(line_of_sight(&grid, w[0], w[1]), "{:?} to {:?} crosses the wall", w[0], w[1]);
        }
        assert!(!line_of_sight(&grid, Cell::new(0, 0), Cell::new(4, 0)));
        // Through a corner between two blocked cells: no sight.
        let mut g = OccupancyGrid::filled(spec, CellState::Free);
        g.set(Cell::new(1, 0), CellState::Occupied);
        g.set(Cell::new(0, 1), CellState::Occupied);
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(1, 1)));
        assert!(line_of_sight(&g, Cell::new(2, 2), Cell::new(4, 4)));
    }

    #[test]
    fn a_turn_round_a_corner_moves_off_the_corner_point() {
        // An obstacle at (2, 2); the path (2, 1) -> (3, 2) -> (2, 3) around its east side, a cell
        // away from the map's edges.
        let spec = GridSpec::with_size(5, 5, 1.0).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set(Cell::new(2, 2), CellState::Occupied);
        let kept = [Cell::new(2, 1), Cell::new(3, 2), Cell::new(2, 3)];
        let w = waypoints(&grid, &kept, 0.3);
        assert_eq!(w[2], spec.cell_to_world(kept[2]), "the goal stays");
        // The middle one moved east, away from the obstacle, by 0.3 of a cell.
        assert!((w[1].x - 3.8).abs() < 1e-12 && (w[1].y - 2.5).abs() < 1e-12, "{:?}", w[1]);
        // Through the cell centres the path touches the obstacle's corner (3, 2); now it clears it.
        let corner = Point::new(3.0, 2.0);
        let dist = |a: Point, b: Point| {
            let (dx, dy) = (b.x - a.x, b.y - a.y);
            ((corner.x - a.x) * dy - (corner.y - a.y) * dx).abs() / dx.hypot(dy)
        };
        assert!(dist(w[0], w[1]) > 0.15, "{}", dist(w[0], w[1]));
        assert!(dist(spec.cell_to_world(kept[0]), spec.cell_to_world(kept[1])) < 1e-12);
    }

    #[test]
    fn a_path_along_the_map_edge_moves_off_it() {
        // Along the bottom row of an open map: the middle waypoints move up, away from the edge.
        let spec = GridSpec::with_size(5, 3, 1.0).unwrap();
        let grid = OccupancyGrid::filled(spec, CellState::Free);
        let kept = [Cell::new(0, 1), Cell::new(2, 0), Cell::new(4, 1)];
        let w = waypoints(&grid, &kept, 0.3);
        assert!((w[1].x - 2.5).abs() < 1e-12 && (w[1].y - 0.8).abs() < 1e-12, "{:?}", w[1]);
    }

    #[test]
    fn a_diagonal_step_past_a_corner_passes_it_at_the_margin() {
        // (1, 0) blocked: the step (0, 0) -> (1, 1) meets it at the corner point (1, 1).
        let spec = GridSpec::with_size(3, 3, 1.0).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set(Cell::new(1, 0), CellState::Occupied);
        let kept = [Cell::new(0, 0), Cell::new(1, 1), Cell::new(2, 2)];
        let w = waypoints_past_corners(&grid, &kept, 0.3);
        assert_eq!(w.len(), 4, "{w:?}");
        // The corner moved 0.3 of a cell towards the free cell (0, 1)'s centre, (0.5, 1.5).
        let d = 0.3 / 2f64.sqrt();
        assert!((w[1].x - (1.0 - d)).abs() < 1e-12 && (w[1].y - (1.0 + d)).abs() < 1e-12, "{:?}", w[1]);
        assert_eq!(&w[2..], &waypoints(&grid, &kept, 0.3)[1..]);
        // Nothing beside blocked, or both: no point put in.
        let open = OccupancyGrid::filled(spec, CellState::Free);
        assert_eq!(waypoints_past_corners(&open, &kept, 0.3), waypoints(&open, &kept, 0.3));
    }
}
