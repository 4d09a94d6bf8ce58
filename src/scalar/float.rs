//! [`Real`] for `f64` and `f32`, through [`libm`] on every target (host and firmware compute the
//! same bits; IEEE `sqrt` is correctly rounded everywhere).

use super::{series_x2_limit, Real, SERIES_DENOMINATORS};

/// Does the target do floating-point arithmetic in hardware (so an FPU operation is cheaper than
/// a few integer ones)? Only a speed choice: results are the same either way.
const HARD_FLOAT: bool = cfg!(any(
    target_arch = "x86_64",
    target_arch = "x86",
    target_arch = "aarch64",
    all(target_arch = "arm", target_abi = "eabihf")
));

macro_rules! all_finite {
    ($t:ty, $fpu:ident, $bits:ident) => {
        /// All finite, by FPU arithmetic: `Σ x·0 == 0` (`x·0` is `±0` for a finite `x`, NaN
        /// otherwise; one multiply-accumulate per element), in four independent sums so that
        /// a pipelined FPU does not wait for each addition.
        #[inline]
        fn $fpu(xs: &[$t]) -> bool {
            let mut a = [0.0 as $t; 4];
            for (i, &x) in xs.iter().enumerate() {
                a[i % 4] += x * 0.0;
            }
            (a[0] + a[1]) + (a[2] + a[3]) == 0.0
        }
        /// All finite, by integer operations on the bits: `min ((bits & E) ^ E) != 0`.
        #[inline]
        fn $bits(xs: &[$t]) -> bool {
            let e = <$t>::INFINITY.to_bits();
            xs.iter().fold(e, |m, &x| m.min((x.to_bits() & e) ^ e)) != 0
        }
    };
}
all_finite!(f64, all_finite_fpu_f64, all_finite_bits_f64);
all_finite!(f32, all_finite_fpu_f32, all_finite_bits_f32);

