//! The strapdown step, run on every sample: validation, the exact integration of the
//! bias-corrected gyroscope `q ← q ⊗ exp(ω Δt / 2)` (series for the small angles a sample
//! produces, exact trigonometry otherwise), the sample's rest test and its share of the block
//! sums `Σ h`, `Σ (q a q*) Δt`, `Σ (q m q*) Δt`. The sample that completes a block of
//! [`AhrsConfig::correction_interval`](super::AhrsConfig::correction_interval) hands the block
//! to [`Ahrs::correct`].
//!
//! Validation costs nothing on valid samples: floats check the rotated sums once (an invalid
//! input propagates into them), fixed point checks its inputs (saturated values are numbers to
//! its arithmetic). A sample that fails goes to the cold path `step_without_invalid`, which
//! drops the invalid accelerometer or magnetometer reading and integrates the rest.

use super::quat::{add3, conj, dot3, newton_factor, qmul, qrot, scale3, scale4, sub3, valid, Q, V};
use super::{to_6d, Ahrs, Coeffs, State, Status};
use crate::so3::sinc_cos_series;
use crate::{Error, Real};

/// The sample that ends a block, as [`Ahrs::correct`] needs it (validated, gyroscope integrated).
pub(super) struct BlockEnd<T> {
    pub(super) gyr: V<T>,
    /// Specific force rotated by `q` (`q a q*`), in the unit of [`AhrsConfig::gravity`] times
    /// `rot_scale()`.
    pub(super) a_n: V<T>,
    /// The magnetometer rotated by `q`, `q m q*`, times `rot_scale()`.
    pub(super) mag_n: Option<V<T>>,
    pub(super) dt: T,
    /// Block duration including this sample.
    pub(super) t: T,
    /// `q` after this sample.
    pub(super) q: Q<T>,
    /// Every sample of the block, this one included, passed the rest test.
    pub(super) still: bool,
}

impl<T: Real> BlockEnd<T> {
    /// The sample that ends a block (`q` after it, `t` the block's duration with it): its
    /// readings rotated by `q`; `None` when they are invalid (the sample then fails its check).
    #[inline(always)]
    pub(super) fn new(
        gyr: &V<T>,
        acc: &V<T>,
        mag: Option<&V<T>>,
        dt: T,
        t: T,
        q: Q<T>,
        still: bool,
    ) -> Option<Self> {
        let a_n = qrot(&q, &scale3(acc, rot_scale()));
        let m_n = mag.map(|m| qrot(&q, &scale3(m, rot_scale())));
        Self::from_rotated(gyr, a_n, m_n, dt, t, q, still)
    }

    /// [`BlockEnd::new`] with the readings already rotated by `q` (`q a q*` and `q m q*`, times
    /// `rot_scale()`).
    #[inline(always)]
    pub(super) fn from_rotated(
        gyr: &V<T>,
        a_n: V<T>,
        mag_n: Option<V<T>>,
        dt: T,
        t: T,
        q: Q<T>,
        still: bool,
    ) -> Option<Self> {
        let mi = mag_n.unwrap_or([T::one(); 3]);
        sum_valid(&sums_to_check(&a_n, &mi)).then_some(BlockEnd {
            gyr: *gyr,
            a_n,
            mag_n,
            dt,
            t,
            q,
            still,
        })
    }
}

/// Fixed point rotates the readings scaled by 1/8 (exact): a rotation's intermediate values
/// reach about 4|v|, and a valid fixed-point reading can have |v| = √3 × the largest value, so
/// unscaled they could saturate silently (the block sums and means keep the scale). Floats
/// need no scale (1): an overflow gives an infinity, which the validity checks report.
#[inline(always)]
pub(super) fn rot_scale<T: Real>() -> T {
    T::from_f64(if T::INVALID_PROPAGATES { 1.0 } else { 0.125 })
}
/// `1/rot_scale()`.
#[inline(always)]
pub(super) fn rot_unscale<T: Real>() -> T {
    T::from_f64(if T::INVALID_PROPAGATES { 1.0 } else { 8.0 })
}

