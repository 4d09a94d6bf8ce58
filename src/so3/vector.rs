//! Skew-symmetric matrices and vector helpers that need no `RealField`.

use super::{Matrix3, Vector3};
use crate::{Error, Real};

/// The cross-product matrix `[r×] = [0 −r3 r2; r3 0 −r1; −r2 r1 0]`, so `[r×] v = r × v`.
///
/// ```
/// use attitude::so3::{skew, Vector3};
/// let r = Vector3::new(1.0, 2.0, 3.0);
/// let v = Vector3::new(-1.0, 0.5, 2.0);
/// assert_eq!(skew(&r) * v, r.cross(&v));
/// ```
#[inline]
pub fn skew<T: Real>(r: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -r.z, r.y, r.z, z, -r.x, -r.y, r.x, z)
}

/// The vector of the skew-symmetric part of `m`: `vex(m) = ((m32 − m23)/2, (m13 − m31)/2,
/// (m21 − m12)/2)`, so `vex(skew(r)) = r`.
#[inline]
pub fn vex<T: Real>(m: &Matrix3<T>) -> Vector3<T> {
    let h = T::HALF;
    Vector3::new(
        (m[(2, 1)] - m[(1, 2)]) * h,
        (m[(0, 2)] - m[(2, 0)]) * h,
        (m[(1, 0)] - m[(0, 1)]) * h,
    )
}

/// Euclidean norm without intermediate overflow or underflow ([`Real::hypot3`]).
#[inline]
pub fn norm<T: Real>(v: &Vector3<T>) -> T {
    T::hypot3(v.x, v.y, v.z)
}

/// Are all components valid (finite floats, unsaturated fixed point)?
#[inline]
pub fn is_valid_vector<T: Real>(v: &Vector3<T>) -> bool {
    v.x.is_valid() && v.y.is_valid() && v.z.is_valid()
}

/// Are all elements valid (finite floats, unsaturated fixed point)?
#[inline]
pub fn is_valid_matrix<T: Real>(m: &Matrix3<T>) -> bool {
    m.iter().all(|e| e.is_valid())
}

/// The unit vector along `v`.
///
/// # Errors
/// [`Error::NonFinite`] for a non-finite (or saturated) component, [`Error::ZeroVector`] when the
/// length is zero or so small that its reciprocal is not representable.
///
/// ```
/// use attitude::so3::{normalize, Vector3};
/// use attitude::Error;
/// assert_eq!(normalize(&Vector3::new(0.0, 3.0, 4.0)), Ok(Vector3::new(0.0, 0.6, 0.8)));
/// assert_eq!(normalize(&Vector3::new(0.0f32, 0.0, 0.0)), Err(Error::ZeroVector));
/// ```
pub fn normalize<T: Real>(v: &Vector3<T>) -> Result<Vector3<T>, Error> {
    if !is_valid_vector(v) {
        return Err(Error::NonFinite);
    }
    let mut v = *v;
    let mut n = norm(&v);
    if !(n > T::zero()) || !n.is_valid() {
        return Err(Error::ZeroVector);
    }
    if n < T::HALF {
        // A short vector is first divided by its largest component: in fixed point its norm,
        // rounded to ½ LSB *absolute*, would otherwise carry a large relative error into the
        // result (a vector of a few LSB came out 6% short of unit length in I32F32, found by
        // tests/filter/properties.rs). Vectors of length ≥ ½ (the usual sensor units) skip this.
        let m = v.x.abs().max(v.y.abs()).max(v.z.abs());
        v = Vector3::new(v.x / m, v.y / m, v.z / m);
        n = norm(&v);
    }
    let u = Vector3::new(v.x / n, v.y / n, v.z / n);
    if !is_valid_vector(&u) {
        return Err(Error::ZeroVector);
    }
    Ok(u)
}

/// `C + A·B` with each element formed by [`Real::dot3_add`] (one rounding per element in fixed
/// point).
pub fn mat_mul_add<T: Real>(c: &Matrix3<T>, a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    Matrix3::from_fn(|i, j| {
        T::dot3_add(
            c[(i, j)],
            [a[(i, 0)], a[(i, 1)], a[(i, 2)]],
            [b[(0, j)], b[(1, j)], b[(2, j)]],
        )
    })
}

/// `A·B` with each element formed by [`Real::dot3_add`] (one rounding per element in fixed
/// point).
pub fn mat_mul<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    mat_mul_add(&Matrix3::zeros(), a, b)
}
