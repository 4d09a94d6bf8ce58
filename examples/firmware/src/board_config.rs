//! The board's configuration: loop rate, sensor calibration, mounting. Replace the defaults with
//! the values measured for your board (`attitude calibrate ellipsoid` estimates `ACC_CAL` and
//! `MAG_CAL` from a tumble recording, `attitude calibrate misalignment` `R_mis`). Whatever
//! `MAG_CAL` holds, the board also runs the estimator's online magnetometer calibration, which
//! learns the remaining hard and soft iron while the board turns.

use attitude::ahrs::mag_calibration::Calibration;
use attitude::so3::{Matrix3, Vector3};

/// Filter rate (Hz): the loop waits on a hardware timer, so `Δt = 1 / LOOP_HZ` exactly.
pub const LOOP_HZ: u32 = 50;

/// An affine sensor calibration `x = A (raw − b)` (ellipsoid fit: `A` maps the ellipsoid to the
/// unit sphere up to scale, `b` is the offset; units of the raw reading).
pub struct Affine {
    /// `A`, row-major.
    pub a: [[f32; 3]; 3],
    /// `b`.
    pub b: [f32; 3],
}

/// Accelerometer calibration (identity: the BNO055's factory trim only).
pub const ACC_CAL: Affine = Affine {
    a: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    b: [0.0, 0.0, 0.0],
};

/// Magnetometer calibration, hard and soft iron (identity: uncalibrated).
pub const MAG_CAL: Affine = Affine {
    a: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    b: [0.0, 0.0, 0.0],
};

/// Gyro bias removed before the filter (rad/s, sensor axes); the filter also estimates it.
pub const GYRO_BIAS: [f32; 3] = [0.0, 0.0, 0.0];

/// Accelerometer → magnetometer misalignment `R_mis` (`m_meas = R_mis m_aligned`), row-major;
/// each magnetometer sample is corrected by `R_misᵀ` ([`align_magnetometer`]).
pub const MISALIGNMENT: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Sensor → body (FRD) rotation, row-major (`AhrsConfig::mounting`). The BNO055's default axis map has z out of the top
/// face of the chip: for a board mounted flat, chip up, with the sensor's x along the nose, FRD is
/// a half turn about x (y and z change sign).
pub const BODY_FROM_SENSOR: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];

fn mat(m: &[[f32; 3]; 3]) -> Matrix3<f32> {
    Matrix3::new(
        m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
    )
}

/// `c` as the estimator's known calibration `x̂ = A' x + B'`: `A (x − b)` followed by `Mᵀ`
/// (`M` = `R_mis` for the magnetometer, `I` for the accelerometer), `A' = Mᵀ A`,
/// `B' = −Mᵀ A b`.
pub fn known_calibration(c: &Affine, m: &[[f32; 3]; 3]) -> Calibration<f64> {
    let a = mat(m).transpose() * mat(&c.a);
    let b = -(a * Vector3::new(c.b[0], c.b[1], c.b[2]));
    Calibration {
        a: core::array::from_fn(|i| core::array::from_fn(|j| f64::from(a[(i, j)]))),
        b: [f64::from(b.x), f64::from(b.y), f64::from(b.z)],
    }
}

/// The identity rotation (an accelerometer has no misalignment against itself).
pub const IDENTITY: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
