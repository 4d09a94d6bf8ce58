//! [`GyroCalibration`]: online estimation of the gyroscope's scale factors and axis
//! misalignment from the inclination, a measurement model on the generic
//! [`RecursiveRegression`] estimator (the one the magnetometer calibration uses).
//!
//! # Model
//! The gyroscope reads `ω_m = (I + S) ω` after the bias (scale factors on the diagonal of `S`,
//! misalignment off it). A frame that integrates the corrected rate `(I − Ê) ω_m` turns
//! against the inertial frame at `R (S − Ê − Ê S) ω_m` (`R` the rotation sensor → that
//! frame), so gravity, constant in the inertial frame, moves in it: with `p` the entries of
//! `S − Ê S` (row-major), the drift is `α(t) = Φ(t) p − c(t)`,
//!
//! `Φ(t) = ∫ R M(ω_m) dt`, `M(ω)[:, 3i + j] = e_i ω_j`, `c(t) = ∫ R Ê ω_m dt`,
//!
//! and the specific force `f = a + g·up` integrated since a segment's start `t₀`, projected on
//! two horizontal axes `aᵣ` fixed at `t₀`, is
//!
//! `∫ aᵣ·f dt = oᵣ (t − t₀) + Δvᵣ + ∫ aᵣ·(α × up) dt`,
//!
//! linear in `p`: `y_x = o_x T + Δv_x − (Ψ p)_y + …`, `y_y = o_y T + Δv_y + (Ψ p)_x + …`,
//! `Ψ = ∫ Φ dt` (the `…` terms below). The velocity change `Δv` is bounded while the drift's
//! integral grows with the time and the rotation, which is what makes the regression
//! informative; one measurement per [`WINDOW`]. Nuisance parameters, estimated with `p`:
//! * per segment: the gravity offset `o` (the inclination's error at `t₀`) and the velocity at
//!   `t₀` (2 each);
//! * the bias error `δb` (3; the estimator's bias-in-motion loop turns part of a scale error
//!   into a bias error, and for a steady rotation both drift alike: only changes of the rate
//!   separate them), a random walk, against the bias the learning frame holds (below);
//! * the lever arm `ℓ = r/g` (3): a hand-held sensor turns about a pivot (wrist, elbow) at `r`,
//!   so its velocity is `R (ω × r)`, whose change is `ℓ · (aᵣ(sensor) × ω)` — the largest part
//!   of `Δv` in fast rotations — a random walk too;
//! * the accelerometer's delay `τ` against the gyroscope (1; sampling latency, the
//!   accelerometer's low-pass filter, or a data set that pairs each accelerometer sample with
//!   the gyroscope's next interval): the specific force then shows the tilt of `τ` earlier, a
//!   drift `α = τ R ω` whose integral `τ (Φ − Φ(t₀)) vec(I)` is in phase with the rotation
//!   angle, where the scale's (`Ψ p`) lags it and the lever arm's (`∝ ω`) leads it. Without it
//!   a delay is learnt as calibration: on a trajectory turning by 180° at 51 °/s, a one-sample
//!   offset at 50 Hz (20 ms) is a 1° tilt during the turns.
//!
//! # The learning frame and the application rule
//! The regression is linearised at the current estimate `Ê`: it integrates its own frame with
//! `(I − Ê) ω_m` (kept as a rotation against the estimator's quasi-inertial frame, which
//! integrates only the applied entries), and adds the drift `Ê` predicts back (`c`). Its frame
//! holds the estimator's bias of the segment's start, `b_ref`, for the whole segment (it adds
//! `(b − b_ref) dt` per block), so the estimator's own, known changes of its bias are no drift
//! to explain; at a new segment the bias error moves by the known `−Δb_ref`. So the
//! drift it measures is the residual, which stays a small angle: a segment ends when its
//! rotation could make it larger than [`SEGMENT_DRIFT`] given the estimate's uncertainty, or
//! after [`SEGMENT_TIME`]. The estimator applies an entry of `Ê` once it is determined: its
//! standard deviation below [`DETERMINED_SIGMA`], or below [`SIGNIFICANT_SIGMA`] with the entry
//! beyond [`SIGNIFICANCE`] standard deviations from zero (applying it then leaves an error of
//! about σ instead of the entry's size); until then its integration is today's. The applied
//! correction rotates each block's end orientation by `exp(−E Δθ)`, expressed in the block's
//! end frame (`v − ½ Δθ × v`): integrating the corrected rate per sample, to second order in
//! the block's rotation, at no cost per sample. The fixed point `Ê = S (I + S)⁻¹` makes the
//! correction `I − Ê = (I + S)⁻¹` exact.
//!
//! This is the physics ArduPilot's EKF2 uses for its gyroscope scale-factor states (the
//! attitude error a scale error builds up is proportional to the rotation), here as a
//! regression outside the orientation filter, so the filter is unchanged until an entry is
//! determined.
//!
//! # Observability
//! Gravity observes the drift about the two horizontal axes, so an axis's scale is observed
//! while that axis turns while not vertical, and the misalignment while a rotation about one
//! axis moves another's horizontal projection; a rotation about the vertical only is not
//! observed (the magnetometer is not used: a disturbed or uncalibrated field would teach the
//! gyroscope its errors). Steady rotations confound scale and bias; back-and-forth motion
//! separates them. Back-and-forth rotation at frequency `f` confounds scale and lever arm
//! instead: the drift a scale error `ε` builds has the signature of a lever of `g ε / (2π f)²`
//! (1 % at 1 Hz: 2.5 mm), so there the scale is observed only as well as the lever-arm model
//! fits the motion. Under translations whose accelerations dwarf the tilt's `g ε θ`, the scale
//! is not observed at all. The covariance says what is observed.
//!
//! # Gating rule (a window updates the estimate only if all hold)
//! 1. **Excitation**: the window turned by at least [`MIN_TURN`] (the L1 norm of the block
//!    rotations): at rest or under small rotations nothing is learnt.
//! 2. **Clean window**: every block passed the caller's test (the inclination loop past its
//!    start-up, the accelerometer present); a window that fails ends the segment.
//! 3. **Outlier**: the chi-square distance of the two equations (2 degrees of freedom) below
//!    [`CHI_SQUARE_GATE`], with the equations' noise adapted to the innovations (within
//!    [`NOISE_MIN`]…[`NOISE_MAX`]): an acceleration the model does not explain (a vehicle's
//!    sustained turn) is rejected, not learnt.
//!
//! # Cost
//! Per correction block (nothing per sample): the learning frame's step (three quaternion
//! products and four rotations), and the 18 + 6 + 2 regressor entries and their time
//! integrals. Per window: two scalar updates of the 20-parameter regression. Measured in
//! `docs/accuracy.md`; this is why it is off by default.
//!
//! # Units and scaling
//! The calibration parameters are in percent, the equations are scaled by 10, the bias error
//! is in units of 0.01 rad/s, the lever arm of 0.01 s² and the delay of 0.01 s, and the
//! segment's time integrals are stored times 1/8, so every value stays well inside I8F24's
//! ±128.
//!
//! Invalid input leaves the state unchanged; the state never holds an invalid number.

