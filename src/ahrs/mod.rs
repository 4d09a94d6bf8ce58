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

pub mod broad_metric;
mod quat;

use crate::estimator::Estimator;
pub use crate::estimator::Status;
use crate::so3::{sinc_cos_series, Euler, Matrix3, Quaternion};
use crate::{Error, Real};
use quat::{
    conj, conj_head, head_cos_sin, head_mul, newton_factor, norm2_4, qmul, qrot, renorm_newton,
    scale4, valid, Q, V,
};

/// Parameters of [`Ahrs`]. One default set, physically motivated, for every recording.
///
/// Times in seconds, rates in rad/s, the accelerometer in the unit of [`AhrsConfig::gravity`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
#[non_exhaustive]
pub struct AhrsConfig {
    /// Magnitude of the accelerometer reading at rest, in its unit (9.81 for m/s², 1 for g).
    pub gravity: f64,
    /// Time constant of the inertial-frame accelerometer low-pass (default 3 s: longer than
    /// typical human/robot accelerations, short against gyro drift).
    pub tau_acc: f64,
    /// Heading correction time constant while the sensor turns at one turn per second
    /// (`ω₁` = 2π rad/s; default 9 s). It varies with the rotation rate `|ω|` as
    /// `τ_mag ω₁ / √(ω₀² + |ω|²)` (see the [module docs](self)): when the sensor turns fast,
    /// the heading is averaged over about `τ_mag × 1 turn/s` turns (9).
    pub tau_mag: f64,
    /// The heading's drift floor `ω₀` (default 90 °/s): below this rotation rate the gyroscope
    /// heading is trusted as at this rate (bias residuals drift without rotation), so the
    /// heading time constant is at most `τ_mag ω₁ / ω₀` (36 s by default).
    pub mag_min_rate: f64,
    /// Rest detection: gyro deviation threshold (default 2 °/s).
    pub rest_th_gyr: f64,
    /// Rest detection: accelerometer deviation threshold as a fraction of `gravity`
    /// (default 0.5/9.81 = 0.051, i.e. 0.5 m/s²).
    pub rest_th_acc: f64,
    /// Rest detection low-pass time constant (default 0.5 s).
    pub rest_filter_tau: f64,
    /// Rest must last this long before it is used (default 1.5 s).
    pub rest_min_time: f64,
    /// Bias convergence time constant at rest (default 3 s).
    pub tau_bias_rest: f64,
    /// Bias tracking time constant in motion (default 60 s = 20 `tau_acc`); `f64::INFINITY`
    /// disables motion bias estimation.
    pub tau_bias_motion: f64,
    /// Largest bias magnitude per axis (default 2 °/s); also the rest detector's limit on the
    /// low-passed rate.
    pub bias_clip: f64,
    /// Magnetic disturbance: relative norm threshold (default 0.1).
    pub mag_norm_th: f64,
    /// Magnetic disturbance: dip threshold (default 10°).
    pub mag_dip_th: f64,
    /// Magnetic reference tracking time constant (default 20 s).
    pub tau_mag_ref: f64,
    /// An undisturbed field must last this long before it is trusted again (default 0.5 s).
    pub mag_min_undisturbed_time: f64,
    /// A new consistent field replaces the reference after this long in rotation (default 20 s).
    pub mag_new_time: f64,
    /// The first reference is accepted after this long (default 5 s).
    pub mag_new_first_time: f64,
    /// Rotation rate above which the time for a new field counts (default 20 °/s).
    pub mag_new_min_gyr: f64,
    /// Longest magnetic rejection before the heading correction resumes (default 60 s).
    pub mag_max_rejection_time: f64,
    /// After `mag_max_rejection_time` a disturbed block counts for its duration divided by this
    /// (the heading gain is divided by about this; default 2).
    pub mag_rejection_factor: f64,
    /// A known field in NED (any unit). `None` (default): the reference is estimated and heading
    /// zero is magnetic north. `Some(f)`: norm and dip are taken from `f`, and heading zero is
    /// the direction of `f`'s horizontal component relative to NED's x axis (pass the field
    /// with its declination to get heading relative to true north).
    pub mag_field: Option<[f64; 3]>,
    /// Interval between corrections (default 0.04 s). Every sample integrates the gyroscope
    /// and enters the block means; the sample that completes this interval runs the
    /// accelerometer, rest, bias and magnetometer loops on the block (their time constants are
    /// ≥ 0.5 s, ≥ 12 blocks). `0` corrects on every sample; at most 0.5 s. In fixed point
    /// `1/interval` must be representable.
    pub correction_interval: f64,
    /// Largest accepted time step (s, default 1): a longer gap is rejected
    /// ([`Error::InvalidTimeStep`]), not integrated.
    pub max_dt: f64,
    /// The sensor's mounting, `v_b = M v_s` (row-major rotation matrix, sensor → body), applied
    /// to every reading before the estimator sees it, so the outputs are the body's. `None`
    /// (default): the body frame is the sensor frame. A sensor mounted z-up on an FRD body
    /// (x forward, z up) has `M = diag(1, −1, −1)`. Must be a rotation within 1e-6.
    pub mounting: Option<[[f64; 3]; 3]>,
}

