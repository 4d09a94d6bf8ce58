//! Every call the tools make into the library's estimators, [`Ahrs`] and
//! [`ComplementaryFilter`], is in this module: the rest of the crate sees one [`Estimator`] with
//! one `update` and the outputs in f64, so a change of the estimators' API is a change here only.

use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::so3::{Euler, Matrix3, Vector3};
use attitude::{Error, Real};

/// One of the library's estimators, in the scalar type `T`.
pub enum Estimator<T: Real> {
    /// [`Ahrs`] with [`AhrsConfig::default()`].
    Ahrs(Box<Ahrs<T>>),
    /// The complementary filter with the exponential integrator.
    Complementary(Box<ComplementaryFilter<T, Exponential>>),
}

/// The value the default `Ahrs` takes for the accelerometer at rest (m/s²): what a unit
/// specific-force direction is scaled by to read as an accelerometer.
pub fn ahrs_gravity() -> f64 {
    AhrsConfig::default().gravity
}

impl<T: Real> Estimator<T> {
    /// [`Ahrs`] with [`AhrsConfig::default()`].
    ///
    /// # Errors
    /// The configuration's error (the default is valid in every supported type).
    pub fn ahrs() -> Result<Self, Error> {
        Ok(Estimator::Ahrs(Box::new(
            Ahrs::new(&AhrsConfig::default())?,
        )))
    }

    /// The complementary filter with `config`.
    ///
    /// # Errors
    /// The configuration's error.
    pub fn complementary(config: Config<T>) -> Result<Self, Error> {
        Ok(Estimator::Complementary(Box::new(
            ComplementaryFilter::new(config)?,
        )))
    }

    /// One update with a gyroscope reading (rad/s), an accelerometer reading, an optional
    /// magnetometer reading (`None`: 6D) and the time step `dt` (s). `max_dt` (s) is the longest
    /// accepted step for `Ahrs`, which has no such limit of its own (the complementary filter
    /// applies its configuration's).
    ///
    /// # Errors
    /// The estimator's error; its state is then unchanged.
    pub fn update(
        &mut self,
        gyro: Vector3<T>,
        acc: Vector3<T>,
        mag: Option<Vector3<T>>,
        dt: T,
        max_dt: f64,
    ) -> Result<(), Error> {
        match self {
            Estimator::Complementary(f) => f.update(gyro, acc, mag, dt).map(|_| ()),
            Estimator::Ahrs(f) => {
                if dt.to_f64() > max_dt {
                    return Err(Error::InvalidTimeStep);
                }
                let array = |x: Vector3<T>| [x[0], x[1], x[2]];
                match mag {
                    Some(m) => f.update(array(gyro), array(acc), array(m), dt),
                    None => f.update_6d(array(gyro), array(acc), dt),
                }
                .map(|_| ())
            }
        }
    }

    /// The attitude quaternion `[w, x, y, z]`, body → NED, `w ≥ 0`.
    pub fn quaternion(&self) -> [f64; 4] {
        match self {
            Estimator::Complementary(f) => f.quaternion().to_array().map(|c| c.to_f64()),
            Estimator::Ahrs(f) => f.quaternion().to_array().map(|c| c.to_f64()),
        }
    }

    /// The DCM `R = C_b←n`.
    pub fn dcm(&self) -> Matrix3<f64> {
        match self {
            Estimator::Complementary(f) => f.dcm().map(|x| x.to_f64()),
            Estimator::Ahrs(f) => f.dcm().map(|x| x.to_f64()),
        }
    }

    /// Yaw, pitch and roll in degrees (NaN where the attitude has none).
    pub fn euler_degrees(&self) -> [f64; 3] {
        match self {
            Estimator::Complementary(f) => f.euler().to_degrees_f64(),
            Estimator::Ahrs(f) => Euler::from_dcm(&f.dcm())
                .map(|e| e.to_degrees_f64())
                .unwrap_or([f64::NAN; 3]),
        }
    }

    /// The gyroscope bias estimate (rad/s).
    pub fn bias(&self) -> [f64; 3] {
        match self {
            Estimator::Complementary(f) => {
                let b = f.bias();
                [b.x.to_f64(), b.y.to_f64(), b.z.to_f64()]
            }
            Estimator::Ahrs(f) => f.bias().map(|x| x.to_f64()),
        }
    }
}