/// Are all values valid? Types whose invalid values propagate (floats) test their sum once: an
/// infinity or NaN makes it invalid, and so does a sum of finite values beyond the type's range
/// (reported as [`Error::Saturated`]: such values have no use in a block mean). Fixed point
/// tests each value, since a saturated sum says nothing about the terms.
#[inline(always)]
pub(super) fn sum_valid<T: Real, const N: usize>(v: &[T; N]) -> bool {
    if T::INVALID_PROPAGATES {
        v.iter().fold(T::zero(), |a, x| a + *x).is_valid()
    } else {
        T::all_valid(v)
    }
}

/// The input check of fixed point, whose saturated inputs are valid numbers to its arithmetic:
/// are all inputs valid? Always `true` for floats, whose invalid inputs make the values
/// computed from them invalid, which the step checks instead.
#[inline(always)]
pub(super) fn inputs_valid<T: Real>(gyr: &V<T>, acc: &V<T>, mag: Option<&V<T>>, dt: T) -> bool {
    if T::INVALID_PROPAGATES {
        return true;
    }
    let (g, a) = (gyr, acc);
    match mag {
        Some(m) => T::all_valid(&[dt, g[0], g[1], g[2], a[0], a[1], a[2], m[0], m[1], m[2]]),
        None => T::all_valid(&[dt, g[0], g[1], g[2], a[0], a[1], a[2]]),
    }
}

/// The error of an update whose input failed a check (cold path): [`Error::InvalidTimeStep`] for
/// an invalid or non-positive `dt`, [`Error::NonFinite`] for an invalid reading, and otherwise
/// [`Error::Saturated`] (valid inputs whose results are beyond the type's range).
#[cold]
#[inline(never)]
fn input_error<T: Real>(gyr: &V<T>, acc: &V<T>, mag: Option<&V<T>>, dt: T) -> Error {
    if !dt.is_valid() || !(dt > T::zero()) {
        Error::InvalidTimeStep
    } else if !valid(gyr) || !valid(acc) || mag.is_some_and(|m| !valid(m)) {
        Error::NonFinite
    } else {
        Error::Saturated
    }
}

impl<T: Real> Ahrs<T> {
    /// The sample without its invalid sensors (cold path of [`Ahrs::step`], whose fast checks
    /// failed): an invalid `dt` or gyroscope rejects it; otherwise the accelerometer or
    /// magnetometer reading that is invalid counts as absent, and if the sample still fails
    /// (valid readings whose rotation overflows the type), both do.
    #[cold]
    #[inline(never)]
    fn step_without_invalid(
        &mut self,
        gyr: &V<T>,
        acc: &V<T>,
        mag: Option<&V<T>>,
        dt: T,
    ) -> Result<Status, Error> {
        if !dt.is_valid() || !(dt > T::zero()) {
            return Err(Error::InvalidTimeStep);
        }
        if !valid(gyr) {
            return Err(Error::NonFinite);
        }
        let zero = [T::zero(); 3];
        // keep each reading that is valid on its own; if the sample still fails, drop the
        // accelerometer, then the magnetometer, then both (the first that passes is taken)
        let acc_valid = valid(acc);
        let mag_valid = mag.is_some_and(|m| valid(m));
        let tries = [
            (acc_valid, mag_valid),
            (false, mag_valid),
            (acc_valid, false),
            (false, false),
        ];
        let mut result = Err(Error::Saturated);
        for (i, &(keep_acc, keep_mag)) in tries.iter().enumerate() {
            if i > 0 && (tries[..i].contains(&(keep_acc, keep_mag)) || result.is_ok()) {
                continue;
            }
            let a = if keep_acc { acc } else { &zero };
            let m = if keep_mag { mag } else { None };
            result = self
                .step::<false>(gyr, a, m, dt)
                .map(|st| (st, !keep_acc, !keep_mag));
            if !matches!(result, Err(Error::Saturated)) {
                break;
            }
        }
        let (mut st, acc_rejected, mag_rejected) = result?;
        st.acc_rejected = acc_rejected;
        st.mag_rejected = mag.is_some() && mag_rejected;
        self.s.status = st;
        Ok(st)
    }

