#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
//! crate docs placeholder

pub mod error;
pub mod integrate;
pub mod scalar;
pub mod so3;

pub use error::Error;
pub use scalar::Real;
