//! [`MagCalibration`]: online gyro-aided magnetometer calibration (hard iron and soft iron),
//! a measurement model on the generic [`RecursiveRegression`] estimator.
//!
//! # Model
//! A reading is `m = S m_true + b` (soft iron `S`, hard iron `b`, constant in the sensor frame).
//! Its inverse, the calibration `m_cal = D m − c` with `D = S⁻¹`, `c = D b`, gives the Earth's
//! field in the sensor frame. In the estimator's 6D frame (gyroscope and accelerometer only:
//! the inclination is right, the heading is held by the gyroscope and drifts only slowly) the
//! Earth's field `B₆` is constant. With `R` the 6D orientation (`v₆ = R v_s`):
//!
//! `D m − c = Rᵀ B₆`, and with `D = I + E` (`E` symmetric, trace-free):
//! `m = Rᵀ B₆ + c − E m`,
//!
//! three equations per block, **linear** in the parameters `x = [B₆ (3), c (3), e (5)]`,
//! `e = [E₁₁, E₂₂, E₁₂, E₁₃, E₂₃]` (`E₃₃ = −E₁₁ − E₂₂`). This is the gyro-aided constraint of
//! Troni and Whitcomb (2019), `ṁ = −ω × (m − b)`, integrated: between two orientations the
//! reading minus the hard iron turns with the gyroscope; solving for the field `B₆` jointly
//! (rather than differencing consecutive readings) keeps every block's information about `b`
//! against all earlier orientations, not only the previous one (a differenced measurement
//! over 0.04 s observes `b` only through the small rotation `I − R_k`). The soft-iron term
//! follows the linear form of MAGYC (Rodríguez-Martínez et al. 2024) (`D m − c`, linear in
//! `D`, `c`); the trace of `E` is fixed because the overall scale of `D` is not observable from
//! directions (`αD`, `αc`, `αB₆` fit equally well), and the heading needs no scale. The
//! antisymmetric part of `S` (a rotation of the magnetometer against the gyroscope) is not
//! estimated.
//!
//! Per block (not per sample): `m` is the block mean of the readings expressed in the sensor
//! frame of the block's **mid-point** (the mean rotated with the gyroscope's rotation over half
//! the block), so the intra-block rotation cancels to first order.
//!
//! # Units and scaling
//! Everything is normalised by the norm `N₀` of the first block's mean reading (stored as
//! [`MagCalibrationState::scale`]): the parameters are of order 1, so fixed point (I8F24,
//! ±128) neither saturates nor loses resolution. The prior standard deviations are
//! [`PRIOR_FIELD`]·`N₀`-scaled: `c` 2, `e` 0.15 (soft iron up to ±30 %).
//!
//! The covariance shrinks as the calibration is learnt (variances of 1e-5 and below), where
//! fixed point's absolute resolution (I8F24: 6e-8) would leave it a few hundred steps: the
//! chi-square distances, and so the gating decisions, would follow rounding rather than the
//! data. So once every standard deviation is below `1/`[`UNIT_GAIN`], the regression works on
//! `α x`, `α m` (`α` = [`UNIT_GAIN`] = 8, an exact power of two: floats compute the same
//! bits, scaled), with the covariance `α² P` and the noises `α²`-scaled: 6 more bits of `P`,
//! 3 more of the parameters, with every parameter still below 32. A restart of learning (see
//! the gating rule) goes back to `α = 1`, where the prior fits.
//!
//! The noises (the block's model error [`MEASUREMENT_SIGMA`], the field's drift
//! [`FIELD_DRIFT`]) are relative to `N₀` times a noise scale: the model's errors scale with the
//! Earth's field (an orientation error `δθ` moves the reading by `δθ × B₆`) as well as with
//! the raw reading (the mid-point rotation of a block mean that holds the hard iron), and `N₀`
//! (the first reading, hard iron included) can be well below `|B₆|` when the hard iron points
//! against the field. The scale is the estimate's `|B₆|²/N₀²` rounded down to a power of two
//! in `{1, 2, 4}` and never lowered: exact in every scalar type, so that floats and fixed point
//! take the same gate decisions.
//!
//! # Observability
//! `b` is observed when the sensor takes orientations that differ about at least two axes
//! (rotation about one axis leaves the component of `b` along it unobservable); `E` needs
//! orientations spread in three dimensions. The estimator's covariance says what is observed;
//! the calibration is applied only when the hard iron's standard deviation (the root of the
//! trace of its covariance block) is below [`DETERMINED_SIGMA`] of the field.
//!
//! # Gating rule (a block updates the estimate only if all hold)
//! 1. It has a magnetometer mean and is not at rest (the block's rest test).
//! 2. **Excitation**: its orientation differs from that of the last accepted block by at least
//!    [`MIN_TURN`] (10°). At rest or under a rotation smaller than that nothing is learnt, and
//!    blocks at the same orientation (whose model errors are correlated) are not counted twice.
//! 3. **Disturbance** (once the calibration is determined): the calibrated reading differs from
//!    the predicted field `Rᵀ B₆` by less than [`DISTURBANCE`] (10 %) of `|B₆|` (norm, dip and
//!    heading at once: a magnet or a steel table changes the field, the calibration does not).
//! 4. **Outlier**: the innovation's chi-square distance (3 degrees of freedom) is below
//!    [`CHI_SQUARE_GATE`].
//!
//! If more than half of the recent excited blocks fail gates 3–4 (an exponential average over
//! about [`REOPEN_BLOCKS`] of them), the sensor's hard iron or the place has changed, or the
//! estimate learnt a disturbance: the covariance is reset to the prior around the current
//! estimate and learning starts again (the applied calibration stays until a new one is
//! determined).
//!
//! # Application rule
//! The calibration is applied to the heading once it is **determined** (at least
//! [`MIN_BLOCKS`] accepted blocks, and the hard iron's standard deviation below
//! [`DETERMINED_SIGMA`] of the field, or the uncertainty of the part that turns the heading —
//! the calibrated field's horizontal component across the field, at the current orientation —
//! below [`HEADING_SIGMA`] of the horizontal field) **and** it explains the readings clearly
//! better than the raw readings do (model selection: the RMS residual of the calibrated model
//! below the raw readings' spread in the 6D frame divided by [`BETTER`], both averaged over
//! [`RESIDUAL_BLOCKS`] accepted blocks). An already calibrated magnetometer therefore keeps its
//! readings and the estimator behaves exactly as without the mechanism. A first application,
//! or a later change by more than [`RESET_CHANGE`], resets the heading filter's information
//! (it re-converges as a running mean) and sets the magnetic reference to the calibrated field.
//!
//! # Without a gyroscope
//! A stream of magnetometer readings alone is calibrated by [`FieldNormCalibration`]
//! ([`field_norm`]): a recursive ellipsoid fit (the field's norm is constant) with the same
//! gating, determination and application rules. `Ahrs` always has a gyroscope and uses the
//! gyro-aided model above.
//!
//! # Status
//! On by default ([`super::AhrsConfig::mag_online_calibration`]), in the replay tool and on
//! the board; the firmware's budget replays run without it. What it reaches and costs is
//! measured in `docs/accuracy.md`. A saved calibration ([`MagCalibration::set_state`]) or the
//! offline fit ([`crate::calibration::gyro_aided`]) is applied from the first block.
//!
//! Invalid input leaves the state unchanged; the state never holds an invalid number.

