//! The closed-loop complementary filter (Mahony's explicit complementary filter, written with the
//! crate's DCM `R` = NED → body), exactly as the UCSC ECE 167 course implements it:
//!
//! ```text
//! â = acc/|acc|,  m̂ = R_misᵀ mag / |R_misᵀ mag|,  g, h = unit inertial references
//! e_a = â × (R⁻ g)                     accelerometer error (measured × predicted, body frame)
//! e_m = m̂ × (R⁻ h)                     magnetometer error
//! ω   = gyro − b⁻ + Kp_a e_a + Kp_m e_m
//! R⁺  = step(R⁻, ω, Δt)                e.g. Rexp(ω, Δt) R⁻ (exponential integrator)
//! b⁺  = b⁻ − (Ki_a e_a + Ki_m e_m) Δt  (the same e_a, e_m, computed with R⁻)
//! ```
//!
//! Without a magnetometer sample (6D mode) the `e_m` terms are absent. Per update the filter
//! takes **two square roots** (normalising `acc` and `mag`; one in 6D) and no trigonometry
//! (below the series threshold of [`rexp`](crate::so3::rexp), i.e. `|ω|Δt` up to about 0.2 rad
//! in f64 and 1.6 rad in f32 or I8F24); renormalisation ([`Config::renorm`]) adds none. The
//! one-off work on the first sample (TRIAD initialisation, 6 square roots; dip estimate, 1) is
//! the only exception.
//!
//! Invalid input (NaN, infinities, saturated fixed point, zero vectors, `Δt ≤ 0` or
//! `Δt > max_dt`) returns an [`Error`] and leaves the state untouched; a new state that would be
//! invalid (an overflow or fixed-point saturation anywhere in the update) is rejected the same
//! way, so the state never holds NaN, infinities or saturated values.
//!
//! ```
//! use attitude::filter::{ComplementaryFilter, Config};
//! use attitude::integrate::Exponential;
//! use attitude::so3::Vector3;
//! // a level, north-facing IMU at rest: specific force up, field north and down
//! let mut f = ComplementaryFilter::<f64, Exponential>::new(Config::default()).unwrap();
//! let gyro = Vector3::new(0.001, -0.002, 0.0005);
//! let acc = Vector3::new(0.0, 0.0, -9.81);
//! let mag = Vector3::new(20.0, 0.0, 40.0);
//! for _ in 0..100 {
//!     f.update(gyro, acc, Some(mag), 0.01).unwrap();
//! }
//! let e = f.euler().to_degrees_f64();
//! assert!(e.iter().all(|a| a.abs() < 0.1));
//! // bad input is refused and changes nothing
//! let before = *f.dcm();
//! assert!(f.update(gyro, Vector3::zeros(), Some(mag), 0.01).is_err());
//! assert_eq!(*f.dcm(), before);
//! ```

mod config;

pub use config::Config;

use crate::estimator::{Estimator, Status};
use crate::integrate::{check_dt, Exponential, Integrator};
use crate::so3::{
    determinant, is_valid_matrix, is_valid_vector, normalize, orthonormality_error, Euler, Matrix3,
    Quaternion, Vector3,
};
use crate::wahba::{triad, VectorPair};
use crate::{Error, Real};

/// What one accepted update computed (all in the body frame, rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feedback<T> {
    /// `e_a = â × (R⁻ g)`, orthogonal to `â`.
    pub acc_error: Vector3<T>,
    /// `e_m = m̂ × (R⁻ h)`, orthogonal to `m̂`; `None` in 6D mode.
    pub mag_error: Option<Vector3<T>>,
    /// The rate correction `Kp_a e_a + Kp_m e_m`.
    pub correction: Vector3<T>,
    /// The rate that was integrated, `gyro − b⁻ + correction`.
    pub rate: Vector3<T>,
    /// Whether this update (re)initialised `R` by TRIAD before correcting.
    pub initialised: bool,
}

