//! The support every test crate shares (included with `#[path]` by each `tests/*/main.rs`):
//! - [`recording`]: one loader per recording kind (course CSV, BROAD gzip CSV, the optional
//!   BNO055 readings beside the repository);
//! - [`quaternion`]: reference quaternion arithmetic in `f64`, the oracle side of simulations;
//! - [`tolerance`]: conversions to `f64` and the error measures tolerances are stated in;
//! - [`budget`]: the error budgets per scalar type, in one table.
// Each test crate uses part of the support.
#![allow(dead_code)]

pub mod budget;
pub mod quaternion;
pub mod recording;
pub mod tolerance;
