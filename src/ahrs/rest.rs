//! Rest detection and the gyroscope bias.
//!
//! * **Rest**: the block-mean gyroscope and accelerometer are low-passed in the sensor frame
//!   (time constant [`AhrsConfig::rest_filter_tau`]); every sample of a block must stay within
//!   [`AhrsConfig::rest_th_gyr`] / [`AhrsConfig::rest_th_acc`] of those low-passes (tested per
//!   sample in the strapdown step), the low-passed rate within [`AhrsConfig::bias_clip`], for
//!   [`AhrsConfig::rest_min_time`]. At rest the true rate is zero, so the low-passed gyroscope
//!   **is** the bias: the estimate converges to it, `b ← b + k (ḡ − b)`, `k = T/τ_rest`.
//! * **Bias in motion**: a bias error `e` makes `q_gyr` drift at the rate `e`, which reaches the
//!   inclination low-pass through the same filter: the correction `c` is about `−LP(R_ES) e T`
//!   (horizontal part). A gradient step on that model, `b ← b − LP(R)ᵀ c / τ_motion`, clipped
//!   to [`AhrsConfig::bias_clip`], tracks the bias in the two axes gravity observes.

use super::quat::{lp3, Q, V};
#[cfg(doc)]
use super::AhrsConfig;
use super::{Coeffs, State};
use crate::Real;

impl<T: Real> State<T> {
    /// The rest test of a block with mean rate `gyr` and sensor-frame specific force `a_s`
    /// (`still`: every sample of the block passed the per-sample test), and the bias update at
    /// rest. Returns whether the block is at rest.
    #[inline(always)]
    pub(super) fn detect_rest(
        &mut self,
        c: &Coeffs<T>,
        gyr: &V<T>,
        a_s: &V<T>,
        still: bool,
        dt: T,
    ) -> bool {
        let s = self;
        let one = T::one();
        let zero = T::zero();
        if !s.started {
            s.gyr_lp = *gyr;
            s.acc_lp_s = *a_s;
        }
        let kr = (dt * c.inv_rest_tau).min(one);
        lp3(&mut s.gyr_lp, gyr, kr);
        lp3(&mut s.acc_lp_s, a_s, kr);
        let still = still && s.gyr_lp.iter().all(|x| x.abs() <= c.bias_clip);
        s.rest_t = if still {
            (s.rest_t + dt).min(c.rest_min_t)
        } else {
            zero
        };
        let rest = still && s.rest_t >= c.rest_min_t;
        if rest {
            let kb = (dt * c.inv_tau_bias_rest).min(one);
            lp3(&mut s.bias, &s.gyr_lp, kb);
        }
        rest
    }

    /// The bias step in motion from the inclination correction `qc` (see the module docs).
    #[inline(always)]
    pub(super) fn track_bias_in_motion(&mut self, c: &Coeffs<T>, qc: &Q<T>) {
        let s = self;
        let cx = T::TWO * qc[1];
        let cy = T::TWO * qc[2];
        let r = &s.r_lp;
        let k = c.inv_tau_bias_motion;
        for i in 0..3 {
            let v = r[i] * cx + r[3 + i] * cy;
            s.bias[i] = (s.bias[i] - v * k).clamp(-c.bias_clip, c.bias_clip);
        }
    }
}
