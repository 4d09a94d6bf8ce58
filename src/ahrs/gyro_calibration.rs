//! [`GyroCalibration`]: online estimation of the gyroscope's scale factors and axis
//! misalignment from the inclination, a measurement model on the generic
//! [`RecursiveRegression`] estimator (the one the magnetometer calibration uses).
//!
//! # Model
//! The gyroscope reads `ω_m = (I + S) ω` (scale factors on the diagonal of `S`, misalignment
//! off it), after the bias. The estimator integrates the corrected rate `(I − E) ω_m`, with `E`
//! the learnt correction (zero until it is determined), so its quasi-inertial frame I (the
//! frame of the integrated gyroscope, see [`super`]) turns against the true inertial frame at
//! the rate `R_I (S − E − E S) ω_m` (`R_I` the rotation S → I). Gravity, constant in the true
//! frame, therefore moves in I: over a time span, the specific force's mean in I changes by
//!
//! `Δf̄_I = (ΔΦ̄ p) × f`, `Φ(t) = ∫ R_I M(ω_m) dt`, `M(ω)[:, 3i + j] = e_i ω_j`,
//!
//! with `p` the 9 entries of `P = S − E S` (row-major) and `ΔΦ̄` the change of `Φ`'s mean
//! between two consecutive windows of [`WINDOW`] seconds. The window means remove the linear
//! acceleration: its mean over a window is the velocity change divided by the window, which a
//! hand or a vehicle keeps small, while a scale error's drift grows with the rotation. The
//! means are compared in the 6D frame (`q_acc` applied: "up" is `(0, 0, −1)` there), so each
//! pair of windows gives two equations, the horizontal components of `Δf̄`, linear in `p`:
//! `y_x = −(ΔΦ̄ p)_y`, `y_y = (ΔΦ̄ p)_x` (`f` in g). The learnt `E` is added back
//! (`y + H vec(E)`), so the regression estimates `S − E S` + `E`, whose fixed point `E = S(I +
//! S)⁻¹` makes the applied correction `I − E = (I + S)⁻¹` exact.
//!
//! This is the physics ArduPilot's EKF2 uses for its gyroscope scale-factor states (the
//! attitude error a scale error builds up is proportional to the rotation), here as a
//! regression on the rotation instead of extra states of the orientation filter, and per
//! window instead of per sample: the estimator's inclination needs nothing of it until it is
//! determined.
//!
//! # Cost
//! Per correction block: the 18 horizontal-row entries of `ΔΦ` (`R₆[r, i] Δθ_j`, the block's
//! rotation `Δθ` and the 6D orientation's two horizontal rows `R₆`, which the inclination step
//! computes anyway) and their time integral, 54 multiply-adds. Per window: two scalar updates
//! of a 9-parameter regression. Nothing per sample. The learnt correction is applied once per
//! block as a rotation `exp(−E Δθ)` of the block's end orientation, expressed in the block's
//! end frame (`v − ½ Δθ × v`): the same as integrating the corrected rate per sample up to
//! second order in the block's rotation.
//!
//! # Units and scaling
//! The parameters are in percent, the equations are scaled by 10 (`y` in units of 0.1 g, `H` in
//! rad/10): with [`NOISE`] 0.03 g and the prior variances below, every intermediate value stays
//! well inside I8F24's ±128 (the gain of one equation is at most `√(P/r)/2 ≈ 5`).
//!
//! # Observability
//! Gravity observes the components of the drift about the two horizontal axes, so the scale
//! of an axis is observed while that axis turns while horizontal (or, for the misalignment,
//! when a rotation about one axis moves another one's horizontal projection). A rotation about
//! the vertical only is not observed (the heading would need the magnetometer, which is not
//! used: a disturbed or uncalibrated field would teach the gyroscope its errors). The
//! covariance says what is observed; each parameter is applied once its standard deviation is
//! below [`DETERMINED_SIGMA`], and is zero before.
//!
//! # Gating rule (a pair of windows updates the estimate only if all hold)
//! 1. **Excitation**: the window turned by at least [`MIN_TURN`] (the L1 norm of the block
//!    rotations): at rest or under small rotations nothing is learnt.
//! 2. **Clean windows**: every block of both windows passed the caller's test (the inclination
//!    loop past its start-up, the accelerometer present, no shock).
//! 3. **Outlier**: the chi-square distance of the two equations (2 degrees of freedom) below
//!    [`CHI_SQUARE_GATE`]: an acceleration the window did not average out (a vehicle's
//!    sustained turn) is rejected, not learnt.
//!
//! Invalid input leaves the state unchanged; the state never holds an invalid number.