// the regressor's entries are indexed by row, axis and rate axis together
#![allow(clippy::needless_range_loop)]

use super::quat::{conj, qmul, qrot, renorm_newton, Q, V};
use super::regression::{RecursiveRegression, Rejection};
use crate::Real;

/// The number of calibration parameters: the 9 entries of the 3 × 3 correction (row-major).
pub const PARAMETERS: usize = 9;
/// The time (s) between two measurements of a segment.
pub const WINDOW: f64 = 1.0;
/// Initial standard deviation of one equation (the horizontal specific force integrated since
/// the segment's start, g s: a velocity error of 0.2 m/s); adapted to the innovations within
/// [`NOISE_MIN`]…[`NOISE_MAX`].
pub const NOISE: f64 = 0.02;
/// Least adapted noise (g s): the model's second-order terms.
pub const NOISE_MIN: f64 = 0.002;
/// Largest adapted noise (g s).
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
/// angle (its second-order term, `α²/2`, below 5 %).
pub const SEGMENT_DRIFT: f64 = 0.3;
/// Random-walk standard deviation per window (fraction), so that a slow change (temperature)
/// can be followed.
pub const PROCESS_NOISE: f64 = 0.00003;
/// A parameter whose standard deviation is below this (fraction) is applied.
pub const DETERMINED_SIGMA: f64 = 0.001;
/// A parameter whose standard deviation is below this (fraction) is applied when it is
/// significant (beyond [`SIGNIFICANCE`] standard deviations from zero).
pub const SIGNIFICANT_SIGMA: f64 = 0.005;
/// Standard deviations from zero that make a parameter significant.
pub const SIGNIFICANCE: f64 = 3.0;
/// The longest segment (rad, an entry of its regressor): fixed point's range.
pub const SEGMENT_ROTATION: f64 = 40.0;
/// The least rotation (rad, L1 norm of the block rotations) of a window that updates the
/// estimate: at rest or under a smaller rotation nothing is learnt.
pub const MIN_TURN: f64 = 0.1;
/// Chi-square gate of a window (2 degrees of freedom, 99.9 %).
pub const CHI_SQUARE_GATE: f64 = 13.8;

