//! [`FieldNormCalibration`]: online magnetometer calibration from the magnetometer alone (no
//! gyroscope), a recursive ellipsoid fit on the generic [`RecursiveRegression`] estimator.
//!
//! # When to use it
//! Without a gyroscope nothing tells which part of a reading turns with the body, so the
//! gyro-aided model of [`super::MagCalibration`] cannot be formed. What remains is the field's
//! norm: in a constant field the calibrated reading `D (m − b)` keeps its length while the
//! sensor turns, so the raw readings lie on an ellipsoid. A stream of magnetometer readings
//! alone (a logger, a compass, a board whose gyroscope is absent or broken) is calibrated by
//! this type: feed each reading to [`FieldNormCalibration::learn`], read calibrated ones from
//! [`FieldNormCalibration::calibrate`] (the reading unchanged until a calibration is
//! determined and explains the readings better than the raw ones do). [`super::super::Ahrs`]
//! needs a gyroscope and uses the stronger gyro-aided model; it does not switch to this one when
//! its gyroscope reads zero (a zero rate means "not turning", and then neither model learns
//! anything). The estimate, [`FieldNormCalibration::estimate`], has the form
//! [`AhrsConfig::mag_calibration`](super::super::AhrsConfig::mag_calibration) takes, so a
//! calibration found this way can be given to `Ahrs` as a known one.
//!
//! # Model
//! The readings `m` (reading units) are expressed in working coordinates
//! `d = (m − p) / N` around an origin `p` and a scale `N` that the estimator chooses (below).
//! The ellipsoid `dᵀ Q d − 2 βᵀ d − κ = 0` with `Q = I + G` (`G` symmetric and trace-free: the
//! overall scale of `Q` is fixed, since the field's magnitude is not known) gives, per reading,
//! one equation **linear** in the parameters `x = [β (3), κ, g (5)]`,
//! `g = [G₁₁, G₂₂, G₁₂, G₁₃, G₂₃]` (`G₃₃ = −G₁₁ − G₂₂`):
//!
//! `|d|² = 2 βᵀ d + κ − φ(d)ᵀ g`, `φ(d) = [d₁² − d₃², d₂² − d₃², 2d₁d₂, 2d₁d₃, 2d₂d₃]`,
//!
//! the algebraic (linear least-squares) ellipsoid fit made recursive. Being linear, it needs no
//! starting guess (a linearised geometric fit started at a wrong centre keeps the error of its
//! first linearisations). The equation's noise is `2 (d − b_d)ᵀ Q δ`, about `2 R_d |δ|` for a
//! reading error `δ`: the same for every reading once `Q` is near a multiple of the identity,
//! so the algebraic fit is close to the geometric one. From `x`: the centre
//! `b_d = Q⁻¹ β`, the radius `R_d² = κ + βᵀ b_d`, the hard iron `b = p + N b_d`, the soft-iron
//! correction `D = Q^{1/2}` (the symmetric root, computed by Newton's iteration; the rotation
//! part of a soft iron is invisible to a norm and is not estimated, as in the offline fit
//! [`crate::calibration::ellipsoid`]), and the calibration `x̂ = A (m − b)` with
//! `A = D / (tr D / 3)` (trace 3, like the gyro-aided model's `I + E`: `x̂` stays in the
//! reading's unit).
//!
//! # Units and scaling (fixed point)
//! The working coordinates keep every quantity of order one: at the first reading `p = 0`,
//! `N = |m|`; a reading with `|d| > `[`RESCALE_LIMIT`] rescales `N` to it; once the centre is
//! known to [`RECENTRE_SIGMA`] of the radius, the coordinates move to the estimated centre and
//! radius (`p ← b`, `N ← R_d N / `[`RECENTRE_RADIUS`]) whenever they have drifted from it. A
//! change of coordinates is an exact affine map of the parameters (`β' = (β − Q u) / s`,
//! `κ' = (κ + 2 βᵀ u − uᵀ Q u) / s²`, `g' = g`, with `s = N'/N`, `u = (p' − p)/N`), applied to
//! the estimate and its covariance (`P' = T P Tᵀ`): nothing learnt is lost. The readings must
//! be in a unit the type holds (I8F24: `|m|` below about 100, e.g. µT; the synthetic tests
//! pass with readings up to 108). As in the gyro-aided model, once every standard deviation is
//! below `1/`[`UNIT_GAIN`] the regression works on `α x` from `α |d|²` (`α = 8`, covariance
//! and noise `α²`-scaled), so fixed point keeps the small covariance of a learnt calibration
//! (about 1e-6) with 6 more bits.
//!
//! # Observability
//! The centre is observed when the readings cover the ellipsoid in at least two directions
//! across each axis; the soft iron needs them spread in three dimensions. Readings from one
//! orientation (rest) or from turns about one axis leave parts unobserved, which the
//! covariance shows. A norm-only fit cannot see a rotation of the magnetometer's axes, nor a
//! disturbance that changes the field's direction but not its magnitude.
//!
//! # Gating rule (a reading updates the estimate only if all hold)
//! 1. **Excitation**: it differs from the last accepted reading by at least
//!    `2 sin(`[`MIN_TURN`](super::MIN_TURN)` / 2)` times the field's radius (a turn of at least 10°; before the
//!    radius is estimated, the scale `N`). At rest nothing is learnt, and repeated readings of
//!    one orientation are not counted twice.
//! 2. **Disturbance** (once the centre is known to [`PRELIMINARY_SIGMA`] of the radius, after
//!    [`MIN_BLOCKS`] accepted readings): the calibrated norm differs from the field's by less
//!    than [`DISTURBANCE`] (10 %).
//! 3. **Outlier**: the innovation's chi-square distance (1 degree of freedom) is below
//!    [`NORM_CHI_SQUARE_GATE`], with the reading error [`MEASUREMENT_SIGMA`] of the field.
//!
//! Rejections are counted as in the gyro-aided model: when more than half of the recent
//! excited readings fail gates 2–3 (over about [`REOPEN_BLOCKS`] of them), the covariance goes
//! back to the prior around the current estimate and learning starts again.
//!
//! # Application rule
//! A calibration is **determined** after at least [`MIN_BLOCKS`] accepted readings when the
//! hard iron's standard deviation (the root of the trace of its covariance) is below
//! [`DETERMINED_SIGMA`] of the field's radius. [`FieldNormCalibration::calibrate`] applies it
//! once it is determined **and** explains the readings clearly better than the raw readings do
//! (the RMS relative deviation of the calibrated norm from the radius below the raw norms'
//! relative spread divided by [`BETTER`], both averaged over [`RESIDUAL_BLOCKS`] accepted
//! readings): an already calibrated magnetometer keeps its readings.
//!
//! Invalid input leaves the state unchanged; the state never holds an invalid number.