// the regressor's entries are indexed by row, axis and rate axis together
#![allow(clippy::needless_range_loop)]

use super::quat::{qmul, Q, V};
use super::regression::{RecursiveRegression, Rejection};
use crate::Real;

/// The number of calibration parameters: the 9 entries of the 3 × 3 correction (row-major).
pub const PARAMETERS: usize = 9;
/// The window (s) whose mean specific force in the quasi-inertial frame is one measurement.
pub const WINDOW: f64 = 1.0;
/// Initial standard deviation of one equation (the horizontal part of a window's mean specific
/// force, in g ≈ rad: a velocity change of 0.5 m/s over the window); adapted to the
/// innovations (see [`GyroCalibration::learn`]) within [`NOISE_MIN`]…[`NOISE_MAX`].
pub const NOISE: f64 = 0.05;
/// Least adapted noise (g): the accelerometer's own noise and the model's second-order terms.
pub const NOISE_MIN: f64 = 0.005;
/// Largest adapted noise (g).
pub const NOISE_MAX: f64 = 0.3;
/// Prior standard deviation of a scale factor (fraction; MEMS data sheets give 1–3 %).
pub const PRIOR_SCALE: f64 = 0.03;
/// Prior standard deviation of a misalignment term (fraction).
pub const PRIOR_MISALIGNMENT: f64 = 0.01;
/// Prior standard deviation of a segment's gravity offset (g): the inclination's error at the
/// segment's start.
pub const PRIOR_OFFSET: f64 = 0.1;
/// Random-walk standard deviation per window of the bias error (rad/s): the estimator's bias
/// follows the gyroscope's slowly (its time constant in motion is a minute).
pub const BIAS_PROCESS_NOISE: f64 = 0.0002;
/// The drift (rad) a segment may reach with the current uncertainty of the correction: the
/// segment's rotation limit is this divided by that uncertainty, so the drift stays a small
/// angle (its second-order term below 0.01 g).
pub const SEGMENT_DRIFT: f64 = 0.18;
/// Random-walk standard deviation per window (fraction), so that a slow change (temperature)
/// can be followed.
pub const PROCESS_NOISE: f64 = 0.00003;
/// A parameter whose standard deviation is below this (fraction) is applied.
pub const DETERMINED_SIGMA: f64 = 0.001;
/// The longest segment (rad, an entry of its regressor): fixed point's range.
pub const SEGMENT_ROTATION: f64 = 60.0;
/// The least rotation (rad, L1 norm of the block rotations) of a window that updates the
/// estimate: at rest or under a smaller rotation nothing is learnt.
pub const MIN_TURN: f64 = 0.1;
/// Chi-square gate of a window (2 degrees of freedom, 99.9 %).
pub const CHI_SQUARE_GATE: f64 = 13.8;

/// Parameters in percent, equations scaled by this.
const PERCENT: f64 = 100.0;
const EQUATION_SCALE: f64 = 10.0;
/// The estimator's parameters: the calibration's, then the segment's two gravity offsets and
/// its three bias errors.
const STATES: usize = PARAMETERS + 5;
/// The unit of the segment's bias errors (rad/s).
const BIAS_UNIT: f64 = 0.01;
/// Prior standard deviation of a segment's bias error (rad/s; about 0.5 °/s).
pub const PRIOR_BIAS: f64 = 0.0087;

/// The learnt calibration as a device saves it (and restores it with
/// [`GyroCalibration::set_state`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroCalibrationState<T> {
    /// The correction `E` (row-major, in percent: `ω = (I − E/100) ω_m`).
    pub parameters: [T; PARAMETERS],
    /// Their variances (percent²).
    pub variances: [T; PARAMETERS],
}

/// The current estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroCalibrationEstimate<T> {
    /// The correction matrix `A = I − E` the estimator applies to the bias-corrected rate
    /// (`ω = A ω_m`); the identity where nothing is determined.
    pub correction: [[T; 3]; 3],
    /// The estimate of `E` (fraction, row-major), determined or not.
    pub estimate: [[T; 3]; 3],
    /// Standard deviation of each entry of `E` (fraction).
    pub sigma: [[T; 3]; 3],
    /// Which entries are applied (standard deviation below [`DETERMINED_SIGMA`]).
    pub applied: [[bool; 3]; 3],
}

