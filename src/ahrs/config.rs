//! [`AhrsConfig`], the user's parameters in SI units, and `Coeffs`, the per-update coefficients
//! derived from them in the scalar type (reciprocals, squares, products precomputed once, each
//! checked to be representable: a configuration the type cannot hold is refused with
//! [`Error::InvalidConfig`]).

use super::mag_calibration::Calibration;
use super::quat::{mat_vec, V};
#[cfg(doc)]
use super::Ahrs;
use crate::{Error, Real};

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
    /// `τ_mag ω₁ / √(ω₀² + |ω|²)` (see the [module docs](super)): when the sensor turns fast,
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
    /// A known magnetometer calibration `x̂ = A x + B` (the ellipsoid fit's form, e.g.
    /// `attitude calibrate`'s JSON), applied to every reading in the sensor frame before
    /// anything else. Default `None`.
    pub mag_calibration: Option<Calibration<f64>>,
    /// A known accelerometer calibration `x̂ = A x + B`, applied to every reading in the sensor
    /// frame; the result is in the unit of [`AhrsConfig::gravity`] (1 for the ellipsoid fit's
    /// unit norm). Default `None`.
    pub acc_calibration: Option<Calibration<f64>>,
    /// Online magnetometer calibration (hard and soft iron, see
    /// [`mag_calibration`](super::mag_calibration)), learnt from the gyroscope while the
    /// sensor turns and applied to the heading once determined. Default `true`: every real
    /// board's magnetometer has hard and soft iron; on a calibrated magnetometer the learnt
    /// calibration is never applied and the outputs are those with `false`. Its learning costs
    /// instructions (`docs/accuracy.md`: about 70–180 per update on the host and on a
    /// Cortex-M4F): set `false` where a known calibration is given or every instruction counts.
    pub mag_online_calibration: bool,
    /// A known gyroscope calibration `ω̂ = A ω + B` (scale and misalignment correction `A`, and
    /// `B = −A b` for a known bias `b`), rad/s, applied to every reading in the sensor frame
    /// before integration. Default `None`.
    pub gyro_calibration: Option<Calibration<f64>>,
    /// Online estimation of the gyroscope's scale factors and misalignment (see
    /// [`gyro_calibration`](super::gyro_calibration)) from the inclination's drift while the
    /// sensor turns, applied per entry once determined. Default `false`: on the shared
    /// recordings it does not yet reach its targets (`docs/accuracy.md`).
    pub gyro_online_calibration: bool,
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
            mag_calibration: None,
            acc_calibration: None,
            mag_online_calibration: true,
            gyro_calibration: None,
            gyro_online_calibration: false,
        }
    }
}

/// Per-update coefficients derived from [`AhrsConfig`], in `T`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Coeffs<T> {
    pub(super) inv_g: T,
    pub(super) tau_acc: T,
    pub(super) w2: T,
    pub(super) two_zeta_w: T,
    /// `1/(τ_mag ω₁)` and `(ω₀/(τ_mag ω₁))²`: the heading's process noise (see [`Ahrs::correct`]).
    pub(super) inv_tau_rate: T,
    pub(super) head_q0: T,
    /// `2/√q₀`: the cap of the heading's information time (its recursion keeps it below
    /// `1/√q₀` plus a block; only a block longer than `1/√q₀` reaches the cap).
    pub(super) head_t_max: T,
    pub(super) rest_th_gyr2: T,
    pub(super) rest_th_acc2: T,
    pub(super) inv_rest_tau: T,
    pub(super) rest_min_t: T,
    pub(super) inv_tau_bias_rest: T,
    pub(super) inv_tau_bias_motion: T,
    pub(super) bias_motion_on: bool,
    /// [`AhrsConfig::correction_interval`].
    pub(super) interval: T,
    pub(super) bias_clip: T,
    pub(super) mag_norm_th: T,
    pub(super) sin_dip_th: T,
    pub(super) inv_tau_mag_ref: T,
    pub(super) mag_min_undist_t: T,
    pub(super) mag_new_t: T,
    pub(super) mag_new_first_t: T,
    pub(super) mag_new_min_gyr2: T,
    pub(super) mag_max_reject_t: T,
    pub(super) mag_reject_factor: T,
    pub(super) inv_mag_reject_factor: T,
    pub(super) target: [T; 2],
    pub(super) known_ref: Option<[T; 3]>,
    /// [`AhrsConfig::max_dt`].
    pub(super) max_dt: T,
    /// [`AhrsConfig::mounting`].
    pub(super) mounting: Option<[[T; 3]; 3]>,
    /// What [`Estimator::sample_from_f64`] multiplies the accelerometer by: `1` for floats,
    /// `1/gravity` in fixed point (which carries the accelerometer in g).
    pub(super) acc_input_scale: f64,
    /// [`AhrsConfig::mag_calibration`], [`AhrsConfig::acc_calibration`] in `T` (the
    /// accelerometer's scaled by `acc_input_scale`, so its output is in the type's unit).
    pub(super) mag_cal: Option<Calibration<T>>,
    pub(super) acc_cal: Option<Calibration<T>>,
    /// [`AhrsConfig::gyro_calibration`] in `T`.
    pub(super) gyr_cal: Option<Calibration<T>>,
    /// [`AhrsConfig::gyro_online_calibration`].
    pub(super) gyr_online: bool,
    /// [`AhrsConfig::mag_online_calibration`].
    pub(super) mag_online: bool,
    /// A known calibration or a mounting rotation is applied to the readings.
    pub(super) adjust_inputs: bool,
}