    /// Every sample: validation, the strapdown integration of the gyroscope, the rest test of
    /// the sample and its share of the block sums. The sample that completes a block of
    /// [`AhrsConfig::correction_interval`](super::AhrsConfig::correction_interval) (and the
    /// first one) also runs [`Ahrs::correct`]. `FALLBACK`: a sample that fails a check goes to
    /// [`Ahrs::step_without_invalid`] (which calls this without it).
    #[inline(always)]
    pub(super) fn step<const FALLBACK: bool>(
        &mut self,
        gyr: &V<T>,
        acc: &V<T>,
        mag: Option<&V<T>>,
        dt: T,
    ) -> Result<Status, Error> {
        if !(dt > T::zero()) {
            return Err(Error::InvalidTimeStep);
        }
        // Floats: an invalid input makes the values computed from it invalid, and those are
        // checked below (so the inputs need no test of their own). Fixed point: saturated
        // inputs are valid numbers to the arithmetic, so they are tested here.
        if !inputs_valid(gyr, acc, mag, dt) {
            return self.reject::<FALLBACK>(gyr, acc, mag, dt);
        }
        // No zero test: a zero reading is a reading without a direction (see `update`); the
        // readings are not normalised here, so nothing divides by their norm.
        let hdt = dt * T::HALF;
        let h = scale3(&sub3(gyr, &self.s.bias), hdt);
        let Some(q) = integrate(&self.s.q, &h) else {
            // the gyroscope's step cannot be integrated: the sample is rejected whatever its
            // other readings (NonFinite for an invalid gyroscope, else Saturated)
            return Err(input_error(gyr, &[T::zero(); 3], None, dt));
        };
        let still = self.s.sample_is_still(&self.c, gyr, acc);

        // The block ends at the sample that brings its duration nearest to the interval (not the
        // first one past it: Σ Δt carries the type's rounding of Δt, and a boundary that
        // depends on it would differ between scalar types).
        let t = self.s.blk_t + dt;
        if self.s.started && t + hdt < self.c.interval {
            return match self.s.accumulate(&q, &h, acc, mag, dt, t, still) {
                Some(status) => Ok(status),
                None => self.reject::<FALLBACK>(gyr, acc, mag, dt),
            };
        }
        match BlockEnd::new(gyr, acc, mag, dt, t, q, still) {
            Some(end) => self.correct(&end),
            None => self.reject::<FALLBACK>(gyr, acc, mag, dt),
        }
    }

    /// A sample that failed a check: retried without its invalid readings (`FALLBACK`), or
    /// its error.
    #[inline(always)]
    fn reject<const FALLBACK: bool>(
        &mut self,
        gyr: &V<T>,
        acc: &V<T>,
        mag: Option<&V<T>>,
        dt: T,
    ) -> Result<Status, Error> {
        if FALLBACK {
            self.step_without_invalid(gyr, acc, mag, dt)
        } else {
            Err(input_error(gyr, acc, mag, dt))
        }
    }
}

