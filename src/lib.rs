//! gridnav plans and drives paths for a differential-drive robot on occupancy grids.
//!
//! The pipeline, one module per stage:
//!
//! - [`world`]: landmarks, bounds and named cases, from the built-in study (UTIAS MRCLAM ds1,
//!   Leung et al. 2011), TOML scenarios, MRCLAM landmark files or Moving AI maps;
//! - [`grid`]: the occupancy grid, cells and metres, obstacle inflation (square or disc);
//! - [`plan`]: cost models, heuristics and planners:
//!   - A* (Hart, Nilsson & Raphael, 1968) on integer costs with a radix-heap open list;
//!   - Jump Point Search (Harabor & Grastien, AAAI 2011) for octile grids without corner cutting;
//!   - online planning that senses as it goes: replanning from scratch, and D* Lite (Koenig &
//!     Likhachev, AAAI 2002) ([`plan::online`]);
//! - [`control`]: the unicycle motion model and the study's acceleration-limited P-controller;
//! - [`sim`]: drives (follow a path, or plan while driving) with seeded noise, and batches;
//! - [`eval`]: Monte Carlo experiments with confidence intervals, resumable and sharded;
//! - [`figure`]: figures as layers, written as SVG and rendered to PNG;
//! - [`report`]: the whole study as figures, tables and an HTML page;
//! - [`bench`](mod@bench): the benchmarks behind `gridnav bench`.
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

pub mod bench;
pub mod control;
pub mod error;
pub mod eval;
pub mod figure;
pub mod geometry;
pub mod grid;
pub mod output;
pub mod plan;
pub mod report;
pub mod sim;
pub mod world;
