//! Deterministic simulated sensor data (seeded, `no_std`, no allocation), so tests and the study
//! tool have data without files.
//!
//! * [`Rng`]: a small PRNG (xoshiro256++ seeded by SplitMix64) with uniform and Gaussian draws.
//! * [`CourseTrajectory`]: the course lab's trajectory generator (50 Hz, out-and-back 180°
//!   manoeuvres about six axes, gyro counts, noisy unit accelerometer and magnetometer vectors).
//!
//! The simulation runs in `f64`; convert the samples to the scalar under study at the point of
//! use, as a sensor driver would.

mod rng;
mod trajectory;

pub use rng::Rng;
pub use trajectory::{CourseSample, CourseTrajectory, COURSE_GYRO_COUNTS_PER_DPS, COURSE_HE_NT};
