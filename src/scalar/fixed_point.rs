//! Fixed-point [`Real`]: thin newtypes over `fixed::FixedI32<F>` and `fixed::FixedI64<F>`.
//!
//! Arithmetic is round-to-nearest and **saturating**: a result outside the format's range is
//! pinned to the minimum or maximum ("rail") and [`Real::is_valid`] reports it. Division by zero
//! saturates towards the sign of the dividend (`0/0 = 0`). Nothing panics, in debug builds
//! (overflow checks on) or release builds. The elementary functions come from the integer kernels
//! in `cordic`.

use super::{cordic, series_x2_limit, wide, Real, SERIES_DENOMINATORS};
use core::cmp::Ordering;
use core::fmt;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use fixed::types::extra::{LeEqU32, LeEqU64, U16, U24, U28, U32, U48};
use fixed::{FixedI32, FixedI64};
use num_traits::{One, Zero};

/// Q8.24 fixed point (32 bits, ±128, LSB 6.0e-8): the recommended 32-bit format.
pub type I8F24 = Fx32<U24>;
/// Q16.16 fixed point (32 bits, ±32768, LSB 1.5e-5): supported, too coarse for small rotations.
pub type I16F16 = Fx32<U16>;
/// Q4.28 fixed point (32 bits, ±8, LSB 3.7e-9).
pub type I4F28 = Fx32<U28>;
/// Q16.48 fixed point (64 bits, ±32768, LSB 3.6e-15): the recommended 64-bit format.
pub type I16F48 = Fx64<U48>;
/// Q32.32 fixed point (64 bits, ±2.1e9, LSB 2.3e-10).
pub type I32F32 = Fx64<U32>;

/// Names of the common formats; other formats are named by their container.
const fn format_name(bits: u32, frac: u32) -> &'static str {
    match (bits, frac) {
        (32, 24) => "I8F24",
        (32, 16) => "I16F16",
        (32, 28) => "I4F28",
        (32, 30) => "I2F30",
        (32, _) => "Fx32",
        (64, 48) => "I16F48",
        (64, 32) => "I32F32",
        (64, 56) => "I8F56",
        _ => "Fx64",
    }
}

