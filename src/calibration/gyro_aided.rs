//! Offline gyro-aided magnetometer calibration (hard and soft iron) of a recording with a
//! gyroscope: the online model of [`crate::ahrs::mag_calibration`] run over the whole recording.
//!
//! The gyroscope is integrated into a quasi-inertial frame `I` (`q ← q ⊗ exp(ω Δt/2)`, no
//! accelerometer needed): there the Earth's field is constant up to the gyroscope's drift, which
//! the model's field random walk absorbs. The readings are averaged in `I` over blocks of
//! `block` seconds, and every block enters [`MagCalibration::learn`] with the same gates as
//! online (excitation: at least 10° of turn between accepted blocks; disturbance; chi-square).
//! Returns the estimate `x̂ = A x + B` with the hard iron and its standard deviation.

use crate::ahrs::mag_calibration::{MagCalibration, MagCalibrationEstimate};
use crate::ahrs::quat::qmul;
use crate::{Error, Real};

/// One sample: gyroscope (rad/s, bias-free as far as known), magnetometer (any unit), `Δt` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroMagSample<T> {
    /// Gyroscope, rad/s, sensor frame.
    pub gyr: [T; 3],
    /// Magnetometer, sensor frame.
    pub mag: [T; 3],
    /// Time since the previous sample (s).
    pub dt: T,
}

fn rotate<T: Real>(q: &[T; 4], v: &[T; 3]) -> [T; 3] {
    let c = [q[0], -q[1], -q[2], -q[3]];
    let p = qmul(&qmul(q, &[T::zero(), v[0], v[1], v[2]]), &c);
    [p[1], p[2], p[3]]
}

/// The batch estimate over `samples` with blocks of `block` seconds (0.04 is the online
/// default). Errors: [`Error::InvalidTimeStep`] for an invalid `block` or `Δt`,
/// [`Error::NonFinite`] for invalid readings, [`Error::TooFewObservations`] when no block
/// was learnt from.
pub fn calibrate_gyro_aided<T: Real>(
    samples: &[GyroMagSample<T>],
    block: T,
) -> Result<MagCalibrationEstimate<T>, Error> {
    if !block.is_valid() || !(block > T::zero()) {
        return Err(Error::InvalidTimeStep);
    }
    let mut cal = MagCalibration::<T>::new();
    let mut q = [T::one(), T::zero(), T::zero(), T::zero()];
    let (mut sum, mut t, mut rate) = ([T::zero(); 3], T::zero(), [T::zero(); 3]);
    let mut learnt = 0usize;
    for s in samples {
        if !s.dt.is_valid() || !(s.dt > T::zero()) {
            return Err(Error::InvalidTimeStep);
        }
        if !T::all_valid(&s.gyr) || !T::all_valid(&s.mag) {
            return Err(Error::NonFinite);
        }
        let h = [
            s.gyr[0] * s.dt * T::HALF,
            s.gyr[1] * s.dt * T::HALF,
            s.gyr[2] * s.dt * T::HALF,
        ];
        let a = T::hypot3(h[0], h[1], h[2]);
        let dq = if a > T::zero() {
            let (sa, ca) = a.sin_cos();
            [ca, h[0] / a * sa, h[1] / a * sa, h[2] / a * sa]
        } else {
            [T::one(), T::zero(), T::zero(), T::zero()]
        };
        q = qmul(&q, &dq);
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        q = [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
        let m = rotate(&q, &s.mag);
        for i in 0..3 {
            sum[i] += m[i] * s.dt;
            rate[i] += s.gyr[i] * s.dt;
        }
        t += s.dt;
        if t + s.dt * T::HALF >= block {
            let inv = T::one() / t;
            let mean = [sum[0] * inv, sum[1] * inv, sum[2] * inv];
            let w = [rate[0] * inv, rate[1] * inv, rate[2] * inv];
            let q_mid = MagCalibration::mid_orientation(&q, &w, t);
            let (outcome, _) = cal.learn(&mean, &q_mid, t, false);
            if outcome == crate::ahrs::mag_calibration::BlockOutcome::Updated {
                learnt += 1;
            }
            sum = [T::zero(); 3];
            rate = [T::zero(); 3];
            t = T::zero();
        }
    }
    if learnt < 2 {
        return Err(Error::TooFewObservations);
    }
    Ok(cal.estimate())
}
