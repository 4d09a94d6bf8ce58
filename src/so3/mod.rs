//! Pure rotation math on direction-cosine matrices, generic over [`Real`](crate::Real).
//!
//! Convention (fixed for the whole crate): the DCM `R` maps the inertial NED frame to the body FRD
//! frame, `v_b = R v_n`; its kinematics are `Ṙ = −[ω×] R` with `ω` the body rate in rad/s, and
//! `[r×] = [0 −r3 r2; r3 0 −r1; −r2 r1 0]`, so `[r×] v = r × v`.
//!
//! * [`skew`] / [`vex`], vector helpers ([`normalize`], [`norm`]).
//! * [`rexp`]: the exact exponential increment `expm(−[ω×]Δt)` in the half-angle form, and
//!   [`forward_step`], the first-order step.
//! * [`Euler`] (yaw-pitch-roll 3-2-1) and [`Quaternion`] (Hamilton, scalar first, body → NED).
//! * metrics: [`orthonormality_error`], [`determinant`], [`rotation_angle_between`].
//! * renormalisation: [`renormalize_premerlani`] and the exact projection [`orthogonalize`].

mod euler;
mod metrics;
mod quaternion;
mod renorm;
mod rexp;
mod vector;

pub use euler::{c1, c2, c3, wrap_angle, Euler};
pub use metrics::{determinant, frobenius_norm, orthonormality_error, rotation_angle_between};
pub use quaternion::Quaternion;
pub use renorm::{orthogonalize, renormalize_premerlani};
pub(crate) use rexp::sinc_cos_series;
pub use rexp::{exponential_step, forward_step, rexp, rexp_coefficients, rexp_delta};
pub use vector::{
    is_valid_matrix, is_valid_vector, mat_mul, mat_mul_add, norm, normalize, skew, vex,
};

/// 3×3 matrix of the crate's scalar (re-export of nalgebra's type).
pub type Matrix3<T> = nalgebra::Matrix3<T>;
/// 3-vector of the crate's scalar (re-export of nalgebra's type).
pub type Vector3<T> = nalgebra::Vector3<T>;