/// Parameters in percent, equations scaled by this.
const PERCENT: f64 = 100.0;
const EQUATION_SCALE: f64 = 10.0;
/// The estimator's parameters: the calibration's, the segment's gravity offset (2) and
/// velocity change (2), the bias error (3), the lever arm (3) and the accelerometer's delay (1).
const STATES: usize = PARAMETERS + 11;
const OFFSET: usize = PARAMETERS;
const VELOCITY: usize = PARAMETERS + 2;
const BIAS: usize = PARAMETERS + 4;
const LEVER: usize = PARAMETERS + 7;
const DELAY: usize = PARAMETERS + 10;
/// The unit of the accelerometer's delay (s).
const DELAY_UNIT: f64 = 0.01;
/// Prior standard deviation of the accelerometer's delay against the gyroscope (s): sampling
/// latency and the accelerometer's low-pass filter, or a sample's offset in the convention.
pub const PRIOR_DELAY: f64 = 0.02;
/// The unit of the lever arm `ℓ = r/g` (s²: 0.01 s² is about 0.1 m).
const LEVER_UNIT: f64 = 0.01;
/// Prior standard deviation of the lever arm (s²; about 0.3 m).
pub const PRIOR_LEVER: f64 = 0.03;
/// Random-walk standard deviation of the lever arm per window (s²; about 1 cm): the grip and
/// the pivot change.
pub const LEVER_PROCESS_NOISE: f64 = 0.001;
/// The segment's time integrals are stored times this (fixed point's range).
const INTEGRAL_SCALE: f64 = 0.125;
/// The longest segment (s).
pub const SEGMENT_TIME: f64 = 8.0;
/// Prior standard deviation of a segment's velocity change (g s: 1 m/s).
pub const PRIOR_VELOCITY: f64 = 0.1;
/// The unit of the bias error (rad/s).
const BIAS_UNIT: f64 = 0.01;
/// Prior standard deviation of the bias error (rad/s; about 0.5 °/s).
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
    /// Which entries are applied (determined: see the [module docs](self)).
    pub applied: [[bool; 3]; 3],
}

/// The current window: the span after which the segment's sums are one measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Window<T> {
    duration: T,
    /// L1 norm of the block rotations (rad).
    turn: T,
    usable: bool,
}