impl Default for AhrsConfig {
    fn default() -> Self {
        let deg = core::f64::consts::PI / 180.0;
        AhrsConfig {
            gravity: 9.81,
            tau_acc: 3.0,
            tau_mag: 9.0,
            mag_min_rate: 90.0 * deg,
            rest_th_gyr: 2.0 * deg,
            rest_th_acc: 0.5 / 9.81,
            rest_filter_tau: 0.5,
            rest_min_time: 1.5,
            tau_bias_rest: 3.0,
            tau_bias_motion: 60.0,
            bias_clip: 2.0 * deg,
            mag_norm_th: 0.1,
            mag_dip_th: 10.0 * deg,
            tau_mag_ref: 20.0,
            mag_min_undisturbed_time: 0.5,
            mag_new_time: 20.0,
            mag_new_first_time: 5.0,
            mag_new_min_gyr: 20.0 * deg,
            mag_max_rejection_time: 60.0,
            mag_rejection_factor: 2.0,
            mag_field: None,
            correction_interval: 0.04,
            max_dt: 1.0,
            mounting: None,
        }
    }
}

/// Per-update coefficients derived from [`AhrsConfig`], in `T`.
#[derive(Clone, Copy, Debug)]
struct Coeffs<T> {
    inv_g: T,
    tau_acc: T,
    w2: T,
    two_zeta_w: T,
    /// `1/(τ_mag ω₁)` and `(ω₀/(τ_mag ω₁))²`: the heading's process noise (see [`Ahrs::correct`]).
    inv_tau_rate: T,
    head_q0: T,
    /// `2/√q₀`: the cap of the heading's information time (its recursion keeps it below
    /// `1/√q₀` plus a block; only a block longer than `1/√q₀` reaches the cap).
    head_t_max: T,
    rest_th_gyr2: T,
    rest_th_acc2: T,
    inv_rest_tau: T,
    rest_min_t: T,
    inv_tau_bias_rest: T,
    inv_tau_bias_motion: T,
    bias_motion_on: bool,
    /// [`AhrsConfig::correction_interval`].
    interval: T,
    bias_clip: T,
    mag_norm_th: T,
    sin_dip_th: T,
    inv_tau_mag_ref: T,
    mag_min_undist_t: T,
    mag_new_t: T,
    mag_new_first_t: T,
    mag_new_min_gyr2: T,
    mag_max_reject_t: T,
    mag_reject_factor: T,
    inv_mag_reject_factor: T,
    target: [T; 2],
    known_ref: Option<[T; 3]>,
    /// [`AhrsConfig::max_dt`].
    max_dt: T,
    /// [`AhrsConfig::mounting`].
    mounting: Option<[[T; 3]; 3]>,
    /// What [`Estimator::sample_from_f64`] multiplies the accelerometer by: `1` for floats,
    /// `1/gravity` in fixed point (which carries the accelerometer in g).
    acc_input_scale: f64,
}

/// `ω₁`, one turn per second (rad/s): [`AhrsConfig::tau_mag`] is the heading time constant at
/// about this rotation rate.
const TURN_RATE: f64 = 2.0 * core::f64::consts::PI;

