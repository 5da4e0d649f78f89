//! Benchmarks that are part of the product (`gridnav bench ...`): measured side by side in one
//! process, reported as ratios, never asserted in tests.
//!
//! - [`movingai`]: A* and JPS against the published optimal lengths and the `pathfinding` crate;
//! - [`online`]: replanning from scratch against D* Lite, in lockstep on the same steps;
//! - [`ros`]: ROS maps loaded, given their robot-radius zone, and planned against the peer;
//! - [`costmap`]: binary planning against costmap planning on the same queries;
//! - [`warthog`]: A* and JPS against warthog's C++ A* and jps2+, programs the user builds.

pub mod costmap;
pub mod movingai;
pub mod online;
pub mod ros;
pub mod warthog;

/// `n` start/goal pairs drawn (seeded) from the cells of `grid` no planner blocks.
pub fn random_free_pairs(
    grid: &crate::grid::OccupancyGrid,
    n: usize,
    seed: u64,
) -> Vec<(crate::grid::Cell, crate::grid::Cell)> {
    use rand::{Rng, SeedableRng};
    let spec = *grid.spec();
    let free: Vec<usize> = (0..spec.len()).filter(|&i| !grid.is_obstacle_at(i)).collect();
    if free.is_empty() {
        return Vec::new();
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut pick = || spec.cell(free[rng.random_range(0..free.len())]);
    (0..n).map(|_| (pick(), pick())).collect()
}
