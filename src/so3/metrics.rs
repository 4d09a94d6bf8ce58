//! Orthonormality and distance metrics for DCMs.

use super::Matrix3;
use crate::Real;

/// Frobenius norm `sqrt(Σ m_ij²)`, scaled by the largest element first so that tiny elements do
/// not underflow (fixed point) and large ones do not overflow.
pub fn frobenius_norm<T: Real>(m: &Matrix3<T>) -> T {
    let mut big = T::zero();
    for e in m.iter() {
        big = big.max(e.abs());
    }
    if big == T::zero() {
        return big;
    }
    let mut s = T::zero();
    for e in m.iter() {
        let q = *e / big;
        s += q * q;
    }
    big * s.sqrt()
}

/// `‖RᵀR − I‖_F`: zero for a rotation, `√2((1 + θ²)^N − 1)` after N forward steps of angle θ.
pub fn orthonormality_error<T: Real>(r: &Matrix3<T>) -> T {
    frobenius_norm(&(r.transpose() * r - Matrix3::identity()))
}

/// `det R` (rule of Sarrus).
pub fn determinant<T: Real>(r: &Matrix3<T>) -> T {
    r[(0, 0)] * (r[(1, 1)] * r[(2, 2)] - r[(1, 2)] * r[(2, 1)])
        - r[(0, 1)] * (r[(1, 0)] * r[(2, 2)] - r[(1, 2)] * r[(2, 0)])
        + r[(0, 2)] * (r[(1, 0)] * r[(2, 1)] - r[(1, 1)] * r[(2, 0)])
}

/// The rotation angle of `R1ᵀ R2` in [0, π], as `atan2(2|vex(A)|, tr A − 1)` with
/// `A = R1ᵀR2`: well conditioned for small and large angles, and clamped by construction (no
/// `acos` of a value that rounding pushes past 1).
///
/// Both arguments of `atan2` are kept doubled (no `×½`): in fixed point, halving rounds ties
/// upwards, which is not symmetric under negation, so `vex(Aᵀ) = −vex(A)` would only hold to
/// 1 LSB. Without it the result is symmetric bit for bit, `angle(R1, R2) = angle(R2, R1)`.
pub fn rotation_angle_between<T: Real>(r1: &Matrix3<T>, r2: &Matrix3<T>) -> T {
    let a = r1.transpose() * r2;
    let s = T::hypot3(
        a[(2, 1)] - a[(1, 2)],
        a[(0, 2)] - a[(2, 0)],
        a[(1, 0)] - a[(0, 1)],
    );
    let c = a[(0, 0)] + a[(1, 1)] + a[(2, 2)] - T::one();
    s.atan2(c)
}