// matrices and vectors indexed together: a range loop is the clearest form
#![allow(clippy::needless_range_loop)]

pub mod field_norm;

pub use field_norm::{FieldNormCalibration, FieldNormState};

use super::quat::{conj, qmul, Q, V};
use super::regression::{RecursiveRegression, Rejection};
use crate::so3::{sinc_cos_series, Quaternion};
use crate::Real;

const SOFT_FROM_START: bool = true;

/// Number of parameters: the field in the 6D frame (3), `c` (3), the trace-free symmetric `E` (5).
pub const PARAMETERS: usize = 11;

/// Prior standard deviation of the field `B₆` and of `c` (units of `N₀`).
pub const PRIOR_FIELD: f64 = 2.0;
/// Prior standard deviation of each element of `E`.
pub const PRIOR_SOFT_IRON: f64 = 0.15;
/// Standard deviation of a block's model error (inclination errors, gyroscope drift within the
/// block, noise), relative to `N₀`.
pub const MEASUREMENT_SIGMA: f64 = 0.02;
/// The field's random walk in the 6D frame (the gyroscope's heading drift, the inclination
/// corrections), standard deviation per √s, relative to `N₀`.
pub const FIELD_DRIFT: f64 = 0.003;
/// Variance floors: `c` and `E` (hard and soft iron may drift slowly; keeps fixed point from
/// freezing the estimate), as standard deviations.
pub const FLOOR_SIGMA: f64 = 1e-3;
/// Smallest orientation change between accepted blocks (rad).
pub const MIN_TURN: f64 = 10.0 * core::f64::consts::PI / 180.0;
/// `sin(MIN_TURN / 2)`, the excitation gate on the vector part of the orientation change's
/// quaternion: a literal, so that no target evaluates a sine per block (soft float on a
/// Cortex-M0: about 5 700 instructions). Equal to `libm::sin(MIN_TURN / 2)` (tested).
pub const SIN_HALF_MIN_TURN: f64 = 0.08715574274765817;
/// The calibration is applied once the hard iron's standard deviation is below this fraction of
/// the field's norm.
pub const DETERMINED_SIGMA: f64 = 0.01;
/// The calibration is also determined once the uncertainty of the part that turns the heading
/// (the calibrated field's horizontal component across the field) is below this fraction of
/// the horizontal field (about this many radians of heading).
pub const HEADING_SIGMA: f64 = 0.03;
/// Blocks over which the residuals of the raw and the calibrated readings are averaged.
pub const RESIDUAL_BLOCKS: f64 = 32.0;
/// A calibration is first applied only when the calibrated readings' RMS residual is below
/// the raw readings' (their spread in the 6D frame) divided by this: a magnetometer that is
/// already calibrated keeps its readings (the estimate's own small errors would only add).
pub const BETTER: f64 = 2.0;
/// Relative residual beyond which a block is disturbed (once determined).
pub const DISTURBANCE: f64 = 0.1;
/// Chi-square gate, 3 degrees of freedom (p = 0.001: 16.27).
pub const CHI_SQUARE_GATE: f64 = 16.27;
/// Learning restarts when more than half of the recent excited blocks (an exponential average
/// over about `REOPEN_BLOCKS` of them) were rejected: the estimate (or the place) is wrong.
pub const REOPEN_BLOCKS: u32 = 64;
/// Accepted blocks (each at least [`MIN_TURN`] from the previous one) before the hard iron can
/// be determined, and before the soft iron is estimated.
pub const MIN_BLOCKS: u32 = 150;
/// The hard iron's standard deviation (relative to the field) below which the soft iron is
/// estimated and the disturbance gate applies.
pub const PRELIMINARY_SIGMA: f64 = 0.03;
/// A change of the applied calibration by more than this (relative to the field, in the hard
/// iron or the soft iron) resets the heading filter's information.
pub const RESET_CHANGE: f64 = 0.05;
/// Once every parameter's standard deviation is below `1 / UNIT_GAIN` (and every parameter
/// below `32 / UNIT_GAIN`), the estimator works in units `UNIT_GAIN` times smaller: parameters
/// and readings × 8, covariance × 64 (see the module docs, *Units and scaling*).
pub const UNIT_GAIN: f64 = 8.0;