// matrices and vectors indexed together: a range loop is the clearest form
#![allow(clippy::needless_range_loop)]

use super::{
    mat_vec, soft_iron_matrix, soft_iron_rows, sub, BlockOutcome, Calibration,
    MagCalibrationEstimate, BETTER, DETERMINED_SIGMA, DISTURBANCE, FLOOR_SIGMA, MEASUREMENT_SIGMA,
    MIN_BLOCKS, PRELIMINARY_SIGMA, REOPEN_BLOCKS, RESIDUAL_BLOCKS, SIN_HALF_MIN_TURN, UNIT_GAIN,
};
use crate::ahrs::quat::V;
use crate::ahrs::regression::{RecursiveRegression, Rejection};
use crate::Real;

/// Number of parameters: `β` (3), `κ`, the trace-free symmetric `G` (5).
pub const NORM_PARAMETERS: usize = 9;
/// Prior standard deviation of `β` and `κ` (working units).
pub const PRIOR_CENTRE: f64 = 1.0;
/// Prior standard deviation of each element of `G` (soft iron up to about ±30 %).
pub const PRIOR_SHAPE: f64 = 0.3;
/// Chi-square gate, 1 degree of freedom (p = 0.001: 10.83).
pub const NORM_CHI_SQUARE_GATE: f64 = 10.83;
/// A reading farther than this from the origin (working units) rescales the coordinates.
pub const RESCALE_LIMIT: f64 = 1.25;
/// A reading farther than this (working units) before the centre is known restarts the
/// estimator from it (a scale that far off is not worth keeping, and fixed point would lose
/// the covariance's resolution in the rescale).
pub const RESTART_LIMIT: f64 = 16.0;
/// The coordinates move to the estimated centre once its standard deviation is below this
/// fraction of the radius.
pub const RECENTRE_SIGMA: f64 = 0.1;
/// The radius, in working units, that a recentring gives the ellipsoid (room for a soft iron
/// of ±25 % below [`RESCALE_LIMIT`]).
pub const RECENTRE_RADIUS: f64 = 0.8;
/// The coordinates move when the estimated centre is farther than this from the origin, or
/// the radius differs from [`RECENTRE_RADIUS`] by more than this (working units).
pub const RECENTRE_TOLERANCE: f64 = 0.05;
/// Newton iterations of the symmetric square root `Q^{1/2}` (quadratic convergence from `I`:
/// below 1e-9 for eigenvalues of `Q` within [0.4, 2.5]).
const ROOT_ITERATIONS: usize = 6;