macro_rules! fixed_real {
    (
        $(#[$doc:meta])* $name:ident, $inner:ident, $leq:ident, $bits:ty, $wide:ty, $uwide:ty,
        $nbits:literal, $sqrt:path, $mul:path, $div:path, $smul:path, $umul:path
    ) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Default)]
        #[repr(transparent)]
        pub struct $name<F>(pub $inner<F>);

        impl<F: $leq> $name<F> {
            /// Number of fractional bits.
            pub const FRAC_BITS: u32 = F::U32;
            /// Smallest value (a rail: saturated).
            pub const MIN: Self = Self($inner::<F>::MIN);
            /// Largest value (a rail: saturated).
            pub const MAX: Self = Self($inner::<F>::MAX);

            /// The value with the given raw two's-complement bits.
            #[inline]
            pub const fn from_bits(bits: $bits) -> Self {
                Self($inner::<F>::from_bits(bits))
            }
            /// The raw two's-complement bits.
            #[inline]
            pub const fn to_bits(self) -> $bits {
                self.0.to_bits()
            }
            /// Saturates a wide intermediate to the format.
            #[inline]
            const fn sat(v: $wide) -> Self {
                let b = if v > <$bits>::MAX as $wide {
                    <$bits>::MAX
                } else if v < <$bits>::MIN as $wide {
                    <$bits>::MIN
                } else {
                    v as $bits
                };
                Self::from_bits(b)
            }
            /// Saturates an `i128` kernel result to the format.
            #[inline]
            const fn sat128(v: i128) -> Self {
                let b = if v > <$bits>::MAX as i128 {
                    <$bits>::MAX
                } else if v < <$bits>::MIN as i128 {
                    <$bits>::MIN
                } else {
                    v as $bits
                };
                Self::from_bits(b)
            }
            /// `const` conversion from `f64` (round to nearest, saturating, NaN → 0).
            pub const fn from_f64_const(x: f64) -> Self {
                if x != x {
                    return Self::from_bits(0);
                }
                // Scaling by 2^F is exact (only overflow to ±∞ can happen, and `as` saturates).
                let scaled = x * (1u128 << F::U32) as f64;
                // Round half away from zero on the exact fraction: `scaled ± 0.5` would round
                // twice (wrong for 0.49999999999999994 and for odd integers ≥ 2^52).
                let t = scaled as i128;
                let r = if scaled < 4_503_599_627_370_496.0 && scaled > -4_503_599_627_370_496.0 {
                    let f = scaled - t as f64; // exact for |scaled| < 2^52
                    if f >= 0.5 {
                        t + 1
                    } else if f <= -0.5 {
                        t - 1
                    } else {
                        t
                    }
                } else {
                    t // already an integer (or saturated)
                };
                Self::sat128(r)
            }
            /// Is the value on a rail (the result of saturation)?
            #[inline]
            pub const fn is_saturated(self) -> bool {
                let b = self.to_bits();
                b == <$bits>::MAX || b == <$bits>::MIN
            }
            /// `self * rhs`, or `None` where the exact product would saturate.
            #[inline]
            pub fn checked_mul(self, rhs: Self) -> Option<Self> {
                let r = self * rhs;
                if r.is_saturated() { None } else { Some(r) }
            }
        }

        impl<F: $leq> fmt::Debug for $name<F> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Display::fmt(&self.0, f)
            }
        }
        impl<F: $leq> fmt::Display for $name<F> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Display::fmt(&self.0, f)
            }
        }
        impl<F: $leq> PartialEq for $name<F> {
            #[inline]
            fn eq(&self, other: &Self) -> bool {
                self.to_bits() == other.to_bits()
            }
        }
        impl<F: $leq> Eq for $name<F> {}
        impl<F: $leq> core::hash::Hash for $name<F> {
            fn hash<H: core::hash::Hasher>(&self, state: &mut H) {
                self.to_bits().hash(state)
            }
        }
        impl<F: $leq> PartialOrd for $name<F> {
            #[inline]
            fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
                Some(self.cmp(other))
            }
        }
        impl<F: $leq> Ord for $name<F> {
            #[inline]
            fn cmp(&self, other: &Self) -> Ordering {
                self.to_bits().cmp(&other.to_bits())
            }
        }
        impl<F: $leq> From<$inner<F>> for $name<F> {
            fn from(v: $inner<F>) -> Self {
                Self(v)
            }
        }
        impl<F: $leq> From<$name<F>> for $inner<F> {
            fn from(v: $name<F>) -> Self {
                v.0
            }
        }

        impl<F: $leq> Add for $name<F> {
            type Output = Self;
            #[inline]
            fn add(self, rhs: Self) -> Self {
                Self::from_bits(self.to_bits().saturating_add(rhs.to_bits()))
            }
        }
        impl<F: $leq> Sub for $name<F> {
            type Output = Self;
            #[inline]
            fn sub(self, rhs: Self) -> Self {
                Self::from_bits(self.to_bits().saturating_sub(rhs.to_bits()))
            }
        }
        impl<F: $leq> Neg for $name<F> {
            type Output = Self;
            #[inline]
            fn neg(self) -> Self {
                Self::from_bits(self.to_bits().saturating_neg())
            }
        }
        impl<F: $leq> Mul for $name<F> {
            type Output = Self;
            /// Round-to-nearest product (ties towards +∞), saturating.
            // Inlined everywhere on ARMv6-M (the call costs a fifth of the product there; +2 KB
            // of flash for the I8F24 replay); elsewhere forcing it measured slower (M3, M4F).
            #[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline(always))]
            #[cfg_attr(not(all(target_arch = "arm", not(target_has_atomic = "32"))), inline)]
            fn mul(self, rhs: Self) -> Self {
                Self::from_bits($mul(self.to_bits(), rhs.to_bits(), F::U32))
            }
        }
        impl<F: $leq> Div for $name<F> {
            type Output = Self;
            /// Round-to-nearest quotient, saturating; `x/0` saturates towards the sign of `x`,
            /// `0/0 = 0`.
            #[inline]
            fn div(self, rhs: Self) -> Self {
                Self::from_bits($div(self.to_bits(), rhs.to_bits(), F::U32))
            }
        }
        impl<F: $leq> AddAssign for $name<F> {
            #[inline]
            fn add_assign(&mut self, rhs: Self) {
                *self = *self + rhs;
            }
        }
        impl<F: $leq> SubAssign for $name<F> {
            #[inline]
            fn sub_assign(&mut self, rhs: Self) {
                *self = *self - rhs;
            }
        }
        impl<F: $leq> MulAssign for $name<F> {
            #[inline]
            fn mul_assign(&mut self, rhs: Self) {
                *self = *self * rhs;
            }
        }
        impl<F: $leq> DivAssign for $name<F> {
            #[inline]
            fn div_assign(&mut self, rhs: Self) {
                *self = *self / rhs;
            }
        }
        impl<F: $leq> Zero for $name<F> {
            #[inline]
            fn zero() -> Self {
                Self::from_bits(0)
            }
            #[inline]
            fn is_zero(&self) -> bool {
                self.to_bits() == 0
            }
        }
        impl<F: $leq> One for $name<F> {
            /// One, or the largest value for formats whose range does not reach one.
            #[inline]
            fn one() -> Self {
                Self::sat128(1i128 << F::U32)
            }
        }

        impl<F: $leq + 'static + Send + Sync> Real for $name<F> {
            const NAME: &'static str = format_name($nbits, F::U32);
            const EPSILON_F64: f64 = 1.0 / (1u128 << F::U32) as f64;
            const MAX_F64: f64 = <$bits>::MAX as f64 / (1u128 << F::U32) as f64;
            const EPSILON: Self = Self::from_bits(1);
            const PI: Self = Self::sat128(cordic::q62_to_frac(cordic::PI_Q62, F::U32));
            const FRAC_PI_2: Self = Self::sat128(cordic::q62_to_frac(cordic::FRAC_PI_2_Q62, F::U32));
            const HALF: Self = Self::sat128(if F::U32 == 0 { 0 } else { 1i128 << (F::U32 - 1) });
            const TWO: Self = Self::sat128(2i128 << F::U32);
            const SERIES_X2_LIMIT: Self =
                Self::from_f64_const(series_x2_limit(1.0 / (1u128 << F::U32) as f64));
            const SERIES_RECIPROCALS: [Self; 8] = {
                let d = SERIES_DENOMINATORS;
                [
                    Self::from_f64_const(1.0 / d[0]),
                    Self::from_f64_const(1.0 / d[1]),
                    Self::from_f64_const(1.0 / d[2]),
                    Self::from_f64_const(1.0 / d[3]),
                    Self::from_f64_const(1.0 / d[4]),
                    Self::from_f64_const(1.0 / d[5]),
                    Self::from_f64_const(1.0 / d[6]),
                    Self::from_f64_const(1.0 / d[7]),
                ]
            };

            #[inline]
            fn from_f64(x: f64) -> Self {
                Self::from_f64_const(x)
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self.to_bits() as f64 / (1u128 << F::U32) as f64
            }
            #[inline]
            fn is_valid(self) -> bool {
                !self.is_saturated()
            }
            #[inline]
            fn from_i32(x: i32) -> Self {
                Self::sat128((x as i128) << F::U32)
            }
            #[inline]
            fn abs(self) -> Self {
                Self::from_bits(self.to_bits().saturating_abs())
            }
            #[inline]
            fn sqrt(self) -> Self {
                let b = self.to_bits();
                if b <= 0 {
                    return Self::from_bits(0);
                }
                // sqrt(b/2^F)·2^F = sqrt(b·2^F); b·2^F < 2^(2n−1) fits the unsigned wide type.
                let r = $sqrt((b as $uwide) << F::U32);
                Self::sat(r as $wide)
            }
            #[inline]
            fn sin_cos(self) -> (Self, Self) {
                let (s, c) = cordic::sin_cos(self.to_bits() as i128, F::U32);
                (Self::sat128(s), Self::sat128(c))
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                Self::sat128(cordic::atan2(self.to_bits() as i128, x.to_bits() as i128, F::U32))
            }
            #[inline]
            fn asin(self) -> Self {
                Self::sat128(cordic::asin(self.to_bits() as i128, F::U32))
            }
            #[inline]
            fn acos(self) -> Self {
                Self::sat128(cordic::acos(self.to_bits() as i128, F::U32))
            }
            #[inline]
            fn hypot(self, y: Self) -> Self {
                let a = self.to_bits().unsigned_abs();
                let b = y.to_bits().unsigned_abs();
                // a², b² < 2^(2n−2)·… ≤ 2^(2n): their sum fits the unsigned wide type.
                Self::sat($sqrt($umul(a, a) + $umul(b, b)) as $wide)
            }
            #[inline]
            fn dot3_add(c: Self, a: [Self; 3], b: [Self; 3]) -> Self {
                let f = F::U32;
                if f < 2 {
                    return c + a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                }
                // Exact products (2F fractional bits) pre-shifted by 2 so four terms cannot
                // overflow the wide type; the 2 dropped bits are 2^(2−2F), far below one LSB.
                let p = |x: Self, y: Self| $smul(x.to_bits(), y.to_bits()) >> 2;
                let acc = ((c.to_bits() as $wide) << (f - 2)) + p(a[0], b[0]) + p(a[1], b[1]) + p(a[2], b[2]);
                let sh = f - 2;
                let half: $wide = if sh > 0 { 1 << (sh - 1) } else { 0 };
                Self::sat((acc + half) >> sh)
            }
            #[inline]
            fn hypot3(x: Self, y: Self, z: Self) -> Self {
                let a = x.to_bits().unsigned_abs();
                let b = y.to_bits().unsigned_abs();
                let c = z.to_bits().unsigned_abs();
                // each square ≤ 2^(2n−2); three of them < 2^(2n).
                Self::sat($sqrt($umul(a, a) + $umul(b, b) + $umul(c, c)) as $wide)
            }
        }
    };
}

