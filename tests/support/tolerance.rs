//! Conversions to `f64` and the error measures the tolerances are stated in.

use attitude::so3::{Matrix3, Vector3};
use attitude::Real;

/// A vector of the library's type from `f64` values (rounded by `T::from_f64`).
pub fn vec3<T: Real>(v: [f64; 3]) -> Vector3<T> {
    Vector3::new(T::from_f64(v[0]), T::from_f64(v[1]), T::from_f64(v[2]))
}

/// A vector in `f64` (exact for every type: each is a subset of `f64`'s values, or I16F48's
/// 48 fraction bits and 15 integer bits fit `f64`'s 53).
pub fn vector_f64<T: Real>(v: &Vector3<T>) -> Vector3<f64> {
    v.map(|x| x.to_f64())
}

/// A matrix in `f64` (exact, as [`vector_f64`]).
pub fn matrix_f64<T: Real>(m: &Matrix3<T>) -> Matrix3<f64> {
    m.map(|x| x.to_f64())
}

/// `‖MᵀM − I‖_F` in `f64`.
pub fn orthonormality_f64(m: &Matrix3<f64>) -> f64 {
    (m.transpose() * m - Matrix3::identity())
        .iter()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt()
}

/// `wrap(d) = mod(d + 180, 360) − 180` in degrees.
pub fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// Mean and sample standard deviation (N − 1).
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

/// An error in units of the type's ε (one LSB for fixed point).
pub fn in_epsilons<T: Real>(error: f64) -> f64 {
    error / T::EPSILON_F64
}
