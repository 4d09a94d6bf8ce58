//! The board's configuration: loop rate, sensor calibration, mounting. Replace the defaults with
//! the values measured for your board (the library's calibration module estimates `ACC_CAL` and
//! `MAG_CAL` from a tumble recording, and the misalignment solver `R_mis`).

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

/// `A (raw − b)`.
pub fn calibrate(c: &Affine, raw: [f32; 3]) -> [f32; 3] {
    let v = mat(&c.a) * Vector3::new(raw[0] - c.b[0], raw[1] - c.b[1], raw[2] - c.b[2]);
    [v.x, v.y, v.z]
}

/// The magnetometer in the accelerometer's axes, `R_misᵀ m` (row-major [`MISALIGNMENT`]).
pub fn align_magnetometer(m: [f32; 3]) -> [f32; 3] {
    let v = mat(&MISALIGNMENT).transpose() * Vector3::new(m[0], m[1], m[2]);
    [v.x, v.y, v.z]
}