/// A calibration `x̂ = A x + B` (the form the ellipsoid fit returns), in the reading's units.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Calibration<T> {
    /// `A` (row-major): scale, cross-coupling (soft iron) correction.
    pub a: [[T; 3]; 3],
    /// `B`: offset correction (the hard iron is `−A⁻¹ B`).
    pub b: [T; 3],
}

impl<T: Real> Calibration<T> {
    /// The identity (no correction).
    pub fn identity() -> Self {
        let (o, z) = (T::one(), T::zero());
        Calibration {
            a: [[o, z, z], [z, o, z], [z, z, o]],
            b: [z; 3],
        }
    }
    /// `A x + B`.
    #[inline(always)]
    pub fn apply(&self, x: &[T; 3]) -> [T; 3] {
        let a = &self.a;
        [
            T::dot3_add(self.b[0], a[0], *x),
            T::dot3_add(self.b[1], a[1], *x),
            T::dot3_add(self.b[2], a[2], *x),
        ]
    }
    /// Are all values valid?
    pub fn is_valid(&self) -> bool {
        T::all_valid(&self.a[0])
            && T::all_valid(&self.a[1])
            && T::all_valid(&self.a[2])
            && T::all_valid(&self.b)
    }
}

/// The learnt calibration as a device saves it (and restores it with
/// [`MagCalibration::set_state`]): the normalised parameters and their variances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagCalibrationState<T> {
    /// `N₀`, the unit of the parameters (reading units); zero before the first block.
    pub scale: T,
    /// `[B₆ (3), c (3), e (5)]` in units of `N₀` (see the [module docs](self)).
    pub parameters: [T; PARAMETERS],
    /// Their variances (the diagonal of the covariance).
    pub variances: [T; PARAMETERS],
}

/// The current estimate in the reading's units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagCalibrationEstimate<T> {
    /// The calibration `x̂ = A x + B` (`A = I + E`, `B = −c N₀`).
    pub calibration: Calibration<T>,
    /// The hard iron `b = A⁻¹ c N₀` (`c N₀` if `A` is singular).
    pub hard_iron: [T; 3],
    /// Standard deviation of `c N₀` per axis (reading units).
    pub hard_iron_sigma: [T; 3],
    /// The calibration is determined.
    pub determined: bool,
    /// A calibration is applied to the heading (it was determined and explained the readings
    /// better than the raw readings, see [`BETTER`]).
    pub applied: bool,
}

impl<T: Real> MagCalibrationEstimate<T> {
    /// The estimate in `f64` (each value by [`Real::to_f64`]), for printing and saving.
    pub fn to_f64(&self) -> MagCalibrationEstimate<f64> {
        let v = |x: [T; 3]| x.map(|c| c.to_f64());
        MagCalibrationEstimate {
            calibration: Calibration {
                a: self.calibration.a.map(v),
                b: v(self.calibration.b),
            },
            hard_iron: v(self.hard_iron),
            hard_iron_sigma: v(self.hard_iron_sigma),
            determined: self.determined,
            applied: self.applied,
        }
    }
}

/// What a block did to the calibration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlockOutcome {
    /// Not learnt from: no magnetometer, rest, or too little rotation since the last update.
    NotExcited,
    /// Disturbed or an outlier (gates 3–4).
    Rejected,
    /// Used.
    Updated,
    /// Invalid input or result: nothing changed.
    Invalid,
}

/// What the estimator must do after a block: the applied calibration changed by more than
/// [`RESET_CHANGE`], so the heading filter must forget, and this is the field's new reference
/// `[norm (reading units), cos dip, sin dip]`.
pub type ReferenceReset<T> = Option<[T; 3]>;

