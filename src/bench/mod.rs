//! Benchmarks that are part of the product (`gridnav bench ...`): measured side by side in one
//! process, reported as ratios, never asserted in tests.
//!
//! - [`movingai`]: A* and JPS against the published optimal lengths and the `pathfinding` crate;
//! - [`online`]: replanning from scratch against D* Lite, in lockstep on the same steps;
//! - [`ros`]: ROS maps loaded, given their robot-radius zone, and planned against the peer;
//! - [`costmap`]: binary planning against costmap planning on the same queries.

pub mod costmap;
pub mod movingai;
pub mod online;
pub mod ros;
