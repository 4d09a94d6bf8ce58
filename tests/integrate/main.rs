//! Tests of `attitude::integrate`: the open-loop integrators against the course outputs and closed forms, and their drift bounds.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod course_openloop;
mod drift;
