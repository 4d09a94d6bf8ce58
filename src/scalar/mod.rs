//! The scalar abstraction: one trait, [`Real`], for `f64`, `f32` and fixed point.
//!
//! Every algorithm of the crate is written once, generic over `T: Real`. The trait asks for the
//! closed arithmetic nalgebra needs for `Matrix3<T>` / `Vector3<T>` (containers and arithmetic
//! only: no `RealField`-only API is used), conversions from and to `f64`, and the few elementary
//! functions attitude estimation needs.
//!
//! * `f64` / `f32` call [`libm`] on every target, so the host and a microcontroller compute the
//!   same bits.
//! * Fixed point ([`Fx32`], [`Fx64`], thin newtypes over `fixed::FixedI32<F>` /
//!   `fixed::FixedI64<F>`) uses an integer CORDIC and an integer square root written here. Its
//!   arithmetic rounds to nearest and **saturates** instead of wrapping or panicking; a saturated
//!   value sits on a rail (the format's minimum or maximum), which [`Real::is_valid`] reports.
//!
//! # Example
//! ```
//! use attitude::scalar::{Real, I8F24};
//! let x = I8F24::from_f64(0.5);
//! let (s, c) = x.sin_cos();
//! assert!((s.to_f64() - 0.5f64.sin()).abs() <= 2.0 * I8F24::EPSILON_F64);
//! assert!((c.to_f64() - 0.5f64.cos()).abs() <= 2.0 * I8F24::EPSILON_F64);
//! // Overflow saturates and is reported instead of wrapping:
//! let big = I8F24::from_f64(100.0) * I8F24::from_f64(100.0);
//! assert!(!big.is_valid());
//! ```

mod cordic;
mod fixed_point;
mod float;
pub mod wide;

pub use fixed_point::{Fx32, Fx64, I16F16, I16F48, I32F32, I4F28, I8F24};

use core::fmt::{Debug, Display};
use core::ops::Neg;
use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::{One, Zero};