/// The closed-loop complementary filter; state `R` (NED → body DCM) and gyro bias `b` (rad/s).
/// See the [module documentation](self) for the update.
#[derive(Clone, Copy, Debug)]
pub struct ComplementaryFilter<T: Real, I: Integrator> {
    config: Config<T>,
    integrator: I,
    /// Unit accelerometer reference `g`.
    acc_ref: Vector3<T>,
    /// Unit magnetometer reference `h` (its dip may be replaced by the measured one).
    mag_ref: Vector3<T>,
    /// Unit horizontal part of the configured magnetometer reference (perpendicular to `g`).
    mag_horizontal: Vector3<T>,
    /// `R_misᵀ`, or `None` when `R_mis = I`.
    mis_t: Option<Matrix3<T>>,
    r: Matrix3<T>,
    bias: Vector3<T>,
    initialised: bool,
    dip_known: bool,
    steps: u64,
}

/// Is `m` a rotation within `1e-4` (plus the type's rounding)?
fn check_rotation<T: Real>(m: &Matrix3<T>) -> Result<(), Error> {
    if !is_valid_matrix(m) {
        return Err(Error::NonFinite);
    }
    let tol = T::from_f64(1e-4 + 64.0 * T::EPSILON_F64);
    if !(orthonormality_error(m) <= tol) || !(determinant(m) > T::zero()) {
        return Err(Error::NotARotation);
    }
    Ok(())
}

/// Fails with [`Error::Saturated`] unless every component is valid.
#[inline]
fn valid<T: Real>(v: Vector3<T>) -> Result<Vector3<T>, Error> {
    if is_valid_vector(&v) {
        Ok(v)
    } else {
        Err(Error::Saturated)
    }
}

impl<T: Real> ComplementaryFilter<T, Exponential> {
    /// The course lab's filter: [`Config::course`] with exponential integration.
    ///
    /// # Errors
    /// As [`ComplementaryFilter::new`]; the course configuration is accepted by every supported
    /// scalar type (tested), so this does not fail in practice.
    pub fn course() -> Result<Self, Error> {
        Self::new(Config::course())
    }
}

impl<T: Real, I: Integrator> ComplementaryFilter<T, I> {
    /// A filter with the given configuration and the integrator's default value.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for an invalid value; [`Error::InvalidConfig`] for a negative gain or
    /// `max_dt ≤ 0`; [`Error::ZeroVector`] / [`Error::ParallelVectors`] for zero or parallel
    /// reference vectors; [`Error::NotARotation`] when `initial_dcm` or `misalignment` is not a
    /// rotation (orthonormality error above `1e-4`, or `det ≤ 0`).
    pub fn new(config: Config<T>) -> Result<Self, Error> {
        Self::with_integrator(config, I::default())
    }

    /// A filter with the given configuration and integrator (see [`ComplementaryFilter::new`]).
    ///
    /// # Errors
    /// As [`ComplementaryFilter::new`].
    pub fn with_integrator(config: Config<T>, integrator: I) -> Result<Self, Error> {
        let c = &config;
        for k in [c.kp_acc, c.ki_acc, c.kp_mag, c.ki_mag, c.max_dt] {
            if !k.is_valid() {
                return Err(Error::NonFinite);
            }
            if k < T::zero() {
                return Err(Error::InvalidConfig);
            }
        }
        if !(c.max_dt > T::zero()) {
            return Err(Error::InvalidConfig);
        }
        let g = normalize(&c.acc_reference)?;
        let h = normalize(&c.mag_reference)?;
        let hz = h - g * g.dot(&h);
        let mag_horizontal = normalize(&hz).map_err(|e| match e {
            Error::ZeroVector => Error::ParallelVectors,
            e => e,
        })?;
        // the sine of the angle between g and h must allow TRIAD
        if !(crate::so3::norm(&g.cross(&h)) > T::from_f64(libm::sqrt(T::EPSILON_F64))) {
            return Err(Error::ParallelVectors);
        }
        check_rotation(&c.misalignment)?;
        check_rotation(&c.initial_dcm)?;
        if !is_valid_vector(&c.initial_bias) {
            return Err(Error::NonFinite);
        }
        let mis_t = if c.misalignment == Matrix3::identity() {
            None
        } else {
            Some(c.misalignment.transpose())
        };
        Ok(ComplementaryFilter {
            config,
            integrator,
            acc_ref: g,
            mag_ref: h,
            mag_horizontal,
            mis_t,
            r: c.initial_dcm,
            bias: c.initial_bias,
            initialised: !c.triad_init,
            dip_known: !c.estimate_dip,
            steps: 0,
        })
    }

