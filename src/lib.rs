//! gridnav plans and drives paths for a differential-drive robot on occupancy grids.
//!
//! The pipeline, one module per stage:
//!
//! - [`world`]: landmarks, terrain, bounds and named cases, from the built-in study (UTIAS
//!   MRCLAM ds1, Leung et al. 2011), TOML scenarios, MRCLAM landmark files, Moving AI maps or
//!   ROS map_server maps (read and saved as Nav2 does);
//! - [`grid`]: the grid of cell costs on Nav2's scale, cells and metres (a yaw too), landmark
//!   inflation (square or disc), the exact distance field (Felzenszwalb & Huttenlocher 2012) and
//!   Nav2's inflation layer;
//! - [`plan`]: cost models (unit, octile, costmap), heuristics and planners:
//!   - A* (Hart, Nilsson & Raphael, 1968) on integer costs with a bucket-ring open list;
//!   - Jump Point Search (Harabor & Grastien, AAAI 2011) for octile grids without corner cutting;
//!   - online planning that senses as it goes: replanning from scratch, and D* Lite (Koenig &
//!     Likhachev, AAAI 2002) ([`plan::online`]);
//!   - the way out of the robot-radius zone ([`plan::escape()`]) and line-of-sight thinning
//!     ([`plan::smooth`]);
//! - [`control`]: the unicycle motion model, the study's acceleration-limited P-controller and
//!   regulated pure pursuit (Macenski et al. 2023);
//! - [`estimate`]: the pose from odometry and sightings of landmarks (dead reckoning, an EKF);
//! - [`sim`]: drives (follow a path, or plan while driving) with seeded noise, and batches;
//! - [`eval`]: Monte Carlo experiments with confidence intervals, resumable and sharded;
//! - [`figure`]: figures as layers, written as SVG and rendered to PNG;
//! - [`report`]: the whole study as figures, tables and an HTML page;
//! - `bench` (feature `bench`, on by default): the benchmarks behind `gridnav bench`.
//!
//! ```
//! use gridnav::plan::{AStar, CostModel, Heuristic, Planner};
//! let world = gridnav::world::builtin();
//! let case = world.case("A1").unwrap();
//! let problem = case.problem(&world)?;
//! let mut astar = AStar::new(CostModel::default(), Heuristic::Study);
//! let plan = astar.plan(&problem.grid, problem.start, problem.goal)?;
//! assert_eq!(plan.cells.first(), Some(&problem.start));
//! assert_eq!(plan.cells.last(), Some(&problem.goal));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#[cfg(feature = "bench")]
pub mod bench;
pub mod control;
pub mod error;
pub mod estimate;
pub mod eval;
pub mod figure;
pub mod geometry;
pub mod grid;
pub mod output;
pub mod plan;
pub mod report;
pub mod sim;
pub mod world;