/// A real-number type the attitude algorithms can run on.
///
/// Implemented for `f64`, `f32`, [`Fx32<F>`] and [`Fx64<F>`]. All methods are total: none
/// panics, none loops without bound. For floats, invalid means NaN or infinite; for fixed point,
/// invalid means *saturated* (the value sits on the format's minimum or maximum).
pub trait Real:
    Scalar
    + Copy
    + PartialOrd
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
    + Display
    + Debug
    + Default
    + Send
    + Sync
{
    /// Short name of the type, e.g. `"f64"` or `"I8F24"`.
    const NAME: &'static str;
    /// Resolution as an `f64`: machine epsilon (`2^-52`, `2^-23`) for floats, one LSB for fixed
    /// point.
    const EPSILON_F64: f64;
    /// Largest finite value as an `f64`.
    const MAX_F64: f64;
    /// Resolution ([`Real::EPSILON_F64`]) in this type.
    const EPSILON: Self;
    /// π, correctly rounded to the type.
    const PI: Self;
    /// π/2, correctly rounded to the type.
    const FRAC_PI_2: Self;
    /// One half.
    const HALF: Self;
    /// Two.
    const TWO: Self;
    /// Largest `x²` (with `x = θ/2`, the half rotation angle) for which the degree-8 Taylor
    /// series of `sin x / x` and `cos x` used by [`crate::so3::rexp`] are exact to below half
    /// the type's resolution: `x¹⁰/10! < ε/2`, i.e. `x² ≤ (10!·ε/2)^{1/5}`.
    const SERIES_X2_LIMIT: Self;
    /// The reciprocals in the nested Horner forms of those series, correctly rounded to the type
    /// (constants, so no conversion runs per sample): `sin x / x` uses `1/6, 1/20, 1/42, 1/72`,
    /// `cos x` uses `1/2, 1/12, 1/30, 1/56`.
    const SERIES_RECIPROCALS: [Self; 8];

    /// Does arithmetic on an invalid value give an invalid value? True for IEEE floats: NaN
    /// propagates through every arithmetic operation and an infinity through `+ − ×` and as a
    /// dividend (not as a divisor, nor through `min`, `max` or comparisons), and an overflow
    /// gives an infinity; so where every path from an input to a result is such arithmetic, a
    /// check of the result covers the input. False for saturating fixed point (a saturated value
    /// times a small one is a valid value).
    const INVALID_PROPAGATES: bool = false;

    /// Nearest value of the type; out-of-range values saturate, NaN maps to zero.
    /// Use [`Real::try_from_f64`] to reject such inputs instead.
    fn from_f64(x: f64) -> Self;
    /// The value as `f64` (exact for floats and fixed formats with ≤ 53 significant bits).
    fn to_f64(self) -> f64;
    /// Is the value usable: finite (floats) or not saturated (fixed point)?
    fn is_valid(self) -> bool;

    /// Converts when `x` is finite and inside the type's range; `None` otherwise.
    fn try_from_f64(x: f64) -> Option<Self> {
        if x.is_finite() && x.abs() < Self::MAX_F64 {
            Some(Self::from_f64(x))
        } else {
            None
        }
    }
    /// Converts a small integer exactly (saturating).
    fn from_i32(x: i32) -> Self {
        Self::from_f64(x as f64)
    }

    /// Absolute value (saturating for the most negative fixed-point value).
    fn abs(self) -> Self;
    /// Square root; negative inputs give zero (documented fallback).
    fn sqrt(self) -> Self;
    /// Sine and cosine of the argument in radians.
    fn sin_cos(self) -> (Self, Self);
    /// Four-quadrant arctangent of `self / x` in (−π, π]; `atan2(0, 0) = 0`.
    fn atan2(self, x: Self) -> Self;
    /// Arcsine in [−π/2, π/2]; the argument is clamped to [−1, 1] first.
    fn asin(self) -> Self;
    /// Arccosine in [0, π]; the argument is clamped to [−1, 1] first.
    fn acos(self) -> Self;
    /// `sqrt(self² + y²)` without intermediate overflow or underflow.
    fn hypot(self, y: Self) -> Self;
    /// `sqrt(x² + y² + z²)` without intermediate overflow or underflow.
    fn hypot3(x: Self, y: Self, z: Self) -> Self;

    /// Are all elements valid ([`Real::is_valid`])? Same answer as checking each one; floats
    /// override it with a branch-free test (the per-sample validity checks of the estimators
    /// use it).
    #[inline]
    fn all_valid(xs: &[Self]) -> bool {
        xs.iter().all(|x| x.is_valid())
    }

    /// `c + a·b` for 3-vectors. Fixed point accumulates the exact products in a wide integer and
    /// rounds **once** (matrix products and the integrators use it, so a DCM element gains one
    /// rounding per step, not four); floats evaluate `c + a0·b0 + a1·b1 + a2·b2` left to right.
    #[inline]
    fn dot3_add(c: Self, a: [Self; 3], b: [Self; 3]) -> Self {
        c + a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    /// Sine.
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    /// Cosine.
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    /// The smaller of two values.
    fn min(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }
    /// The larger of two values.
    fn max(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }
    /// Clamps to `[lo, hi]`.
    fn clamp(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
}

/// The denominators behind [`Real::SERIES_RECIPROCALS`].
pub(crate) const SERIES_DENOMINATORS: [f64; 8] = [6.0, 20.0, 42.0, 72.0, 2.0, 12.0, 30.0, 56.0];

/// `(10!·ε/2)^{1/5}` evaluated in a `const` context (Newton's method on `y⁵ = a`).
pub(crate) const fn series_x2_limit(eps: f64) -> f64 {
    let a = 3_628_800.0 * eps / 2.0;
    let mut y = 1.0;
    let mut i = 0;
    while i < 200 {
        let y4 = y * y * y * y;
        y -= (y4 * y - a) / (5.0 * y4);
        i += 1;
    }
    // Stay a little inside the limit: rounding of the Horner evaluation adds about one ulp.
    y * 0.9
}
