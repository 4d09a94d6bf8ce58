//! Tests of `attitude::calibration`: the ellipsoid fit and the misalignment solvers.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod ellipsoid;
mod misalignment;
