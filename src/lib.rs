#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0)` is deliberate throughout: it is true for NaN, which is what input checks need.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
//! # attitude
//!
//! IMU attitude estimation (an AHRS) generic over its scalar type — `f64`, `f32` and fixed
//! point — with numerics that are measured and bounded for every type.
//!
//! ## Quick example: `Ahrs`
//! The estimator for real IMUs ([`ahrs::Ahrs`]): samples in, Euler angles out.
//! ```
//! use attitude::ahrs::{Ahrs, AhrsConfig};
//!
//! let mut ahrs = Ahrs::<f32>::new(&AhrsConfig::default()).unwrap();
//! // level, at rest, facing magnetic north: gyroscope rad/s, accelerometer m/s² (specific
//! // force), magnetometer any unit, dt s
//! let (gyr, acc, mag) = ([0.0; 3], [0.0, 0.0, -9.81], [20.0, 0.0, 40.0]);
//! for _ in 0..500 {
//!     ahrs.update(gyr, acc, Some(mag), 0.01).unwrap(); // None: no magnetometer (6D)
//! }
//! let e = ahrs.euler(); // yaw, pitch, roll (rad) of the body (FRD; see AhrsConfig::mounting)
//! assert!(e.yaw.abs() < 1e-5 && e.pitch.abs() < 1e-5 && e.roll.abs() < 1e-5);
//! ```
//! Both estimators implement [`Estimator`] (one input type, quaternion / DCM / Euler outputs,
//! [`Estimator::update_batch`], and [`Estimator::update_batch_into`] for the bias and status
//! of each sample too); [`Estimator::sample_from_f64`] converts readings in the user's
//! units into the scalar type (fixed point carries the accelerometer in g).
//!
//! ## Conventions
//! * Frames: inertial **NED** (x north, y east, z down); body **FRD** (x nose, y right, z down).
//! * The DCM `R` maps inertial to body, `v_b = R v_n`; kinematics `Ṙ = −[ω×] R`, `ω` the body
//!   rate in rad/s; `[r×] v = r × v`.
//! * Integrators: forward `R⁺ = R⁻ − [ω×]R⁻Δt`; exponential `R⁺ = Rexp(ω, Δt) R⁻`,
//!   `Rexp = expm(−[ω×]Δt)` in the half-angle form with per-type Taylor thresholds.
//! * Euler angles 3-2-1: `R = C1(φ) C2(θ) C3(ψ)`; pitch by `atan2(−R13, hypot(R11, R12))`; at
//!   gimbal lock yaw is set to 0 ([`so3::Euler::from_dcm`]).
//! * Quaternions: Hamilton, scalar first, `v_n = q v_b q*` (so `q` corresponds to `Rᵀ`), `w ≥ 0`.
//! * Units: rad, rad/s, s. Accelerometer and magnetometer readings are directions (any unit).
//!
//! ## Scalar types
//! [`Real`] is implemented for `f64`, `f32` (both through `libm`, so host and microcontroller
//! compute the same bits) and for saturating fixed point [`scalar::Fx32`] / [`scalar::Fx64`]
//! (aliases [`scalar::I8F24`], [`scalar::I16F16`], [`scalar::I4F28`], [`scalar::I16F48`],
//! [`scalar::I32F32`]) with an integer CORDIC and square root accurate to ≤ 0.53 LSB.
//!
//! ## The DCM propagator
//! ```
//! use attitude::integrate::{Exponential, Propagator, RenormPolicy};
//! use attitude::scalar::I8F24;
//! use attitude::so3::{Euler, Matrix3, Vector3};
//! use attitude::Real;
//!
//! // 10 °/s of yaw for 10 s at 50 Hz, in Q8.24 fixed point
//! let w = Vector3::new(0.0, 0.0, 10f64.to_radians()).map(I8F24::from_f64);
//! let mut p = Propagator::new(Matrix3::identity(), Exponential, RenormPolicy::never());
//! for _ in 0..500 {
//!     p.step(&w, I8F24::from_f64(0.02)).unwrap();
//! }
//! let yaw = Euler::from_dcm(p.dcm()).unwrap().yaw.to_f64().to_degrees();
//! assert!((yaw - 100.0).abs() < 1e-3);
//! ```
//!
//! ## Features
//! * `mint`: conversions to and from the `mint` interop types (the public `nalgebra` is 0.35;
//!   a user on another version converts through `mint`).
//! * `serde`: `Serialize`/`Deserialize` for the configurations, [`Sample`], [`Status`] and
//!   [`BatchCounts`].
//! * `std`: kept for compatibility; [`Error`] implements `core::error::Error` without it.
//!
//! The library is `#![no_std]` and has no `unsafe`; MSRV Rust 1.93.

pub mod ahrs;
pub mod broad;
pub mod calibration;
pub mod error;
pub mod estimator;
pub mod filter;
pub mod integrate;
#[cfg(feature = "mint")]
pub mod interop;
pub mod precision;
pub mod report;
pub mod scalar;
pub mod sim;
pub mod so3;
pub mod wahba;

pub use error::Error;
pub use estimator::{BatchCounts, BatchOutput, Estimator, Sample, Status};
pub use scalar::Real;