/// `q ⊗ exp(h)` for the half rotation vector `h = (ω − b) Δt / 2`, scaled by the Newton factor
/// of `q`; `None` when `|h|` is beyond the type's range.
///
/// Below `|h|² = 1e-2`, `sin|h|/|h|` and `cos|h|` to `h⁶` (the series of `rexp`, one term
/// shorter: truncation below `|h|⁸/40320 ≤ 2.5e-13` at the limit, and so is the step's norm
/// error `|dq|² − 1`, which the next sample removes; below 1e-22 for 1 rad/s at 100 Hz).
/// Above it, `|h|` without forming `h²` (which saturates 32-bit fixed point above 11 rad), and
/// the axis before the sine: `(sin a)/a` loses its relative precision in fixed point when `a`
/// is large (the axis `h/a` is exact to the last bit).
///
/// The Newton factor of the previous `q` (`|q|² = 1 + e` → `f = (3 − |q|²)/2`) scales the
/// product: it removes `e` as `renorm_newton` would, but is computed from `q` alongside the
/// product instead of after it, so the per-sample dependency chain `q → q` is one product and
/// one scaling long. This sample's rounding (a few ε) is removed by the next.
#[inline(always)]
pub(super) fn integrate<T: Real>(q: &Q<T>, h: &V<T>) -> Option<Q<T>> {
    let h2 = dot3(h, h);
    let dq = if series_applies(h2) {
        exp_series(h, h2)
    } else {
        exp_exact(h)?
    };
    Some(rotate_step(q, &dq))
}

/// Does `exp(h)` take the series (`|h|² = h2` below its limit; `false` for an invalid `h2`)?
#[inline(always)]
pub(super) fn series_applies<T: Real>(h2: T) -> bool {
    h2 <= T::from_f64(1e-2)
}

/// `exp(h)` by the series (see [`integrate`]), `h2 = |h|²`.
#[inline(always)]
pub(super) fn exp_series<T: Real>(h: &V<T>, h2: T) -> Q<T> {
    let (f, w) = sinc_cos_series::<T, 3>(h2);
    [w, h[0] * f, h[1] * f, h[2] * f]
}

/// `exp(h)` by its trigonometry (see [`integrate`]); `None` when `|h|` is invalid.
#[inline(always)]
pub(super) fn exp_exact<T: Real>(h: &V<T>) -> Option<Q<T>> {
    let a = T::hypot3(h[0], h[1], h[2]);
    if !a.is_valid() {
        return None;
    }
    let (sa, ca) = a.sin_cos();
    Some([ca, h[0] / a * sa, h[1] / a * sa, h[2] / a * sa])
}

/// `q ⊗ dq` scaled by the Newton factor of `q` (see [`integrate`]).
#[inline(always)]
pub(super) fn rotate_step<T: Real>(q: &Q<T>, dq: &Q<T>) -> Q<T> {
    scale4(&qmul(q, dq), newton_factor(q))
}

impl<T: Real> State<T> {
    /// The rest test of one sample: every sample of the block so far passed, and this one's
    /// deviations from the rest low-passes are below the thresholds (the first sample passes).
    #[inline(always)]
    fn sample_is_still(&self, c: &Coeffs<T>, gyr: &V<T>, acc: &V<T>) -> bool {
        self.blk_still && (!self.started || self.near_rest_lowpass(c, gyr, acc))
    }

    /// Are the sample's deviations from the rest low-passes below the thresholds?
    #[inline(always)]
    pub(super) fn near_rest_lowpass(&self, c: &Coeffs<T>, gyr: &V<T>, acc: &V<T>) -> bool {
        let dg = sub3(gyr, &self.gyr_lp);
        let da = sub3(acc, &self.acc_lp_s);
        dot3(&dg, &dg) < c.rest_th_gyr2 && dot3(&da, &da) < c.rest_th_acc2
    }

