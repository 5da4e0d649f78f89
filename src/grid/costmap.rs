//! Cost layers: what raises a cell's cost above what its source says, combined by maximum as
//! Nav2's layered costmap combines its layers.
//!
//! The inflation layer is Nav2's (`nav2_costmap_2d/inflation_layer`): with `d` the distance
//! from a cell's centre to the nearest occupied cell's centre, a cell costs 253 (inscribed) for
//! `d <= robot radius`, `floor(252 exp(-k (d - radius)))` for `radius < d <= inflation radius`
//! (`k` the cost scaling factor), and nothing beyond. It reads the distance field once and looks
//! each cost up in a table indexed by the squared cell distance, so it is linear in the cells.
//! Unknown cells (255) stay unknown within the robot radius: the maximum keeps them (Nav2
//! writes 253 over them).
//!
//! ```
//! use gridnav::grid::{Cell, CellState, DistanceField, GridSpec, InflationLayer, OccupancyGrid};
//! let mut grid = OccupancyGrid::filled(GridSpec::with_size(20, 1, 0.05)?, CellState::Free);
//! grid.set(Cell::new(0, 0), CellState::Occupied);
//! let layer = InflationLayer { robot_radius_m: 0.1, inflation_radius_m: 0.55, cost_scaling_factor: 3.0 };
//! grid.inflate(&DistanceField::new(&grid), &layer);
//! assert_eq!(grid.cost(Cell::new(2, 0)), 253); // 0.10 m: inscribed
//! assert_eq!(grid.cost(Cell::new(4, 0)), 186); // 0.20 m: floor(252 exp(-3 x 0.1))
//! assert_eq!(grid.cost(Cell::new(12, 0)), 0); // 0.60 m: beyond the inflation radius
//! # Ok::<(), gridnav::error::GridError>(())
//! ```

use super::distance::squared_cells_within;
use super::{DistanceField, OccupancyGrid, cost};

/// Nav2's inflation layer parameters (its names: `inflation_radius`, `cost_scaling_factor`; the
/// robot's inscribed radius).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct InflationLayer {
    /// Cells whose centre is this close to an occupied cell's are inscribed (253), m.
    pub robot_radius_m: f64,
    /// Costs fall to 0 beyond this distance, m.
    pub inflation_radius_m: f64,
    /// How fast costs fall beyond the robot radius, 1/m.
    pub cost_scaling_factor: f64,
}

impl InflationLayer {
    /// The values of Nav2's bringup parameters: inflation radius 0.55 m, cost scaling factor 3.0
    /// (the plugin's own default factor is 10); no robot radius.
    pub const NAV2: InflationLayer =
        InflationLayer { robot_radius_m: 0.0, inflation_radius_m: 0.55, cost_scaling_factor: 3.0 };

    /// The robot-radius zone alone: inscribed within `radius_m`, nothing graded.
    pub fn inscribed(radius_m: f64) -> Self {
        InflationLayer { robot_radius_m: radius_m, inflation_radius_m: radius_m, cost_scaling_factor: 0.0 }
    }

    /// What raises a grid around its walls, as `plan`, `drive` and `eval` are told it: graded
    /// costs out to `inflation_radius_m` (Nav2's 0.55 m when none is given and `graded` costs
    /// are wanted, by the costmap model), inside them the robot-radius zone; the zone alone
    /// without graded costs; `None` when neither is asked for.
    pub fn asked(
        robot_radius_m: Option<f64>,
        inflation_radius_m: Option<f64>,
        cost_scaling_factor: f64,
        graded: bool,
    ) -> Option<Self> {
        match inflation_radius_m.or(graded.then_some(Self::NAV2.inflation_radius_m)) {
            Some(inflation_radius_m) => Some(InflationLayer {
                robot_radius_m: robot_radius_m.unwrap_or(0.0),
                inflation_radius_m,
                cost_scaling_factor,
            }),
            None => robot_radius_m.map(Self::inscribed),
        }
    }

