//! Tests of `attitude::scalar`: the fixed-point kernels against exact oracles, their accuracy over each format's range, the wide arithmetic and fixed-point regressions.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod accuracy;
mod oracles;
mod properties;
mod regression;
mod wide;
