//! [`Ahrs`]: the accurate estimator for real motion (gyro bias, rest detection, acceleration- and
//! magnetic-disturbance robustness), generic over [`Real`].
//!
//! # Frames and conventions
//! * The body frame is the **sensor frame S**, whatever its axes are: the estimator never
//!   assumes FRD. The reference frame is **NED** with north = the direction of the local
//!   **horizontal magnetic field** (heading zero is magnetic north) unless a known field is
//!   passed ([`AhrsConfig::mag_field`]).
//! * The accelerometer measures specific force: at rest it reads `+g` along the axis that
//!   points **up** (NED `−z`). Any unit; [`AhrsConfig::gravity`] gives its value at rest
//!   (9.81 for m/s²). The magnetometer may use any unit (its norm is compared with a reference
//!   estimated from the data).
//! * Outputs follow the crate: [`Ahrs::quaternion`] rotates S vectors into NED,
//!   `v_n = q v_s q*` (`w ≥ 0`), and [`Ahrs::dcm`] is `R = C_{s←n}` (`v_s = R v_n`). For a
//!   sensor mounted as FRD these are the crate's body quaternion and DCM. [`enu_from_ned`] gives
//!   the ENU-referenced quaternion (the BROAD convention `q_ES = q_EN ⊗ q_NS`).
//!
//! # Structure (after Laidig and Seel's VQF, 2023)
//! The orientation is the product of three parts, `q = q_δ ⊗ q_acc ⊗ q_gyr`:
//! 1. `q_gyr` (S → a quasi-inertial frame I) integrates the bias-corrected gyroscope exactly
//!    (`q ← q ⊗ exp(ω Δt / 2)`, series for small angles).
//! 2. The specific force is rotated into I and low-passed there by a critically damped
//!    second-order Butterworth low-pass (time constant [`AhrsConfig::tau_acc`]). In an inertial frame the
//!    linear acceleration integrates to a bounded velocity change, so its low-pass tends to
//!    zero, while gravity stays constant: the filtered vector is gravity even during strong
//!    translational motion. `q_acc` (a rotation about horizontal axes only) is updated so that
//!    the filtered vector points exactly up. Limit: an acceleration sustained for longer than
//!    `tau_acc` (a vehicle accelerating or turning) is indistinguishable from a tilt without
//!    velocity aiding, and tilts the estimate (no norm test helps: a horizontal acceleration
//!    `h` tilts the filtered vector by `atan h` long before its norm `√(1+h²)` departs from
//!    `g` enough to be detected, and a vertical one changes the norm without tilting).
//! 3. `q_δ` is a rotation about the **vertical** axis only, so the magnetometer can change the
//!    heading but never the inclination. The magnetometer, rotated by `q_acc ⊗ q_gyr`, gives a
//!    horizontal direction; `δ` moves towards the angle that aligns it with north, with the
//!    gain of a scalar Kalman filter (below).
//!
//! The state holds `q` itself (so reading it costs nothing), `q_acc` and `q_δ`; every sample
//! integrates `q ← q ⊗ exp(ω Δt / 2)`, and a correction recovers `q_gyr = (q_δ ⊗ q_acc)* ⊗ q`,
//! updates `q_acc` and `q_δ` and recomposes `q`.
//!
//! Supporting mechanisms, each with its physical reason:
//! * **Rest detection**: the gyroscope and accelerometer deviations from their own low-pass
//!   (time constant [`AhrsConfig::rest_filter_tau`]) stay below thresholds a resting MEMS IMU
//!   does not exceed, for [`AhrsConfig::rest_min_time`]. At rest the true rate is zero, so the
//!   low-passed gyroscope **is** the bias: the bias estimate converges to it with time
//!   constant [`AhrsConfig::tau_bias_rest`].
//! * **Bias in motion**: a bias error `e` makes `q_gyr` drift at the rate `e`; the inclination
//!   correction cancels that drift, so its rate, rotated into S, is `−e` in the two axes that
//!   gravity observes. Integrating it with time constant [`AhrsConfig::tau_bias_motion`]
//!   (≫ `tau_acc`, which averages out the residual linear acceleration) tracks the bias. Bias
//!   estimates are clipped to [`AhrsConfig::bias_clip`].
//! * **Magnetic disturbance**: the Earth's field has a fixed norm and dip at a place;
//!   a reading whose norm or dip departs from the reference by more than
//!   [`AhrsConfig::mag_norm_th`] / [`AhrsConfig::mag_dip_th`] is disturbed and does not correct
//!   the heading (the gyroscope holds it) for up to [`AhrsConfig::mag_max_rejection_time`];
//!   after that the correction resumes at a reduced gain, so that a wrong reference cannot
//!   freeze the heading for ever. The reference is estimated from the data: the first field
//!   that stays consistent for [`AhrsConfig::mag_new_first_time`] becomes it; it is then
//!   tracked while undisturbed ([`AhrsConfig::tau_mag_ref`]); a different field that stays
//!   consistent for [`AhrsConfig::mag_new_time`] while the sensor rotates (a homogeneous field
//!   keeps its norm and dip under rotation, a local disturbance does not) replaces it.
//! * **Heading gain from the rotation rate**: the magnetometer's heading carries errors that
//!   depend on the orientation (residual hard and soft iron, field gradients), which average
//!   out only over many orientations, so it is worth averaging for as long as the gyroscope
//!   holds the heading; and the gyroscope's heading drift comes mostly from rotation (scale
//!   factor and axis misalignment errors turn a rotation into a heading error), not from time.
//!   So `δ` is a scalar Kalman filter's estimate whose process noise grows with the rotation
//!   rate: `Q ∝ ω₀² + |ω|²` (`ω` the bias-corrected block-mean rate, `ω₀` =
//!   [`AhrsConfig::mag_min_rate`] a floor for drifts without rotation). Kept in its time form
//!   `t = R/P` (the heading is as good as the mean of the last `t` seconds of magnetometer
//!   headings): a block of duration `T` that corrects adds `T` (gain `T/(t + T)`), and time
//!   divides, `t ← t/(1 + t T q)`, `q = (ω₀² + |ω|²)/(τ_mag ω₁)²`, `ω₁` one turn per second
//!   (2π rad/s). The steady state is the time constant `τ_mag ω₁ / √(ω₀² + |ω|²)`: 36 s
//!   at rest, 8.7 s at one turn per second. A rejected block adds nothing, so after a rejection
//!   in motion the heading converges faster.
//! * **Fast initial convergence**: during the first `τ` of each low-pass its gain is `T/t`, `t`
//!   the time it has run (the running mean over time, whatever the step lengths), so the first
//!   sample already gives the inclination; the heading filter starts with `t = 0`, so its first
//!   gain is 1 and it is a running mean until `t` meets its steady state.
//! * **Gyroscope calibration** (optional, [`AhrsConfig::gyro_online_calibration`]): a scale
//!   or misalignment error makes the integrated frame turn in proportion to the rotation, so
//!   gravity drifts in it; [`gyro_calibration`] regresses that drift on the rotation and
//!   corrects each block's rotation by the determined entries.
//! * **Multi-rate**: every sample integrates the gyroscope and adds to the block sums; the
//!   loops above run once per [`AhrsConfig::correction_interval`] on the block means (the
//!   specific force and the magnetometer averaged in the quasi-inertial frame, where gravity
//!   and the Earth's field are constant). Their time constants are ≥ 12 intervals, so this
//!   changes their result little (see the tests) and divides their cost by the samples per
//!   interval.
//!
//! Every update takes its own `Δt`. An invalid gyroscope or `Δt` (non-finite or saturated,
//! `Δt ≤ 0`, a gap beyond [`AhrsConfig::max_dt`]) gives a typed [`Error`] and leaves the state
//! untouched; an invalid accelerometer or magnetometer reading counts as absent for its sample
//! (see [`Ahrs::update`]); a computation that would leave an invalid value in the state is
//! rolled back ([`Error::Saturated`]).
//!
//! # Example
//! ```
//! use attitude::ahrs::{Ahrs, AhrsConfig};
//! // level, at rest, facing magnetic north (dip 60°), 100 Hz
//! let mut f = Ahrs::<f32>::new(&AhrsConfig::default()).unwrap();
//! let (c, s) = (60f32.to_radians().cos(), 60f32.to_radians().sin());
//! for _ in 0..200 {
//!     f.update([0.0; 3], [0.0, 0.0, -9.81], Some([40.0 * c, 0.0, 40.0 * s]), 0.01).unwrap();
//! }
//! let q = f.quaternion();
//! assert!((q.w - 1.0).abs() < 1e-5);
//! ```

