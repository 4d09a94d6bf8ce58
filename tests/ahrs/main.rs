//! Tests of `attitude::ahrs`: the estimator on synthetic motion and on BROAD, its batch path, and its magnetometer and gyroscope calibrations.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod batch;
mod broad;
mod gyro_calibration;
mod mag_calibration;
mod synthetic;
