//! Loading the course reference files copied into `tests/data/` (see `tests/data/README.md`).
#![allow(dead_code)]

use attitude::so3::{Euler, Matrix3, Vector3};
use attitude::Real;
use std::path::PathBuf;

/// A CSV file with a header, all fields numbers.
pub struct Table {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn load(name: &str) -> Table {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/course")
            .join(name);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        let mut lines = text.lines();
        let names = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|f| f.parse::<f64>().unwrap()).collect())
            .collect();
        Table { names, rows }
    }
    pub fn col(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
    pub fn get(&self, row: usize, name: &str) -> f64 {
        self.rows[row][self.col(name)]
    }
    pub fn v3(&self, row: usize, names: [&str; 3]) -> [f64; 3] {
        names.map(|n| self.get(row, n))
    }
}

/// One sample of `C_trajectory_noise*.csv` in f64, gyro converted to rad/s as the course does.
#[derive(Clone, Copy, Debug)]
pub struct CourseSample {
    pub gyro: [f64; 3],
    pub acc: [f64; 3],
    pub mag: [f64; 3],
    /// True yaw, pitch, roll (deg).
    pub truth_deg: [f64; 3],
}

pub fn course_trajectory(name: &str) -> Vec<CourseSample> {
    let t = Table::load(name);
    (0..t.rows.len())
        .map(|i| CourseSample {
            gyro: t
                .v3(i, ["gyro_x_counts", "gyro_y_counts", "gyro_z_counts"])
                .map(|c| c / 131.068 * std::f64::consts::PI / 180.0),
            acc: t.v3(i, ["acc_x", "acc_y", "acc_z"]),
            mag: t.v3(i, ["mag_x", "mag_y", "mag_z"]),
            truth_deg: t.v3(i, ["yaw_deg", "pitch_deg", "roll_deg"]),
        })
        .collect()
}

pub fn vec3<T: Real>(v: [f64; 3]) -> Vector3<T> {
    Vector3::new(T::from_f64(v[0]), T::from_f64(v[1]), T::from_f64(v[2]))
}

/// `wrap(d) = mod(d + 180, 360) − 180` in degrees.
pub fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// The true DCM of a trajectory row, from its Euler angles (f64).
pub fn truth_dcm(s: &CourseSample) -> Matrix3<f64> {
    let r = s.truth_deg.map(f64::to_radians);
    Euler::new(r[0], r[1], r[2]).to_dcm()
}

/// Mean and sample standard deviation (N − 1).
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

pub const HE_NT: [f64; 3] = [22770.0, 5329.0, 41510.2];
pub const DT: f64 = 0.02;