mod batch;
mod config;
pub mod gyro_calibration;
mod heading;
mod inclination;
pub mod mag_calibration;
mod magnetic;
pub(crate) mod quat;
pub mod regression;
mod rest;
mod strapdown;

use crate::estimator::Estimator;
pub use crate::estimator::Status;
use crate::so3::{Euler, Matrix3, Quaternion};
use crate::{Error, Real};
pub use config::AhrsConfig;
use config::Coeffs;
use gyro_calibration::{GyroCalibration, GyroCalibrationEstimate, GyroCalibrationState};
use mag_calibration::{MagCalibration, MagCalibrationEstimate, MagCalibrationState};
use magnetic::MagRef;
use quat::{
    conj_head, dot3, head_cos_sin, head_mul, qmul, qrot, renorm_newton, scale3, sub3, valid, Q, V,
};
use strapdown::BlockEnd;

#[derive(Clone, Copy, Debug)]
pub(super) struct State<T> {
    started: bool,
    /// The orientation S → NED, `q_δ ⊗ q_acc ⊗ q_gyr`: integrated every sample, recomposed by
    /// each correction (`q_gyr` is not stored: it is `(q_δ ⊗ q_acc)* ⊗ q`).
    q: Q<T>,
    acc_lp: V<T>,
    acc_lpv: V<T>,
    /// low-passed rotation matrix S → E (row-major), same filter as `acc_lp`
    r_lp: [T; 6],
    r_lpv: [T; 6],
    q_acc: Q<T>,
    /// `[cos(δ/2), sin(δ/2)]` of the heading rotation about NED z.
    head: [T; 2],
    bias: V<T>,
    gyr_lp: V<T>,
    acc_lp_s: V<T>,
    rest_t: T,
    /// Time the accelerometer loop has run, up to its time constant (while below it, the loop
    /// takes the running mean).
    t_acc_init: T,
    /// The heading's information as a time: the heading offset is the mean of the last
    /// `head_t` seconds of magnetometer headings (see [`Ahrs::correct`]).
    head_t: T,
    mag_ref: MagRef<T>,
    mag_ref_valid: bool,
    cand: MagRef<T>,
    cand_t: T,
    undist_t: T,
    reject_t: T,
    /// Duration and sums of the current block (see [`Ahrs::correct`]).
    blk_t: T,
    blk_h: V<T>,
    blk_an: V<T>,
    /// `Σ (q m q*) Δt` and `Σ Δt` over the block's samples with a magnetometer.
    blk_mn: V<T>,
    blk_tm: T,
    /// Every sample of the current block passed the rest test.
    blk_still: bool,
    status: Status,
}