/// The sums over the current window.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Window<T> {
    duration: T,
    /// `∫ (Φ(t) − Φ(segment start)) dt` over the window.
    phi_integral: [T; 18],
    /// `∫ (Φ_b(t) − Φ_b(segment start)) dt`, the bias regressor's.
    bias_integral: [T; 6],
    /// `∫ f_I dt` (g s), the specific force in the quasi-inertial frame.
    force_integral: V<T>,
    /// L1 norm of the block rotations (rad).
    turn: T,
    usable: bool,
}

/// The current segment: the windows whose gravity offset is one pair of parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment<T> {
    /// `Φ(t) − Φ(start)`, horizontal rows of the 6D frame (row 0: entries 0..9, row 1: 9..18).
    phi: [T; 18],
    /// `Φ_b(t) − Φ_b(start)`, `Φ_b = ∫ R₆ dt` (horizontal rows): a bias error's drift.
    bias: [T; 6],
    /// The horizontal rows of the inclination rotation (quasi-inertial → 6D) at the start:
    /// the fixed axes the windows' specific force is projected on.
    axes: [T; 6],
    /// The rotation (an entry of `phi`, rad) at which the segment ends.
    limit: T,
    active: bool,
}

/// The online gyroscope calibration (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroCalibration<T: Real> {
    regression: RecursiveRegression<T, STATES>,
    /// The variance of one scaled equation, adapted to the innovations.
    noise: T,
    /// `E` applied (fraction, row-major), zero where not determined.
    applied: [T; PARAMETERS],
    any_applied: bool,
    window: Window<T>,
    segment: Segment<T>,
    /// The horizontal rows at the end of the last block (the start of the next), and whether
    /// they are known.
    rows_start: [T; 6],
    rows_known: bool,
}

impl<T: Real> Default for GyroCalibration<T> {
    fn default() -> Self {
        Self::new()
    }
}

fn squared_scaled<T: Real>(sigma: f64, scale: f64) -> T {
    T::from_f64((sigma * scale) * (sigma * scale))
}

fn prior_variances<T: Real>() -> [T; STATES] {
    let s = squared_scaled(PRIOR_SCALE, PERCENT);
    let mut v = [squared_scaled(PRIOR_MISALIGNMENT, PERCENT); STATES];
    v[0] = s;
    v[4] = s;
    v[8] = s;
    v[PARAMETERS] = squared_scaled(PRIOR_OFFSET, EQUATION_SCALE);
    v[PARAMETERS + 1] = v[PARAMETERS];
    for i in PARAMETERS + 2..STATES {
        v[i] = squared_scaled(PRIOR_BIAS, 1.0 / BIAS_UNIT);
    }
    v
}

impl<T: Real> Window<T> {
    fn new() -> Self {
        let z = T::zero();
        Window {
            duration: z,
            phi_integral: [z; 18],
            bias_integral: [z; 6],
            force_integral: [z; 3],
            turn: z,
            usable: true,
        }
    }
}

impl<T: Real> GyroCalibration<T> {
    /// No calibration learnt: the prior (zero, [`PRIOR_SCALE`], [`PRIOR_MISALIGNMENT`]).
    pub fn new() -> Self {
        let z = T::zero();
        GyroCalibration {
            regression: RecursiveRegression::new([z; STATES], prior_variances()),
            noise: squared_scaled(NOISE, EQUATION_SCALE),
            applied: [z; PARAMETERS],
            any_applied: false,
            window: Window::new(),
            segment: Segment {
                phi: [z; 18],
                bias: [z; 6],
                axes: [z; 6],
                limit: z,
                active: false,
            },
            rows_start: [z; 6],
            rows_known: false,
        }
    }

