//! Benchmarks that are part of the product (`gridnav bench ...`): measured side by side in one
//! process, reported as ratios, never asserted in tests.
//!
//! - [`online`]: replanning from scratch against D* Lite, in lockstep on the same steps.

pub mod online;