/// The accurate estimator (see the [module docs](self) for the model and the conventions).
#[derive(Clone, Copy, Debug)]
pub struct Ahrs<T: Real> {
    c: Coeffs<T>,
    s: State<T>,
    /// The online magnetometer calibration (outside `State`: a correction's roll-back copy
    /// does not carry it; it learns only after a correction succeeded).
    cal: MagCalibration<T>,
    /// The online gyroscope calibration (outside `State` for the same reason).
    gyro: GyroCalibration<T>,
}

impl<T: Real> State<T> {
    fn new(c: &Coeffs<T>) -> Self {
        let z = T::zero();
        let one = T::one();
        State {
            started: false,
            q: [one, z, z, z],
            acc_lp: [z; 3],
            acc_lpv: [z; 3],
            r_lp: [z; 6],
            r_lpv: [z; 6],
            q_acc: [one, z, z, z],
            head: [one, z],
            bias: [z; 3],
            gyr_lp: [z; 3],
            acc_lp_s: [z; 3],
            rest_t: z,
            t_acc_init: z,
            head_t: z,
            mag_ref: c.known_ref.unwrap_or([z; 3]),
            mag_ref_valid: c.known_ref.is_some(),
            cand: [z; 3],
            cand_t: z,
            undist_t: z,
            reject_t: z,
            blk_t: z,
            blk_h: [z; 3],
            blk_an: [z; 3],
            blk_mn: [z; 3],
            blk_tm: z,
            blk_still: true,
            status: Status::default(),
        }
    }