    /// A sample inside a block: the new `q` and the block sums `Σ h`, `Σ (q a q*) Δt`,
    /// `Σ (q m q*) Δt` (`q_δ ⊗ q_acc` is constant within a block, so these are the
    /// quasi-inertial sums, with `q_gyr`, rotated by it). `None`, state untouched, when the
    /// rotated sums are invalid (a float reading near the type's largest value overflows in
    /// the rotation; in floats they also carry any invalid reading). Not tested: `h` (an invalid
    /// or too large one fails `integrate`), `q` (a product of unit quaternions), `Σ h` and
    /// `Σ Δt` (the block is shorter than the interval, ≤ 0.5 s).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn accumulate(
        &mut self,
        q: &Q<T>,
        h: &V<T>,
        acc: &V<T>,
        mag: Option<&V<T>>,
        dt: T,
        t: T,
        still: bool,
    ) -> Option<Status> {
        let kd = dt * rot_scale::<T>();
        let ai = qrot(q, &scale3(acc, kd));
        let sh = add3(&self.blk_h, h);
        let si = add3(&self.blk_an, &ai);
        let (sm, tm) = match mag {
            Some(m) => (
                add3(&self.blk_mn, &qrot(q, &scale3(m, kd))),
                self.blk_tm + dt,
            ),
            None => (self.blk_mn, self.blk_tm),
        };
        if !sum_valid(&sums_to_check(&si, &sm)) {
            return None;
        }
        let s = self;
        s.q = *q;
        s.blk_t = t;
        s.blk_h = sh;
        s.blk_an = si;
        s.blk_mn = sm;
        s.blk_tm = tm;
        s.blk_still = still;
        s.set_in_block_status();
        Some(s.status)
    }

    /// The status of a sample inside a block: the last correction's flags, nothing rejected.
    #[inline(always)]
    pub(super) fn set_in_block_status(&mut self) {
        self.status.corrected = false;
        self.status.acc_rejected = false;
        self.status.mag_rejected = false;
    }
}

/// The six block sums whose validity decides whether a sample inside a block is accepted (in
/// the order [`sum_valid`] adds them).
#[inline(always)]
pub(super) fn sums_to_check<T: Real>(an: &V<T>, mn: &V<T>) -> [T; 6] {
    [an[0], an[1], an[2], mn[0], mn[1], mn[2]]
}

impl<T: Real> State<T> {
    /// `(1/T, Δt/T)` for a block of duration `T` ending with a sample of step `Δt`: the weights
    /// of the earlier sums and of the last sample in the means `x̄ = Σ x Δt / T`. A block of one
    /// sample (the first one, or one with `Δt ≥` the interval) takes the sample as is, `(0, 1)`:
    /// `1/T` of a short first step may not be representable in fixed point.
    #[inline(always)]
    pub(super) fn block_weights(&self, last_dt: T, t: T) -> (T, T) {
        if self.blk_t > T::zero() {
            let inv = T::one() / t;
            (inv, last_dt * inv)
        } else {
            (T::zero(), T::one())
        }
    }

    /// The block means of the gyroscope (sensor frame), of the specific force in the sensor
    /// frame (for the rest low-pass) and in the quasi-inertial frame (in units of gravity, for
    /// the inclination), and a new empty block. `head`: `(cos δ, sin δ)`.
    // parallel arrays are indexed together: a range loop is the clearest form
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub(super) fn take_block_means(
        &mut self,
        c: &Coeffs<T>,
        x: &BlockEnd<T>,
        inv: T,
        w: T,
        head: (T, T),
    ) -> (V<T>, V<T>, V<T>) {
        let s = self;
        let zero = T::zero();
        let mut gyr = [zero; 3];
        let mut a_n = [zero; 3];
        for i in 0..3 {
            gyr[i] = s.bias[i] + s.blk_h[i] * (T::TWO * inv) + (x.gyr[i] - s.bias[i]) * w;
            a_n[i] = s.blk_an[i] * inv + x.a_n[i] * w;
        }
        // The sensor-frame mean (for the rest low-pass) is the mean rotated back by the last q:
        // exact without rotation, and off by at most the rotation within the block (0.08° at
        // the rest threshold of 2 °/s over 0.04 s) otherwise, when the gyroscope test already
        // fails.
        let a_s = scale3(&qrot(&conj(&x.q), &a_n), rot_unscale());
        let a_i = scale3(
            &qrot(&conj(&s.q_acc), &to_6d(head, &a_n)),
            c.inv_g * rot_unscale(),
        );
        s.blk_t = zero;
        s.blk_h = [zero; 3];
        s.blk_an = [zero; 3];
        s.blk_mn = [zero; 3];
        s.blk_tm = zero;
        s.blk_still = true;
        (gyr, a_s, a_i)
    }
}
