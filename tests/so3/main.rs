//! Tests of `attitude::so3`: the rotation kernels' properties in every scalar type.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod properties;