/// Online magnetometer calibration (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagCalibration<T: Real> {
    filter: RecursiveRegression<T, PARAMETERS>,
    scale: T,
    /// `1 / scale` (zero before the first block): computed once, not per block (a division is
    /// a library call in fixed point on a Cortex-M0).
    inv_scale: T,
    started: bool,
    /// Orientation (S → 6D) of the last accepted block.
    last: Q<T>,
    /// Exponential average of the rejection indicator over excited blocks (0–1).
    rejected: T,
    /// Accepted blocks since the (re)start.
    accepted: u32,
    /// The raw reading's mean in the 6D frame, and the mean squared residuals of the raw
    /// reading against it and of the calibrated reading against the model (exponential means
    /// over about [`RESIDUAL_BLOCKS`] accepted blocks; normalised units).
    raw_field: V<T>,
    residual_raw: T,
    residual_cal: T,
    /// The heading-relevant uncertainty fell below [`HEADING_SIGMA`] (latched until a restart).
    heading_determined: bool,
    /// A saved state was restored: the first block re-learns only the field.
    restored: bool,
    /// The calibration applied to the heading (normalised: `m̃_cal = A m̃ − c`).
    applied: Option<Applied<T>>,
    /// The regression's unit gain `α` (1 or [`UNIT_GAIN`]): it estimates `α x` from `α m`.
    unit: T,
    /// The noises' scale (1, 2 or 4; never lowered): see [`MagCalibration::field_ratio`].
    noise_scale: T,
}

/// The applied calibration in normalised units.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Applied<T> {
    a: [[T; 3]; 3],
    c: V<T>,
}

fn prior_variances<T: Real>() -> [T; PARAMETERS] {
    let f = T::from_f64(PRIOR_FIELD * PRIOR_FIELD);
    let e = T::from_f64(PRIOR_SOFT_IRON * PRIOR_SOFT_IRON);
    [f, f, f, f, f, f, e, e, e, e, e]
}

/// Rotation matrix (S → 6D, `v₆ = R v_s`) of a unit quaternion, row-major: the crate's
/// [`Quaternion::to_rotation_body_to_ned`] as arrays.
#[inline(always)]
fn matrix<T: Real>(q: &Q<T>) -> [[T; 3]; 3] {
    let r = Quaternion::new(q[0], q[1], q[2], q[3]).to_rotation_body_to_ned();
    core::array::from_fn(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]])
}

#[inline(always)]
fn sub<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn mat_vec<T: Real>(r: &[[T; 3]; 3], v: &V<T>) -> V<T> {
    [
        T::dot3_add(T::zero(), r[0], *v),
        T::dot3_add(T::zero(), r[1], *v),
        T::dot3_add(T::zero(), r[2], *v),
    ]
}

#[inline(always)]
fn mat_t_vec<T: Real>(r: &[[T; 3]; 3], v: &V<T>) -> V<T> {
    let mut o = [T::zero(); 3];
    for (i, oi) in o.iter_mut().enumerate() {
        *oi = r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2];
    }
    o
}

/// The soft-iron regressor `J(m)`: `E m = J(m) e`.
#[inline(always)]
fn soft_iron_rows<T: Real>(m: &V<T>) -> [[T; 5]; 3] {
    let z = T::zero();
    [
        [m[0], z, m[1], m[2], z],
        [z, m[1], m[0], z, m[2]],
        [-m[2], -m[2], z, m[0], m[1]],
    ]
}

/// `I + E` from `e`.
fn soft_iron_matrix<T: Real>(e: &[T]) -> [[T; 3]; 3] {
    let o = T::one();
    [
        [o + e[0], e[2], e[3]],
        [e[2], o + e[1], e[4]],
        [e[3], e[4], o - e[0] - e[1]],
    ]
}

impl<T: Real> Default for MagCalibration<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> MagCalibration<T> {
    /// An estimator that knows nothing (it starts at the first block).
    pub fn new() -> Self {
        let z = T::zero();
        MagCalibration {
            filter: RecursiveRegression::new([z; PARAMETERS], prior_variances()),
            scale: z,
            inv_scale: z,
            started: false,
            last: [T::one(), z, z, z],
            rejected: z,
            accepted: 0,
            raw_field: [z; 3],
            residual_raw: z,
            residual_cal: z,
            heading_determined: false,
            restored: false,
            applied: None,
            unit: T::one(),
            noise_scale: T::one(),
        }
    }

    /// The parameters `x` (the regression's estimate over `α`).
    fn parameters(&self) -> [T; PARAMETERS] {
        let k = T::one() / self.unit;
        self.filter.estimate().map(|v| v * k)
    }

    /// The orientation (S → 6D) at the middle of a block that ends at `q_end` after turning at
    /// the (bias-corrected) rate `rate` for `duration`: `q_end ⊗ exp(−rate duration / 4)`
    /// (the quaternion of a rotation by `−rate duration / 2`).
    pub fn mid_orientation(q_end: &Q<T>, rate: &V<T>, duration: T) -> Q<T> {
        let k = -duration * T::from_f64(0.25);
        let h = [rate[0] * k, rate[1] * k, rate[2] * k];
        let h2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
        let dq = if h2 <= T::from_f64(1e-2) {
            let (f, w) = sinc_cos_series::<T, 3>(h2);
            [w, h[0] * f, h[1] * f, h[2] * f]
        } else {
            let a = T::hypot3(h[0], h[1], h[2]);
            let (sa, ca) = a.sin_cos();
            [ca, h[0] / a * sa, h[1] / a * sa, h[2] / a * sa]
        };
        qmul(q_end, &dq)
    }

    /// Learns from one block: `mean_6d` the block's mean reading (raw, i.e. before the applied
    /// calibration) in the 6D frame, `q_mid` the 6D orientation at the block's middle
    /// ([`MagCalibration::mid_orientation`]), `duration` the block's duration (s), `rest` the
    /// block's rest test. Returns what it did and, when the applied calibration changed by more
    /// than [`RESET_CHANGE`], the new field reference for the heading filter.
    pub fn learn(
        &mut self,
        mean_6d: &V<T>,
        q_mid: &Q<T>,
        duration: T,
        rest: bool,
    ) -> (BlockOutcome, ReferenceReset<T>) {
        if !T::all_valid(q_mid) {
            return (BlockOutcome::Invalid, None);
        }
        self.learn_at(mean_6d, || *q_mid, duration, rest)
    }

