//! Inclination: the specific force low-passed in the quasi-inertial frame, and the rotation
//! `q_acc` about horizontal axes that makes it point exactly up.
//!
//! The block-mean specific force, rotated into the quasi-inertial frame I (where gravity is
//! constant), goes through a second-order Butterworth low-pass `y'' = ω²(u − y) − √2 ω y'`,
//! `ω = √2/τ` ([`AhrsConfig::tau_acc`]), integrated semi-implicitly (`ω T ≪ 1`); during its
//! first `τ` it takes the running mean instead, so the first block already gives the
//! inclination. In an inertial frame the linear acceleration integrates to a bounded velocity
//! change, so its low-pass tends to zero while gravity stays: the filtered vector is gravity
//! even during strong translational motion. The rotation matrix S → E goes through the same
//! filter, for the bias-in-motion model ([`super::rest`]).
//!
//! The correction is the minimal rotation taking the filtered vector `a_e` to "up" (NED −z):
//! axis `a_e × (0, 0, −1)`, angle `θ` with `tan θ = |p|`, `p = (a_x, a_y)/(−a_z)`. In the steady
//! state (`|p| ≤ 0.05`) a series without square root; otherwise the exact form.

use super::quat::{lp3, norm2_4, qmul, qrot, renorm_newton, Q, V};
#[cfg(doc)]
use super::AhrsConfig;
use super::{running_mean_gain, Coeffs, State};
use crate::Real;

impl<T: Real> State<T> {
    /// The low-pass step with the block's quasi-inertial specific force `a_i` and 6D
    /// orientation `q6`, then the inclination correction `qc` (applied to `q_acc`; the bias
    /// step in motion follows it unless at `rest`). Returns `qc`, `None` for a zero vector.
    // parallel arrays are indexed together: a range loop is the clearest form
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub(super) fn correct_inclination(
        &mut self,
        c: &Coeffs<T>,
        a_i: &V<T>,
        q6: &Q<T>,
        rest: bool,
        dt: T,
    ) -> Option<Q<T>> {
        let s = self;
        let one = T::one();
        let zero = T::zero();
        // ---- accelerometer low-pass in the quasi-inertial frame ----
        // second-order Butterworth y'' = ω²(u − y) − √2 ω y', ω = √2/τ, integrated
        // semi-implicitly (ω T ≪ 1); the first τ seconds take the running mean instead
        let r6 = rot_matrix(q6);
        let init = s.t_acc_init < c.tau_acc;
        if init {
            let k = running_mean_gain(&mut s.t_acc_init, dt, c.tau_acc);
            lp3(&mut s.acc_lp, a_i, k);
            for i in 0..6 {
                s.r_lp[i] += k * (r6[i] - s.r_lp[i]);
            }
        } else {
            let kw = dt * c.w2;
            let kd = dt * c.two_zeta_w;
            for i in 0..3 {
                s.acc_lpv[i] += kw * (a_i[i] - s.acc_lp[i]) - kd * s.acc_lpv[i];
                s.acc_lp[i] += dt * s.acc_lpv[i];
            }
            if c.bias_motion_on {
                for i in 0..6 {
                    s.r_lpv[i] += kw * (r6[i] - s.r_lp[i]) - kd * s.r_lpv[i];
                    s.r_lp[i] += dt * s.r_lpv[i];
                }
            }
        }

        // ---- inclination correction: rotate the filtered vector to "up" (NED −z) ----
        let a_e = qrot(&s.q_acc, &s.acc_lp);
        let a_z = a_e[2];
        // The minimal rotation taking a_e/|a_e| to "up" (0, 0, −1) has the axis
        // a_e × (0,0,−1) ∝ (−a_y, a_x, 0) and the angle θ with tan θ = |p|, p = (a_x, a_y)/(−a_z).
        let inv = one / -a_z;
        let (px, py) = (a_e[0] * inv, a_e[1] * inv);
        let lim = T::from_f64(0.05);
        // (ratios, not squares: no underflow of tiny vectors; a saturated or infinite `inv`
        // fails the test unless the horizontal part is exactly zero, when q = 1 is exact)
        let small = a_z < zero && px.abs() <= lim && py.abs() <= lim;
        let qc = if small {
            // The steady state (q_acc follows the filtered vector every block, θ ≲ 1e-2):
            // q ∝ [1, tan(θ/2) axis] with tan(θ/2)/tan θ = 1/(1 + √(1 + t²))
            // = (1 − t²/4 + t⁴/8 − 5t⁶/64)/2, t² = |p|² ≤ 5e-3 (next term below 2e-10
            // relative: an error of the correction angle, not of the norm), normalised by
            // (1 + x)^(−1/2) = 1 − x/2 + 3x²/8, x = tan²(θ/2) ≤ 1.3e-3 (next term below 1e-9;
            // `renorm_newton` below removes the rest). No square root.
            let t2 = px * px + py * py;
            let f = T::HALF
                * (one
                    - t2 * T::from_f64(0.25)
                        * (one - t2 * T::HALF * (one - t2 * T::from_f64(0.625))));
            let (qx, qy) = (-py * f, px * f);
            let x = qx * qx + qy * qy;
            let r = one - x * T::HALF * (one - x * T::from_f64(0.75));
            Some([r, qx * r, qy * r, zero])
        } else {
            large_tilt_correction(a_e)
        };
        if let Some(qc) = &qc {
            s.q_acc = qmul(qc, &s.q_acc);
            if c.bias_motion_on && !rest && !init {
                s.track_bias_in_motion(c, qc);
            }
        }
        renorm_newton(&mut s.q_acc);
        qc
    }
}