/// Magnetic reference `[norm, cos dip, sin dip]` (dip positive downwards).
type MagRef<T> = [T; 3];

#[derive(Clone, Copy, Debug)]
struct State<T> {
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

/// One sample as [`Ahrs::correct`] needs it (validated, gyroscope integrated).
struct Sample<T> {
    gyr: V<T>,
    /// Specific force rotated by `q` (`q a q*`), in the unit of [`AhrsConfig::gravity`] times
    /// `rot_scale()`.
    a_n: V<T>,
    /// The magnetometer rotated by `q`, `q m q*`, times `rot_scale()`.
    mag_n: Option<V<T>>,
    dt: T,
    /// Block duration including this sample.
    t: T,
    /// `q` after this sample.
    q: Q<T>,
    /// Every sample of the block, this one included, passed the rest test.
    still: bool,
}

/// The accurate estimator (see the [module docs](self) for the model and the conventions).
#[derive(Clone, Copy, Debug)]
pub struct Ahrs<T: Real> {
    c: Coeffs<T>,
    s: State<T>,
}

fn pos(x: f64) -> Result<f64, Error> {
    if x > 0.0 && !x.is_nan() {
        Ok(x)
    } else {
        Err(Error::InvalidConfig)
    }
}

/// `1/x` for a positive time constant, `0` for `+∞` (the mechanism is off).
fn inv_or_zero(x: f64) -> Result<f64, Error> {
    let x = pos(x)?;
    Ok(if x.is_infinite() { 0.0 } else { 1.0 / x })
}

fn finite_pos(x: f64) -> Result<f64, Error> {
    let x = pos(x)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::InvalidConfig)
    }
}

/// The mounting matrix in `T`, checked to be a rotation (orthonormal within 1e-6, det > 0).
fn mounting<T: Real>(m: &[[f64; 3]; 3]) -> Result<[[T; 3]; 3], Error> {
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| m[i][k] * m[j][k]).sum();
            let e = if i == j { d - 1.0 } else { d };
            worst = worst.max(if e.is_nan() { f64::INFINITY } else { e.abs() });
        }
    }
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if !(worst <= 1e-6) || !(det > 0.0) {
        return Err(Error::InvalidConfig);
    }
    Ok(m.map(|r| r.map(T::from_f64)))
}

