//! The `attitude` command's logic, as a library so that its tests can call it.
//!
//! * [`recording`]: the one reader of recordings (CSV and `.csv.gz`, BROAD and course layouts),
//!   estimate files and calibration readings;
//! * [`estimators`]: every call into the library's estimators;
//! * [`replay`], [`calibrate`], [`eval`], [`study`]: the subcommands;
//! * [`plot`] (SVG line charts) and [`json`] (the JSON layout).

pub mod calibrate;
pub mod estimators;
pub mod eval;
pub mod json;
pub mod plot;
pub mod recording;
pub mod replay;
pub mod study;
