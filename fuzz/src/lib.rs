//! Helpers shared by the fuzz targets: numbers that are usually physical but sometimes any bit
//! pattern, metrics evaluated in `f64` on stored values, and per-type bounds.

use arbitrary::Arbitrary;
use attitude::so3::Matrix3;
use attitude::Real;

/// A number: mostly in a physical range (so the properties that need one are exercised), and
/// sometimes an arbitrary `f64` bit pattern (NaN, ±∞, subnormals, huge).
#[derive(Arbitrary, Clone, Copy, Debug)]
pub enum Num {
    /// `x / 1000` (±32.8).
    Milli(i16),
    /// `x / 2^15` (±1).
    Unit(i16),
    /// Any bit pattern.
    Raw(f64),
}

impl Num {
    /// The value as `f64`.
    pub fn get(self) -> f64 {
        match self {
            Num::Milli(x) => x as f64 / 1000.0,
            Num::Unit(x) => x as f64 / 32768.0,
            Num::Raw(x) => x,
        }
    }
}

/// A time step: mostly 0 … 0.65 s, sometimes anything (0, negative, NaN, huge).
#[derive(Arbitrary, Clone, Copy, Debug)]
pub enum Dt {
    /// `x / 10⁵` s.
    Typical(u16),
    /// Any bit pattern.
    Raw(f64),
}

impl Dt {
    /// The value as `f64`.
    pub fn get(self) -> f64 {
        match self {
            Dt::Typical(x) => x as f64 / 1e5,
            Dt::Raw(x) => x,
        }
    }
}

/// One IMU sample of arbitrary values, for the estimator targets: gyroscope, accelerometer,
/// optional magnetometer (a 6D update when absent) and time step.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct ImuSample {
    /// Gyroscope (rad/s).
    pub gyr: [Num; 3],
    /// Accelerometer (the target picks the unit).
    pub acc: [Num; 3],
    /// Magnetometer, if this is a 9D sample.
    pub mag: Option<[Num; 3]>,
    /// Time step since the previous sample.
    pub dt: Dt,
}

/// The matrix as `f64`.
pub fn mf<T: Real>(m: &Matrix3<T>) -> Matrix3<f64> {
    m.map(|e| e.to_f64())
}

/// `‖MᵀM − I‖_F` in `f64`.
pub fn orth(m: &Matrix3<f64>) -> f64 {
    (m.transpose() * m - Matrix3::identity())
        .iter()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt()
}

/// `det M` in `f64`.
pub fn det(m: &Matrix3<f64>) -> f64 {
    attitude::so3::determinant(m)
}

/// Bitwise equality of two matrices (NaN-safe).
pub fn same<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_f64().to_bits() == y.to_f64().to_bits())
}

/// Runs `$body` with the type alias `$t` set to the scalar type chosen by `$sel` (7 types).
#[macro_export]
macro_rules! with_type {
    ($sel:expr, $t:ident => $body:expr) => {
        match $sel % 7 {
            0 => {
                type $t = f64;
                $body
            }
            1 => {
                type $t = f32;
                $body
            }
            2 => {
                type $t = attitude::scalar::I8F24;
                $body
            }
            3 => {
                type $t = attitude::scalar::I16F16;
                $body
            }
            4 => {
                type $t = attitude::scalar::I4F28;
                $body
            }
            5 => {
                type $t = attitude::scalar::I16F48;
                $body
            }
            _ => {
                type $t = attitude::scalar::I32F32;
                $body
            }
        }
    };
}