impl<T: Real> Coeffs<T> {
    fn new(cfg: &AhrsConfig) -> Result<Self, Error> {
        // fixed point carries the accelerometer in g (see `acc_input_scale`)
        let g_user = finite_pos(cfg.gravity)?;
        let g = if T::INVALID_PROPAGATES { g_user } else { 1.0 };
        let conv = |x: f64| T::try_from_f64(x).ok_or(Error::InvalidConfig);
        let (target, known_ref) = match cfg.mag_field {
            None => ([T::one(), T::zero()], None),
            Some(f) => {
                let n = libm::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
                let h = libm::hypot(f[0], f[1]);
                if !(h > 0.0) || !n.is_finite() {
                    return Err(Error::InvalidConfig);
                }
                (
                    [conv(f[0] / h)?, conv(f[1] / h)?],
                    Some([conv(n)?, conv(h / n)?, conv(f[2] / n)?]),
                )
            }
        };
        let tau_bm = inv_or_zero(cfg.tau_bias_motion)?;
        let factor = finite_pos(cfg.mag_rejection_factor)?;
        Ok(Coeffs {
            inv_g: conv(1.0 / g)?,
            tau_acc: conv(finite_pos(cfg.tau_acc)?)?,
            w2: conv(2.0 / (cfg.tau_acc * cfg.tau_acc))?,
            two_zeta_w: conv(2.0 / cfg.tau_acc)?,
            inv_tau_rate: conv(1.0 / (finite_pos(cfg.tau_mag)? * TURN_RATE))?,
            head_q0: {
                let x = finite_pos(cfg.mag_min_rate)? / (cfg.tau_mag * TURN_RATE);
                conv(x * x)?
            },
            head_t_max: conv(2.0 * cfg.tau_mag * TURN_RATE / finite_pos(cfg.mag_min_rate)?)?,
            rest_th_gyr2: conv({
                let x = finite_pos(cfg.rest_th_gyr)?;
                x * x
            })?,
            // in the accelerometer's own unit (the rest test compares raw readings)
            rest_th_acc2: conv({
                let x = finite_pos(cfg.rest_th_acc)? * g;
                x * x
            })?,
            inv_rest_tau: conv(1.0 / finite_pos(cfg.rest_filter_tau)?)?,
            rest_min_t: conv(finite_pos(cfg.rest_min_time)?)?,
            inv_tau_bias_rest: conv(1.0 / finite_pos(cfg.tau_bias_rest)?)?,
            inv_tau_bias_motion: conv(tau_bm)?,
            bias_motion_on: tau_bm > 0.0,
            interval: {
                let i = cfg.correction_interval;
                if !(0.0..=0.5).contains(&i) {
                    return Err(Error::InvalidConfig);
                }
                if i > 0.0 {
                    conv(1.0 / i)?;
                }
                conv(i)?
            },

            bias_clip: conv(finite_pos(cfg.bias_clip)?)?,
            mag_norm_th: conv(finite_pos(cfg.mag_norm_th)?)?,
            sin_dip_th: conv(libm::sin(finite_pos(cfg.mag_dip_th)?.min(1.5)))?,
            inv_tau_mag_ref: conv(1.0 / finite_pos(cfg.tau_mag_ref)?)?,
            mag_min_undist_t: conv(finite_pos(cfg.mag_min_undisturbed_time)?)?,
            mag_new_t: conv(finite_pos(cfg.mag_new_time)?)?,
            mag_new_first_t: conv(finite_pos(cfg.mag_new_first_time)?)?,
            mag_new_min_gyr2: conv({
                let x = pos(cfg.mag_new_min_gyr)?;
                x * x
            })?,
            mag_max_reject_t: conv(finite_pos(cfg.mag_max_rejection_time)?)?,
            mag_reject_factor: conv(factor)?,
            inv_mag_reject_factor: conv(1.0 / factor)?,
            target,
            known_ref,
            max_dt: conv(finite_pos(cfg.max_dt)?)?,
            mounting: cfg.mounting.as_ref().map(mounting).transpose()?,
            acc_input_scale: g / g_user,
        })
    }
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

#[inline(always)]
fn sub3<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// Fixed point rotates the readings scaled by 1/8 (exact): a rotation's intermediate values
/// reach about 4|v|, and a valid fixed-point reading can have |v| = √3 × the largest value, so
/// unscaled they could saturate silently (the block sums and means keep the scale). Floats
/// need no scale (1): an overflow gives an infinity, which the validity checks report.
#[inline(always)]
fn rot_scale<T: Real>() -> T {
    T::from_f64(if T::INVALID_PROPAGATES { 1.0 } else { 0.125 })
}
/// `1/rot_scale()`.
#[inline(always)]
fn rot_unscale<T: Real>() -> T {
    T::from_f64(if T::INVALID_PROPAGATES { 1.0 } else { 8.0 })
}

/// Are all values valid? Types whose invalid values propagate (floats) test their sum once: an
/// infinity or NaN makes it invalid, and so does a sum of finite values beyond the type's range
/// (reported as [`Error::Saturated`]: such values have no use in a block mean). Fixed point
/// tests each value, since a saturated sum says nothing about the terms.
#[inline(always)]
fn sum_valid<T: Real, const N: usize>(v: &[T; N]) -> bool {
    if T::INVALID_PROPAGATES {
        v.iter().fold(T::zero(), |a, x| a + *x).is_valid()
    } else {
        T::all_valid(v)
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

#[inline(always)]
fn add3<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
fn dot3<T: Real>(a: &V<T>, b: &V<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn lp3<T: Real>(y: &mut V<T>, x: &V<T>, k: T) {
    for i in 0..3 {
        y[i] += k * (x[i] - y[i]);
    }
}
#[inline(always)]
fn scale3<T: Real>(a: &V<T>, k: T) -> V<T> {
    [a[0] * k, a[1] * k, a[2] * k]
}
/// The exact minimal rotation taking `a_e/|a_e|` to "up" (0, 0, −1), `None` for a zero vector.
/// With `u = a_e/|a_e|` (normalised first: in fixed point the products of a short vector would
/// lose the unit norm): `q ∝ [1 − u_z, −u_y, u_x, 0]`, `|q|² = 2(1 − u_z)`. For u_z > 0 (more
/// than a quarter turn away) that is ill-conditioned, so turn half a turn about x first
/// (u → (u_x, −u_y, −u_z)): `q ∝ [−u_y, 1 + u_z, 0, −u_x]`, `|q|² = 2(1 + u_z)`. Used at
/// start-up and after shocks; the steady state takes the series in the inclination step of
/// [`Ahrs::update`].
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

/// Does the field `cur` (`[norm, cos dip, sin dip]`) agree with the reference `r` within the
/// norm and dip thresholds (the dip test is `|sin(dip_cur − dip_ref)| < sin(th)` on the same
/// side)?
#[inline(always)]
fn mag_close<T: Real>(cur: &MagRef<T>, r: &MagRef<T>, c: &Coeffs<T>) -> bool {
    (cur[0] - r[0]).abs() < c.mag_norm_th * r[0]
        && (cur[2] * r[1] - cur[1] * r[2]).abs() < c.sin_dip_th
        && cur[1] * r[1] + cur[2] * r[2] > T::zero()
}

/// The running mean's gain over time: `t ← min(t + T, τ)`, gain `T / t` (`1/n` after `n`
/// equal steps, whatever their length; `T/τ` once `t` reaches `τ`).
#[inline(always)]
fn running_mean_gain<T: Real>(t: &mut T, dt: T, tau: T) -> T {
    *t = (*t + dt).min(tau);
    (dt / *t).min(T::one())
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

impl<T: Real> Ahrs<T> {
    /// A new estimator. Errors: [`Error::InvalidConfig`] for a non-positive or non-finite
    /// parameter (time constants may be `+∞` where documented) or a value the type cannot
    /// represent.
    pub fn new(config: &AhrsConfig) -> Result<Self, Error> {
        let c = Coeffs::new(config)?;
        Ok(Ahrs {
            s: State::new(&c),
            c,
        })
    }

    /// Back to the initial state (same configuration).
    pub fn reset(&mut self) {
        self.s = State::new(&self.c);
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
        match &self.c.mounting {
            None => self.step::<true>(&gyr, &acc, mag.as_ref(), dt),
            Some(m) => {
                let (g, a) = (mat_vec(m, &gyr), mat_vec(m, &acc));
                let mg = mag.map(|v| mat_vec(m, &v));
                self.step::<true>(&g, &a, mg.as_ref(), dt)
            }
        }
    }

    /// A 6D update (no magnetometer): `update(gyr, acc, None, dt)`.
    #[inline]
    pub fn update_6d(&mut self, gyr: V<T>, acc: V<T>, dt: T) -> Result<Status, Error> {
        self.update(gyr, acc, None, dt)
    }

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
    /// [`AhrsConfig::correction_interval`] (and the first one) also runs [`Ahrs::correct`].
    /// `FALLBACK`: a sample that fails a check goes to [`Ahrs::step_without_invalid`] (which
    /// calls this without it).
    #[inline(always)]
    fn step<const FALLBACK: bool>(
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
        if !T::INVALID_PROPAGATES {
            let (g, a) = (gyr, acc);
            let ok = match mag {
                Some(m) => {
                    T::all_valid(&[dt, g[0], g[1], g[2], a[0], a[1], a[2], m[0], m[1], m[2]])
                }
                None => T::all_valid(&[dt, g[0], g[1], g[2], a[0], a[1], a[2]]),
            };
            if !ok {
                return if FALLBACK {
                    self.step_without_invalid(gyr, acc, mag, dt)
                } else {
                    Err(input_error(gyr, acc, mag, dt))
                };
            }
        }
        // No zero test: a zero reading is a reading without a direction (see `update`); the
        // readings are not normalised here, so nothing divides by their norm.
        let c = &self.c;
        let s = &self.s;
        let one = T::one();

        // ---- strapdown integration of the gyroscope: q ← q ⊗ exp(ω Δt/2) ----
        let hdt = dt * T::HALF;
        let h = scale3(&sub3(gyr, &s.bias), hdt);
        let h2 = dot3(&h, &h);
        let dq = if h2 <= T::from_f64(1e-2) {
            // sin|h|/|h| and cos|h| to h⁶ (the series of `rexp`, one term shorter: truncation
            // below |h|⁸/40320 ≤ 2.5e-13 at the limit, and so is the step's norm error
            // |dq|² − 1, which the next sample removes; below 1e-22 for 1 rad/s at 100 Hz; the
            // fourth term would cost 5–10 % of an update's wall-clock time)
            let (f, w) = sinc_cos_series::<T, 3>(h2);
            [w, h[0] * f, h[1] * f, h[2] * f]
        } else {
            // |h| without forming h² (which saturates 32-bit fixed point above 11 rad); a step
            // whose |h| is beyond the type's range (each component within it) cannot be
            // integrated
            let a = T::hypot3(h[0], h[1], h[2]);
            if !a.is_valid() {
                return Err(input_error(gyr, acc, mag, dt));
            }
            let (sa, ca) = a.sin_cos();
            // axis first, then sin: (sin a)/a loses its relative precision in fixed point
            // when a is large (the axis h/a is exact to the last bit)
            [ca, h[0] / a * sa, h[1] / a * sa, h[2] / a * sa]
        };
        // The Newton factor of the previous q (|q|² = 1 + e → f = (3 − |q|²)/2) scales the
        // product: it removes e as `renorm_newton` would, but is computed from s.q alongside
        // the product instead of after it, so the per-sample dependency chain q → q is one
        // product and one scaling long. This sample's rounding (a few ε) is removed by the next.
        let f = newton_factor(&s.q);
        let q = scale4(&qmul(&s.q, &dq), f);

        // ---- rest test of this sample: deviations from the rest low-passes ----
        let still = s.blk_still
            && (!s.started || {
                let dg = sub3(gyr, &s.gyr_lp);
                let da = sub3(acc, &s.acc_lp_s);
                dot3(&dg, &dg) < c.rest_th_gyr2 && dot3(&da, &da) < c.rest_th_acc2
            });

        // The block ends at the sample that brings its duration nearest to the interval (not the
        // first one past it: Σ Δt carries the type's rounding of Δt, and a boundary that
        // depends on it would differ between scalar types).
        let t = s.blk_t + dt;
        if s.started && t + hdt < c.interval {
            // Inside a block: accumulate Σ h and Σ (q a q*) Δt. q_δ ⊗ q_acc is constant within
            // a block, so these are the quasi-inertial sums (with q_gyr) rotated by it.
            let kd = dt * rot_scale::<T>();
            let ai = qrot(&q, &scale3(acc, kd));
            let sh = add3(&s.blk_h, &h);
            let si = add3(&s.blk_an, &ai);
            let (sm, tm) = match mag {
                Some(m) => (add3(&s.blk_mn, &qrot(&q, &scale3(m, kd))), s.blk_tm + dt),
                None => (s.blk_mn, s.blk_tm),
            };
            // The rotated sums (a float reading near the type's largest value overflows in the
            // rotation; in floats they also carry any invalid accelerometer or magnetometer
            // value). Not tested: h (an invalid or too large one fails the series test, and then
            // |h| fails its own test above), q (a product of unit quaternions), Σ h and Σ Δt
            // (the block is shorter than the interval, ≤ 0.5 s).
            let ok = sum_valid(&[si[0], si[1], si[2], sm[0], sm[1], sm[2]]);
            if !ok {
                return if FALLBACK {
                    self.step_without_invalid(gyr, acc, mag, dt)
                } else {
                    Err(input_error(gyr, acc, mag, dt))
                };
            }
            let s = &mut self.s;
            s.q = q;
            s.blk_t = t;
            s.blk_h = sh;
            s.blk_an = si;
            s.blk_mn = sm;
            s.blk_tm = tm;
            s.blk_still = still;
            s.status.corrected = false;
            s.status.acc_rejected = false;
            s.status.mag_rejected = false;
            return Ok(s.status);
        }
        let a_n = qrot(&q, &scale3(acc, rot_scale()));
        let m_n = mag.map(|m| qrot(&q, &scale3(m, rot_scale())));
        let mi = m_n.unwrap_or([one; 3]);
        let ok = sum_valid(&[a_n[0], a_n[1], a_n[2], mi[0], mi[1], mi[2]]);
        if !ok {
            return if FALLBACK {
                self.step_without_invalid(gyr, acc, mag, dt)
            } else {
                Err(input_error(gyr, acc, mag, dt))
            };
        }
        self.correct(&Sample {
            gyr: *gyr,
            a_n,
            mag_n: m_n,
            dt,
            t,
            q,
            still,
        })
    }

    /// The corrections, once per block (duration `T = Σ Δt`), from the block means
    /// `x̄ = Σ x Δt / T` of the gyroscope, of the specific force (in the quasi-inertial frame,
    /// and rotated back into the sensor frame for the rest low-pass) and of the magnetometer
    /// (in the quasi-inertial frame). Every time constant of these loops is at least 12 blocks
    /// long (0.5 s against the default 0.04 s), so the means lose nothing they could use.
    // parallel arrays are indexed together: a range loop is the clearest form
    #[allow(clippy::needless_range_loop)]
    #[inline(never)]
    fn correct(&mut self, x: &Sample<T>) -> Result<Status, Error> {
        let c = &self.c;
        let one = T::one();
        let zero = T::zero();
        let dt = x.t; // the block's duration: the step of every loop below

        // ---- block means: x̄ = Σ_{earlier} x Δt / T + x (Δt / T) ----
        // (a block of one sample, the first one or one with Δt ≥ the interval, takes the sample
        // as is: 1/T of a short first step may not be representable in fixed point)
        let (inv, w) = if self.s.blk_t > zero {
            let inv = one / dt;
            (inv, x.dt * inv)
        } else {
            (zero, one)
        };
        // The parts of q, without forming q_gyr: the 6D orientation q_acc ⊗ q_gyr is q_δ* ⊗ q,
        // NED vectors come into the 6D frame by q_δ* (a turn by −δ about z) and into the
        // quasi-inertial frame by q_acc* after it.
        let mut q6 = head_mul(&conj_head(&self.s.head), &x.q);
        let (cd, sd) = head_cos_sin(&self.s.head);
        let to_6d = |v: &V<T>| [cd * v[0] + sd * v[1], cd * v[1] - sd * v[0], v[2]];
        // The magnetometer's block mean in the quasi-inertial frame (where the Earth's field is
        // constant), as a unit vector and a norm. Samples without one (6D updates) count as
        // zero in m' = Σ m Δt / T, which scales it by f = T_m / T: the norm is |m'|/f.
        let mag_mean = if x.mag_n.is_some() || self.s.blk_tm > zero {
            let (now, wm) = match x.mag_n {
                Some(m) => (m, w),
                None => ([zero; 3], zero),
            };
            let b = &self.s.blk_mn;
            let m = [
                b[0] * inv + now[0] * wm,
                b[1] * inv + now[1] * wm,
                b[2] * inv + now[2] * wm,
            ];
            let f = self.s.blk_tm * inv + wm;
            let n = T::hypot3(m[0], m[1], m[2]);
            // (f = 1 unless the block had 6D updates)
            let mn = (if f == one { n } else { n / f }) * rot_unscale::<T>();
            if !n.is_valid() || !mn.is_valid() {
                return Err(Error::Saturated);
            }
            // a zero mean (fields that cancelled over the block) gives no direction: no
            // heading correction in this block
            (n > zero).then(|| {
                // one division instead of three, unless 1/n is beyond the type's range
                let r = one / n;
                let u = if r.is_valid() {
                    scale3(&m, r)
                } else {
                    [m[0] / n, m[1] / n, m[2] / n]
                };
                (to_6d(&u), mn)
            })
        } else {
            None
        };
        let backup = self.s;
        let s = &mut self.s;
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
            &qrot(&conj(&s.q_acc), &to_6d(&a_n)),
            c.inv_g * rot_unscale(),
        );
        s.blk_t = zero;
        s.blk_h = [zero; 3];
        s.blk_an = [zero; 3];
        s.blk_mn = [zero; 3];
        s.blk_tm = zero;
        s.blk_still = true;

        // ---- rest detection (sensor frame) ----
        if !s.started {
            s.gyr_lp = gyr;
            s.acc_lp_s = a_s;
        }
        let kr = (dt * c.inv_rest_tau).min(one);
        lp3(&mut s.gyr_lp, &gyr, kr);
        lp3(&mut s.acc_lp_s, &a_s, kr);
        let still = x.still && s.gyr_lp.iter().all(|x| x.abs() <= c.bias_clip);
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

        // ---- accelerometer low-pass in the quasi-inertial frame ----
        // second-order Butterworth y'' = ω²(u − y) − √2 ω y', ω = √2/τ, integrated
        // semi-implicitly (ω T ≪ 1); the first τ seconds take the running mean instead
        let r6 = rot_matrix(&q6);
        let init = s.t_acc_init < c.tau_acc;
        if init {
            let k = running_mean_gain(&mut s.t_acc_init, dt, c.tau_acc);
            lp3(&mut s.acc_lp, &a_i, k);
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
        if let Some(qc) = qc {
            s.q_acc = qmul(&qc, &s.q_acc);
            // the new 6D orientation qc ⊗ q_acc ⊗ q_gyr = qc ⊗ q6
            q6 = qmul(&qc, &q6);
            if c.bias_motion_on && !rest && !init {
                // The drift of q_gyr from a bias error e (S frame) reaches the filtered vector
                // through the same low-pass: correction ≈ −LP(R_ES) e T (horizontal part).
                // Gradient step on that model: b ← b − LP(R)ᵀ c / τ_b.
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

        renorm_newton(&mut s.q_acc);

        // ---- heading from the magnetometer (rotation about the vertical only) ----
        let mut mag_disturbed = false;
        let mut mag_used = false;
        if let Some((m6, mn)) = mag_mean {
            // the mean in the corrected 6D frame
            let m_e = match qc {
                Some(qc) => qrot(&qc, &m6),
                None => m6,
            };
            let hh = (m_e[0] * m_e[0] + m_e[1] * m_e[1]).sqrt();
            let cur: MagRef<T> = [mn, hh, m_e[2]];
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
                    && (s.cand_t >= c.mag_new_t
                        || (!s.mag_ref_valid && s.cand_t >= c.mag_new_first_t))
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
                let wr = scale3(&sub3(&gyr, &s.bias), c.inv_tau_rate);
                let q = c.head_q0 + dot3(&wr, &wr);
                s.head_t = s.head_t / (one + s.head_t * dt * q);
            }
            // then the block adds its (weighted) duration: the running mean's gain
            let k = if w > zero && hh > zero {
                running_mean_gain(&mut s.head_t, dt * w, c.head_t_max)
            } else {
                zero
            };
            mag_disturbed = dist;
            if k > zero {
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
                mag_used = true;
            }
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
        Ok(s.status)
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

impl<T: Real> Estimator<T> for Ahrs<T> {
    #[inline]
    fn update(
        &mut self,
        gyr: [T; 3],
        acc: [T; 3],
        mag: Option<[T; 3]>,
        dt: T,
    ) -> Result<Status, Error> {
        Ahrs::update(self, gyr, acc, mag, dt)
    }
    fn quaternion(&self) -> Quaternion<T> {
        Ahrs::quaternion(self)
    }
    fn bias(&self) -> [T; 3] {
        self.s.bias
    }
    fn reset(&mut self) {
        Ahrs::reset(self)
    }
    fn acc_input_scale(&self) -> f64 {
        self.c.acc_input_scale
    }
}

/// `M v` for a row-major 3 × 3 matrix.
#[inline(always)]
fn mat_vec<T: Real>(m: &[[T; 3]; 3], v: &V<T>) -> V<T> {
    [dot3(&m[0], v), dot3(&m[1], v), dot3(&m[2], v)]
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