    /// Validity of the values an update computes from its inputs without a bound. Not checked,
    /// because bounded by construction: `r_lp`/`r_lpv` (a stable low-pass of rotation-matrix
    /// elements in [−1, 1]), the magnetic reference and candidate (low-passes of a validated
    /// norm and of unit-vector components), the timers (clamped, the start-up ones included),
    /// the heading's information time (clamped too, at `Coeffs::head_t_max`) and the block sums
    /// (checked on the fast path of [`Ahrs::step`], reset by a correction).
    #[inline(always)]
    fn is_valid(&self) -> bool {
        let (g, a, h, b) = (&self.q, &self.q_acc, &self.head, &self.bias);
        let (l, v, r, s) = (&self.acc_lp, &self.acc_lpv, &self.gyr_lp, &self.acc_lp_s);
        T::all_valid(&[
            g[0], g[1], g[2], g[3], a[0], a[1], a[2], a[3], h[0], h[1], b[0], b[1], b[2], l[0],
            l[1], l[2], v[0], v[1], v[2], r[0], r[1], r[2], s[0], s[1], s[2],
        ])
    }
}

/// The running mean's gain over time: `t ← min(t + T, τ)`, gain `T / t` (`1/n` after `n`
/// equal steps, whatever their length; `T/τ` once `t` reaches `τ`).
#[inline(always)]
pub(super) fn running_mean_gain<T: Real>(t: &mut T, dt: T, tau: T) -> T {
    *t = (*t + dt).min(tau);
    (dt / *t).min(T::one())
}

/// The applied online calibration on a block's mean field `(unit vector, norm)` in the 6D
/// frame, at the block's mid orientation `q_mid`: the calibrated `(unit vector, norm)`; the raw
/// field if the calibration gives no valid value, `None` (no heading correction) for a zero
/// calibrated field.
fn calibrated_field<T: Real>(
    cal: &MagCalibration<T>,
    raw: &(V<T>, T),
    q_mid: &Q<T>,
) -> Option<(V<T>, T)> {
    let (u, n) = raw;
    match cal.apply_6d(&scale3(u, *n), q_mid) {
        Some(v) => {
            let n = T::hypot3(v[0], v[1], v[2]);
            let r = T::one() / n;
            (n > T::zero() && r.is_valid()).then(|| (scale3(&v, r), n))
        }
        None => Some(*raw),
    }
}

/// [`calibrated_field`] of a block's mean field `raw`, at the block's mid orientation: from
/// its end `q6` back by half the block's bias-corrected `rate`.
#[inline(always)]
fn calibrated_block_field<T: Real>(
    cal: &MagCalibration<T>,
    raw: &(V<T>, T),
    q6: &Q<T>,
    rate: &V<T>,
    dt: T,
) -> Option<(V<T>, T)> {
    let q_mid = MagCalibration::mid_orientation(q6, rate, dt);
    calibrated_field(cal, raw, &q_mid)
}

/// A NED vector in the 6D frame: turned by `−δ` about z, `head = (cos δ, sin δ)`.
#[inline(always)]
fn to_6d<T: Real>(head: (T, T), v: &V<T>) -> V<T> {
    let (cd, sd) = head;
    [cd * v[0] + sd * v[1], cd * v[1] - sd * v[0], v[2]]
}

impl<T: Real> Ahrs<T> {
    /// A new estimator. Errors: [`Error::InvalidConfig`] for a non-positive or non-finite
    /// parameter (time constants may be `+∞` where documented) or a value the type cannot
    /// represent.
    pub fn new(config: &AhrsConfig) -> Result<Self, Error> {
        let c = Coeffs::new(config)?;
        Ok(Ahrs {
            s: State::new(&c),
            c,
            cal: MagCalibration::new(),
            gyro: GyroCalibration::new(),
        })
    }

    /// Back to the initial state (same configuration; the online calibrations start afresh
    /// too).
    pub fn reset(&mut self) {
        self.s = State::new(&self.c);
        self.cal = MagCalibration::new();
        self.gyro = GyroCalibration::new();
    }

