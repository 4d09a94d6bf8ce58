//! Every call the tools make into the library's estimators goes through [`Estimator`], a thin
//! owner of [`Ahrs`] or the [`ComplementaryFilter`], with the outputs in f64 and readings in
//! their own units converted by the estimator itself ([`attitude::Estimator::sample_from_f64`]).
//! It holds the two in an enum, not as a `dyn attitude::Estimator`: a trait object's vtable
//! would compile every method of the trait for every scalar type, the batch updates that the
//! tools never call among them.

use attitude::ahrs::mag_calibration::MagCalibrationEstimate;
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::so3::{Matrix3, Vector3};
use attitude::{Error, Estimator as Trait, Real, Status};

/// The online gyroscope calibration's estimate in f64 (see
/// [`attitude::ahrs::gyro_calibration::GyroCalibrationEstimate`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GyroCalibration {
    /// The correction `A = I − E` applied to the rate.
    pub correction: [[f64; 3]; 3],
    /// `E` (fractions), determined or not.
    pub estimate: [[f64; 3]; 3],
    /// Standard deviations of `E`'s entries.
    pub sigma: [[f64; 3]; 3],
    /// The entries applied.
    pub applied: [[bool; 3]; 3],
}

impl std::fmt::Display for GyroCalibration {
    /// `gyroscope calibration (percent, ± sigma, * applied): [[..], [..], [..]]`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "gyroscope calibration E [%] (± sigma, * applied): [")?;
        for i in 0..3 {
            write!(f, "{}[", if i > 0 { ", " } else { "" })?;
            for j in 0..3 {
                write!(
                    f,
                    "{}{:+.3}±{:.3}{}",
                    if j > 0 { ", " } else { "" },
                    100.0 * self.estimate[i][j],
                    100.0 * self.sigma[i][j],
                    if self.applied[i][j] { "*" } else { "" }
                )?;
            }
            write!(f, "]")?;
        }
        write!(f, "]")
    }
}

/// The online magnetometer calibration's estimate in f64 (the library's
/// [`MagCalibrationEstimate`]), as the replay prints it and saves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagCalibration(pub MagCalibrationEstimate<f64>);

impl MagCalibration {
    /// The JSON `attitude replay --save-mag-cal` writes: `a` and `b` of `x̂ = A x + B` (what
    /// `--mag-cal FILE.json` loads), the hard iron, its standard deviation and the flags.
    pub fn json(&self) -> serde_json::Value {
        let e = &self.0;
        serde_json::json!({
            "a": e.calibration.a,
            "b": e.calibration.b,
            "hard_iron": e.hard_iron,
            "hard_iron_sigma": e.hard_iron_sigma,
            "determined": e.determined,
            "applied": e.applied,
        })
    }
}

impl std::fmt::Display for MagCalibration {
    /// `magnetometer calibration (online, applied): hard iron [..] ± [..]; A [[..]], B [..]`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let e = &self.0;
        let v = |v: &[f64; 3], p: usize| {
            let c: Vec<String> = v.iter().map(|x| format!("{x:.p$}")).collect();
            format!("[{}]", c.join(", "))
        };
        let state = match (e.applied, e.determined) {
            (true, _) => "applied",
            (false, true) => "determined, not applied",
            (false, false) => "not determined",
        };
        let rows: Vec<String> = e.calibration.a.iter().map(|r| v(r, 5)).collect();
        write!(
            f,
            "magnetometer calibration (online, {state}): hard iron {} ± {}; x^ = A x + B, A [{}], B {}",
            v(&e.hard_iron, 4),
            v(&e.hard_iron_sigma, 4),
            rows.join(", "),
            v(&e.calibration.b, 4)
        )
    }
}

/// One of the library's estimators, in the scalar type `T`.
pub struct Estimator<T: Real>(Inner<T>);

/// The estimators [`Estimator`] can own (boxed: `Ahrs`'s state is large).
enum Inner<T: Real> {
    Ahrs(Box<Ahrs<T>>),
    Complementary(Box<ComplementaryFilter<T, Exponential>>),
}

