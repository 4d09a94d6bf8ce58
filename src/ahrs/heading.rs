//! The heading: `q_δ`, a rotation about the vertical only, so the magnetometer can change the
//! heading but never the inclination.
//!
//! The block's mean field in the corrected 6D frame gives a horizontal direction; `δ` moves
//! towards the angle that aligns it with north (or with [`AhrsConfig::mag_field`]'s horizontal
//! direction) with the gain of a scalar Kalman filter of the heading offset whose process noise
//! grows with the rotation rate, `Q ∝ ω₀² + |ω|²` (`ω` the bias-corrected block-mean rate,
//! `ω₀` = [`AhrsConfig::mag_min_rate`]): the gyroscope's heading drift comes mostly from
//! rotation (scale-factor and misalignment errors), and the magnetometer's heading errors depend
//! on the orientation, so they average out only over many orientations.
//!
//! The filter is kept in its time form `t = R/P`, the seconds of magnetometer headings the
//! estimate is worth: time passing divides it, `t ← t/(1 + t T q)`,
//! `q = (ω₀² + |ω|²)/(τ_mag ω₁)²` (`ω₁` one turn per second), and a block of duration `T` that
//! corrects adds `T`, with gain `T/(t + T)`. The steady state is the time constant
//! `τ_mag ω₁/√(ω₀² + |ω|²)`: 36 s at rest and 8.7 s at one turn per second with the defaults
//! (`τ_mag ω₁/|ω|` without the floor, so `τ_mag` itself at one turn per second). A disturbed block adds nothing (after
//! [`AhrsConfig::mag_max_rejection_time`] of rejection, its duration divided by
//! [`AhrsConfig::mag_rejection_factor`]); `t = 0` at start-up makes the first gain 1.

use super::quat::{dot3, head_cos_sin, scale3, sub3, V};
#[cfg(doc)]
use super::AhrsConfig;
use super::{running_mean_gain, Coeffs, State};
use crate::so3::sinc_cos_series;
use crate::Real;

impl<T: Real> State<T> {
    /// The heading filter's step with the block's field `m_e` in the corrected 6D frame (its
    /// horizontal norm `hh`), mean rate `gyr` and disturbance verdict `dist`. Returns whether
    /// the heading was corrected.
    #[inline(always)]
    pub(super) fn correct_heading(
        &mut self,
        c: &Coeffs<T>,
        m_e: &V<T>,
        hh: T,
        gyr: &V<T>,
        dist: bool,
        dt: T,
    ) -> bool {
        let s = self;
        let one = T::one();
        let zero = T::zero();
        // Gain: a scalar Kalman filter of the heading offset, in its time form (see
        // `head_t`). The block's heading counts for its duration (less after a long
        // rejection, nothing while rejected). Time passing with rotation rate ω first
        // takes information away: t ← t / (1 + t T q), q = (ω₀² + |ω|²)/(τ_mag ω₁)².
        let w = if !dist {
            s.reject_t = (s.reject_t - c.mag_reject_factor * dt).max(zero);
            one
        } else if s.reject_t <= c.mag_max_reject_t {
            s.reject_t = (s.reject_t + dt).min(c.mag_max_reject_t + dt);
            zero
        } else {
            c.inv_mag_reject_factor
        };
        // (t = 0, no information yet, has none to lose: skipping it also keeps 0 × ∞ out
        // when a tiny τ_mag makes q overflow)
        if s.head_t > zero {
            let wr = scale3(&sub3(gyr, &s.bias), c.inv_tau_rate);
            let q = c.head_q0 + dot3(&wr, &wr);
            s.head_t = s.head_t / (one + s.head_t * dt * q);
        }
        // then the block adds its (weighted) duration: the running mean's gain
        let k = if w > zero && hh > zero {
            running_mean_gain(&mut s.head_t, dt * w, c.head_t_max)
        } else {
            zero
        };
        if !(k > zero) {
            return false;
        }
        let [ch, sh] = s.head;
        let (cd, sd) = head_cos_sin(&s.head);
        let x9 = cd * m_e[0] - sd * m_e[1];
        let y9 = sd * m_e[0] + cd * m_e[1];
        let [tx, ty] = c.target;
        let cross = x9 * ty - y9 * tx;
        let dot = x9 * tx + y9 * ty;
        // e = atan2(cross, dot); |(x9, y9)| = hh. Within 30° of the target (the steady
        // state) and at a small gain, e = asin(cross/hh) ≈ σ(1 + σ²/6) (error < 0.3 % of
        // e at 30°, i.e. a gain change, no bias); otherwise exact.
        let e = if k < T::from_f64(0.01) && dot > zero && cross.abs() < T::HALF * hh {
            let sg = cross / hh;
            sg * (one + sg * sg * T::from_f64(1.0 / 6.0))
        } else {
            cross.atan2(dot)
        };
        let (sp, cp) = sin_cos_small(k * e * T::HALF);
        let mut hq = [ch * cp - sh * sp, sh * cp + ch * sp];
        let f = one + T::HALF - T::HALF * (hq[0] * hq[0] + hq[1] * hq[1]);
        hq[0] *= f;
        hq[1] *= f;
        s.head = hq;
        true
    }
}

/// `(sin φ, cos φ)`: Taylor series for `|φ| ≤ 0.05` (to φ⁴: error below `φ⁷/5040 < 2e-13`),
/// exact otherwise.
#[inline(always)]
fn sin_cos_small<T: Real>(phi: T) -> (T, T) {
    if phi.abs() <= T::from_f64(0.05) {
        let (s, c) = sinc_cos_series::<T, 2>(phi * phi);
        (phi * s, c)
    } else {
        phi.sin_cos()
    }
}