/// The state a device saves (and restores with [`FieldNormCalibration::set_state`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldNormState<T> {
    /// The working coordinates' origin `p` (reading units).
    pub origin: [T; 3],
    /// Their scale `N` (reading units); zero before the first reading.
    pub scale: T,
    /// `[β (3), κ, g (5)]` in working units (see the [module docs](self)).
    pub parameters: [T; NORM_PARAMETERS],
    /// Their variances (the diagonal of the covariance).
    pub variances: [T; NORM_PARAMETERS],
    /// Accepted readings (saturating at [`MIN_BLOCKS`] on restore).
    pub accepted: u32,
}

/// Online magnetometer calibration from the field's norm (see the [module docs](self)).
///
/// ```
/// use attitude::ahrs::mag_calibration::FieldNormCalibration;
/// // a 45 µT field read through a hard iron of (20, −10, 15) µT and a 10 % x gain, while the
/// // sensor tumbles (directions spread over the sphere)
/// let mut cal = FieldNormCalibration::<f32>::new();
/// for k in 0..2000 {
///     let (t, z) = (k as f32 * 2.39996, 1.0 - 2.0 * ((k * 7919 % 2000) as f32 + 0.5) / 2000.0);
///     let r = (1.0 - z * z).sqrt();
///     let m = [45.0 * 1.1 * r * t.cos() + 20.0, 45.0 * r * t.sin() - 10.0, 45.0 * z + 15.0];
///     cal.learn(&m);
/// }
/// assert!(cal.determined() && cal.is_applied());
/// let b = cal.estimate().hard_iron;
/// assert!((b[0] - 20.0).abs() < 0.1 && (b[1] + 10.0).abs() < 0.1 && (b[2] - 15.0).abs() < 0.1);
/// // calibrated readings have a constant norm
/// let n = |v: [f32; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
/// let (a, c) = (cal.calibrate(&[69.5, -10.0, 15.0]), cal.calibrate(&[20.0, -10.0, 60.0]));
/// assert!((n(a) - n(c)).abs() < 0.01 * n(a));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldNormCalibration<T: Real> {
    filter: RecursiveRegression<T, NORM_PARAMETERS>,
    origin: V<T>,
    scale: T,
    /// The last accepted reading (reading units).
    last: V<T>,
    /// Exponential average of the rejection indicator over excited readings (0–1).
    rejected: T,
    /// Accepted readings since the (re)start.
    accepted: u32,
    /// Running mean of the raw norm (reading units), and the mean squared relative deviations
    /// of the raw norm from it and of the calibrated norm from the radius.
    raw_norm: T,
    residual_raw: T,
    residual_cal: T,
    /// The calibration applied by [`FieldNormCalibration::calibrate`].
    applied: Option<Calibration<T>>,
    /// The regression's unit gain `α` (1 or [`UNIT_GAIN`]): it estimates `α x` from `α |d|²`.
    unit: T,
}

/// The ellipsoid's geometry in working units.
struct Geometry<T> {
    /// `Q = I + G`.
    q: [[T; 3]; 3],
    /// `Q⁻¹`.
    q_inv: [[T; 3]; 3],
    /// The centre `b_d = Q⁻¹ β`.
    centre: V<T>,
    /// The radius `R_d` (`R_d² = κ + βᵀ b_d`).
    radius: T,
}

fn prior_variances<T: Real>() -> [T; NORM_PARAMETERS] {
    let c = T::from_f64(PRIOR_CENTRE * PRIOR_CENTRE);
    let g = T::from_f64(PRIOR_SHAPE * PRIOR_SHAPE);
    [c, c, c, c, g, g, g, g, g]
}