    /// The cost of a cell `d` metres from the nearest occupied cell's centre.
    pub fn cost_at(&self, d: f64) -> u8 {
        if d == 0.0 {
            cost::LETHAL
        } else if d <= self.robot_radius_m {
            cost::INSCRIBED
        } else if d <= self.inflation_radius_m {
            self.graded(d)
        } else {
            cost::FREE
        }
    }

    /// Nav2's fall-off beyond the robot radius: `floor(252 exp(-k (d - radius)))`.
    fn graded(&self, d: f64) -> u8 {
        let fall = (-self.cost_scaling_factor * (d - self.robot_radius_m).max(0.0)).exp();
        (cost::MAX_GRADED as f64 * fall).floor() as u8
    }

    /// The layer's cost by squared cell distance, up to the last one within the inflation
    /// radius (the radii read as [`DistanceField::squared_cells_within`] reads them).
    fn table(&self, cell_m: f64, largest_d2: u64) -> Vec<u8> {
        let inscribed = squared_cells_within(self.robot_radius_m, cell_m) as u64;
        let reach = (squared_cells_within(self.inflation_radius_m.max(self.robot_radius_m), cell_m) as u64)
            .min(largest_d2);
        (0..=reach)
            .map(|d2| match d2 {
                0 => cost::LETHAL,
                d2 if d2 <= inscribed => cost::INSCRIBED,
                d2 => self.graded((d2 as f64).sqrt() * cell_m),
            })
            .collect()
    }
}

impl OccupancyGrid {
    /// Raises every cell to the inflation layer's cost from `field` (the maximum of the two, as
    /// Nav2's layers combine), and returns how many cells it raised.
    pub fn inflate(&mut self, field: &DistanceField, layer: &InflationLayer) -> usize {
        let spec = *self.spec();
        let largest = (spec.cols() as u64).pow(2) + (spec.rows() as u64).pow(2);
        let table = layer.table(spec.cell_m(), largest);
        let mut raised = 0;
        for (c, &d2) in self.costs.iter_mut().zip(field.squared()) {
            if let Some(&l) = table.get(d2 as usize)
                && l > *c
            {
                *c = l;
                raised += 1;
            }
        }
        if raised > 0 {
            self.revision += 1;
        }
        raised
    }

    /// Marks inscribed (253) every free or graded cell whose centre lies within `radius_m` of the
    /// centre of an occupied cell (distance <= radius, Nav2's inscribed rule), read off `field`.
    /// Unknown and unmapped cells stay as they are. Returns how many cells it marked.
    pub fn inflate_cells(&mut self, field: &DistanceField, radius_m: f64) -> usize {
        self.inflate(field, &InflationLayer::inscribed(radius_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, CellState, GridSpec};

    #[test]
    fn nav2s_formula_cell_by_cell() {
        let spec = GridSpec::with_size(30, 1, 0.05).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set(Cell::new(0, 0), CellState::Occupied);
        let layer =
            InflationLayer { robot_radius_m: 0.22, inflation_radius_m: 0.55, cost_scaling_factor: 3.0 };
        grid.inflate(&DistanceField::new(&grid), &layer);
        for col in 0..30 {
            let d = col as f64 * 0.05;
            let want = if col == 0 {
                254
            } else if d <= 0.22 {
                253
            } else if d <= 0.55 + 1e-9 {
                (252.0 * (-3.0 * (d - 0.22)).exp()).floor() as u8
            } else {
                0
            };
            assert_eq!(grid.cost(Cell::new(col, 0)), want, "column {col}, {d} m");
        }
    }

    #[test]
    fn unknown_cells_stay_unknown_and_graded_ones_keep_the_higher_cost() {
        let spec = GridSpec::with_size(4, 1, 0.1).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set(Cell::new(0, 0), CellState::Occupied);
        grid.set(Cell::new(1, 0), CellState::Unmapped);
        grid.set_cost(Cell::new(3, 0), 200);
        grid.inflate(
            &DistanceField::new(&grid),
            &InflationLayer { robot_radius_m: 0.1, ..InflationLayer::NAV2 },
        );
        assert_eq!(grid.costs(), &[254, 255, 186, 200]);
    }
}