    /// [`MagCalibration::learn`] with the mid orientation computed only when a gate needs it
    /// (not at rest once started); `q_mid` must give a valid orientation (as
    /// [`MagCalibration::mid_orientation`] does from a valid end orientation and rate).
    #[inline(always)]
    pub(super) fn learn_at(
        &mut self,
        mean_6d: &V<T>,
        q_mid: impl FnOnce() -> Q<T>,
        duration: T,
        rest: bool,
    ) -> (BlockOutcome, ReferenceReset<T>) {
        if !T::all_valid(mean_6d) || !duration.is_valid() {
            return (BlockOutcome::Invalid, None);
        }
        if !self.started {
            return self.first_block(mean_6d, &q_mid());
        }
        let inv = self.inv_scale;
        let m6 = [mean_6d[0] * inv, mean_6d[1] * inv, mean_6d[2] * inv];
        if !T::all_valid(&m6) {
            return (BlockOutcome::Invalid, None);
        }
        self.add_field_drift(duration);
        // gates 1–2: rest, excitation (orientation change since the last accepted block)
        if rest {
            return (BlockOutcome::NotExcited, None);
        }
        let q_mid = &q_mid();
        let d = qmul(&conj(&self.last), q_mid);
        let turn2 = d[1] * d[1] + d[2] * d[2] + d[3] * d[3];
        let half = T::from_f64(SIN_HALF_MIN_TURN);
        if !(turn2 >= half * half) {
            return (BlockOutcome::NotExcited, None);
        }
        self.update_excited(&m6, q_mid)
    }

    /// The first block ([`MagCalibration::start`]), normalised by its own norm `N₀` (or by
    /// the restored state's).
    #[inline(never)] // once: `start`'s matrices stay out of the frame of every block's `learn`
    fn first_block(&mut self, mean_6d: &V<T>, q_mid: &Q<T>) -> (BlockOutcome, ReferenceReset<T>) {
        let n = if self.restored {
            self.scale
        } else {
            T::hypot3(mean_6d[0], mean_6d[1], mean_6d[2])
        };
        if !(n > T::zero()) || !n.is_valid() {
            return (BlockOutcome::Invalid, None);
        }
        let inv = T::one() / n;
        if !inv.is_valid() {
            return (BlockOutcome::Invalid, None);
        }
        let m6 = [mean_6d[0] * inv, mean_6d[1] * inv, mean_6d[2] * inv];
        if !T::all_valid(&m6) {
            return (BlockOutcome::Invalid, None);
        }
        self.start(n, &m6, q_mid);
        let reset = if self.started {
            self.refresh_applied()
        } else {
            None
        };
        (BlockOutcome::Updated, reset)
    }

    /// A constant in the regression's units (each constant converted once it is scaled, so
    /// that fixed point does not round a small constant before scaling it).
    fn in_units(&self, v: f64) -> T {
        let scaled = self.unit != T::one();
        T::from_f64(if scaled { v * UNIT_GAIN * UNIT_GAIN } else { v })
    }

    /// The field's drift in the 6D frame over a block of `duration`: process noise on `B₆`.
    /// The model's errors scale with the Earth's field (an orientation error δθ moves the
    /// reading by δθ × B₆) as well as with the raw reading (`N₀`, hard iron included): the
    /// noises are relative to the larger ([`MagCalibration::field_ratio`]).
    fn add_field_drift(&mut self, duration: T) {
        self.noise_scale = self.noise_scale.max(self.field_ratio());
        let q = self.in_units(FIELD_DRIFT * FIELD_DRIFT) * self.noise_scale * duration;
        self.filter.add_process_noise_to(0, &[q; 3]);
    }