    /// The block's end orientation `q` (sensor → 6D frame) with the learnt correction of the
    /// block's rotation `theta` (rad, bias-corrected, sensor frame): `q ⊗ exp(v/2)`,
    /// `v = u − ½ θ × u`, `u = −E θ`. `q` itself while nothing is applied.
    #[inline]
    pub fn correct_orientation(&self, q: &Q<T>, theta: &V<T>) -> Q<T> {
        if !self.any_applied {
            return *q;
        }
        let e = &self.applied;
        let mut u = [T::zero(); 3];
        for i in 0..3 {
            u[i] = -(e[3 * i] * theta[0] + e[3 * i + 1] * theta[1] + e[3 * i + 2] * theta[2]);
        }
        let h = T::HALF;
        let v = [
            u[0] - h * (theta[1] * u[2] - theta[2] * u[1]),
            u[1] - h * (theta[2] * u[0] - theta[0] * u[2]),
            u[2] - h * (theta[0] * u[1] - theta[1] * u[0]),
        ];
        let r = qmul(q, &[T::one(), v[0] * h, v[1] * h, v[2] * h]);
        if T::all_valid(&r) {
            r
        } else {
            *q
        }
    }

    /// One correction block: its rotation `theta` (rad, bias-corrected, sensor frame, the
    /// learnt correction not applied), the two horizontal rows `r6` of the rotation sensor → 6D
    /// frame at its end, the block's mean specific force `force` in the quasi-inertial frame
    /// (g), its duration `dt`, whether the block is `usable` (gate 2), and the inclination
    /// rotation `q_acc` (quasi-inertial → 6D) after its correction. Returns the chi-square
    /// distance of a window that updated the estimate, `None` otherwise.
    pub fn learn(
        &mut self,
        theta: &V<T>,
        r6: &[T; 6],
        force: &V<T>,
        q_acc: &Q<T>,
        dt: T,
        usable: bool,
    ) -> Option<T> {
        let ok = T::all_valid(theta) && T::all_valid(r6) && T::all_valid(force) && dt.is_valid();
        if !ok {
            self.window.usable = false;
            self.rows_known = false;
            return None;
        }
        let h = T::HALF;
        // the block's rows: the mean of its start and end (the trapezoid rule: exact to
        // Δθ²/12 of the block's rotation); the end alone for the first block
        let start = if self.rows_known {
            self.rows_start
        } else {
            *r6
        };
        self.rows_start = *r6;
        self.rows_known = true;
        let (mut w, mut g) = (self.window, self.segment);
        for r in 0..2 {
            for i in 0..3 {
                let rr = (start[3 * r + i] + r6[3 * r + i]) * h;
                let d = rr * dt;
                w.bias_integral[3 * r + i] += (g.bias[3 * r + i] + d * h) * dt;
                g.bias[3 * r + i] += d;
                for j in 0..3 {
                    let k = 9 * r + 3 * i + j;
                    let d = rr * theta[j];
                    w.phi_integral[k] += (g.phi[k] + d * h) * dt;
                    g.phi[k] += d;
                }
            }
        }
        for i in 0..3 {
            w.force_integral[i] += force[i] * dt;
        }
        w.duration += dt;
        w.turn += theta[0].abs() + theta[1].abs() + theta[2].abs();
        w.usable = w.usable && usable;
        let valid = T::all_valid(&g.phi)
            && T::all_valid(&g.bias)
            && T::all_valid(&w.bias_integral)
            && T::all_valid(&w.phi_integral)
            && T::all_valid(&w.force_integral)
            && w.duration.is_valid()
            && w.turn.is_valid();
        if !valid {
            // an overflow (a window of impossible rotation): start afresh
            self.window = Window::new();
            self.segment.active = false;
            self.segment.phi = [T::zero(); 18];
            self.segment.bias = [T::zero(); 6];
            return None;
        }
        self.window = w;
        self.segment = g;
        if w.duration >= T::from_f64(WINDOW) {
            self.close_window(q_acc)
        } else {
            None
        }
    }

