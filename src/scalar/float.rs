//! [`Real`] for `f64` and `f32`, through [`libm`] on every target (host and firmware compute the
//! same bits; IEEE `sqrt` is correctly rounded everywhere).

use super::{series_x2_limit, Real, SERIES_DENOMINATORS};

macro_rules! float_real {
    ($t:ty, $name:literal, $sqrt:path, $sincos:path, $atan2:path, $asin:path, $acos:path, $hypot:path) => {
        impl Real for $t {
            const NAME: &'static str = $name;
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
                self.is_finite()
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
            /// Branch-free: `x − x` is `+0` for a finite `x` and NaN otherwise, so the sum of
            /// those is zero exactly when every element is finite.
            #[inline]
            fn all_valid(xs: &[Self]) -> bool {
                xs.iter().fold(0.0, |a, &x| a + (x - x)) == 0.0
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
    libm::hypot
);
float_real!(
    f32,
    "f32",
    libm::sqrtf,
    libm::sincosf,
    libm::atan2f,
    libm::asinf,
    libm::acosf,
    libm::hypotf
);

#[cfg(test)]
mod tests {
    use super::*;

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