    /// Back to the configured initial state (`R0`, `b0`, references, pending initialisation).
    pub fn reset(&mut self) {
        let c = self.config;
        self.r = c.initial_dcm;
        self.bias = c.initial_bias;
        self.initialised = !c.triad_init;
        self.dip_known = !c.estimate_dip;
        self.mag_ref = normalize(&c.mag_reference).unwrap_or(self.mag_ref);
        self.steps = 0;
    }

    /// Replaces the state. Marks the filter initialised (no TRIAD on the next sample).
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::NotARotation`] as for the configuration; the state is then
    /// unchanged.
    pub fn set_state(&mut self, dcm: Matrix3<T>, bias: Vector3<T>) -> Result<(), Error> {
        check_rotation(&dcm)?;
        if !is_valid_vector(&bias) {
            return Err(Error::NonFinite);
        }
        self.r = dcm;
        self.bias = bias;
        self.initialised = true;
        Ok(())
    }

    /// One update with a gyro sample (rad/s), an accelerometer sample, an optional magnetometer
    /// sample (any units: only directions are used) and the time step `Δt` (s) over which the gyro
    /// rate is held. `None` for `mag` is the 6D (gyro + accelerometer) update.
    ///
    /// On the first valid sample of a filter configured with [`Config::triad_init`], `R` is first
    /// set by TRIAD from this sample, then corrected and propagated with it as usual.
    ///
    /// # Errors
    /// [`Error::InvalidTimeStep`] for `Δt ≤ 0`, invalid, or `> max_dt`; [`Error::NonFinite`] for
    /// an invalid component; [`Error::ZeroVector`] for a zero accelerometer or magnetometer
    /// vector; [`Error::ParallelVectors`] when the TRIAD initialisation sees parallel
    /// accelerometer and magnetometer vectors; [`Error::Saturated`] when the new state would
    /// not be representable. On any error the state is unchanged.
    pub fn update(
        &mut self,
        gyro: Vector3<T>,
        acc: Vector3<T>,
        mag: Option<Vector3<T>>,
        dt: T,
    ) -> Result<Feedback<T>, Error> {
        let (a, m) = self.checked_directions(&gyro, &acc, mag, dt)?;
        let g = self.acc_ref;
        // the dip, from the first magnetometer sample
        let h = match m {
            Some(m) if !self.dip_known => {
                let cos = a.dot(&m);
                let sin = crate::so3::norm(&a.cross(&m));
                valid(g * cos + self.mag_horizontal * sin)?
            }
            _ => self.mag_ref,
        };
        // TRIAD initialisation
        let init = !self.initialised;
        let r = if init {
            self.initial_dcm(&a, m.as_ref(), &h)?
        } else {
            self.r
        };

        let e_a = a.cross(&(r * g));
        let e_m = m.map(|m| m.cross(&(r * h)));
        let c = &self.config;
        let mut correction = e_a * c.kp_acc;
        let mut bias_rate = e_a * c.ki_acc;
        if let Some(e_m) = e_m {
            correction = valid(correction + e_m * c.kp_mag)?;
            bias_rate = valid(bias_rate + e_m * c.ki_mag)?;
        } else {
            correction = valid(correction)?;
            bias_rate = valid(bias_rate)?;
        }
        let rate = valid(valid(gyro - self.bias)? + correction)?;
        // |ω Δt|² must be representable (fixed point) for the integrator's series/threshold test
        let v = valid(rate * dt)?;
        if !v.dot(&v).is_valid() {
            return Err(Error::Saturated);
        }
        let mut r_next = self.integrator.step(&r, &rate, dt);
        let p = c.renorm;
        if p.every > 0 && (self.steps + 1).is_multiple_of(p.every as u64) {
            r_next = p.apply(&r_next);
        }
        if !is_valid_matrix(&r_next) {
            return Err(Error::Saturated);
        }
        let b_next = valid(self.bias - valid(bias_rate * dt)?)?;

        self.r = r_next;
        self.bias = b_next;
        self.mag_ref = h;
        if m.is_some() {
            self.dip_known = true;
        }
        self.initialised = true;
        self.steps += 1;
        Ok(Feedback {
            acc_error: e_a,
            mag_error: e_m,
            correction,
            rate,
            initialised: init,
        })
    }

    /// A sample's checks (the step, the gap rule, a valid gyroscope) and its measured
    /// directions: the accelerometer's, and the magnetometer's after the misalignment `R_misᵀ`.
    fn checked_directions(
        &self,
        gyro: &Vector3<T>,
        acc: &Vector3<T>,
        mag: Option<Vector3<T>>,
        dt: T,
    ) -> Result<(Vector3<T>, Option<Vector3<T>>), Error> {
        check_dt(dt)?;
        if dt > self.config.max_dt {
            return Err(Error::InvalidTimeStep);
        }
        if !is_valid_vector(gyro) {
            return Err(Error::NonFinite);
        }
        let a = normalize(acc)?;
        let Some(raw) = mag else {
            return Ok((a, None));
        };
        if !is_valid_vector(&raw) {
            return Err(Error::NonFinite);
        }
        let aligned = match &self.mis_t {
            None => raw,
            Some(mt) => valid(mt * raw)?,
        };
        Ok((a, Some(normalize(&aligned)?)))
    }

    /// The TRIAD attitude of the first sample: from the accelerometer `a` and the magnetometer
    /// `m` against the references `g` and `h`; without a magnetometer, the tilt from `a` with
    /// the heading kept from `R` as far as possible.
    fn initial_dcm(
        &self,
        a: &Vector3<T>,
        m: Option<&Vector3<T>>,
        h: &Vector3<T>,
    ) -> Result<Matrix3<T>, Error> {
        let (a, g, r) = (*a, self.acc_ref, self.r);
        let h = *h;
        let acc_pair = VectorPair::new(a, g);
        Ok(match m {
            Some(&m) => triad(&acc_pair, &VectorPair::new(m, h), self.config.triad_anchor)?,
            None => {
                // tilt from the accelerometer, heading kept from R as far as possible
                let n = self.mag_horizontal;
                let e = g.cross(&n);
                triad(
                    &acc_pair,
                    &VectorPair::new(r * n, n),
                    crate::wahba::Anchor::First,
                )
                .or_else(|_| {
                    triad(
                        &acc_pair,
                        &VectorPair::new(r * e, e),
                        crate::wahba::Anchor::First,
                    )
                })?
            }
        })
    }

    /// Integrates the gyroscope alone (`R⁺ = Rexp(gyro − b, Δt) R`, bias unchanged): the update
    /// of a sample without a usable accelerometer. It does not initialise `R`.
    ///
    /// # Errors
    /// [`Error::InvalidTimeStep`] for `Δt ≤ 0`, invalid, or `> max_dt`; [`Error::NonFinite`]
    /// for an invalid gyroscope; [`Error::Saturated`] when the new state would not be
    /// representable. On any error the state is unchanged.
    pub fn propagate(&mut self, gyro: Vector3<T>, dt: T) -> Result<(), Error> {
        check_dt(dt)?;
        if dt > self.config.max_dt {
            return Err(Error::InvalidTimeStep);
        }
        if !is_valid_vector(&gyro) {
            return Err(Error::NonFinite);
        }
        let rate = valid(gyro - self.bias)?;
        let v = valid(rate * dt)?;
        if !v.dot(&v).is_valid() {
            return Err(Error::Saturated);
        }
        let mut r_next = self.integrator.step(&self.r, &rate, dt);
        let p = self.config.renorm;
        if p.every > 0 && (self.steps + 1).is_multiple_of(p.every as u64) {
            r_next = p.apply(&r_next);
        }
        if !is_valid_matrix(&r_next) {
            return Err(Error::Saturated);
        }
        self.r = r_next;
        self.steps += 1;
        Ok(())
    }

    /// The DCM `R` (NED → body, `v_b = R v_n`).
    pub fn dcm(&self) -> &Matrix3<T> {
        &self.r
    }

    /// The attitude as a unit quaternion (Hamilton, scalar first, body → NED, i.e. of `Rᵀ`,
    /// `w ≥ 0`). `R` is a valid near-rotation by invariant, so the conversion cannot fail; the
    /// identity is returned if it ever did.
    pub fn quaternion(&self) -> Quaternion<T> {
        Quaternion::from_dcm(&self.r).unwrap_or_else(|_| Quaternion::identity())
    }

    /// Yaw, pitch, roll (3-2-1, radians) of `R` ([`Euler::from_dcm`]).
    pub fn euler(&self) -> Euler<T> {
        Euler::from_dcm(&self.r).unwrap_or_default()
    }

    /// The gyro-bias estimate `b` (rad/s, body frame), subtracted from the gyro.
    pub fn bias(&self) -> &Vector3<T> {
        &self.bias
    }

    /// The configuration the filter was built with.
    pub fn config(&self) -> &Config<T> {
        &self.config
    }

    /// The unit accelerometer reference `g` in use.
    pub fn acc_reference(&self) -> &Vector3<T> {
        &self.acc_ref
    }

    /// The unit magnetometer reference `h` in use (with the estimated dip once measured).
    pub fn mag_reference(&self) -> &Vector3<T> {
        &self.mag_ref
    }

    /// Whether `R` has been initialised (always true without [`Config::triad_init`]).
    pub fn is_initialised(&self) -> bool {
        self.initialised
    }

    /// Number of accepted updates.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

/// The shared estimator interface. Per-sensor validity: an invalid or zero accelerometer
/// reading makes the sample a gyroscope-only step ([`ComplementaryFilter::propagate`]), and an
/// invalid or zero magnetometer reading makes it a 6D update; both are reported in [`Status`].
/// Valid samples run [`ComplementaryFilter::update`] unchanged (every sample corrects).
impl<T: Real, I: Integrator> Estimator<T> for ComplementaryFilter<T, I> {
    fn update(
        &mut self,
        gyr: [T; 3],
        acc: [T; 3],
        mag: Option<[T; 3]>,
        dt: T,
    ) -> Result<Status, Error> {
        let usable = |v: &Vector3<T>| is_valid_vector(v) && *v != Vector3::zeros();
        let a = Vector3::from(acc);
        let m = mag.map(Vector3::from);
        let mag_ok = m.filter(usable);
        let mut status = Status {
            mag_rejected: mag.is_some() && mag_ok.is_none(),
            ..Status::default()
        };
        if usable(&a) {
            ComplementaryFilter::update(self, Vector3::from(gyr), a, mag_ok, dt)?;
            status.corrected = true;
            status.mag_used = mag_ok.is_some();
        } else {
            self.propagate(Vector3::from(gyr), dt)?;
            status.acc_rejected = true;
        }
        Ok(status)
    }
    fn quaternion(&self) -> Quaternion<T> {
        ComplementaryFilter::quaternion(self)
    }
    fn dcm(&self) -> Matrix3<T> {
        self.r
    }
    fn euler(&self) -> Euler<T> {
        ComplementaryFilter::euler(self)
    }
    fn bias(&self) -> [T; 3] {
        [self.bias[0], self.bias[1], self.bias[2]]
    }
    fn reset(&mut self) {
        ComplementaryFilter::reset(self)
    }
}
