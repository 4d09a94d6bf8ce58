//! Tests of `attitude::filter`, the course's complementary filter: the course reference run, its behaviour, and its properties in every scalar type.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod behaviour;
mod course;
mod properties;
