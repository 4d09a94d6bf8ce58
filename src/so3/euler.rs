//! Yaw-pitch-roll (3-2-1) Euler angles: `R = C1(φ) C2(θ) C3(ψ)`.

use super::{is_valid_matrix, Matrix3};
use crate::{Error, Real};

/// Elementary rotation about x: `C1(φ) = [1 0 0; 0 c s; 0 −s c]`.
pub fn c1<T: Real>(phi: T) -> Matrix3<T> {
    let (s, c) = phi.sin_cos();
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(o, z, z, z, c, s, z, -s, c)
}

/// Elementary rotation about y: `C2(θ) = [c 0 −s; 0 1 0; s 0 c]`.
pub fn c2<T: Real>(theta: T) -> Matrix3<T> {
    let (s, c) = theta.sin_cos();
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(c, z, -s, z, o, z, s, z, c)
}

/// Elementary rotation about z: `C3(ψ) = [c s 0; −s c 0; 0 0 1]`.
pub fn c3<T: Real>(psi: T) -> Matrix3<T> {
    let (s, c) = psi.sin_cos();
    let (z, o) = (T::zero(), T::one());
    Matrix3::new(c, s, z, -s, c, z, z, z, o)
}

/// Wraps an angle in radians into (−π, π].
///
/// For fixed point the sum of two in-range angles is already within (−2π, 2π]; one correction
/// suffices. For floats, any finite angle is reduced (remainder by 2π).
pub fn wrap_angle<T: Real>(a: T) -> T {
    let two_pi = T::PI * T::TWO;
    let mut a = a;
    if !(a.abs() <= two_pi) && a.is_valid() {
        // |a| > 2π: reduce with a remainder computed in f64 (only off the per-sample path)
        a = T::from_f64(libm::remainder(a.to_f64(), 2.0 * core::f64::consts::PI));
    }
    if a > T::PI {
        a -= two_pi;
    } else if a <= -T::PI {
        a += two_pi;
    }
    a
}

/// Yaw ψ, pitch θ, roll φ in radians (3-2-1 sequence, `R = C1(φ) C2(θ) C3(ψ)`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Euler<T> {
    /// ψ, rotation about the NED down axis, in (−π, π].
    pub yaw: T,
    /// θ, in [−π/2, π/2].
    pub pitch: T,
    /// φ, in (−π, π].
    pub roll: T,
}

impl<T: Real> Euler<T> {
    /// Angles from yaw, pitch and roll (radians).
    pub fn new(yaw: T, pitch: T, roll: T) -> Self {
        Euler { yaw, pitch, roll }
    }

    /// `R = C1(φ) C2(θ) C3(ψ)`, the NED → body DCM.
    pub fn to_dcm(&self) -> Matrix3<T> {
        c1(self.roll) * c2(self.pitch) * c3(self.yaw)
    }

    /// Extracts the angles from a DCM, never producing NaN:
    /// `ψ = atan2(R12, R11)`, `θ = atan2(−R13, hypot(R11, R12))` (no `asin` of an element that
    /// drift can push past 1), and roll from the rotation that remains once yaw is removed,
    /// `C1(φ)C2(θ) = R C3(ψ)ᵀ`: `φ = atan2(R31 sin ψ − R32 cos ψ, R22 cos ψ − R21 sin ψ)`.
    ///
    /// Away from the gimbal lock this equals `atan2(R23, R33)`. Near it (`cos θ` a few units of
    /// the resolution) `ψ` is poorly determined, but this roll formula uses only full-size
    /// elements and absorbs the error of `ψ`, so the angles still reproduce `R` to a few units
    /// of the resolution (with `atan2(R23, R33)`, fixed point lost up to 0.04 rad there).
    ///
    /// **Gimbal lock.** When `hypot(R11, R12) ≤ 4ε` (θ within about `4ε` of ±90°), only `φ ∓ ψ` is
    /// defined; this function then sets `ψ = 0` and puts the whole rotation into roll, which the
    /// formula above reduces to: `φ = atan2(R21, R22)` at θ = +90°, `φ = atan2(−R21, R22)` at
    /// θ = −90°.
    ///
    /// # Errors
    /// [`Error::NonFinite`] when an element is not finite (or saturated).
    ///
    /// ```
    /// use attitude::so3::Euler;
    /// let e = Euler::new(0.3, -0.2, 1.1f64);
    /// let back = Euler::from_dcm(&e.to_dcm()).unwrap();
    /// assert!((back.yaw - 0.3).abs() < 1e-15 && (back.roll - 1.1).abs() < 1e-15);
    /// ```
    pub fn from_dcm(r: &Matrix3<T>) -> Result<Self, Error> {
        if !is_valid_matrix(r) {
            return Err(Error::NonFinite);
        }
        let (r11, r12, r13) = (r[(0, 0)], r[(0, 1)], r[(0, 2)]);
        let ch = r11.hypot(r12);
        let pitch = (-r13).atan2(ch);
        let lock = T::EPSILON * T::from_i32(4);
        let yaw = if ch <= lock {
            T::zero()
        } else {
            r12.atan2(r11)
        };
        let (s, c) = yaw.sin_cos();
        let (r21, r22) = (r[(1, 0)], r[(1, 1)]);
        let (r31, r32) = (r[(2, 0)], r[(2, 1)]);
        let roll = (r31 * s - r32 * c).atan2(r22 * c - r21 * s);
        Ok(Euler { yaw, pitch, roll })
    }

    /// The angles in degrees as `f64` (for reports).
    pub fn to_degrees_f64(&self) -> [f64; 3] {
        let k = 180.0 / core::f64::consts::PI;
        [
            self.yaw.to_f64() * k,
            self.pitch.to_f64() * k,
            self.roll.to_f64() * k,
        ]
    }
}