/// The exact minimal rotation taking `a_e/|a_e|` to "up" (0, 0, −1), `None` for a zero vector.
/// With `u = a_e/|a_e|` (normalised first: in fixed point the products of a short vector would
/// lose the unit norm): `q ∝ [1 − u_z, −u_y, u_x, 0]`, `|q|² = 2(1 − u_z)`. For u_z > 0 (more
/// than a quarter turn away) that is ill-conditioned, so turn half a turn about x first
/// (u → (u_x, −u_y, −u_z)): `q ∝ [−u_y, 1 + u_z, 0, −u_x]`, `|q|² = 2(1 + u_z)`. Used at
/// start-up and after shocks; the steady state takes the series in the inclination step of
/// `correct_inclination`.
#[inline(never)]
fn large_tilt_correction<T: Real>(a_e: V<T>) -> Option<Q<T>> {
    let one = T::one();
    let zero = T::zero();
    let an = T::hypot3(a_e[0], a_e[1], a_e[2]);
    if !(an > zero) {
        return None;
    }
    let u = [a_e[0] / an, a_e[1] / an, a_e[2] / an];
    let q = if u[2] <= zero {
        [one - u[2], -u[1], u[0], zero]
    } else {
        [-u[1], one + u[2], zero, -u[0]]
    };
    // normalised by its own norm, not the closed form √(2(1 ∓ u_z)): the two agree for a unit
    // u, but in fixed point a vector a few LSB long has a quantised norm, so u is not unit
    let n = (norm2_4(&q)).sqrt();
    if !(n > zero) {
        return None;
    }
    Some([q[0] / n, q[1] / n, q[2] / n, q[3] / n])
}

/// Rows 0 and 1 (the horizontal E axes in S coordinates) of the rotation matrix of
/// `v_e = q v_s q*`, row-major.
#[inline(always)]
fn rot_matrix<T: Real>(q: &Q<T>) -> [T; 6] {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let two = T::TWO;
    let one = T::one();
    [
        one - two * (y * y + z * z),
        two * (x * y - w * z),
        two * (x * z + w * y),
        two * (x * y + w * z),
        one - two * (x * x + z * z),
        two * (y * z - w * x),
    ]
}