macro_rules! float_real {
    ($t:ty, $name:literal, $sqrt:path, $sincos:path, $atan2:path, $asin:path, $acos:path, $hypot:path, $fpu:ident, $bits:ident) => {
        impl Real for $t {
            const NAME: &'static str = $name;
            const INVALID_PROPAGATES: bool = true;
            const EPSILON_F64: f64 = <$t>::EPSILON as f64;
            const MAX_F64: f64 = <$t>::MAX as f64;
            const EPSILON: Self = <$t>::EPSILON;
            const PI: Self = core::f64::consts::PI as $t;
            const FRAC_PI_2: Self = core::f64::consts::FRAC_PI_2 as $t;
            const HALF: Self = 0.5;
            const TWO: Self = 2.0;
            const SERIES_X2_LIMIT: Self = series_x2_limit(<$t>::EPSILON as f64) as $t;
            const SERIES_RECIPROCALS: [Self; 8] = {
                let d = SERIES_DENOMINATORS;
                [
                    (1.0 / d[0]) as $t,
                    (1.0 / d[1]) as $t,
                    (1.0 / d[2]) as $t,
                    (1.0 / d[3]) as $t,
                    (1.0 / d[4]) as $t,
                    (1.0 / d[5]) as $t,
                    (1.0 / d[6]) as $t,
                    (1.0 / d[7]) as $t,
                ]
            };

            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn is_valid(self) -> bool {
                if HARD_FLOAT {
                    // `x − x` is +0 exactly for a finite x: two FPU operations instead of the
                    // integer exponent test
                    self - self == 0.0
                } else {
                    self.is_finite()
                }
            }
            #[inline]
            fn try_from_f64(x: f64) -> Option<Self> {
                let v = x as $t;
                if v.is_finite() {
                    Some(v)
                } else {
                    None
                }
            }
            #[inline]
            fn abs(self) -> Self {
                if self < 0.0 {
                    -self
                } else {
                    self
                }
            }
            #[inline]
            fn sqrt(self) -> Self {
                if self > 0.0 {
                    $sqrt(self)
                } else if self.is_nan() {
                    self
                } else {
                    0.0
                }
            }
            #[inline]
            fn sin_cos(self) -> (Self, Self) {
                $sincos(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
            #[inline]
            fn asin(self) -> Self {
                $asin(Real::clamp(self, -1.0, 1.0))
            }
            #[inline]
            fn acos(self) -> Self {
                $acos(Real::clamp(self, -1.0, 1.0))
            }
            #[inline]
            fn hypot(self, y: Self) -> Self {
                $hypot(self, y)
            }
            #[inline]
            fn hypot3(x: Self, y: Self, z: Self) -> Self {
                // fast path first: a finite sum of squares well above the subnormals is the
                // answer (then every component is finite and the largest one nonzero)
                let s = x * x + y * y + z * z;
                if s.is_finite() && s > <$t>::MIN_POSITIVE / <$t>::EPSILON {
                    return $sqrt(s);
                }
                let m = Real::max(Real::max(Real::abs(x), Real::abs(y)), Real::abs(z));
                if !(m > 0.0) || !m.is_finite() {
                    // zero, NaN or infinite: the plain formula gives the IEEE answer
                    return $sqrt(s);
                }
                let (a, b, c) = (x / m, y / m, z / m);
                m * $sqrt(a * a + b * b + c * c)
            }
            /// Branch-free. With a floating-point unit: `x·0` is `±0` for a finite `x` and NaN
            /// otherwise, so the sum of those is zero exactly when every element is finite (one
            /// multiply-accumulate per element). Without one (soft float, where each operation is a
            /// library call): the smallest `(bits & E) ^ E` over the elements, `E` the exponent
            /// mask, is zero exactly when some exponent is all ones (an infinity or a NaN).
            /// Both give the answer of checking each element.
            #[inline]
            fn all_valid(xs: &[Self]) -> bool {
                if HARD_FLOAT {
                    $fpu(xs)
                } else {
                    $bits(xs)
                }
            }
        }
    };
}

float_real!(
    f64,
    "f64",
    libm::sqrt,
    libm::sincos,
    libm::atan2,
    libm::asin,
    libm::acos,
    libm::hypot,
    all_finite_fpu_f64,
    all_finite_bits_f64
);
float_real!(
    f32,
    "f32",
    libm::sqrtf,
    libm::sincosf,
    libm::atan2f,
    libm::asinf,
    libm::acosf,
    libm::hypotf,
    all_finite_fpu_f32,
    all_finite_bits_f32
);

#[cfg(test)]
mod tests {
    use super::*;

    /// Both forms of `all_valid` (FPU sum and integer bit test) agree with checking each element
    /// on every special value, alone and mixed with ordinary ones.
    #[test]
    fn all_valid_both_forms() {
        let sp64 = [
            0.0,
            -0.0,
            1.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        for &a in &sp64 {
            for &b in &sp64 {
                for xs in [[a, b, 1.0], [1.0, a, b], [f64::MAX, a, b]] {
                    let want = xs.iter().all(|x| x.is_finite());
                    assert_eq!(all_finite_fpu_f64(&xs), want, "{xs:?}");
                    assert_eq!(all_finite_bits_f64(&xs), want, "{xs:?}");
                    assert_eq!(<f64 as Real>::all_valid(&xs), want);
                    let ys = xs.map(|x| x as f32);
                    let want = ys.iter().all(|x| x.is_finite());
                    assert_eq!(all_finite_fpu_f32(&ys), want, "{ys:?}");
                    assert_eq!(all_finite_bits_f32(&ys), want, "{ys:?}");
                    assert_eq!(<f32 as Real>::all_valid(&ys), want);
                }
            }
        }
        assert!(all_finite_fpu_f32(&[]) && all_finite_bits_f32(&[]));
    }

    #[test]
    fn float_fallbacks() {
        assert_eq!(Real::sqrt(-1.0f64), 0.0);
        assert_eq!(Real::asin(2.0f64), core::f64::consts::FRAC_PI_2);
        // clamped to acos(-1); libm acosf(-1) is 1 ulp below the nearest f32 to π
        assert!((Real::acos(-3.0f32) - core::f32::consts::PI).abs() <= f32::EPSILON * 4.0);
        // no overflow / underflow of the squares (one rounding of the scaled result)
        assert!(
            (<f64 as Real>::hypot3(3e200, 4e200, 0.0) / 5e200 - 1.0).abs() <= 2.0 * f64::EPSILON
        );
        assert!(
            (<f32 as Real>::hypot3(3e-30, 4e-30, 0.0) / 5e-30 - 1.0).abs() <= 2.0 * f32::EPSILON
        );
        assert!(!Real::is_valid(f64::NAN));
        assert!(<f32 as Real>::try_from_f64(1e300).is_none());
    }
}