/// The inverse of a 3 × 3 matrix by cofactors; `None` if singular or invalid.
fn inverse3<T: Real>(a: &[[T; 3]; 3]) -> Option<[[T; 3]; 3]> {
    let cof = [
        [
            a[1][1] * a[2][2] - a[1][2] * a[2][1],
            a[0][2] * a[2][1] - a[0][1] * a[2][2],
            a[0][1] * a[1][2] - a[0][2] * a[1][1],
        ],
        [
            a[1][2] * a[2][0] - a[1][0] * a[2][2],
            a[0][0] * a[2][2] - a[0][2] * a[2][0],
            a[0][2] * a[1][0] - a[0][0] * a[1][2],
        ],
        [
            a[1][0] * a[2][1] - a[1][1] * a[2][0],
            a[0][1] * a[2][0] - a[0][0] * a[2][1],
            a[0][0] * a[1][1] - a[0][1] * a[1][0],
        ],
    ];
    let det = a[0][0] * cof[0][0] + a[0][1] * cof[1][0] + a[0][2] * cof[2][0];
    if !(det.abs() > T::EPSILON) || !det.is_valid() {
        return None;
    }
    let mut out = cof;
    for row in out.iter_mut() {
        for v in row.iter_mut() {
            *v /= det;
        }
    }
    let ok = out.iter().all(|r| T::all_valid(r));
    ok.then_some(out)
}