    /// The window is complete: it updates the estimate if it passes the gates; the segment
    /// restarts after it if it was not usable or its rotation reached [`SEGMENT_ROTATION`].
    fn close_window(&mut self, q_acc: &Q<T>) -> Option<T> {
        let w = self.window;
        self.window = Window::new();
        let inv = T::one() / w.duration;
        let mut mean = [T::zero(); 18];
        for k in 0..18 {
            mean[k] = w.phi_integral[k] * inv;
        }
        let force = [
            w.force_integral[0] * inv,
            w.force_integral[1] * inv,
            w.force_integral[2] * inv,
        ];
        let ended = !w.usable || g_exceeds(&self.segment.phi, self.segment.limit);
        let mut bias = [T::zero(); 6];
        for k in 0..6 {
            bias[k] = w.bias_integral[k] * inv;
        }
        let excited = w.turn >= T::from_f64(MIN_TURN);
        let result = if self.segment.active && w.usable && excited {
            self.update(&mean, &bias, &force)
        } else {
            None
        };
        if ended || !self.segment.active {
            // a new segment from here: Φ relative to now, new axes, a new gravity offset
            self.segment.phi = [T::zero(); 18];
            self.segment.bias = [T::zero(); 6];
            self.segment.axes = super::inclination::rot_matrix(q_acc);
            self.segment.active = true;
            let v = squared_scaled(PRIOR_OFFSET, EQUATION_SCALE);
            self.regression.restart_parameter(PARAMETERS, T::zero(), v);
            self.regression
                .restart_parameter(PARAMETERS + 1, T::zero(), v);
            self.segment.limit = self.segment_limit();
            let v = squared_scaled(PRIOR_BIAS, 1.0 / BIAS_UNIT);
            for i in PARAMETERS + 2..STATES {
                self.regression.restart_parameter(i, T::zero(), v);
            }
        }
        result
    }

    /// The window's two equations: its mean specific force projected on the segment's axes,
    /// `y_x = o_x − (Φ̄ p)_y`, `y_y = o_y + (Φ̄ p)_x`, the applied `E` added back.
    fn update(&mut self, mean: &[T; 18], bias: &[T; 6], force: &V<T>) -> Option<T> {
        let a = &self.segment.axes;
        let y_x = a[0] * force[0] + a[1] * force[1] + a[2] * force[2];
        let y_y = a[3] * force[0] + a[4] * force[1] + a[5] * force[2];
        let mut h_x = [T::zero(); STATES];
        let mut h_y = [T::zero(); STATES];
        let (mut back_x, mut back_y) = (T::zero(), T::zero());
        let to_rows = T::from_f64(EQUATION_SCALE / PERCENT);
        for m in 0..PARAMETERS {
            h_x[m] = -mean[9 + m];
            h_y[m] = mean[m];
            back_x += h_x[m] * self.applied[m];
            back_y += h_y[m] * self.applied[m];
            h_x[m] *= to_rows;
            h_y[m] *= to_rows;
        }
        h_x[PARAMETERS] = T::one();
        h_y[PARAMETERS + 1] = T::one();
        // a bias error δb drifts like a rate: −R₆ δb (the sign of a reading too high by δb)
        let to_bias = T::from_f64(EQUATION_SCALE * BIAS_UNIT);
        for i in 0..3 {
            h_x[PARAMETERS + 2 + i] = -bias[3 + i] * to_bias;
            h_y[PARAMETERS + 2 + i] = bias[i] * to_bias;
        }
        let scale = T::from_f64(EQUATION_SCALE);
        let y = [(y_x + back_x) * scale, (y_y + back_y) * scale];
        let gate = T::from_f64(CHI_SQUARE_GATE);
        let q = squared_scaled::<T>(PROCESS_NOISE, PERCENT);
        let mut process = [T::zero(); STATES];
        process[..PARAMETERS].copy_from_slice(&[q; PARAMETERS]);
        let qb = squared_scaled::<T>(BIAS_PROCESS_NOISE, 1.0 / BIAS_UNIT);
        process[PARAMETERS + 2..].copy_from_slice(&[qb; 3]);
        let mut next = self.regression;
        next.add_process_noise(&process);
        let distance = next.distance(&[h_x, h_y], &y, self.noise)?;
        // the noise follows the innovations: r ← r (1 + k (d²/2 − 1)), d² capped at 4 per
        // equation so that an outlier moves it by a bounded step
        let k = T::from_f64(0.05);
        let ratio = (distance * T::HALF).min(T::from_f64(4.0));
        let noise = self.noise * (T::one() + k * (ratio - T::one()));
        let (lo, hi) = (
            squared_scaled(NOISE_MIN, EQUATION_SCALE),
            squared_scaled(NOISE_MAX, EQUATION_SCALE),
        );
        if noise.is_valid() {
            self.noise = noise.max(lo).min(hi);
        }
        match next.update(&[h_x, h_y], &y, self.noise, gate) {
            Ok(d2) => {
                self.regression = next;
                self.refresh_applied();
                Some(d2)
            }
            Err(Rejection::Outlier(_)) => None,
            Err(Rejection::Invalid) => None,
        }
    }