/// `$body` with `$estimator` bound to a reference to the estimator `$inner` holds (`&` or
/// `&mut`, as `$inner` is); the body calls the trait's methods by their full path, as a trait
/// object would (the estimators have inherent methods of the same names).
macro_rules! with_estimator {
    (&mut $inner:expr, $estimator:ident => $body:expr) => {
        match &mut $inner {
            Inner::Ahrs(boxed) => {
                let $estimator = &mut **boxed;
                $body
            }
            Inner::Complementary(boxed) => {
                let $estimator = &mut **boxed;
                $body
            }
        }
    };
    (&$inner:expr, $estimator:ident => $body:expr) => {
        match &$inner {
            Inner::Ahrs(boxed) => {
                let $estimator = &**boxed;
                $body
            }
            Inner::Complementary(boxed) => {
                let $estimator = &**boxed;
                $body
            }
        }
    };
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
        Self::ahrs_with_max_dt(AhrsConfig::default().max_dt)
    }

    /// [`Ahrs`] with [`AhrsConfig::default()`] and the gap limit `max_dt` (s).
    ///
    /// # Errors
    /// The configuration's error (a `max_dt` that is not positive and finite, or that the type
    /// cannot represent).
    pub fn ahrs_with_max_dt(max_dt: f64) -> Result<Self, Error> {
        let mut config = AhrsConfig::default();
        config.max_dt = max_dt;
        Self::ahrs_with_config(&config)
    }

    /// [`Ahrs`] with `config`.
    ///
    /// # Errors
    /// The configuration's error.
    pub fn ahrs_with_config(config: &AhrsConfig) -> Result<Self, Error> {
        Ok(Estimator(Inner::Ahrs(Box::new(Ahrs::<T>::new(config)?))))
    }

    /// The complementary filter with `config`.
    ///
    /// # Errors
    /// The configuration's error.
    pub fn complementary(config: Config<T>) -> Result<Self, Error> {
        Ok(Estimator(Inner::Complementary(Box::new(
            ComplementaryFilter::<T, Exponential>::new(config)?,
        ))))
    }

    /// One update from readings in their own units: gyroscope (rad/s), accelerometer (m/s² for
    /// `Ahrs`), optional magnetometer (`None`: 6D) and the time step `dt` (s). A reading out of
    /// the scalar type's range counts as absent for this sample ([`Status`] says so).
    ///
    /// # Errors
    /// The estimator's error; its state is then unchanged.
    pub fn update(
        &mut self,
        gyro: [f64; 3],
        acc: [f64; 3],
        mag: Option<[f64; 3]>,
        dt: f64,
    ) -> Result<Status, Error> {
        with_estimator!(&mut self.0, e => {
            let sample = Trait::sample_from_f64(e, gyro, acc, mag, dt);
            Trait::update_sample(e, &sample)
        })
    }

    /// One update with readings already in `T` (the course trajectory's exact values).
    ///
    /// # Errors
    /// The estimator's error; its state is then unchanged.
    pub fn update_exact(
        &mut self,
        gyro: Vector3<T>,
        acc: Vector3<T>,
        mag: Option<Vector3<T>>,
        dt: T,
    ) -> Result<Status, Error> {
        let array = |x: Vector3<T>| [x[0], x[1], x[2]];
        with_estimator!(&mut self.0, e => Trait::update(e, array(gyro), array(acc), mag.map(array), dt))
    }

    /// The attitude quaternion `[w, x, y, z]`, body → NED, `w ≥ 0`.
    pub fn quaternion(&self) -> [f64; 4] {
        with_estimator!(&self.0, e => Trait::quaternion(e))
            .to_array()
            .map(|c| c.to_f64())
    }

    /// The DCM `R = C_b←n`.
    pub fn dcm(&self) -> Matrix3<f64> {
        with_estimator!(&self.0, e => Trait::dcm(e)).map(|x| x.to_f64())
    }

    /// Yaw, pitch and roll in degrees.
    pub fn euler_degrees(&self) -> [f64; 3] {
        with_estimator!(&self.0, e => Trait::euler(e)).to_degrees_f64()
    }

    /// The online gyroscope calibration's estimate in f64 (`Ahrs` only): the correction matrix
    /// applied, the estimate of `E` and its standard deviations (fractions).
    pub fn gyro_calibration(&self) -> Option<GyroCalibration> {
        let e = with_estimator!(&self.0, e => Trait::gyro_calibration(e))?;
        let f = |m: [[T; 3]; 3]| m.map(|r| r.map(|x| x.to_f64()));
        Some(GyroCalibration {
            correction: f(e.correction),
            estimate: f(e.estimate),
            sigma: f(e.sigma),
            applied: e.applied,
        })
    }

    /// The online magnetometer calibration's estimate in f64 (`Ahrs` only).
    pub fn mag_calibration(&self) -> Option<MagCalibration> {
        match &self.0 {
            Inner::Ahrs(ahrs) => Some(MagCalibration(ahrs.mag_calibration().to_f64())),
            Inner::Complementary(_) => None,
        }
    }

    /// The gyroscope bias estimate (rad/s).
    pub fn bias(&self) -> [f64; 3] {
        with_estimator!(&self.0, e => Trait::bias(e)).map(|x| x.to_f64())
    }
}