    /// An excited block's gates 3–4 and update, `m6` its mean reading over `N₀` at the mid
    /// orientation `q_mid`: `m = Rᵀ B₆ + c − J(m) e` in the sensor frame. Not inlined: its
    /// rows and the regression's copies (about 1 KB in 32-bit types) are on the stack only
    /// while it runs, not in the frame of the estimator's correction that calls `learn`.
    #[inline(never)]
    fn update_excited(&mut self, m6: &V<T>, q_mid: &Q<T>) -> (BlockOutcome, ReferenceReset<T>) {
        let zero = T::zero();
        let r = matrix(q_mid);
        let m = mat_t_vec(&r, m6);
        let x = self.parameters();
        let preliminary = self.preliminary();
        // the calibrated and the raw readings' residuals (which model explains the data?)
        let res_cal = {
            let a = soft_iron_matrix(&x[6..]);
            let cal = mat_vec(&a, &m);
            let pred = mat_t_vec(&r, &[x[0], x[1], x[2]]);
            let d = [
                cal[0] - x[3] - pred[0],
                cal[1] - x[4] - pred[1],
                cal[2] - x[5] - pred[2],
            ];
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        };
        let res_raw = {
            let raw = sub(m6, &self.raw_field);
            raw[0] * raw[0] + raw[1] * raw[1] + raw[2] * raw[2]
        };
        // gate 3: the calibrated reading against the predicted field
        if preliminary {
            let f2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
            let th = T::from_f64(DISTURBANCE * DISTURBANCE);
            if !(res_cal <= th * f2) {
                return self.reject();
            }
        }
        // gate 4 and the update
        let j = soft_iron_rows(&m);
        let mut rows = [[zero; PARAMETERS]; 3];
        for (i, row) in rows.iter_mut().enumerate() {
            row[0] = r[0][i];
            row[1] = r[1][i];
            row[2] = r[2][i];
            row[3 + i] = T::one();
            // the soft iron only once the hard iron is roughly known (before, E = 0 and its
            // covariance stay at the prior)
            if preliminary || SOFT_FROM_START {
                for k in 0..5 {
                    row[6 + k] = -j[i][k];
                }
            }
        }
        let noise = self.in_units(MEASUREMENT_SIGMA * MEASUREMENT_SIGMA) * self.noise_scale;
        let y = m.map(|v| v * self.unit);
        match self
            .filter
            .update(&rows, &y, noise, T::from_f64(CHI_SQUARE_GATE))
        {
            Ok(_) => {}
            Err(Rejection::Outlier(_)) => return self.reject(),
            Err(Rejection::Invalid) => return (BlockOutcome::Invalid, None),
        }
        self.accept(m6, q_mid, res_cal, res_raw);
        if !self.heading_determined && self.accepted >= MIN_BLOCKS {
            self.heading_determined = self.heading_sigma_below(&r, &m);
        }
        (BlockOutcome::Updated, self.refresh_applied())
    }

    /// After an accepted update: the variance floor, the finer units once they fit, the
    /// gate-failure average decays, and the raw field and the two residuals' running means
    /// (over [`RESIDUAL_BLOCKS`]) take the block's values.
    fn accept(&mut self, m6: &V<T>, q_mid: &Q<T>, res_cal: T, res_raw: T) {
        let f = self.in_units(FLOOR_SIGMA * FLOOR_SIGMA);
        let mut floor = [f; PARAMETERS];
        floor[0] = T::zero();
        floor[1] = T::zero();
        floor[2] = T::zero();
        self.filter.floor_variances(&floor);
        if self.unit == T::one() {
            let gain = T::from_f64(UNIT_GAIN);
            if to_finer_units(&mut self.filter, gain) {
                self.unit = gain;
            }
        }
        self.rejected -= self.rejected * T::from_f64(1.0 / REOPEN_BLOCKS as f64);
        self.accepted = self.accepted.saturating_add(1);
        self.last = *q_mid;
        let k = T::from_f64(1.0 / RESIDUAL_BLOCKS);
        for i in 0..3 {
            self.raw_field[i] += k * (m6[i] - self.raw_field[i]);
        }
        self.residual_cal += k * (res_cal - self.residual_cal);
        self.residual_raw += k * (res_raw - self.residual_raw);
    }