/// `ω₁`, one turn per second (rad/s): [`AhrsConfig::tau_mag`] is the heading time constant at
/// about this rotation rate.
const TURN_RATE: f64 = 2.0 * core::f64::consts::PI;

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

/// A known calibration in `T`, its output scaled by `scale` (`x̂ = s(A x + B)`; the input is
/// the reading in the type's unit, which for the accelerometer is the user's times `scale`, so
/// `A` stays and `B` scales).
fn known_calibration<T: Real>(
    k: Option<&Calibration<f64>>,
    scale: f64,
) -> Result<Option<Calibration<T>>, Error> {
    let Some(k) = k else { return Ok(None) };
    let conv = |x: f64| T::try_from_f64(x).ok_or(Error::InvalidConfig);
    let mut out = Calibration::<T>::identity();
    for i in 0..3 {
        for j in 0..3 {
            out.a[i][j] = conv(k.a[i][j])?;
        }
        out.b[i] = conv(k.b[i] * scale)?;
    }
    Ok(Some(out))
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
    /// The readings after the known calibrations (in the sensor frame), then the mounting (into
    /// the body frame). Applied only when `adjust_inputs`; an invalid result counts as an
    /// invalid reading.
    #[inline(always)]
    pub(super) fn adjusted(
        &self,
        gyr: V<T>,
        acc: V<T>,
        mag: Option<V<T>>,
    ) -> (V<T>, V<T>, Option<V<T>>) {
        let gyr = self.gyr_cal.as_ref().map_or(gyr, |k| k.apply(&gyr));
        let acc = self.acc_cal.as_ref().map_or(acc, |k| k.apply(&acc));
        let mag = match &self.mag_cal {
            Some(k) => mag.map(|m| k.apply(&m)),
            None => mag,
        };
        match &self.mounting {
            Some(m) => (
                mat_vec(m, &gyr),
                mat_vec(m, &acc),
                mag.map(|v| mat_vec(m, &v)),
            ),
            None => (gyr, acc, mag),
        }
    }

    /// The coefficients of `cfg` in `T` (see [`Ahrs::new`] for the errors).
    pub(super) fn new(cfg: &AhrsConfig) -> Result<Self, Error> {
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
            mag_cal: known_calibration(cfg.mag_calibration.as_ref(), 1.0)?,
            acc_cal: known_calibration(cfg.acc_calibration.as_ref(), g / g_user)?,
            mag_online: cfg.mag_online_calibration,
            gyr_cal: known_calibration(cfg.gyro_calibration.as_ref(), 1.0)?,
            gyr_online: cfg.gyro_online_calibration,
            adjust_inputs: cfg.mounting.is_some()
                || cfg.gyro_calibration.is_some()
                || cfg.mag_calibration.is_some()
                || cfg.acc_calibration.is_some(),
        })
    }
}
