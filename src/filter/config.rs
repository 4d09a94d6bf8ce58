//! Configuration of the [`ComplementaryFilter`](super::ComplementaryFilter).

use crate::integrate::RenormPolicy;
use crate::so3::{Matrix3, Vector3};
use crate::wahba::Anchor;
use crate::Real;

/// Gains, reference vectors, sensor alignment and initial state of the complementary filter.
///
/// All fields are public; [`Config::default`] is for a real IMU (specific-force accelerometer,
/// heading relative to magnetic north, dip taken from the data), [`Config::course`] reproduces
/// the UCSC ECE 167 lab exactly. The filter checks the configuration when it is built
/// ([`ComplementaryFilter::new`](super::ComplementaryFilter::new)).
///
/// Reference vectors are directions in NED (any length, normalised by the filter). The
/// accelerometer reference must have the **same sign convention as the measurement**: a real
/// accelerometer measures specific force, which at rest is *up* (`[0, 0, −1]` in NED; a level
/// FRD body reads `[0, 0, −g]`), while the course's simulated "accelerometer" is the gravity
/// direction `[0, 0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config<T> {
    /// Proportional gain of the accelerometer feedback `Kp_a` (1/s), ≥ 0.
    pub kp_acc: T,
    /// Integral (bias) gain of the accelerometer feedback `Ki_a` (1/s²), ≥ 0.
    pub ki_acc: T,
    /// Proportional gain of the magnetometer feedback `Kp_m` (1/s), ≥ 0.
    pub kp_mag: T,
    /// Integral (bias) gain of the magnetometer feedback `Ki_m` (1/s²), ≥ 0.
    pub ki_mag: T,
    /// What the accelerometer reads in NED when the body is at rest (direction only).
    pub acc_reference: Vector3<T>,
    /// The magnetic field direction in NED. With [`Config::estimate_dip`] only its horizontal
    /// direction (the declination) is used; the dip is measured from the first sample.
    pub mag_reference: Vector3<T>,
    /// Accelerometer → magnetometer misalignment `R_mis` (`m_meas = R_mis m_aligned`): each
    /// magnetometer sample is corrected by `R_misᵀ` before use. Identity when aligned.
    pub misalignment: Matrix3<T>,
    /// Initial DCM `R0` (NED → body).
    pub initial_dcm: Matrix3<T>,
    /// Initial gyro-bias estimate `b0` (rad/s).
    pub initial_bias: Vector3<T>,
    /// Replace `R0` by TRIAD on the first valid sample (with a magnetometer sample; without one,
    /// the tilt is taken from the accelerometer and the heading kept from `R0`).
    pub triad_init: bool,
    /// Which sensor the TRIAD initialisation matches exactly ([`Anchor::First`] = accelerometer).
    pub triad_anchor: Anchor,
    /// Take the magnetic dip from the first valid magnetometer sample: the magnetometer reference
    /// becomes the direction at the measured angle `acos(â·m̂)` from the accelerometer reference,
    /// in the vertical plane of `mag_reference`.
    pub estimate_dip: bool,
    /// Largest accepted time step (s): a longer gap is rejected, not integrated.
    pub max_dt: T,
    /// Renormalisation of `R` after the update ([`RenormPolicy::never`] in the course).
    pub renorm: RenormPolicy,
}

impl<T: Real> Config<T> {
    /// The course lab's filter (UCSC ECE 167 Lab 4, `IntegrateClosedLoop`): `Kp = 10`, `Ki = 1`
    /// for both sensors, `Ge = [0, 0, 1]` (the course's "accelerometer" is the gravity
    /// *direction*, not specific force), `He = [22770, 5329, 41510.2]` nT normalised, `R0 = I`,
    /// `b0 = 0`, no TRIAD initialisation, no dip estimate, no renormalisation. Use it with the
    /// [`Exponential`](crate::integrate::Exponential) integrator
    /// ([`ComplementaryFilter::course`](super::ComplementaryFilter::course)).
    pub fn course() -> Self {
        let he = [22770.0, 5329.0, 41510.2];
        let n = libm::sqrt(he[0] * he[0] + he[1] * he[1] + he[2] * he[2]);
        let v =
            |x: f64, y: f64, z: f64| Vector3::new(T::from_f64(x), T::from_f64(y), T::from_f64(z));
        Config {
            kp_acc: T::from_i32(10),
            ki_acc: T::one(),
            kp_mag: T::from_i32(10),
            ki_mag: T::one(),
            acc_reference: v(0.0, 0.0, 1.0),
            mag_reference: v(he[0] / n, he[1] / n, he[2] / n),
            misalignment: Matrix3::identity(),
            initial_dcm: Matrix3::identity(),
            initial_bias: Vector3::zeros(),
            triad_init: false,
            triad_anchor: Anchor::Second,
            estimate_dip: false,
            max_dt: T::one(),
            renorm: RenormPolicy::never(),
        }
    }

    /// The same configuration without the magnetometer's influence (`Kp_m = Ki_m = 0`).
    pub fn without_mag(mut self) -> Self {
        self.kp_mag = T::zero();
        self.ki_mag = T::zero();
        self
    }

    /// The same configuration without the accelerometer's influence (`Kp_a = Ki_a = 0`).
    pub fn without_acc(mut self) -> Self {
        self.kp_acc = T::zero();
        self.ki_acc = T::zero();
        self
    }

    /// The same configuration without bias estimation (`Ki_a = Ki_m = 0`).
    pub fn without_bias_estimation(mut self) -> Self {
        self.ki_acc = T::zero();
        self.ki_mag = T::zero();
        self
    }
}

impl<T: Real> Default for Config<T> {
    /// For a real IMU: accelerometer reference `[0, 0, −1]` (specific force at rest points up in
    /// NED), magnetometer reference magnetic north `[1, 0, 0]` with the dip estimated from the
    /// first sample (heading relative to magnetic north), `Kp_a = Kp_m = 1`, `Ki_a = Ki_m = 0.01`
    /// (rates of hundreds of Hz; not tuned on any benchmark), TRIAD initialisation anchored on the
    /// accelerometer, Premerlani–Bizard renormalisation every 8 updates, gaps over 1 s rejected.
    fn default() -> Self {
        let v =
            |x: i32, y: i32, z: i32| Vector3::new(T::from_i32(x), T::from_i32(y), T::from_i32(z));
        Config {
            kp_acc: T::one(),
            ki_acc: T::from_f64(0.01),
            kp_mag: T::one(),
            ki_mag: T::from_f64(0.01),
            acc_reference: v(0, 0, -1),
            mag_reference: v(1, 0, 0),
            misalignment: Matrix3::identity(),
            initial_dcm: Matrix3::identity(),
            initial_bias: Vector3::zeros(),
            triad_init: true,
            triad_anchor: Anchor::First,
            estimate_dip: true,
            max_dt: T::one(),
            renorm: RenormPolicy::every(8, crate::integrate::RenormMethod::PremerlaniBizard),
        }
    }
}
