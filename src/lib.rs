#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0)` is deliberate throughout: it is true for NaN, which is what input checks need.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
//! crate docs placeholder

pub mod calibration;
pub mod error;
pub mod integrate;
pub mod scalar;
pub mod so3;
pub mod wahba;

pub use error::Error;
pub use scalar::Real;