fixed_real!(
    /// Fixed point with 32 bits and `F` fractional bits: a newtype over `fixed::FixedI32<F>`
    /// whose arithmetic rounds to nearest and saturates (see the module docs).
    Fx32, FixedI32, LeEqU32, i32, i64, u64, 32, cordic::sqrt_round_u64,
    wide::mul_round_shift, wide::div_round, wide::smul32, wide::umul32
);
fixed_real!(
    /// Fixed point with 64 bits and `F` fractional bits: a newtype over `fixed::FixedI64<F>`
    /// whose arithmetic rounds to nearest and saturates (see the module docs).
    Fx64, FixedI64, LeEqU64, i64, i128, u128, 64, cordic::sqrt_round_u128,
    mul_round_shift_i128, div_round_i128, smul64, umul64
);

/// Saturates an `i128` to `i64`.
#[inline(always)]
const fn sat_i128(v: i128) -> i64 {
    if v > i64::MAX as i128 {
        i64::MAX
    } else if v < i64::MIN as i128 {
        i64::MIN
    } else {
        v as i64
    }
}

/// [`Fx64`] product with `f ≤ 64` fractional bits: `sat((a·b + 2^(f−1)) >> f)` on `i128` (round
/// to nearest, ties towards +∞); `|a·b| ≤ 2^126`, so adding the half cannot overflow.
#[inline(always)]
const fn mul_round_shift_i128(a: i64, b: i64, f: u32) -> i64 {
    let p = a as i128 * b as i128;
    if f == 0 {
        return sat_i128(p);
    }
    sat_i128((p + (1 << (f - 1))) >> f)
}

/// [`Fx64`] quotient: `round(a·2^f / b)` (ties away from zero) on the magnitudes in `u128`
/// (`|a|·2^f < 2^127`), saturated; `a/0` is the rail of the sign of `a`, `0/0 = 0`.
#[inline(always)]
const fn div_round_i128(a: i64, b: i64, f: u32) -> i64 {
    if b == 0 {
        return if a > 0 {
            i64::MAX
        } else if a < 0 {
            i64::MIN
        } else {
            0
        };
    }
    let num = (a.unsigned_abs() as u128) << f;
    let den = b.unsigned_abs() as u128;
    let mut q = num / den;
    let r = num % den;
    if r >= den - r {
        q += 1;
    }
    let neg = (a < 0) != (b < 0);
    if q > i64::MAX as u128 + 1 {
        return if neg { i64::MIN } else { i64::MAX };
    }
    let q = q as i128;
    sat_i128(if neg { -q } else { q })
}

/// Exact signed 64×64→128 product.
#[inline(always)]
const fn smul64(a: i64, b: i64) -> i128 {
    a as i128 * b as i128
}

/// Exact unsigned 64×64→128 product.
#[inline(always)]
const fn umul64(a: u64, b: u64) -> u128 {
    a as u128 * b as u128
}