/// The current segment: the measurements that share one gravity offset and one velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment<T> {
    /// Time since the start (s).
    elapsed: T,
    /// `Φ(t) − Φ(start)` on the segment's two axes (row 0: entries 0..9, row 1: 9..18).
    phi: [T; 18],
    /// `∫ (Φ − Φ(start)) dt` since the start, times [`INTEGRAL_SCALE`].
    phi_integral: [T; 18],
    /// `Φ_b(t) − Φ_b(start)`, `Φ_b = ∫ aᵣᵀ R dt`: a bias error's drift.
    bias: [T; 6],
    /// Its integral since the start, times [`INTEGRAL_SCALE`].
    bias_integral: [T; 6],
    /// `c(t) − c(start)`, `c = ∫ aᵣᵀ R Ê ω_m dt` with the linearisation point `Ê` of each
    /// block.
    predicted: [T; 2],
    /// Its integral since the start, times [`INTEGRAL_SCALE`].
    predicted_integral: [T; 2],
    /// `∫ f dt` since the start (g s), the specific force in the learning frame.
    force_integral: V<T>,
    /// The two horizontal axes (learning frame) the drift is projected on, fixed at the start.
    axes: [V<T>; 2],
    /// The axes in the sensor frame at the end of the last block (for the trapezoid rule).
    axes_sensor: [V<T>; 2],
    /// The rotation (an entry of `phi`, rad) at which the segment ends.
    limit: T,
    /// `aᵣ(sensor) × ω` at the start: the lever arm's velocity regressor then.
    lever_start: [V<T>; 2],
    /// The same at the end of the last block.
    lever_now: [V<T>; 2],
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
    /// The learning frame against the estimator's quasi-inertial frame: the learning frame
    /// integrates the gyroscope corrected by the whole estimate (the linearisation point), the
    /// estimator's by the applied entries only.
    learning: Q<T>,
    /// The mean rate of the last block (rad/s).
    rate: V<T>,
    /// The estimator's gyroscope bias of the last block (rad/s).
    bias: V<T>,
    /// The bias the learning frame integrates with during the segment (rad/s): the estimator's
    /// at the segment's start.
    reference_bias: V<T>,
    /// Whether `reference_bias` is set (the first segment has started).
    referenced: bool,
    window: Window<T>,
    segment: Segment<T>,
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
    v[OFFSET] = squared_scaled(PRIOR_OFFSET, EQUATION_SCALE);
    v[OFFSET + 1] = v[OFFSET];
    v[VELOCITY] = squared_scaled(PRIOR_VELOCITY, EQUATION_SCALE);
    v[VELOCITY + 1] = v[VELOCITY];
    for x in v.iter_mut().skip(BIAS).take(3) {
        *x = squared_scaled(PRIOR_BIAS, 1.0 / BIAS_UNIT);
    }
    for x in v.iter_mut().skip(LEVER).take(3) {
        *x = squared_scaled(PRIOR_LEVER, 1.0 / LEVER_UNIT);
    }
    v[DELAY] = squared_scaled(PRIOR_DELAY, 1.0 / DELAY_UNIT);
    v
}

impl<T: Real> Window<T> {
    fn new() -> Self {
        let z = T::zero();
        Window {
            duration: z,
            turn: z,
            usable: true,
        }
    }
}

impl<T: Real> Segment<T> {
    fn new(
        axes: [V<T>; 2],
        axes_sensor: [V<T>; 2],
        limit: T,
        lever: [V<T>; 2],
        active: bool,
    ) -> Self {
        let z = T::zero();
        Segment {
            elapsed: z,
            phi: [z; 18],
            phi_integral: [z; 18],
            bias: [z; 6],
            bias_integral: [z; 6],
            predicted: [z; 2],
            predicted_integral: [z; 2],
            force_integral: [z; 3],
            axes,
            axes_sensor,
            limit,
            lever_start: lever,
            lever_now: lever,
            active,
        }
    }

    /// One block's regressors on the segment's two axes: its rotation `theta` turned into
    /// the rotation `Φ` (and the bias error's drift `Φ_b`, the linearisation point's
    /// predicted rotation `c`) along each axis, the axis in the sensor frame taken as the
    /// trapezoid of its value at the block's start and at its end (`axes_end`; exact to
    /// Δθ²/12 of the block's rotation), and their time integrals by the trapezoid rule over
    /// the block, scaled into fixed point's range ([`INTEGRAL_SCALE`]).
    fn integrate(&mut self, theta: &V<T>, predicted_body: &V<T>, axes_end: &[V<T>; 2], dt: T) {
        let h = T::HALF;
        let hi = dt * h * T::from_f64(INTEGRAL_SCALE);
        for r in 0..2 {
            let mut axis = [T::zero(); 3];
            for i in 0..3 {
                axis[i] = (self.axes_sensor[r][i] + axes_end[r][i]) * h;
            }
            for i in 0..3 {
                for j in 0..3 {
                    let k = 9 * r + 3 * i + j;
                    let before = self.phi[k];
                    self.phi[k] += axis[i] * theta[j];
                    self.phi_integral[k] += (before + self.phi[k]) * hi;
                }
                let k = 3 * r + i;
                let before = self.bias[k];
                self.bias[k] += axis[i] * dt;
                self.bias_integral[k] += (before + self.bias[k]) * hi;
            }
            let before = self.predicted[r];
            self.predicted[r] += axis[0] * predicted_body[0]
                + axis[1] * predicted_body[1]
                + axis[2] * predicted_body[2];
            self.predicted_integral[r] += (before + self.predicted[r]) * hi;
        }
    }