    /// One update: gyroscope `gyr` (rad/s), accelerometer `acc` and optional magnetometer `mag`
    /// (any unit), all in the sensor frame, over the step `dt` (s) since the previous sample.
    /// The accelerometer is in the unit of [`AhrsConfig::gravity`] for floats and in g in
    /// fixed point: [`Estimator::sample_from_f64`] converts readings in the user's unit.
    ///
    /// Errors (state untouched): [`Error::InvalidTimeStep`] for `dt ≤ 0`, an invalid `dt` or
    /// `dt >` [`AhrsConfig::max_dt`]; [`Error::NonFinite`] for an invalid gyroscope reading;
    /// [`Error::Saturated`] if the update would leave an invalid value in the state.
    ///
    /// An invalid accelerometer or magnetometer reading (NaN, infinite, saturated, or so large
    /// that its rotation overflows) counts as absent: the gyroscope is integrated, and
    /// [`Status::acc_rejected`] / [`Status::mag_rejected`] report it. An absent accelerometer
    /// enters the block like a zero reading.
    ///
    /// A zero accelerometer or magnetometer reading (a free fall, a sensor not ready) is not an
    /// error but a reading without a direction: the gyroscope is integrated as always, and the
    /// reading enters the block mean as zero. A block whose specific force sums to zero leaves
    /// the inclination low-pass to its direction (a low-pass input of zero only shrinks it); a
    /// block whose field sums to zero gets no heading correction, and zero readings among
    /// others shrink the mean's norm, which the disturbance test rejects like any field of the
    /// wrong norm.
    #[inline]
    pub fn update(
        &mut self,
        gyr: V<T>,
        acc: V<T>,
        mag: Option<V<T>>,
        dt: T,
    ) -> Result<Status, Error> {
        if dt > self.c.max_dt {
            return Err(Error::InvalidTimeStep);
        }
        if !self.c.adjust_inputs {
            return self.step::<true>(&gyr, &acc, mag.as_ref(), dt);
        }
        let (gyr, acc, mag) = self.c.adjusted(gyr, acc, mag);
        self.step::<true>(&gyr, &acc, mag.as_ref(), dt)
    }

    /// A 6D update (no magnetometer): `update(gyr, acc, None, dt)`.
    #[inline]
    pub fn update_6d(&mut self, gyr: V<T>, acc: V<T>, dt: T) -> Result<Status, Error> {
        self.update(gyr, acc, None, dt)
    }

    /// The corrections, once per block (duration `T = Σ Δt`), from the block means
    /// `x̄ = Σ x Δt / T` of the gyroscope, of the specific force (in the quasi-inertial frame,
    /// and rotated back into the sensor frame for the rest low-pass) and of the magnetometer
    /// (in the quasi-inertial frame). Every time constant of these loops is at least 12 blocks
    /// long (0.5 s against the default 0.04 s), so the means lose nothing they could use.
    /// A correction that would leave an invalid value in the state is rolled back.
    #[inline(never)]
    fn correct(&mut self, x: &BlockEnd<T>) -> Result<Status, Error> {
        let dt = x.t; // the block's duration: the step of every loop below
        let (inv, w) = self.s.block_weights(x.dt, dt);
        // The parts of q, without forming q_gyr: the 6D orientation q_acc ⊗ q_gyr is q_δ* ⊗ q,
        // NED vectors come into the 6D frame by q_δ* (a turn by −δ about z) and into the
        // quasi-inertial frame by q_acc* after it.
        let q6 = head_mul(&conj_head(&self.s.head), &x.q);
        let head = head_cos_sin(&self.s.head);
        let raw_field = self.s.block_mean_field(x, inv, w, head)?;
        let backup = self.s;
        let (gyr, a_s, a_i) = self.s.take_block_means(&self.c, x, inv, w, head);
        // the block's rotation, and the learnt gyroscope correction of it (skipped, with its
        // rotation, while nothing is applied and nothing is learnt)
        let gyro_on = self.c.gyr_online || self.gyro.is_applied();
        let theta_bias = self.s.bias;
        let theta = if gyro_on {
            scale3(&sub3(&gyr, &theta_bias), dt)
        } else {
            [T::zero(); 3]
        };
        let q6 = if gyro_on {
            self.gyro.correct_orientation(&q6, &theta)
        } else {
            q6
        };
        // the online calibration, once applied, corrects the block's mean field
        let field = match raw_field {
            Some(f) if self.cal.is_applied() => {
                calibrated_block_field(&self.cal, &f, &q6, &sub3(&gyr, &self.s.bias), dt)
            }
            f => f,
        };
        let c = &self.c;
        let s = &mut self.s;
        let rest = s.detect_rest(c, &gyr, &a_s, x.still, dt);
        let q6_before = q6;
        let qc = s.correct_inclination(c, &a_i, &q6, rest, dt);
        // the new 6D orientation qc ⊗ q_acc ⊗ q_gyr = qc ⊗ q6, and the field in it
        let q6 = qc.map_or(q6, |qc| qmul(&qc, &q6));
        let (mut mag_disturbed, mut mag_used) = (false, false);
        if let Some((m6, norm)) = field {
            let m_e = qc.map_or(m6, |qc| qrot(&qc, &m6));
            let hh = (m_e[0] * m_e[0] + m_e[1] * m_e[1]).sqrt();
            mag_disturbed = s.judge_field(c, &[norm, hh, m_e[2]], dt);
            mag_used = s.correct_heading(c, &m_e, hh, &gyr, mag_disturbed, dt);
        }
        let mut q = head_mul(&s.head, &q6);
        renorm_newton(&mut q);
        s.q = q;
        s.started = true;
        s.status = Status {
            corrected: true,
            rest,
            mag_disturbed,
            mag_used,
            mag_reference: s.mag_ref_valid,
            acc_rejected: false,
            mag_rejected: false,
        };
        if !s.is_valid() {
            self.s = backup;
            return Err(Error::Saturated);
        }
        // the online calibrations learn once the inclination's start-up running mean is over
        if c.gyr_online && s.t_acc_init >= c.tau_acc {
            self.learn_gyro_calibration(&theta, &theta_bias, &q6_before, &backup.q_acc, &a_i, dt);
        }
        if self.c.mag_online && self.s.t_acc_init >= self.c.tau_acc {
            if let Some(field) = raw_field {
                let rate = sub3(&gyr, &backup.bias);
                self.learn_mag_calibration(&field, qc, &q6, &rate, dt, x.still);
            }
        }
        Ok(self.s.status)
    }

