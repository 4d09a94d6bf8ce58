//! The [`Estimator`] trait that both estimators implement: one input type, an optional
//! magnetometer, quaternion / DCM / Euler outputs, the gap rule and a batch path.
//!
//! # Inputs
//! A [`Sample`] holds the gyroscope (rad/s), the accelerometer (specific force, a direction in
//! the estimator's unit), an optional magnetometer (a direction, any unit) and the step `Δt`
//! (s) since the previous sample, all in the sensor frame as plain arrays `[x, y, z]`.
//! [`Estimator::sample_from_f64`] builds one from readings in the user's own units (m/s² or g
//! as the configuration says), converting into the scalar type's range: in fixed point the
//! accelerometer is carried in g, so a ±16 g accelerometer fits I8F24's ±128.
//!
//! # Per-sensor validity
//! A sample keeps what is good in it. A valid gyroscope and `Δt` are always integrated; an
//! invalid (NaN, infinite, saturated, out of the type's range) accelerometer or magnetometer
//! reading counts as absent for that sample, and [`Status::acc_rejected`] /
//! [`Status::mag_rejected`] say so. Only an invalid gyroscope, an invalid `Δt`, `Δt ≤ 0` or a
//! gap `Δt > max_dt` rejects the whole sample (a typed [`Error`], state unchanged).
//!
//! # Example
//! ```
//! use attitude::ahrs::{Ahrs, AhrsConfig};
//! use attitude::{Estimator, Sample};
//!
//! fn run<E: Estimator<f32>>(e: &mut E, samples: &[Sample<f32>]) -> f32 {
//!     for s in samples {
//!         e.update_sample(s).unwrap();
//!     }
//!     e.euler().yaw
//! }
//! let mut ahrs = Ahrs::<f32>::new(&AhrsConfig::default()).unwrap();
//! let still = Sample::new([0.0; 3], [0.0, 0.0, -9.81], Some([20.0, 0.0, 40.0]), 0.01);
//! assert!(run(&mut ahrs, &[still; 100]).abs() < 1e-4);
//! ```

use crate::so3::{Euler, Matrix3, Quaternion};
use crate::{Error, Real};

/// One sample of the three sensors, in the sensor frame (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sample<T> {
    /// Body rate (rad/s).
    pub gyr: [T; 3],
    /// Specific force, in the estimator's accelerometer unit.
    pub acc: [T; 3],
    /// Magnetic field (any unit), or `None` for a 6D sample.
    pub mag: Option<[T; 3]>,
    /// Time since the previous sample (s).
    pub dt: T,
}

impl<T: Real> Sample<T> {
    /// A sample from values already in the scalar type.
    pub const fn new(gyr: [T; 3], acc: [T; 3], mag: Option<[T; 3]>, dt: T) -> Self {
        Sample { gyr, acc, mag, dt }
    }

    /// A sample from `f64` readings, the accelerometer multiplied by `acc_scale` (exact `1` for
    /// floats; the estimator's [`Estimator::sample_from_f64`] chooses it). Values outside the
    /// type's range become invalid (saturated in fixed point, infinite in floats), so the
    /// estimator treats that sensor as absent for this sample; a NaN stays invalid.
    #[inline(always)]
    pub fn from_f64(
        gyr: [f64; 3],
        acc: [f64; 3],
        mag: Option<[f64; 3]>,
        dt: f64,
        acc_scale: f64,
    ) -> Self {
        Sample {
            gyr: convert(gyr, 1.0),
            acc: convert(acc, acc_scale),
            mag: mag.map(|m| convert(m, 1.0)),
            dt: convert_one(dt),
        }
    }
}

/// `x` in `T`, or an invalid value of `T` (infinite, or saturated in fixed point) when `x` is
/// NaN or outside the type's range.
#[inline(always)]
fn convert_one<T: Real>(x: f64) -> T {
    T::try_from_f64(x).unwrap_or_else(|| T::from_f64(f64::INFINITY))
}

#[inline(always)]
fn convert<T: Real>(v: [f64; 3], scale: f64) -> [T; 3] {
    v.map(|x| convert_one(x * scale))
}

