//! The goal's cost floor: the least graded cost any path pays on its way into the goal, added to
//! A*'s estimate under the costmap model.
//!
//! A move changes a cell's Chebyshev distance to the goal by at most one, so a path from a cell
//! `r` rings out enters at least one cell of each ring `r - 1, ..., 0` (ring 0 is the goal), and
//! pays at least the cheapest cell of each. Under the costmap model a move into a cell of cost
//! `c` costs its length plus `c` times the per-cost ticks of its direction, a diagonal's larger
//! than a straight move's; so `floor(r) = per_cost_straight * sum of the rings' cheapest costs`
//! never overestimates the graded part of the cost still to go, while the heuristic, which
//! knows lengths only, bounds the rest. The sum stays consistent: a move one ring inward lowers
//! the floor by that ring's cheapest cost, at most the cost of the cell it enters. Where the goal
//! stands in an inflation zone every ring near it is graded, and the octile estimate alone had
//! charged nothing for them (`gridnav bench costmap` on depot: 16 % fewer expansions, the same
//! plans).

use crate::grid::{Cell, OccupancyGrid};

/// The floor ([`at`](Self::at)) for the rings up to a reach; farther rings get the reach's (a lower
/// bound still, and consistent, the floor no longer growing).
#[derive(Debug, Clone, Default)]
pub struct GoalFloor {
    /// `sums[r]`: the floor of a cell `r` rings out, in ticks; never empty once built.
    sums: Vec<u64>,
    /// Each ring's cheapest cell cost (obstacles included, as 253 and above).
    cheapest: Vec<u8>,
}

impl GoalFloor {
    pub fn new() -> Self {
        Self::default()
    }

    /// The floor around `goal` for cells up to `reach` rings out, each unit of cell cost worth
    /// `per_cost` ticks: a pass over the cells of the square `reach - 1` around the goal, a row
    /// at a time.
    pub fn build(&mut self, grid: &OccupancyGrid, goal: Cell, reach: u32, per_cost: u64) {
        let spec = grid.spec();
        let (cols, rows) = (spec.cols() as usize, spec.rows() as usize);
        let (gx, gy) = (goal.col as usize, goal.row as usize);
        // Rings 0..reach - 1 are the ones a cell `reach` rings out must cross.
        let inner = (reach as usize).saturating_sub(1);
        self.cheapest.clear();
        self.cheapest.resize(reach as usize, u8::MAX);
        let costs = grid.costs();
        if reach > 0 {
            for y in gy.saturating_sub(inner)..=(gy + inner).min(rows - 1) {
                let dy = y.abs_diff(gy);
                let row = &costs[y * cols..][..cols];
                // The cells with |dx| <= dy are all of ring dy; those beyond, ring |dx|.
                let (lo, hi) = (gx.saturating_sub(dy), (gx + dy).min(cols - 1));
                let middle = row[lo..=hi].iter().copied().min().unwrap_or(u8::MAX);
                self.cheapest[dy] = self.cheapest[dy].min(middle);
                let outer = &mut self.cheapest[dy + 1..];
                let right = &row[(hi + 1).min(cols)..(gx + inner + 1).min(cols)];
                outer.iter_mut().zip(right).for_each(|(m, &c)| *m = (*m).min(c));
                let left = &row[gx.saturating_sub(inner)..lo];
                outer.iter_mut().zip(left.iter().rev()).for_each(|(m, &c)| *m = (*m).min(c));
            }
        }
        self.sums.clear();
        self.sums.push(0);
        let mut sum = 0u64;
        for &c in &self.cheapest {
            // A ring with no cell to enter is crossed by no path: it adds nothing.
            let c = if crate::grid::cost::is_obstacle(c) { 0 } else { c as u64 };
            sum = sum.saturating_add(c.saturating_mul(per_cost));
            self.sums.push(sum);
        }
    }

    /// The floor of a cell `ring` rings out from the goal.
    #[inline(always)]
    pub fn at(&self, ring: u32) -> u64 {
        let last = self.sums.len() - 1;
        self.sums[(ring as usize).min(last)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;

    /// The floor by its definition: each ring's cheapest enterable cell, summed inward.
    fn by_definition(grid: &OccupancyGrid, goal: Cell, reach: u32, per: u64) -> Vec<u64> {
        let mut cheapest = vec![None::<u8>; reach as usize];
        for (c, _) in grid.iter() {
            let r = c.chebyshev(goal) as usize;
            let cost = grid.cost(c);
            if r < reach as usize && !crate::grid::cost::is_obstacle(cost) {
                cheapest[r] = Some(cheapest[r].map_or(cost, |m| m.min(cost)));
            }
        }
        std::iter::once(0)
            .chain(cheapest.iter().scan(0, |s, m| {
                *s += m.unwrap_or(0) as u64 * per;
                Some(*s)
            }))
            .collect()
    }

    #[test]
    fn sums_each_rings_cheapest_cell_at_every_goal_and_reach() {
        let spec = GridSpec::with_size(13, 9, 0.1).unwrap();
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let kinds = [0, 0, 40, 120, 252, 253, 254, 7];
        let costs: Vec<u8> = (0..spec.len()).map(|_| kinds[rng.random_range(0..kinds.len())]).collect();
        let grid = OccupancyGrid::from_costs(spec, costs).unwrap();
        let mut floor = GoalFloor::new();
        for goal in grid.iter().map(|(c, _)| c) {
            for reach in 0..15 {
                floor.build(&grid, goal, reach, 3);
                let want = by_definition(&grid, goal, reach, 3);
                for r in 0..20u32 {
                    assert_eq!(floor.at(r), want[(r as usize).min(want.len() - 1)], "{goal:?} {reach} {r}");
                }
            }
        }
    }
}
