//! The exponential increment `Rexp(ω, Δt) = expm(−[ω×]Δt)` and the forward (Euler) step.

use super::{mat_mul_add, skew, Matrix3, Vector3};
use crate::Real;

/// The coefficients `(A, B)` of `Rexp = I − A [v×] + B [v×]²` with `v = ωΔt`, `θ = |v|`:
/// `A = sin θ / θ`, `B = (1 − cos θ)/θ²`.
///
/// Half-angle form, `x = θ/2`, `s = sin x / x`, `c = cos x`: `A = s·c`, `B = s²/2` — no
/// `1 − cos θ` cancellation anywhere. For `x² ≤ T::SERIES_X2_LIMIT` the degree-8 Taylor series of
/// `s` and `c` are used (truncation `< x¹⁰/10! <` half the type's resolution), so the per-sample
/// path has no trigonometry and no square root; above it, `θ = sqrt(θ²)` and [`Real::sin_cos`].
///
/// `θ²` is formed from `v = ωΔt` (not from `|ω|²`, which overflows 32-bit fixed point above
/// 11 rad/s). In fixed point `θ²` underflows only where `θ²/6` is itself below one LSB, so the
/// series' correction terms lose nothing the type could represent.
pub fn rexp_coefficients<T: Real>(v: &Vector3<T>) -> (T, T) {
    let th2 = v.x * v.x + v.y * v.y + v.z * v.z;
    let x2 = th2 * T::HALF * T::HALF;
    let (s, c) = if x2 <= T::SERIES_X2_LIMIT {
        sinc_cos_series::<T, 4>(x2)
    } else {
        let x = th2.sqrt() * T::HALF;
        let (sx, cx) = x.sin_cos();
        (sx / x, cx)
    };
    (s * c, s * s * T::HALF)
}

/// `(sin x / x, cos x)` from `x²`: their Taylor series to `x^{2N}` (`N ≤ 4`) in nested Horner
/// form with the type's [`Real::SERIES_RECIPROCALS`],
/// `sin x / x = 1 − x²/6 (1 − x²/20 (1 − x²/42 (1 − x²/72)))`,
/// `cos x = 1 − x²/2 (1 − x²/12 (1 − x²/30 (1 − x²/56)))`. No trigonometry, no square root,
/// exact at `x = 0`; the truncation is below `x^{2N+2}/(2N+2)!`, so the caller picks `N` and
/// the range of `x²` together (`N = 4` up to `T::SERIES_X2_LIMIT` is exact to half the type's
/// resolution; a per-sample caller with small steps takes fewer terms).
#[inline(always)]
pub(crate) fn sinc_cos_series<T: Real, const N: usize>(x2: T) -> (T, T) {
    let one = T::one();
    let k = T::SERIES_RECIPROCALS;
    let (mut s, mut c) = (one, one);
    for i in (0..N).rev() {
        s = one - x2 * k[i] * s;
        c = one - x2 * k[4 + i] * c;
    }
    (s, c)
}

/// `Rexp(ω, Δt) = expm(−[ω×]Δt) = I − (sin θ/θ)[v×] + ((1 − cos θ)/θ²)[v×]²`, `v = ωΔt`,
/// `θ = |ω|Δt`: the exact increment for a constant body rate, `R⁺ = Rexp(ω, Δt) R⁻`.
///
/// See [`rexp_coefficients`] for the evaluation (half-angle form, per-type series threshold).
///
/// ```
/// use attitude::so3::{c3, rexp, Vector3};
/// // 0.5 rad about body z equals the elementary rotation C3(0.5)
/// let r = rexp(&Vector3::new(0.0, 0.0, 0.25), 2.0f64);
/// assert!((r - c3(0.5f64)).abs().max() < 1e-15);
/// ```
pub fn rexp<T: Real>(omega: &Vector3<T>, dt: T) -> Matrix3<T> {
    Matrix3::identity() + rexp_delta(omega, dt)
}

/// `Rexp(ω, Δt) − I = −A[v×] + B[v×]²`, the small part of the increment.
///
/// The exponential step uses `R⁺ = R⁻ + (Rexp − I) R⁻` rather than `Rexp · R⁻`: the diagonal
/// `1 − B(v_j² + v_k²)` of `Rexp` would be rounded against 1 on every step (for a constant rate
/// coherently, so the loss grows like N·ε); added as a small correction it keeps its bits.
pub fn rexp_delta<T: Real>(omega: &Vector3<T>, dt: T) -> Matrix3<T> {
    let v = omega * dt;
    let (a, b) = rexp_coefficients(&v);
    let k = skew(&v);
    k * k * b - k * a
}

/// The forward (Euler) step `R⁺ = R⁻ − [ω×] R⁻ Δt`: first order, it inflates `R` by
/// `sqrt(1 + θ²)` in the plane normal to `ω` on every step.
pub fn forward_step<T: Real>(r: &Matrix3<T>, omega: &Vector3<T>, dt: T) -> Matrix3<T> {
    mat_mul_add(r, &(-skew(&(omega * dt))), r)
}

/// The exponential step `R⁺ = R⁻ + (Rexp(ω, Δt) − I) R⁻` (see [`rexp_delta`]), one rounding per
/// element in fixed point ([`mat_mul_add`]).
pub fn exponential_step<T: Real>(r: &Matrix3<T>, omega: &Vector3<T>, dt: T) -> Matrix3<T> {
    mat_mul_add(r, &rexp_delta(omega, dt), r)
}