    /// The online gyroscope calibration learns from the block (its own gates decide): the
    /// rotation `θ` and the bias it was corrected by, the 6D orientation before the
    /// inclination step and the quasi-inertial frame before (`q_acc_before`) and after it,
    /// and the block's specific force `a_i` in that frame.
    #[inline(always)]
    fn learn_gyro_calibration(
        &mut self,
        theta: &V<T>,
        bias: &V<T>,
        q6_before: &Q<T>,
        q_acc_before: &Q<T>,
        a_i: &V<T>,
        dt: T,
    ) {
        let usable = has_force(a_i);
        let q_acc = self.s.q_acc;
        self.gyro.learn(
            theta,
            bias,
            q6_before,
            q_acc_before,
            &q_acc,
            a_i,
            dt,
            usable,
        );
    }

    /// The online magnetometer calibration learns from the block's raw mean field, brought
    /// into the corrected 6D frame (the inclination step `qc`), at the block's mid orientation
    /// (from the new 6D orientation `q6` and the block's bias-corrected `rate`). A calibration
    /// that changed a lot resets the heading's information and the magnetic reference.
    #[inline(always)]
    fn learn_mag_calibration(
        &mut self,
        raw_field: &(V<T>, T),
        qc: Option<Q<T>>,
        q6: &Q<T>,
        rate: &V<T>,
        dt: T,
        still: bool,
    ) {
        let (u, n) = raw_field;
        let m = scale3(u, *n);
        let m = qc.map_or(m, |qc| qrot(&qc, &m));
        let q_mid = || MagCalibration::mid_orientation(q6, rate, dt);
        if let (_, Some(r)) = self.cal.learn_at(&m, q_mid, dt, still) {
            let s = &mut self.s;
            s.head_t = T::zero();
            s.mag_ref = r;
            s.mag_ref_valid = true;
            s.undist_t = self.c.mag_min_undist_t;
            s.reject_t = T::zero();
        }
    }

    /// Orientation: rotates sensor-frame vectors into NED, `v_n = q v_s q*`, with `w ≥ 0`.
    #[inline]
    pub fn quaternion(&self) -> Quaternion<T> {
        positive_w(self.s.q)
    }

    /// The 6D orientation (gyroscope and accelerometer only, heading from integration).
    pub fn quaternion_6d(&self) -> Quaternion<T> {
        positive_w(head_mul(&conj_head(&self.s.head), &self.s.q))
    }

    /// The DCM `R = C_{s←n}` (`v_s = R v_n`) of [`Ahrs::quaternion`].
    pub fn dcm(&self) -> Matrix3<T> {
        self.quaternion().to_dcm()
    }

    /// The 3-2-1 Euler angles (rad) of [`Ahrs::dcm`]: those of the body when the sensor is
    /// mounted as FRD or [`AhrsConfig::mounting`] says how it is mounted.
    pub fn euler(&self) -> Euler<T> {
        Estimator::euler(self)
    }