/// What an update did. Flags that come from a correction (`rest`, `mag_*`) keep the value of the
/// last correction between corrections; `acc_rejected` and `mag_rejected` are this sample's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct Status {
    /// This update ran the corrections (it completed a correction block, or the estimator
    /// corrects on every sample).
    pub corrected: bool,
    /// Rest detected (the gyroscope bias is being estimated from the low-passed gyroscope).
    pub rest: bool,
    /// The magnetometer was judged disturbed (norm or dip off the reference).
    pub mag_disturbed: bool,
    /// The magnetometer corrected the heading in the last correction.
    pub mag_used: bool,
    /// A magnetic reference (norm, dip) is established.
    pub mag_reference: bool,
    /// This sample's accelerometer reading was invalid or out of range and counted as absent.
    pub acc_rejected: bool,
    /// This sample's magnetometer reading was invalid or out of range and counted as absent.
    pub mag_rejected: bool,
}

/// Per-sample counts of a batch ([`Estimator::update_batch`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct BatchCounts {
    /// Samples integrated.
    pub accepted: usize,
    /// Samples rejected whole (an error; the state kept the previous estimate).
    pub rejected: usize,
    /// Accepted samples whose accelerometer counted as absent.
    pub acc_rejected: usize,
    /// Accepted samples whose magnetometer counted as absent.
    pub mag_rejected: usize,
    /// Accepted samples at rest.
    pub rest: usize,
    /// Accepted samples whose last correction judged the magnetometer disturbed.
    pub mag_disturbed: usize,
}

impl BatchCounts {
    /// Counts one sample's outcome.
    pub(crate) fn add(&mut self, r: &Result<Status, Error>) {
        match r {
            Ok(s) => {
                self.accepted += 1;
                self.acc_rejected += usize::from(s.acc_rejected);
                self.mag_rejected += usize::from(s.mag_rejected);
                self.rest += usize::from(s.rest);
                self.mag_disturbed += usize::from(s.mag_disturbed);
            }
            Err(_) => self.rejected += 1,
        }
    }
}

/// An attitude estimator: samples in, the orientation of the sensor out.
///
/// Outputs follow the crate's conventions: [`Estimator::quaternion`] rotates body vectors into
/// NED (`v_n = q v_b q*`, `w ≥ 0`), [`Estimator::dcm`] is `R = C_{b←n}`, [`Estimator::euler`]
/// the 3-2-1 angles of `R`.
pub trait Estimator<T: Real> {
    /// One update (see the [module docs](self) for the inputs and per-sensor validity).
    ///
    /// # Errors
    /// The state is unchanged on error: [`Error::InvalidTimeStep`] for `Δt ≤ 0`, an invalid
    /// `Δt` or a gap longer than the configuration's `max_dt`; [`Error::NonFinite`] for an
    /// invalid gyroscope reading; [`Error::Saturated`] when the update would leave an invalid
    /// value in the state.
    fn update(
        &mut self,
        gyr: [T; 3],
        acc: [T; 3],
        mag: Option<[T; 3]>,
        dt: T,
    ) -> Result<Status, Error>;

    /// The orientation, body → NED, `w ≥ 0`.
    fn quaternion(&self) -> Quaternion<T>;

    /// The gyroscope bias estimate (rad/s, subtracted from the reading).
    fn bias(&self) -> [T; 3];

    /// Back to the initial state (same configuration).
    fn reset(&mut self);

    /// The online gyroscope calibration's estimate, for an estimator that learns one
    /// ([`crate::ahrs::Ahrs`]); `None` by default.
    fn gyro_calibration(
        &self,
    ) -> Option<crate::ahrs::gyro_calibration::GyroCalibrationEstimate<T>> {
        None
    }

    /// The accelerometer scale [`Estimator::sample_from_f64`] applies (`1` by default: the
    /// accelerometer goes in as given).
    fn acc_input_scale(&self) -> f64 {
        1.0
    }

    /// A sample from readings in the user's own units (the accelerometer in the unit the
    /// configuration names), converted into `T` (see [`Sample::from_f64`]).
    #[inline(always)]
    fn sample_from_f64(
        &self,
        gyr: [f64; 3],
        acc: [f64; 3],
        mag: Option<[f64; 3]>,
        dt: f64,
    ) -> Sample<T> {
        Sample::from_f64(gyr, acc, mag, dt, self.acc_input_scale())
    }