    fn reject(&mut self) -> (BlockOutcome, ReferenceReset<T>) {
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
            self.heading_determined = false;
            self.rejected = T::zero();
        }
        (BlockOutcome::Rejected, None)
    }

    /// The first block: the field follows from the reading and the prior (or restored) `c`, `E`,
    /// `B₆ = R((I + E) m − c)`, with the covariance that follows: `P_BB = L P_θ Lᵀ + r I`,
    /// `P_Bθ = L P_θ`, `L = R [−I | J(m)]`, `θ = [c, e]`.
    fn start(&mut self, scale: T, m6: &V<T>, q_mid: &Q<T>) {
        let zero = T::zero();
        let x0 = *self.filter.estimate();
        let p0 = self.filter.covariance();
        let mut var = [zero; 8];
        for (k, v) in var.iter_mut().enumerate() {
            *v = p0[3 + k][3 + k];
        }
        let r = matrix(q_mid);
        let m = mat_t_vec(&r, m6);
        let j = soft_iron_rows(&m);
        let a = soft_iron_matrix(&x0[6..]);
        let am = mat_vec(&a, &m);
        let b6 = mat_vec(&r, &[am[0] - x0[3], am[1] - x0[4], am[2] - x0[5]]);
        // L (3 × 8) over θ = [c, e]
        let mut l = [[zero; 8]; 3];
        for i in 0..3 {
            for k in 0..3 {
                l[i][k] = -r[i][k];
            }
            for k in 0..5 {
                l[i][3 + k] = r[i][0] * j[0][k] + r[i][1] * j[1][k] + r[i][2] * j[2][k];
            }
        }
        let mut p = [[zero; PARAMETERS]; PARAMETERS];
        for k in 0..8 {
            p[3 + k][3 + k] = var[k];
        }
        for i in 0..3 {
            for k in 0..8 {
                let v = l[i][k] * var[k];
                p[i][3 + k] = v;
                p[3 + k][i] = v;
            }
            for i2 in 0..3 {
                let mut acc = zero;
                for k in 0..8 {
                    acc += l[i][k] * var[k] * l[i2][k];
                }
                if i == i2 {
                    acc += T::from_f64(MEASUREMENT_SIGMA * MEASUREMENT_SIGMA);
                }
                p[i][i2] = acc;
            }
        }
        let mut x = x0;
        x[0] = b6[0];
        x[1] = b6[1];
        x[2] = b6[2];
        let filter = RecursiveRegression::with_covariance(x, p);
        if filter.is_valid() {
            self.filter = filter;
            self.unit = T::one();
            self.scale = scale;
            self.inv_scale = T::one() / scale;
            self.started = true;
            self.restored = false;
            self.last = *q_mid;
            self.raw_field = *m6;
        }
    }

    /// Is the hard iron determined (`√tr P_cc < DETERMINED_SIGMA |B₆|`, after at least
    /// [`MIN_BLOCKS`] accepted blocks)?
    pub fn determined(&self) -> bool {
        self.accepted >= MIN_BLOCKS
            && (self.heading_determined || self.sigma_below(DETERMINED_SIGMA))
    }

    /// Is the uncertainty of the calibrated field's horizontal component across the field (the
    /// part that turns the heading), at this orientation, below [`HEADING_SIGMA`] of the
    /// horizontal field? With `u = Rᵀ e⊥` (`e⊥` horizontal, across `B₆`) and the calibrated
    /// reading's sensitivity `G = [−I | J(m)]` to `θ = [c, e]`: `σ² = (uᵀG) P_θθ (uᵀG)ᵀ`.
    fn heading_sigma_below(&self, r: &[[T; 3]; 3], m: &V<T>) -> bool {
        let x = self.filter.estimate();
        let p = self.filter.covariance();
        let h2 = x[0] * x[0] + x[1] * x[1];
        let h = h2.sqrt();
        if !(h > T::zero()) {
            return false;
        }
        let e = [-x[1] / h, x[0] / h, T::zero()];
        let u = mat_t_vec(r, &e);
        let j = soft_iron_rows(m);
        let mut g = [T::zero(); 8];
        for k in 0..3 {
            g[k] = -u[k];
        }
        for k in 0..5 {
            g[3 + k] = u[0] * j[0][k] + u[1] * j[1][k] + u[2] * j[2][k];
        }
        let mut var = T::zero();
        for a in 0..8 {
            let mut acc = T::zero();
            for b in 0..8 {
                acc += p[3 + a][3 + b] * g[b];
            }
            var += g[a] * acc;
        }
        let th = T::from_f64(HEADING_SIGMA * HEADING_SIGMA);
        var < th * h2
    }

    /// The noises' scale `|B₆|² / N₀²` of the estimate, as the largest power of two at most
    /// that in `{1, 2, 4}`: at least the scale of the first reading (`N₀`, hard iron
    /// included), and exact in every scalar type (a power of two scales floats and fixed
    /// point alike). The estimator keeps the largest seen since the start, so the scale
    /// changes at most twice and the scalar types take the same gate decisions.
    fn field_ratio(&self) -> T {
        let x = self.filter.estimate();
        let f2 = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) / (self.unit * self.unit);
        let (two, four) = (T::from_f64(2.0), T::from_f64(4.0));
        if f2 >= four {
            four
        } else if f2 >= two {
            two
        } else {
            T::one()
        }
    }

    fn preliminary(&self) -> bool {
        self.accepted >= MIN_BLOCKS && self.sigma_below(PRELIMINARY_SIGMA)
    }

    fn sigma_below(&self, sigma: f64) -> bool {
        if !self.started {
            return false;
        }
        let p = self.filter.covariance();
        let x = self.filter.estimate();
        let tr = p[3][3] + p[4][4] + p[5][5];
        let f2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
        let th = T::from_f64(sigma * sigma);
        tr < th * f2
    }

    /// Updates the applied calibration from the estimate when determined; returns the new field
    /// reference when it changed by more than [`RESET_CHANGE`].
    fn refresh_applied(&mut self) -> ReferenceReset<T> {
        // (once applied, it stays; before, only if it explains the data clearly better)
        let better = self.residual_cal * T::from_f64(BETTER * BETTER) < self.residual_raw;
        if !self.determined() || (self.applied.is_none() && !better) {
            return None;
        }
        let x = self.parameters();
        let new = Applied {
            a: soft_iron_matrix(&x[6..]),
            c: [x[3], x[4], x[5]],
        };
        // (before the first application the heading used the raw reading: the identity)
        let identity = Applied {
            a: soft_iron_matrix(&[T::zero(); 5]),
            c: [T::zero(); 3],
        };
        let big = match self.applied.as_ref().or(Some(&identity)) {
            None => true,
            Some(old) => {
                let mut change = T::zero();
                for i in 0..3 {
                    change = change.max((new.c[i] - old.c[i]).abs());
                    for k in 0..3 {
                        change = change.max((new.a[i][k] - old.a[i][k]).abs());
                    }
                }
                change > T::from_f64(RESET_CHANGE)
            }
        };
        self.applied = Some(new);
        if !big {
            return None;
        }
        let f = T::hypot3(x[0], x[1], x[2]);
        let h = x[0].hypot(x[1]);
        if !(f > T::zero()) {
            return None;
        }
        let reference = [f * self.scale, h / f, x[2] / f];
        T::all_valid(&reference).then_some(reference)
    }

    /// Is a calibration applied to the heading?
    #[inline(always)]
    pub fn is_applied(&self) -> bool {
        self.applied.is_some()
    }

    /// The applied calibration on a block mean: `mean_6d` (raw, 6D frame) becomes
    /// `R (A Rᵀ m − c N₀)` with `R` the block's mid orientation. `None` if none is applied or the
    /// result is invalid.
    pub fn apply_6d(&self, mean_6d: &V<T>, q_mid: &Q<T>) -> Option<V<T>> {
        let ap = self.applied.as_ref()?;
        let r = matrix(q_mid);
        let inv = self.inv_scale;
        let m6 = [mean_6d[0] * inv, mean_6d[1] * inv, mean_6d[2] * inv];
        let m = mat_t_vec(&r, &m6);
        let cal = mat_vec(&ap.a, &m);
        let cal = [cal[0] - ap.c[0], cal[1] - ap.c[1], cal[2] - ap.c[2]];
        let out = mat_vec(&r, &cal);
        let out = [
            out[0] * self.scale,
            out[1] * self.scale,
            out[2] * self.scale,
        ];
        T::all_valid(&out).then_some(out)
    }

    /// The current estimate in the reading's units (identity before the first block).
    pub fn estimate(&self) -> MagCalibrationEstimate<T> {
        let x = self.parameters();
        let p = self.filter.covariance();
        let s = self.scale;
        let sigma_unit = self.scale / self.unit;
        let a = soft_iron_matrix(&x[6..]);
        let c = [x[3] * s, x[4] * s, x[5] * s];
        // b = A⁻¹ c (Cramer's rule; A = I + E is near the identity, det A ≈ 1)
        let cof = [
            a[1][1] * a[2][2] - a[1][2] * a[2][1],
            a[0][2] * a[2][1] - a[0][1] * a[2][2],
            a[0][1] * a[1][2] - a[0][2] * a[1][1],
            a[1][2] * a[2][0] - a[1][0] * a[2][2],
            a[0][0] * a[2][2] - a[0][2] * a[2][0],
            a[0][2] * a[1][0] - a[0][0] * a[1][2],
            a[1][0] * a[2][1] - a[1][1] * a[2][0],
            a[0][1] * a[2][0] - a[0][0] * a[2][1],
            a[0][0] * a[1][1] - a[0][1] * a[1][0],
        ];
        let det = a[0][0] * cof[0] + a[0][1] * cof[3] + a[0][2] * cof[6];
        let inv = [
            [cof[0], cof[1], cof[2]],
            [cof[3], cof[4], cof[5]],
            [cof[6], cof[7], cof[8]],
        ];
        let b = mat_vec(&inv, &c);
        let b = if det > T::zero() && T::all_valid(&[b[0] / det, b[1] / det, b[2] / det]) {
            [b[0] / det, b[1] / det, b[2] / det]
        } else {
            c
        };
        MagCalibrationEstimate {
            calibration: Calibration {
                a,
                b: [-c[0], -c[1], -c[2]],
            },
            hard_iron: b,
            hard_iron_sigma: [
                p[3][3].sqrt() * sigma_unit,
                p[4][4].sqrt() * sigma_unit,
                p[5][5].sqrt() * sigma_unit,
            ],
            determined: self.determined(),
            applied: self.applied.is_some(),
        }
    }

    /// The state to save.
    pub fn state(&self) -> MagCalibrationState<T> {
        let p = self.filter.covariance();
        let k = T::one() / (self.unit * self.unit);
        let mut variances = [T::zero(); PARAMETERS];
        for (i, v) in variances.iter_mut().enumerate() {
            *v = p[i][i] * k;
        }
        MagCalibrationState {
            scale: self.scale,
            parameters: self.parameters(),
            variances,
        }
    }

    /// Restores a saved state (the correlations are not kept; the field in the 6D frame is
    /// forgotten, since the 6D frame's heading is not the saved run's: it is re-learnt from the
    /// first block). Error [`crate::Error::NonFinite`] for invalid values (state unchanged).
    pub fn set_state(&mut self, saved: &MagCalibrationState<T>) -> Result<(), crate::Error> {
        let ok = saved.scale.is_valid()
            && saved.scale > T::zero()
            && T::all_valid(&saved.parameters)
            && T::all_valid(&saved.variances)
            && saved.variances.iter().all(|v| *v >= T::zero());
        if !ok {
            return Err(crate::Error::NonFinite);
        }
        let mut next = Self::new();
        next.scale = saved.scale;
        next.inv_scale = T::one() / saved.scale;
        let mut variances = saved.variances;
        let prior = prior_variances::<T>();
        variances[0] = prior[0];
        variances[1] = prior[1];
        variances[2] = prior[2];
        next.filter = RecursiveRegression::new(saved.parameters, variances);
        next.restored = true;
        next.accepted = MIN_BLOCKS;
        // (a restored calibration is trusted: it was applied before)
        next.residual_raw = T::one();
        *self = next;
        Ok(())
    }
}

/// `filter` in units `gain` times finer ([`RecursiveRegression::to_finer_units`]) once its
/// estimate and covariance fit them: every variance at most 1 and every parameter at most 32
/// in magnitude after the change. Returns whether it changed.
pub(super) fn to_finer_units<T: Real, const N: usize>(
    filter: &mut RecursiveRegression<T, N>,
    gain: T,
) -> bool {
    let p = filter.covariance();
    let small = (0..N).all(|i| p[i][i] * gain * gain <= T::one());
    let fits = filter
        .estimate()
        .iter()
        .all(|v| v.abs() * gain <= T::from_f64(32.0));
    small && fits && filter.to_finer_units(gain)
}
