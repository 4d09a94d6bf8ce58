//! Unit quaternions: Hamilton convention, scalar first `[w, x, y, z]`.
//!
//! A quaternion `q` here rotates body vectors into NED, `v_n = q v_b q*`, so it corresponds to
//! `Rᵀ` (the transpose of the crate's NED → body DCM). Conversions return `w ≥ 0`.

use super::{is_valid_matrix, Matrix3, Vector3};
use crate::{Error, Real};

/// A quaternion `w + x i + y j + z k` (Hamilton, scalar first).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Quaternion<T> {
    /// Scalar part.
    pub w: T,
    /// `i` component.
    pub x: T,
    /// `j` component.
    pub y: T,
    /// `k` component.
    pub z: T,
}

impl<T: Real> Quaternion<T> {
    /// `w + x i + y j + z k`.
    pub fn new(w: T, x: T, y: T, z: T) -> Self {
        Quaternion { w, x, y, z }
    }

    /// The identity rotation `[1, 0, 0, 0]`.
    pub fn identity() -> Self {
        Quaternion::new(T::one(), T::zero(), T::zero(), T::zero())
    }

    /// Components as an array `[w, x, y, z]`.
    pub fn to_array(&self) -> [T; 4] {
        [self.w, self.x, self.y, self.z]
    }

    /// Hamilton product `self ⊗ rhs`.
    pub fn mul(&self, r: &Self) -> Self {
        let (a, b) = (self, r);
        Quaternion {
            w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        }
    }

    /// The conjugate `[w, −x, −y, −z]` (the inverse rotation for a unit quaternion).
    pub fn conjugate(&self) -> Self {
        Quaternion::new(self.w, -self.x, -self.y, -self.z)
    }

    /// Euclidean norm, without intermediate overflow or underflow.
    pub fn norm(&self) -> T {
        T::hypot3(self.w, self.x, self.y).hypot(self.z)
    }

    /// The unit quaternion of the same direction, with `w ≥ 0`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for invalid components, [`Error::ZeroVector`] for a zero quaternion.
    pub fn normalized(&self) -> Result<Self, Error> {
        let a = self.to_array();
        if a.iter().any(|c| !c.is_valid()) {
            return Err(Error::NonFinite);
        }
        // Divide by the largest magnitude first: in fixed point a small quaternion's norm,
        // rounded to ½ LSB absolute, would otherwise carry a large *relative* error into the
        // result (measured 128 LSB off unit norm for a norm of ~0.004 in I4F28).
        let m = a.iter().fold(T::zero(), |m, c| m.max(c.abs()));
        if !(m > T::zero()) {
            return Err(Error::ZeroVector);
        }
        let s = Quaternion::new(self.w / m, self.x / m, self.y / m, self.z / m);
        let n = s.norm();
        if !(n > T::zero()) {
            return Err(Error::ZeroVector);
        }
        let n = if self.w < T::zero() { -n } else { n };
        Ok(Quaternion::new(s.w / n, s.x / n, s.y / n, s.z / n))
    }

    /// Rotates a vector, `q v q*` (body → NED for this crate's quaternions).
    pub fn rotate(&self, v: &Vector3<T>) -> Vector3<T> {
        self.to_rotation_body_to_ned() * v
    }

    /// The body → NED rotation matrix of `q`, i.e. `Rᵀ`.
    pub fn to_rotation_body_to_ned(&self) -> Matrix3<T> {
        let (w, x, y, z) = (self.w, self.x, self.y, self.z);
        let one = T::one();
        let two = T::TWO;
        Matrix3::new(
            one - two * (y * y + z * z),
            two * (x * y - w * z),
            two * (x * z + w * y),
            two * (x * y + w * z),
            one - two * (x * x + z * z),
            two * (y * z - w * x),
            two * (x * z - w * y),
            two * (y * z + w * x),
            one - two * (x * x + y * y),
        )
    }

    /// The crate's DCM `R` (NED → body) of this quaternion: the transpose of its rotation matrix.
    pub fn to_dcm(&self) -> Matrix3<T> {
        self.to_rotation_body_to_ned().transpose()
    }

    /// The quaternion of a DCM `R` (NED → body), by Shepperd's method: the largest of
    /// `1 + tr`, `1 + 2M11 − tr`, … selects the component computed by a square root, so no
    /// division by a small number occurs. Returns a unit quaternion with `w ≥ 0`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for invalid elements; [`Error::ZeroVector`] if `R` is so far from a
    /// rotation that the result has no direction.
    ///
    /// ```
    /// use attitude::so3::{c3, Quaternion};
    /// let q = Quaternion::from_dcm(&c3(0.5f64)).unwrap();
    /// // yaw 0.5 rad: rotation about down by +0.5 rad, body → NED
    /// assert!((q.w - 0.25f64.cos()).abs() < 1e-15 && (q.z - 0.25f64.sin()).abs() < 1e-15);
    /// ```
    pub fn from_dcm(r: &Matrix3<T>) -> Result<Self, Error> {
        if !is_valid_matrix(r) {
            return Err(Error::NonFinite);
        }
        let m = r.transpose(); // body → NED
        let (m11, m22, m33) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
        let tr = m11 + m22 + m33;
        let one = T::one();
        let quarter = T::HALF * T::HALF;
        let q = if tr >= m11 && tr >= m22 && tr >= m33 {
            let w = (one + tr).sqrt() * T::HALF;
            let k = quarter / w;
            Quaternion::new(
                w,
                (m[(2, 1)] - m[(1, 2)]) * k,
                (m[(0, 2)] - m[(2, 0)]) * k,
                (m[(1, 0)] - m[(0, 1)]) * k,
            )
        } else if m11 >= m22 && m11 >= m33 {
            let x = (one + m11 + m11 - tr).sqrt() * T::HALF;
            let k = quarter / x;
            Quaternion::new(
                (m[(2, 1)] - m[(1, 2)]) * k,
                x,
                (m[(0, 1)] + m[(1, 0)]) * k,
                (m[(0, 2)] + m[(2, 0)]) * k,
            )
        } else if m22 >= m33 {
            let y = (one + m22 + m22 - tr).sqrt() * T::HALF;
            let k = quarter / y;
            Quaternion::new(
                (m[(0, 2)] - m[(2, 0)]) * k,
                (m[(0, 1)] + m[(1, 0)]) * k,
                y,
                (m[(1, 2)] + m[(2, 1)]) * k,
            )
        } else {
            let z = (one + m33 + m33 - tr).sqrt() * T::HALF;
            let k = quarter / z;
            Quaternion::new(
                (m[(1, 0)] - m[(0, 1)]) * k,
                (m[(0, 2)] + m[(2, 0)]) * k,
                (m[(1, 2)] + m[(2, 1)]) * k,
                z,
            )
        };
        q.normalized()
    }
}
