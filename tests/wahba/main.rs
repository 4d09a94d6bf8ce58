//! Tests of `attitude::wahba`: the optimal solvers and TRIAD.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod solvers;
mod triad;