    /// Gyroscope bias estimate (rad/s), sensor frame (subtracted from the reading).
    pub fn bias(&self) -> [T; 3] {
        self.s.bias
    }

    /// Status of the last successful update.
    pub fn status(&self) -> Status {
        self.s.status
    }

    /// The magnetic reference `(norm, dip)` (dip in rad, positive downwards), once established.
    pub fn mag_reference(&self) -> Option<(T, T)> {
        if self.s.mag_ref_valid {
            let r = self.s.mag_ref;
            Some((r[0], r[2].atan2(r[1])))
        } else {
            None
        }
    }

    /// Heading offset `δ` (rad) applied on top of the 6D orientation (rotation about NED z).
    pub fn heading_offset(&self) -> T {
        T::TWO * self.s.head[1].atan2(self.s.head[0])
    }

    /// The online magnetometer calibration: estimate and uncertainty, in the reading's units
    /// (after the known [`AhrsConfig::mag_calibration`], if any).
    pub fn mag_calibration(&self) -> MagCalibrationEstimate<T> {
        self.cal.estimate()
    }

    /// The online calibration's state, to save (see [`Ahrs::set_mag_calibration`]).
    pub fn mag_calibration_state(&self) -> MagCalibrationState<T> {
        self.cal.state()
    }

    /// Restores a saved online calibration (e.g. at power-on): when it was determined, it is
    /// applied from the first block. Error [`Error::NonFinite`] for invalid values (state
    /// untouched).
    pub fn set_mag_calibration(&mut self, saved: &MagCalibrationState<T>) -> Result<(), Error> {
        self.cal.set_state(saved)
    }

    /// The online gyroscope calibration: estimate, uncertainty and the applied correction.
    pub fn gyro_calibration(&self) -> GyroCalibrationEstimate<T> {
        self.gyro.estimate()
    }

    /// The online gyroscope calibration's state, to save (see
    /// [`Ahrs::set_gyro_calibration`]).
    pub fn gyro_calibration_state(&self) -> GyroCalibrationState<T> {
        self.gyro.state()
    }

    /// Restores a saved online gyroscope calibration (e.g. at power-on): its determined
    /// entries are applied from the next block. Error [`Error::NonFinite`] for invalid values
    /// (state untouched).
    pub fn set_gyro_calibration(&mut self, saved: &GyroCalibrationState<T>) -> Result<(), Error> {
        self.gyro.set_state(saved)
    }

    /// Sets the gyroscope bias estimate (e.g. from a previous run). Error
    /// [`Error::NonFinite`] for an invalid value (state untouched).
    pub fn set_bias(&mut self, bias: [T; 3]) -> Result<(), Error> {
        if !valid(&bias) {
            return Err(Error::NonFinite);
        }
        self.s.bias = bias;
        Ok(())
    }
}

/// A block whose mean specific force is below 0.1 g (an absent or unready accelerometer; its
/// readings enter the block as zero) teaches the gyroscope calibration nothing. Accelerations
/// are not excluded here: the calibration's window means average them out, and its chi-square
/// gate rejects what they do not.
#[inline(always)]
fn has_force<T: Real>(a_i: &V<T>) -> bool {
    dot3(a_i, a_i) > T::from_f64(0.01)
}

fn positive_w<T: Real>(q: Q<T>) -> Quaternion<T> {
    if q[0] < T::zero() {
        Quaternion::new(-q[0], -q[1], -q[2], -q[3])
    } else {
        Quaternion::new(q[0], q[1], q[2], q[3])
    }
}

/// `q_ES = q_EN ⊗ q_NS` with `q_EN = [0, 1/√2, 1/√2, 0]` (half a turn about (x+y)/√2: swaps x and
/// y, negates z): a NED-referenced quaternion as an ENU-referenced one (BROAD's convention).
/// Returns `w ≥ 0`.
pub fn enu_from_ned<T: Real>(q: &Quaternion<T>) -> Quaternion<T> {
    // [0, a, a, 0] ⊗ [w, x, y, z] = a [−(x + y), w + z, w − z, y − x]
    let a = T::from_f64(core::f64::consts::FRAC_1_SQRT_2);
    positive_w([
        -a * (q.x + q.y),
        a * (q.w + q.z),
        a * (q.w - q.z),
        a * (q.y - q.x),
    ])
}
