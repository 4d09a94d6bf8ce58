//! Tests of `attitude::broad`, the BROAD metric, against closed forms.
//!
//! One test crate per library module; the shared loaders, reference arithmetic and the ε budgets
//! are in `tests/support`.

#[path = "../support/mod.rs"]
mod support;

mod metric;