    /// [`Estimator::update`] with a [`Sample`].
    #[inline]
    fn update_sample(&mut self, sample: &Sample<T>) -> Result<Status, Error> {
        self.update(sample.gyr, sample.acc, sample.mag, sample.dt)
    }

    /// The DCM `R` (NED → body, `v_b = R v_n`).
    fn dcm(&self) -> Matrix3<T> {
        self.quaternion().to_dcm()
    }

    /// The 3-2-1 Euler angles (rad) of [`Estimator::dcm`] (at gimbal lock yaw is 0).
    fn euler(&self) -> Euler<T> {
        // the state is always a valid rotation, so `from_dcm` cannot fail; identity otherwise
        Euler::from_dcm(&self.dcm()).unwrap_or(Euler {
            roll: T::zero(),
            pitch: T::zero(),
            yaw: T::zero(),
        })
    }

    /// Runs every sample in order and writes the orientation after each one into
    /// `quaternions` (the previous one for a rejected sample). Bit-identical to calling
    /// [`Estimator::update_sample`] in a loop; [`Estimator::update_batch_into`] with only the
    /// quaternions.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] (nothing run) when the slices differ in length. A rejected
    /// sample is counted, not returned.
    #[inline]
    fn update_batch(
        &mut self,
        samples: &[Sample<T>],
        quaternions: &mut [Quaternion<T>],
    ) -> Result<BatchCounts, Error> {
        self.update_batch_into(samples, BatchOutput::new(quaternions))
    }

    /// As [`Estimator::update_batch`], and also writes each sample's outcome (its [`Status`]
    /// or the error that rejected it) into `outcomes`; [`Estimator::update_batch_into`] with
    /// the quaternions and the outcomes.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] (nothing run) when the slices differ in length.
    #[inline]
    fn update_batch_with_outcomes(
        &mut self,
        samples: &[Sample<T>],
        quaternions: &mut [Quaternion<T>],
        outcomes: &mut [Result<Status, Error>],
    ) -> Result<BatchCounts, Error> {
        self.update_batch_into(
            samples,
            BatchOutput::new(quaternions).with_outcomes(outcomes),
        )
    }

    /// Runs every sample in order and writes, for each one, what `out` asks for: the
    /// orientation after it, and optionally the bias estimate after it
    /// ([`Estimator::bias`]) and its outcome (the [`Status`], or the error that rejected it).
    /// Element `i` of every slice belongs to `samples[i]`; a rejected sample gets the previous
    /// orientation and bias. Bit-identical to [`Estimator::update_sample`] in a loop followed
    /// by [`Estimator::quaternion`] and [`Estimator::bias`] (the default implementation does
    /// exactly that; [`Ahrs`](crate::ahrs::Ahrs) runs its batch path).
    ///
    /// ```
    /// use attitude::ahrs::{Ahrs, AhrsConfig};
    /// use attitude::so3::Quaternion;
    /// use attitude::{BatchOutput, Error, Estimator, Sample, Status};
    ///
    /// let mut ahrs = Ahrs::<f32>::new(&AhrsConfig::default()).unwrap();
    /// let still = Sample::new([0.01, 0.0, 0.0], [0.0, 0.0, -9.81], Some([20.0, 0.0, 40.0]), 0.01);
    /// let mut samples = [still; 1000]; // 10 s at rest, the gyroscope reading 0.01 rad/s in x
    /// samples[7].dt = -1.0; // rejected: reported, the state untouched
    /// let mut quaternions = [Quaternion::identity(); 1000];
    /// let mut biases = [[0.0f32; 3]; 1000];
    /// let mut outcomes = [Ok(Status::default()); 1000];
    /// let out = BatchOutput::new(&mut quaternions)
    ///     .with_biases(&mut biases)
    ///     .with_outcomes(&mut outcomes);
    /// let counts = ahrs.update_batch_into(&samples, out).unwrap();
    /// assert_eq!((counts.accepted, counts.rejected), (999, 1));
    /// assert_eq!(outcomes[7], Err(Error::InvalidTimeStep));
    /// // rest is detected after a while, and from then on the bias estimate learns the reading
    /// assert!(!outcomes[100].unwrap().rest && outcomes[999].unwrap().rest);
    /// assert!(biases[100][0] == 0.0 && (biases[999][0] - 0.01).abs() < 1e-3);
    /// ```
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] (nothing run) when a slice of `out` differs in length from
    /// `samples`. A rejected sample is counted and reported in the outcomes, not returned.
    fn update_batch_into(
        &mut self,
        samples: &[Sample<T>],
        out: BatchOutput<'_, T>,
    ) -> Result<BatchCounts, Error> {
        if !out.fits(samples.len()) {
            return Err(Error::LengthMismatch);
        }
        let mut out = out;
        let mut counts = BatchCounts::default();
        for (i, s) in samples.iter().enumerate() {
            let outcome = self.update_sample(s);
            counts.add(&outcome);
            out.write(i, self.quaternion(), || self.bias(), outcome);
        }
        Ok(counts)
    }
}