    /// The rotation a new segment may reach: [`SEGMENT_DRIFT`] over the largest uncertainty of
    /// the applied correction (`√(P_kk + (x_k − applied_k)²)`), at most [`SEGMENT_ROTATION`].
    fn segment_limit(&self) -> T {
        let x = self.regression.estimate();
        let p = self.regression.covariance();
        let percent = T::from_f64(PERCENT);
        let mut worst = T::zero();
        for k in 0..PARAMETERS {
            let d = x[k] - self.applied[k] * percent;
            worst = worst.max(p[k][k] + d * d);
        }
        let limit = T::from_f64(SEGMENT_DRIFT * PERCENT) / worst.sqrt();
        let most = T::from_f64(SEGMENT_ROTATION);
        if limit.is_valid() {
            limit.min(most)
        } else {
            most
        }
    }

    /// `applied`: the estimate's entries whose standard deviation is below
    /// [`DETERMINED_SIGMA`], zero for the others.
    fn refresh_applied(&mut self) {
        let x = self.regression.estimate();
        let p = self.regression.covariance();
        let limit = T::from_f64((DETERMINED_SIGMA * PERCENT) * (DETERMINED_SIGMA * PERCENT));
        let to_fraction = T::from_f64(1.0 / PERCENT);
        self.any_applied = false;
        for k in 0..PARAMETERS {
            self.applied[k] = if p[k][k] <= limit {
                self.any_applied = true;
                x[k] * to_fraction
            } else {
                T::zero()
            };
        }
    }

    /// Is any entry applied?
    pub fn is_applied(&self) -> bool {
        self.any_applied
    }

    /// The current estimate (see [`GyroCalibrationEstimate`]).
    pub fn estimate(&self) -> GyroCalibrationEstimate<T> {
        let x = self.regression.estimate();
        let p = self.regression.covariance();
        let to_fraction = T::from_f64(1.0 / PERCENT);
        let limit = T::from_f64((DETERMINED_SIGMA * PERCENT) * (DETERMINED_SIGMA * PERCENT));
        let z = T::zero();
        let mut out = GyroCalibrationEstimate {
            correction: [[z; 3]; 3],
            estimate: [[z; 3]; 3],
            sigma: [[z; 3]; 3],
            applied: [[false; 3]; 3],
        };
        for i in 0..3 {
            for j in 0..3 {
                let k = 3 * i + j;
                let identity = if i == j { T::one() } else { z };
                out.correction[i][j] = identity - self.applied[k];
                out.estimate[i][j] = x[k] * to_fraction;
                out.sigma[i][j] = p[k][k].max(z).sqrt() * to_fraction;
                out.applied[i][j] = p[k][k] <= limit;
            }
        }
        out
    }

    /// The state to save (see [`GyroCalibration::set_state`]).
    pub fn state(&self) -> GyroCalibrationState<T> {
        let p = self.regression.covariance();
        let mut variances = [T::zero(); PARAMETERS];
        for k in 0..PARAMETERS {
            variances[k] = p[k][k];
        }
        let mut parameters = [T::zero(); PARAMETERS];
        parameters.copy_from_slice(&self.regression.estimate()[..PARAMETERS]);
        GyroCalibrationState {
            parameters,
            variances,
        }
    }

    /// Restores a saved state: the entries it determined are applied from the next block.
    /// Error [`crate::Error::NonFinite`] for invalid values or negative variances (state
    /// untouched).
    pub fn set_state(&mut self, saved: &GyroCalibrationState<T>) -> Result<(), crate::Error> {
        let ok = T::all_valid(&saved.parameters)
            && T::all_valid(&saved.variances)
            && saved.variances.iter().all(|v| *v >= T::zero());
        if !ok {
            return Err(crate::Error::NonFinite);
        }
        *self = GyroCalibration::new();
        let mut estimate = [T::zero(); STATES];
        let mut variances = prior_variances();
        estimate[..PARAMETERS].copy_from_slice(&saved.parameters);
        variances[..PARAMETERS].copy_from_slice(&saved.variances);
        self.regression = RecursiveRegression::new(estimate, variances);
        self.refresh_applied();
        Ok(())
    }
}

/// Has an entry of the segment's regressor reached `limit` (in magnitude)?
fn g_exceeds<T: Real>(phi: &[T; 18], limit: T) -> bool {
    phi.iter().any(|x| !(x.abs() < limit))
}