    fn is_valid(&self) -> bool {
        T::all_valid(&self.phi)
            && T::all_valid(&self.phi_integral)
            && T::all_valid(&self.bias)
            && T::all_valid(&self.bias_integral)
            && T::all_valid(&self.predicted)
            && T::all_valid(&self.predicted_integral)
            && T::all_valid(&self.force_integral)
            && self.elapsed.is_valid()
    }
}

/// `a × b`.
#[inline(always)]
fn cross<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `M v` for a row-major 3 × 3 matrix stored flat.
#[inline(always)]
fn flat_mat_vec<T: Real>(m: &[T], v: &V<T>) -> V<T> {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

impl<T: Real> GyroCalibration<T> {
    /// No calibration learnt: the prior (zero, [`PRIOR_SCALE`], [`PRIOR_MISALIGNMENT`]).
    pub fn new() -> Self {
        let z = T::zero();
        let one = T::one();
        GyroCalibration {
            regression: RecursiveRegression::new([z; STATES], prior_variances()),
            noise: squared_scaled(NOISE, EQUATION_SCALE),
            applied: [z; PARAMETERS],
            any_applied: false,
            learning: [one, z, z, z],
            rate: [z; 3],
            bias: [z; 3],
            reference_bias: [z; 3],
            referenced: false,
            window: Window::new(),
            segment: Segment::new([[z; 3]; 2], [[z; 3]; 2], z, [[z; 3]; 2], false),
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
        let u = flat_mat_vec(&self.applied, theta);
        let u = [-u[0], -u[1], -u[2]];
        let h = T::HALF;
        let c = cross(theta, &u);
        let v = [u[0] - h * c[0], u[1] - h * c[1], u[2] - h * c[2]];
        let r = qmul(q, &[T::one(), v[0] * h, v[1] * h, v[2] * h]);
        if T::all_valid(&r) {
            r
        } else {
            *q
        }
    }

    /// One correction block: its rotation `theta` (rad, corrected by the estimator's gyroscope
    /// bias `bias` (rad/s), sensor frame, no calibration applied), the estimator's 6D
    /// orientation `q6` at its end (the applied correction included), the inclination rotation
    /// before (`q_acc`, quasi-inertial → 6D, the one `force` was rotated with) and after the
    /// block's correction (`q_acc_next`), the block's mean specific force `force` in the
    /// quasi-inertial frame (g), its duration `dt` and whether it is `usable` (gate 2).
    /// Returns the chi-square distance of a window that updated the estimate, `None` otherwise.
    #[allow(clippy::too_many_arguments)]
    pub fn learn(
        &mut self,
        theta: &V<T>,
        bias: &V<T>,
        q6: &Q<T>,
        q_acc: &Q<T>,
        q_acc_next: &Q<T>,
        force: &V<T>,
        dt: T,
        usable: bool,
    ) -> Option<T> {
        let ok = T::all_valid(theta)
            && T::all_valid(bias)
            && T::all_valid(q6)
            && T::all_valid(force)
            && dt.is_valid();
        if !ok {
            self.window.usable = false;
            return None;
        }
        if !self.referenced {
            self.reference_bias = *bias;
            self.referenced = true;
        }
        let (learning, q_learning, predicted_body) =
            self.advance_learning_frame(theta, bias, dt, q6, q_acc);
        let f = qrot(&learning, force);
        let (mut wn, mut g) = (self.window, self.segment);
        let back = conj(&q_learning);
        let axes_end = [qrot(&back, &g.axes[0]), qrot(&back, &g.axes[1])];
        g.integrate(theta, &predicted_body, &axes_end, dt);
        g.axes_sensor = axes_end;
        // the block's mean rate, for the lever arm's velocity ω × r at the block's end
        let inv_dt = T::one() / dt;
        let rate = [theta[0] * inv_dt, theta[1] * inv_dt, theta[2] * inv_dt];
        g.lever_now = [cross(&axes_end[0], &rate), cross(&axes_end[1], &rate)];
        for i in 0..3 {
            g.force_integral[i] += f[i] * dt;
        }
        g.elapsed += dt;
        wn.duration += dt;
        wn.turn += theta[0].abs() + theta[1].abs() + theta[2].abs();
        wn.usable = wn.usable && usable && g.active;
        let valid = g.is_valid()
            && T::all_valid(&g.lever_now[0])
            && T::all_valid(&g.lever_now[1])
            && T::all_valid(&learning)
            && wn.duration.is_valid()
            && wn.turn.is_valid();
        if !valid {
            // an overflow (a window of impossible rotation): start afresh
            self.window = Window::new();
            self.segment.active = false;
            return None;
        }
        self.learning = learning;
        self.rate = rate;
        self.bias = *bias;
        self.window = wn;
        self.segment = g;
        if wn.duration >= T::from_f64(WINDOW) {
            self.close_window(q_acc_next, &q_learning)
        } else {
            None
        }
    }

    /// The learning frame after a block of rotation `theta` (corrected by the estimator's
    /// `bias`, duration `dt`) ending at the 6D orientation `q6` (`q_acc` the inclination
    /// rotation the block ran with): its rotation against the quasi-inertial frame grows by the
    /// difference of the two integrations, `δ = (E_applied − Ê) θ + (b − b_ref) dt`, taken at
    /// the block's mid-point: the learning frame holds the bias at the segment's reference
    /// `b_ref`, so the estimator's own changes of its bias (known) are not a drift to explain.
    /// Returns the new learning frame (against the quasi-inertial one), the orientation in it
    /// (`learning ⊗ q_gyr`) and the rotation the linearisation point predicts, `Ê θ`.
    fn advance_learning_frame(
        &self,
        theta: &V<T>,
        bias: &V<T>,
        dt: T,
        q6: &Q<T>,
        q_acc: &Q<T>,
    ) -> (Q<T>, Q<T>, V<T>) {
        let h = T::HALF;
        let estimate = self.linearisation_point();
        let mut delta = flat_mat_vec(&self.applied, theta);
        let predicted_body = flat_mat_vec(&estimate, theta);
        for i in 0..3 {
            delta[i] += (bias[i] - self.reference_bias[i]) * dt - predicted_body[i];
        }
        let c = cross(theta, &delta);
        let delta_end = [
            delta[0] - h * c[0],
            delta[1] - h * c[1],
            delta[2] - h * c[2],
        ];
        let q_gyr = qmul(&conj(q_acc), q6);
        let w = qrot(&q_gyr, &delta_end);
        let mut learning = qmul(&self.learning, &[T::one(), w[0] * h, w[1] * h, w[2] * h]);
        renorm_newton(&mut learning);
        let q_learning = qmul(&learning, &q_gyr);
        (learning, q_learning, predicted_body)
    }

    /// The whole estimate `Ê` (fraction, row-major): the learning frame's correction.
    fn linearisation_point(&self) -> [T; PARAMETERS] {
        let x = self.regression.estimate();
        let to_fraction = T::from_f64(1.0 / PERCENT);
        let mut e = [T::zero(); PARAMETERS];
        for k in 0..PARAMETERS {
            e[k] = x[k] * to_fraction;
        }
        e
    }

    /// The window is complete: it updates the estimate if it passes the gates; a new segment
    /// starts after it if it was not usable, the segment's rotation reached its limit, or no
    /// segment was running.
    fn close_window(&mut self, q_acc: &Q<T>, q_learning: &Q<T>) -> Option<T> {
        let w = self.window;
        self.window = Window::new();
        let excited = w.turn >= T::from_f64(MIN_TURN);
        let result = if self.segment.active && w.usable && excited {
            self.update()
        } else {
            None
        };
        let g = &self.segment;
        let ended =
            !w.usable || reaches_limit(&g.phi, g.limit) || !(g.elapsed < T::from_f64(SEGMENT_TIME));
        if ended || !g.active {
            self.start_segment(q_acc, q_learning);
        }
        result
    }

    /// A new segment at the end of a block: the axes are the 6D frame's horizontal ones in the
    /// learning frame (`q_acc` the inclination rotation after the block's correction,
    /// `q_learning` the rotation sensor → learning frame), a new gravity offset, the rotation
    /// limit from the current uncertainty.
    fn start_segment(&mut self, q_acc: &Q<T>, q_learning: &Q<T>) {
        let z = T::zero();
        let one = T::one();
        let to_learning = qmul(&self.learning, &conj(q_acc));
        let axes = [
            qrot(&to_learning, &[one, z, z]),
            qrot(&to_learning, &[z, one, z]),
        ];
        let back = conj(q_learning);
        let sensor = [qrot(&back, &axes[0]), qrot(&back, &axes[1])];
        // the rate of the last block, in the new axes
        let rate = self.segment_rate();
        let lever = [cross(&sensor[0], &rate), cross(&sensor[1], &rate)];
        self.segment = Segment::new(axes, sensor, self.segment_limit(), lever, true);
        // the new segment holds the estimator's bias of now: the bias error it sees,
        // `b − b_ref`, moves by the change of the reference
        let to_units = T::from_f64(1.0 / BIAS_UNIT);
        for i in 0..3 {
            let change = self.bias[i] - self.reference_bias[i];
            self.regression
                .shift_parameter(BIAS + i, -change * to_units);
        }
        self.reference_bias = self.bias;
        let v = squared_scaled(PRIOR_OFFSET, EQUATION_SCALE);
        self.regression.restart_parameter(OFFSET, z, v);
        self.regression.restart_parameter(OFFSET + 1, z, v);
        let v = squared_scaled(PRIOR_VELOCITY, EQUATION_SCALE);
        self.regression.restart_parameter(VELOCITY, z, v);
        self.regression.restart_parameter(VELOCITY + 1, z, v);
    }

    /// The measurement at the end of a window: the integral of the specific force since the
    /// segment's start on its axes, `y_x = o_x T + v_x − (Ψ p)_y + …`,
    /// `y_y = o_y T + v_y + (Ψ p)_x + …` (`Ψ = ∫ Φ dt`, `T` the time since the start, `v` the
    /// velocity change, `…` the bias error's drift), the drift the linearisation points
    /// predicted added back.
    fn update(&mut self) -> Option<T> {
        let g = &self.segment;
        let a = &g.axes;
        let unscale = T::from_f64(1.0 / INTEGRAL_SCALE);
        let f = &g.force_integral;
        let p = &g.predicted_integral;
        let y_x = a[0][0] * f[0] + a[0][1] * f[1] + a[0][2] * f[2] - p[1] * unscale;
        let y_y = a[1][0] * f[0] + a[1][1] * f[1] + a[1][2] * f[2] + p[0] * unscale;
        let mut h_x = [T::zero(); STATES];
        let mut h_y = [T::zero(); STATES];
        let to_rows = T::from_f64(EQUATION_SCALE / PERCENT / INTEGRAL_SCALE);
        for m in 0..PARAMETERS {
            h_x[m] = -g.phi_integral[9 + m] * to_rows;
            h_y[m] = g.phi_integral[m] * to_rows;
        }
        h_x[OFFSET] = g.elapsed;
        h_y[OFFSET + 1] = g.elapsed;
        h_x[VELOCITY] = T::one();
        h_y[VELOCITY + 1] = T::one();
        // a bias error δb drifts like a rate: R δb
        let to_bias = T::from_f64(EQUATION_SCALE * BIAS_UNIT / INTEGRAL_SCALE);
        for i in 0..3 {
            h_x[BIAS + i] = -g.bias_integral[3 + i] * to_bias;
            h_y[BIAS + i] = g.bias_integral[i] * to_bias;
        }
        // a sensor turning about a pivot at `r` moves at ω × r: its velocity change since the
        // start, `aᵣ · R (ω × r) = r · (aᵣ(sensor) × ω)`, with `ℓ = r/g`
        let to_lever = T::from_f64(EQUATION_SCALE * LEVER_UNIT);
        for i in 0..3 {
            h_x[LEVER + i] = (g.lever_now[0][i] - g.lever_start[0][i]) * to_lever;
            h_y[LEVER + i] = (g.lever_now[1][i] - g.lever_start[1][i]) * to_lever;
        }
        // an accelerometer delayed by τ against the gyroscope reads the tilt of τ earlier: a
        // drift α = τ R ω, whose integral is τ (Φ − Φ(start)) p₁ (p₁ = I, the trace entries)
        let to_delay = T::from_f64(EQUATION_SCALE * DELAY_UNIT);
        h_x[DELAY] = -(g.phi[9] + g.phi[13] + g.phi[17]) * to_delay;
        h_y[DELAY] = (g.phi[0] + g.phi[4] + g.phi[8]) * to_delay;
        let scale = T::from_f64(EQUATION_SCALE);
        let y = [y_x * scale, y_y * scale];
        let gate = T::from_f64(CHI_SQUARE_GATE);
        let q = squared_scaled::<T>(PROCESS_NOISE, PERCENT);
        let mut process = [T::zero(); STATES];
        process[..PARAMETERS].copy_from_slice(&[q; PARAMETERS]);
        let qb = squared_scaled::<T>(BIAS_PROCESS_NOISE, 1.0 / BIAS_UNIT);
        process[BIAS..LEVER].copy_from_slice(&[qb; 3]);
        let ql = squared_scaled::<T>(LEVER_PROCESS_NOISE, 1.0 / LEVER_UNIT);
        process[LEVER..DELAY].copy_from_slice(&[ql; 3]);
        let mut next = self.regression;
        next.add_process_noise(&process);
        let distance = next.distance(&[h_x, h_y], &y, self.noise)?;
        // the noise follows the innovations: r ← r (1 + k (d²/2 − 1)), d² capped at 4 per
        // equation so that an outlier moves it by a bounded step
        let k = T::from_f64(0.1);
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
            Err(Rejection::Outlier(_) | Rejection::Invalid) => None,
        }
    }

    /// The mean rate of the last block.
    fn segment_rate(&self) -> V<T> {
        self.rate
    }

    /// The rotation a new segment may reach: [`SEGMENT_DRIFT`] over the largest standard
    /// deviation of the estimate (the residual drift of the learning frame), at most
    /// [`SEGMENT_ROTATION`].
    fn segment_limit(&self) -> T {
        let p = self.regression.covariance();
        let mut worst = T::zero();
        for k in 0..PARAMETERS {
            worst = worst.max(p[k][k]);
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
        let to_fraction = T::from_f64(1.0 / PERCENT);
        self.any_applied = false;
        for k in 0..PARAMETERS {
            self.applied[k] = if is_determined(x[k], p[k][k]) {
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
                out.applied[i][j] = is_determined(x[k], p[k][k]);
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

/// Is an entry (percent, variance percent²) determined: its standard deviation below
/// [`DETERMINED_SIGMA`], or below [`SIGNIFICANT_SIGMA`] with the estimate beyond
/// [`SIGNIFICANCE`] standard deviations (applying it then leaves an error of about σ instead of
/// the estimate's size)?
fn is_determined<T: Real>(x: T, variance: T) -> bool {
    let small = T::from_f64((DETERMINED_SIGMA * PERCENT) * (DETERMINED_SIGMA * PERCENT));
    let moderate = T::from_f64((SIGNIFICANT_SIGMA * PERCENT) * (SIGNIFICANT_SIGMA * PERCENT));
    let k2 = T::from_f64(SIGNIFICANCE * SIGNIFICANCE);
    variance <= small || (variance <= moderate && x * x >= k2 * variance)
}

/// Has an entry of the segment's regressor reached `limit` (in magnitude)?
fn reaches_limit<T: Real>(phi: &[T; 18], limit: T) -> bool {
    phi.iter().any(|x| !(x.abs() < limit))
}