fn mat_mul<T: Real>(a: &[[T; 3]; 3], b: &[[T; 3]; 3]) -> [[T; 3]; 3] {
    let mut o = [[T::zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            o[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    o
}

/// The symmetric square root of a symmetric positive definite `q` near the identity:
/// Newton's iteration `Y ← (Y + Y⁻¹ q) / 2` from `Y = I` (every iterate is a rational function of
/// `q`, so it commutes with `q` and stays symmetric). `None` if an iterate is singular.
fn sqrt_spd3<T: Real>(q: &[[T; 3]; 3]) -> Option<[[T; 3]; 3]> {
    let mut y = soft_iron_matrix(&[T::zero(); 5]);
    for _ in 0..ROOT_ITERATIONS {
        let yq = mat_mul(&inverse3(&y)?, q);
        for i in 0..3 {
            for j in 0..3 {
                y[i][j] = (y[i][j] + yq[i][j]) * T::HALF;
            }
        }
    }
    // symmetric by construction; rounding is averaged out of the off-diagonal
    for i in 0..3 {
        for j in i + 1..3 {
            let v = (y[i][j] + y[j][i]) * T::HALF;
            y[i][j] = v;
            y[j][i] = v;
        }
    }
    y.iter().all(|r| T::all_valid(r)).then_some(y)
}

/// `φ(d) = J(d)ᵀ d`: `dᵀ G d = φ(d)ᵀ g`.
fn shape_rows<T: Real>(d: &V<T>) -> [T; 5] {
    let j = soft_iron_rows(d);
    core::array::from_fn(|k| j[0][k] * d[0] + j[1][k] * d[1] + j[2][k] * d[2])
}

impl<T: Real> Default for FieldNormCalibration<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> FieldNormCalibration<T> {
    /// An estimator that knows nothing (it starts at the first reading).
    pub fn new() -> Self {
        let z = T::zero();
        FieldNormCalibration {
            filter: RecursiveRegression::new([z; NORM_PARAMETERS], prior_variances()),
            origin: [z; 3],
            scale: z,
            last: [z; 3],
            rejected: z,
            accepted: 0,
            raw_norm: z,
            residual_raw: z,
            residual_cal: z,
            applied: None,
            unit: T::one(),
        }
    }

    /// The parameters `x` (the regression's estimate over `α`).
    fn parameters(&self) -> [T; NORM_PARAMETERS] {
        let k = T::one() / self.unit;
        self.filter.estimate().map(|v| v * k)
    }

    /// The ellipsoid's geometry from the current estimate (`None` if not an ellipsoid).
    fn geometry(&self) -> Option<Geometry<T>> {
        let x = self.parameters();
        let q = soft_iron_matrix(&x[4..]);
        let q_inv = inverse3(&q)?;
        let centre = mat_vec(&q_inv, &[x[0], x[1], x[2]]);
        let r2 = x[3] + x[0] * centre[0] + x[1] * centre[1] + x[2] * centre[2];
        if !(r2 > T::zero()) || !r2.is_valid() || !T::all_valid(&centre) {
            return None;
        }
        Some(Geometry {
            q,
            q_inv,
            centre,
            radius: r2.sqrt(),
        })
    }

    /// The covariance of the centre `b_d` (working units): `L P Lᵀ`,
    /// `L = Q⁻¹ [I | 0 | −J(b_d)]` (from `Q b_d = β`).
    fn centre_covariance(&self, geo: &Geometry<T>) -> [[T; 3]; 3] {
        let p = self.filter.covariance();
        let j = soft_iron_rows(&geo.centre);
        // M = [I | 0 | −J] as 3 × 9
        let mut m = [[T::zero(); NORM_PARAMETERS]; 3];
        for i in 0..3 {
            m[i][i] = T::one();
            for k in 0..5 {
                m[i][4 + k] = -j[i][k];
            }
        }
        let mut l = [[T::zero(); NORM_PARAMETERS]; 3];
        for i in 0..3 {
            for k in 0..NORM_PARAMETERS {
                l[i][k] = geo.q_inv[i][0] * m[0][k]
                    + geo.q_inv[i][1] * m[1][k]
                    + geo.q_inv[i][2] * m[2][k];
            }
        }
        let mut out = [[T::zero(); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let mut acc = T::zero();
                for k in 0..NORM_PARAMETERS {
                    let mut pl = T::zero();
                    for n in 0..NORM_PARAMETERS {
                        pl += p[k][n] * l[b][n];
                    }
                    acc += l[a][k] * pl;
                }
                out[a][b] = acc;
                out[b][a] = acc;
            }
        }
        // (the regression's covariance is α² times that of x)
        let k = T::one() / (self.unit * self.unit);
        out.map(|row| row.map(|v| v * k))
    }

    /// Is the centre's standard deviation below `sigma` times the radius?
    fn centre_sigma_below(&self, geo: &Geometry<T>, sigma: f64) -> bool {
        let c = self.centre_covariance(geo);
        let tr = c[0][0] + c[1][1] + c[2][2];
        tr < T::from_f64(sigma * sigma) * geo.radius * geo.radius
    }

    fn preliminary(&self, geo: Option<&Geometry<T>>) -> bool {
        match geo {
            Some(g) => self.accepted >= MIN_BLOCKS && self.centre_sigma_below(g, PRELIMINARY_SIGMA),
            None => false,
        }
    }

    /// Is the calibration determined (see the [module docs](self))?
    pub fn determined(&self) -> bool {
        self.accepted >= MIN_BLOCKS
            && self
                .geometry()
                .is_some_and(|g| self.centre_sigma_below(&g, DETERMINED_SIGMA))
    }

    /// Is a calibration applied by [`FieldNormCalibration::calibrate`]?
    pub fn is_applied(&self) -> bool {
        self.applied.is_some()
    }

    /// The reading calibrated with the applied calibration, or unchanged when none is applied
    /// (or the result is not a valid number).
    pub fn calibrate(&self, reading: &[T; 3]) -> [T; 3] {
        match &self.applied {
            Some(c) => {
                let out = c.apply(reading);
                if T::all_valid(&out) {
                    out
                } else {
                    *reading
                }
            }
            None => *reading,
        }
    }

    /// Moves the working coordinates to origin `p + N u` and scale `N s` (an exact affine map of
    /// the parameters and their covariance, see the [module docs](self)). Returns false (state
    /// unchanged) if the result is not valid.
    fn change_coordinates(&mut self, u: &V<T>, s: T) -> bool {
        const P: usize = NORM_PARAMETERS;
        let zero = T::zero();
        let inv_s = T::one() / s;
        let inv_s2 = inv_s * inv_s;
        let j = soft_iron_rows(u);
        // uᵀ J(u) (= φ(u))
        let ju: [T; 5] = core::array::from_fn(|k| u[0] * j[0][k] + u[1] * j[1][k] + u[2] * j[2][k]);
        let mut t = [[zero; P]; P];
        let mut offset = [zero; P];
        for i in 0..3 {
            t[i][i] = inv_s;
            for k in 0..5 {
                t[i][4 + k] = -j[i][k] * inv_s;
            }
            offset[i] = -u[i] * inv_s;
            t[3][i] = T::TWO * u[i] * inv_s2;
        }
        t[3][3] = inv_s2;
        for k in 0..5 {
            t[3][4 + k] = -ju[k] * inv_s2;
            t[4 + k][4 + k] = T::one();
        }
        offset[3] = -(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * inv_s2;
        // (the regression works on α x: the same map, its offset α times)
        for v in offset.iter_mut() {
            *v *= self.unit;
        }
        let x = self.filter.estimate();
        let p = self.filter.covariance();
        let mut x2 = [zero; P];
        for i in 0..P {
            let mut acc = offset[i];
            for k in 0..P {
                acc += t[i][k] * x[k];
            }
            x2[i] = acc;
        }
        // T P, then (T P) Tᵀ (upper triangle, mirrored)
        let mut tp = [[zero; P]; P];
        for i in 0..P {
            for k in 0..P {
                let mut acc = zero;
                for n in 0..P {
                    acc += t[i][n] * p[n][k];
                }
                tp[i][k] = acc;
            }
        }
        let mut p2 = [[zero; P]; P];
        for i in 0..P {
            for k in i..P {
                let mut acc = zero;
                for n in 0..P {
                    acc += tp[i][n] * t[k][n];
                }
                p2[i][k] = acc;
                p2[k][i] = acc;
            }
        }
        let filter = RecursiveRegression::with_covariance(x2, p2);
        let origin = [
            self.origin[0] + self.scale * u[0],
            self.origin[1] + self.scale * u[1],
            self.origin[2] + self.scale * u[2],
        ];
        let scale = self.scale * s;
        if !filter.is_valid() || !T::all_valid(&origin) || !(scale > zero) || !scale.is_valid() {
            return false;
        }
        self.filter = filter;
        self.origin = origin;
        self.scale = scale;
        true
    }

    /// Starts (or restarts) at `reading`, whose norm `n` is valid and positive, and learns from
    /// it; the state is unchanged if that gives an invalid result.
    fn restart(&mut self, reading: &V<T>, n: T) -> BlockOutcome {
        let mut fresh = Self::new();
        fresh.scale = n;
        fresh.raw_norm = n;
        fresh.last = *reading;
        let outcome = fresh.update(reading, n, None);
        if outcome != BlockOutcome::Invalid {
            *self = fresh;
        }
        outcome
    }

    /// Learns from one reading (reading units; a block mean works as well). Returns what it
    /// did; [`BlockOutcome::Invalid`] (state unchanged) for an invalid reading, one whose norm
    /// is beyond the type's range, or an invalid result.
    pub fn learn(&mut self, reading: &[T; 3]) -> BlockOutcome {
        let zero = T::zero();
        if !T::all_valid(reading) {
            return BlockOutcome::Invalid;
        }
        // (a reading whose norm is beyond the type's range is out of range, like an invalid one)
        let n = T::hypot3(reading[0], reading[1], reading[2]);
        if !n.is_valid() {
            return BlockOutcome::Invalid;
        }
        if !(self.scale > zero) {
            if !(n > zero) || !(T::one() / n).is_valid() {
                return BlockOutcome::Invalid;
            }
            return self.restart(reading, n);
        }
        let geo = self.geometry();
        // gate 1: excitation (a turn of at least MIN_TURN since the last accepted reading)
        let radius = match &geo {
            Some(g) if self.accepted as usize >= 2 * NORM_PARAMETERS => {
                (g.radius * self.scale).min(self.scale)
            }
            _ => self.scale,
        };
        let step = sub(reading, &self.last);
        let chord = T::from_f64(2.0 * SIN_HALF_MIN_TURN) * radius;
        if !(T::hypot3(step[0], step[1], step[2]) >= chord) {
            return BlockOutcome::NotExcited;
        }
        self.update(reading, n, geo)
    }

    /// A reading in working coordinates, `(m − p) / N`.
    fn working(&self, reading: &V<T>) -> V<T> {
        let inv = T::one() / self.scale;
        let v = sub(reading, &self.origin);
        [v[0] * inv, v[1] * inv, v[2] * inv]
    }

    fn update(&mut self, reading: &V<T>, n: T, geo: Option<Geometry<T>>) -> BlockOutcome {
        let zero = T::zero();
        let preliminary = self.preliminary(geo.as_ref());
        let d = self.working(reading);
        if !T::all_valid(&d) {
            return BlockOutcome::Invalid;
        }
        // gate 2: the calibrated norm against the radius
        let relative = geo.as_ref().and_then(|g| {
            let v = sub(&d, &g.centre);
            let qv = mat_vec(&g.q, &v);
            let n2 = v[0] * qv[0] + v[1] * qv[1] + v[2] * qv[2];
            (n2 >= zero && n2.is_valid()).then(|| n2.sqrt() / g.radius - T::one())
        });
        if preliminary {
            match relative {
                Some(r) if r.abs() < T::from_f64(DISTURBANCE) => {}
                _ => return self.reject(),
            }
        }
        let backup = *self;
        if let Err(outcome) = self.fit_coordinates(reading, n, &d, geo.as_ref(), preliminary) {
            return outcome;
        }
        let d = self.working(reading);
        if !T::all_valid(&d) {
            *self = backup;
            return BlockOutcome::Invalid;
        }
        // gate 3 and the update: |d|² = 2 βᵀ d + κ − φ(d)ᵀ g, noise (2 σ R_d²)²
        let phi = shape_rows(&d);
        let mut row = [zero; NORM_PARAMETERS];
        for i in 0..3 {
            row[i] = T::TWO * d[i];
        }
        row[3] = T::one();
        for k in 0..5 {
            row[4 + k] = -phi[k];
        }
        let y = [(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * self.unit];
        let r_d = match self.geometry() {
            Some(g) if self.accepted as usize >= 2 * NORM_PARAMETERS => g.radius.min(T::one()),
            _ => T::one(),
        };
        let sigma = T::from_f64(2.0 * MEASUREMENT_SIGMA) * r_d * r_d * self.unit;
        let noise = (sigma * sigma).max(T::EPSILON);
        match self
            .filter
            .update(&[row], &y, noise, T::from_f64(NORM_CHI_SQUARE_GATE))
        {
            Ok(_) => {}
            Err(Rejection::Outlier(_)) => {
                *self = backup;
                return self.reject();
            }
            Err(Rejection::Invalid) => {
                *self = backup;
                return BlockOutcome::Invalid;
            }
        }
        self.accept(reading, n, relative);
        BlockOutcome::Updated
    }

    /// The working coordinates for `reading` (norm `n`, `d` in the current coordinates):
    /// rescaled for a reading far out (a restart if very far before the centre is known,
    /// which is the `Err` outcome), moved to the estimated centre and radius once they are
    /// known. `Err(Invalid)` when the rescale fails; a failed move keeps the old coordinates,
    /// which remain exact.
    fn fit_coordinates(
        &mut self,
        reading: &V<T>,
        n: T,
        d: &V<T>,
        geo: Option<&Geometry<T>>,
        preliminary: bool,
    ) -> Result<(), BlockOutcome> {
        let dn = T::hypot3(d[0], d[1], d[2]);
        if dn > T::from_f64(RESCALE_LIMIT) {
            if !preliminary && dn > T::from_f64(RESTART_LIMIT) {
                return Err(self.restart(reading, n));
            }
            if !self.change_coordinates(&[T::zero(); 3], dn) {
                return Err(BlockOutcome::Invalid);
            }
        } else if let Some(g) = geo {
            let far = T::hypot3(g.centre[0], g.centre[1], g.centre[2]);
            let tol = T::from_f64(RECENTRE_TOLERANCE);
            let target = T::from_f64(RECENTRE_RADIUS);
            if (far > tol || (g.radius - target).abs() > tol)
                && self.accepted as usize >= 2 * NORM_PARAMETERS
                && far < T::TWO
                && self.centre_sigma_below(g, RECENTRE_SIGMA)
            {
                self.change_coordinates(&g.centre, g.radius / target);
            }
        }
        Ok(())
    }

    /// After an accepted update: the variance floor, the finer units (as in the gyro-aided
    /// model) once they fit, the gate-failure average decays, and the residual statistics
    /// (relative, with the estimate before this reading: `relative` its calibrated norm's
    /// error) take the reading.
    fn accept(&mut self, reading: &V<T>, n: T, relative: Option<T>) {
        let f = if self.unit == T::one() {
            T::from_f64(FLOOR_SIGMA * FLOOR_SIGMA)
        } else {
            T::from_f64(FLOOR_SIGMA * FLOOR_SIGMA * UNIT_GAIN * UNIT_GAIN)
        };
        self.filter.floor_variances(&[f; NORM_PARAMETERS]);
        if self.unit == T::one() {
            let gain = T::from_f64(UNIT_GAIN);
            if super::to_finer_units(&mut self.filter, gain) {
                self.unit = gain;
            }
        }
        self.rejected -= self.rejected * T::from_f64(1.0 / REOPEN_BLOCKS as f64);
        self.accepted = self.accepted.saturating_add(1);
        self.last = *reading;
        let k = T::from_f64(1.0 / RESIDUAL_BLOCKS);
        let raw = n / self.raw_norm - T::one();
        if raw.is_valid() {
            self.residual_raw += k * (raw * raw - self.residual_raw);
        }
        self.raw_norm += k * (n - self.raw_norm);
        if let Some(r) = relative {
            self.residual_cal += k * (r * r - self.residual_cal);
        }
        self.refresh_applied();
    }

    fn reject(&mut self) -> BlockOutcome {
        let k = T::from_f64(1.0 / REOPEN_BLOCKS as f64);
        self.rejected += k * (T::one() - self.rejected);
        if self.rejected > T::HALF {
            // the hard iron or the place changed (or the estimate learnt a disturbance): learn
            // again with the prior's covariance around the current estimate; the applied
            // calibration stays until a new one is determined
            let x = self.parameters();
            self.filter = RecursiveRegression::new(x, prior_variances());
            self.unit = T::one();
            self.accepted = 0;
            self.rejected = T::zero();
        }
        BlockOutcome::Rejected
    }

    /// The calibration in reading units: `x̂ = A (m − b)`, `A = D / (tr D / 3)`, and the field's
    /// norm in the unit of `x̂`.
    fn calibration(&self, geo: &Geometry<T>) -> Option<(Calibration<T>, V<T>, T)> {
        let root = sqrt_spd3(&geo.q)?;
        let trace = root[0][0] + root[1][1] + root[2][2];
        let k = T::from_f64(3.0) / trace;
        let mut a = root;
        for row in a.iter_mut() {
            for v in row.iter_mut() {
                *v *= k;
            }
        }
        let b = [
            self.origin[0] + self.scale * geo.centre[0],
            self.origin[1] + self.scale * geo.centre[1],
            self.origin[2] + self.scale * geo.centre[2],
        ];
        let ab = mat_vec(&a, &b);
        let c = Calibration {
            a,
            b: [-ab[0], -ab[1], -ab[2]],
        };
        let field = geo.radius * self.scale * k;
        (c.is_valid() && T::all_valid(&b) && field.is_valid() && trace > T::zero())
            .then_some((c, b, field))
    }

    fn refresh_applied(&mut self) {
        let better = self.residual_cal * T::from_f64(BETTER * BETTER) < self.residual_raw;
        if !self.determined() || (self.applied.is_none() && !better) {
            return;
        }
        if let Some((c, _, _)) = self.geometry().and_then(|g| self.calibration(&g)) {
            self.applied = Some(c);
        }
    }

    /// The field's norm in the unit of the calibrated reading (`None` before an ellipsoid is
    /// estimated).
    pub fn field_norm(&self) -> Option<T> {
        let g = self.geometry()?;
        self.calibration(&g).map(|(_, _, f)| f)
    }

    /// The current estimate in the reading's units (the identity, with a zero hard iron and
    /// sigma, while no ellipsoid is estimated or while a value of it is beyond the type's
    /// range). `hard_iron_sigma` is the centre's standard deviation per axis; `applied`
    /// says whether [`FieldNormCalibration::calibrate`] applies a calibration.
    pub fn estimate(&self) -> MagCalibrationEstimate<T> {
        let geo = self.geometry();
        let found = geo.as_ref().and_then(|g| {
            let (c, b, _) = self.calibration(g)?;
            let cov = self.centre_covariance(g);
            let sigma = [0, 1, 2].map(|i| cov[i][i].max(T::zero()).sqrt() * self.scale);
            // (an uncertainty beyond the type's range, early on in a narrow fixed-point format,
            // gives the fallback below)
            T::all_valid(&sigma).then_some((c, b, sigma))
        });
        let (calibration, hard_iron, hard_iron_sigma) = match found {
            Some(f) => f,
            None => (Calibration::identity(), [T::zero(); 3], [T::zero(); 3]),
        };
        MagCalibrationEstimate {
            calibration,
            hard_iron,
            hard_iron_sigma,
            determined: self.determined(),
            applied: self.applied.is_some(),
        }
    }

    /// The state to save.
    pub fn state(&self) -> FieldNormState<T> {
        let p = self.filter.covariance();
        let k = T::one() / (self.unit * self.unit);
        FieldNormState {
            origin: self.origin,
            scale: self.scale,
            parameters: self.parameters(),
            variances: core::array::from_fn(|i| p[i][i] * k),
            accepted: self.accepted,
        }
    }

    /// Restores a saved state (the correlations are not kept). A state that was determined is
    /// applied at once (a restored calibration is trusted: it was applied before). Error
    /// [`crate::Error::NonFinite`] for invalid values (state unchanged).
    pub fn set_state(&mut self, saved: &FieldNormState<T>) -> Result<(), crate::Error> {
        let ok = saved.scale.is_valid()
            && saved.scale > T::zero()
            && T::all_valid(&saved.origin)
            && T::all_valid(&saved.parameters)
            && T::all_valid(&saved.variances)
            && saved.variances.iter().all(|v| *v >= T::zero());
        if !ok {
            return Err(crate::Error::NonFinite);
        }
        let mut next = Self::new();
        next.origin = saved.origin;
        next.scale = saved.scale;
        next.filter = RecursiveRegression::new(saved.parameters, saved.variances);
        next.accepted = saved.accepted.min(MIN_BLOCKS);
        next.last = saved.origin;
        if let Some(g) = next.geometry() {
            next.raw_norm = g.radius * saved.scale;
            if next.determined() {
                next.applied = next.calibration(&g).map(|(c, _, _)| c);
            }
        }
        *self = next;
        Ok(())
    }
}