/// Where a batch ([`Estimator::update_batch_into`]) writes its outputs: one element per
/// sample in each slice, the orientation always, the bias estimate and the outcome when asked
/// for (`None`: not written, and not computed where the estimator can skip them). Built with
/// [`BatchOutput::new`] and the `with_` methods (`#[non_exhaustive]`: outputs may be added).
#[derive(Debug)]
#[non_exhaustive]
pub struct BatchOutput<'a, T> {
    /// The orientation after each sample (body → NED, `w ≥ 0`; the previous one for a
    /// rejected sample).
    pub quaternions: &'a mut [Quaternion<T>],
    /// The gyroscope bias estimate after each sample (rad/s, [`Estimator::bias`]).
    pub biases: Option<&'a mut [[T; 3]]>,
    /// Each sample's outcome: its [`Status`] (what [`Estimator::update`] returns), or the
    /// error that rejected it.
    pub outcomes: Option<&'a mut [Result<Status, Error>]>,
}

impl<'a, T> BatchOutput<'a, T> {
    /// The orientations only.
    #[inline]
    pub fn new(quaternions: &'a mut [Quaternion<T>]) -> Self {
        BatchOutput {
            quaternions,
            biases: None,
            outcomes: None,
        }
    }

    /// Also the bias estimate after each sample.
    #[inline]
    pub fn with_biases(self, biases: &'a mut [[T; 3]]) -> Self {
        BatchOutput {
            biases: Some(biases),
            ..self
        }
    }

    /// Also each sample's outcome.
    #[inline]
    pub fn with_outcomes(self, outcomes: &'a mut [Result<Status, Error>]) -> Self {
        BatchOutput {
            outcomes: Some(outcomes),
            ..self
        }
    }

    /// Every slice has `n` elements.
    #[inline]
    pub fn fits(&self, n: usize) -> bool {
        self.quaternions.len() == n
            && self.biases.as_ref().is_none_or(|b| b.len() == n)
            && self.outcomes.as_ref().is_none_or(|o| o.len() == n)
    }

    /// The outputs from sample `start` on (`start` at most the length).
    #[inline]
    pub(crate) fn tail(&mut self, start: usize) -> BatchOutput<'_, T> {
        BatchOutput {
            quaternions: &mut self.quaternions[start..],
            biases: self.biases.as_deref_mut().map(|b| &mut b[start..]),
            outcomes: self.outcomes.as_deref_mut().map(|o| &mut o[start..]),
        }
    }

    /// Writes sample `j`'s outputs.
    #[inline(always)]
    pub(crate) fn write(
        &mut self,
        j: usize,
        quaternion: Quaternion<T>,
        bias: impl FnOnce() -> [T; 3],
        outcome: Result<Status, Error>,
    ) {
        self.quaternions[j] = quaternion;
        if let Some(b) = self.biases.as_deref_mut() {
            b[j] = bias();
        }
        if let Some(o) = self.outcomes.as_deref_mut() {
            o[j] = outcome;
        }
    }
}
