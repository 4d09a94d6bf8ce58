//! The magnetic field of a block: its mean in the quasi-inertial frame, the reference it is
//! judged against, and the disturbance test.
//!
//! The Earth's field has a fixed norm and dip at a place. A block whose mean field departs
//! from the reference by more than [`AhrsConfig::mag_norm_th`] (relative norm) or
//! [`AhrsConfig::mag_dip_th`] (dip) is disturbed and does not correct the heading. The
//! reference is estimated from the data: the first field that stays consistent for
//! [`AhrsConfig::mag_new_first_time`] becomes it; it is tracked while undisturbed
//! ([`AhrsConfig::tau_mag_ref`], after [`AhrsConfig::mag_min_undisturbed_time`] of agreement);
//! a different field that stays consistent for [`AhrsConfig::mag_new_time`] while the sensor
//! rotates faster than [`AhrsConfig::mag_new_min_gyr`] replaces it (a homogeneous field keeps
//! its norm and dip under rotation, a local disturbance does not).

use super::quat::{dot3, lp3, scale3, V};
use super::strapdown::{rot_unscale, BlockEnd};
#[cfg(doc)]
use super::AhrsConfig;
use super::{to_6d, Coeffs, State};
use crate::{Error, Real};

/// Magnetic reference `[norm, cos dip, sin dip]` (dip positive downwards).
pub(super) type MagRef<T> = [T; 3];

impl<T: Real> State<T> {
    /// The block's mean field in the 6D frame, as a unit vector and a norm; `None` without
    /// magnetometer readings or for a zero mean (fields that cancelled: no direction). `inv`,
    /// `w`: `1/T` and the last sample's weight `Δt/T`; `head`: `(cos δ, sin δ)`. Samples
    /// without a reading count as zero in `m' = Σ m Δt / T`, which scales it by
    /// `f = T_m / T`: the norm is `|m'|/f`.
    #[inline(always)]
    pub(super) fn block_mean_field(
        &self,
        x: &BlockEnd<T>,
        inv: T,
        w: T,
        head: (T, T),
    ) -> Result<Option<(V<T>, T)>, Error> {
        let one = T::one();
        let zero = T::zero();
        if !(x.mag_n.is_some() || self.blk_tm > zero) {
            return Ok(None);
        }
        let (now, wm) = match x.mag_n {
            Some(m) => (m, w),
            None => ([zero; 3], zero),
        };
        let b = &self.blk_mn;
        let m = [
            b[0] * inv + now[0] * wm,
            b[1] * inv + now[1] * wm,
            b[2] * inv + now[2] * wm,
        ];
        let f = self.blk_tm * inv + wm;
        let n = T::hypot3(m[0], m[1], m[2]);
        // (f = 1 unless the block had 6D updates)
        let mn = (if f == one { n } else { n / f }) * rot_unscale::<T>();
        if !n.is_valid() || !mn.is_valid() {
            return Err(Error::Saturated);
        }
        // a zero mean (fields that cancelled over the block) gives no direction: no
        // heading correction in this block
        Ok((n > zero).then(|| {
            // one division instead of three, unless 1/n is beyond the type's range
            let r = one / n;
            let u = if r.is_valid() {
                scale3(&m, r)
            } else {
                [m[0] / n, m[1] / n, m[2] / n]
            };
            (to_6d(head, &u), mn)
        }))
    }

    /// Judges the block's field `cur` (`[norm, cos dip, sin dip]`) against the reference and
    /// tracks the reference and the candidate for a new one. Returns whether it is disturbed.
    #[inline(always)]
    pub(super) fn judge_field(&mut self, c: &Coeffs<T>, cur: &MagRef<T>, dt: T) -> bool {
        let s = self;
        let one = T::one();
        let zero = T::zero();
        let cur = *cur;
        let k_ref = (dt * c.inv_tau_mag_ref).min(one);
        let mut dist = s.status.mag_disturbed;
        if s.mag_ref_valid {
            if mag_close(&cur, &s.mag_ref, c) {
                s.undist_t = (s.undist_t + dt).min(c.mag_min_undist_t);
                if s.undist_t >= c.mag_min_undist_t {
                    dist = false;
                    lp3(&mut s.mag_ref, &cur, k_ref);
                }
            } else {
                s.undist_t = zero;
                dist = true;
            }
        } else {
            dist = false;
        }
        // candidate for a (new) reference
        if s.cand[0] > zero && mag_close(&cur, &s.cand, c) {
            let g2 = dot3(&s.gyr_lp, &s.gyr_lp);
            if !s.mag_ref_valid || g2 >= c.mag_new_min_gyr2 {
                s.cand_t = (s.cand_t + dt).min(c.mag_new_t);
            }
            lp3(&mut s.cand, &cur, k_ref);
            if (dist || !s.mag_ref_valid)
                && (s.cand_t >= c.mag_new_t || (!s.mag_ref_valid && s.cand_t >= c.mag_new_first_t))
            {
                s.mag_ref = s.cand;
                s.mag_ref_valid = true;
                dist = false;
                s.undist_t = c.mag_min_undist_t;
            }
        } else {
            s.cand_t = zero;
            s.cand = cur;
        }
        dist
    }
}

/// Does the field `cur` (`[norm, cos dip, sin dip]`) agree with the reference `r` within the
/// norm and dip thresholds (the dip test is `|sin(dip_cur − dip_ref)| < sin(th)` on the same
/// side)?
#[inline(always)]
fn mag_close<T: Real>(cur: &MagRef<T>, r: &MagRef<T>, c: &Coeffs<T>) -> bool {
    (cur[0] - r[0]).abs() < c.mag_norm_th * r[0]
        && (cur[2] * r[1] - cur[1] * r[2]).abs() < c.sin_dip_th
        && cur[1] * r[1] + cur[2] * r[2] > T::zero()
}
