//! The online gyroscope calibration (`AhrsConfig::gyro_online_calibration`) and the known one
//! (`AhrsConfig::gyro_calibration`) on synthetic motion with a known truth.
//!
//! The simulator integrates a body rate exactly (f64, 200 Hz) and produces an ideal IMU whose
//! gyroscope reads `(I + S) ω` (`S` the scale factors) and whose accelerometer reads the
//! specific force `Rᵀ (a_n − g_n)`. The motion tumbles about every body axis, back and forth at
//! incommensurate frequencies (so that a scale error and a bias error drift differently).

// 3 × 3 matrices indexed by row and column together
#![allow(clippy::needless_range_loop)]

use crate::support::quaternion::{exponential, multiply, rotate_inverse};
use attitude::ahrs::gyro_calibration::GyroCalibrationState;
use attitude::ahrs::mag_calibration::Calibration;
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::scalar::{I16F48, I8F24};
use attitude::Real;

const G: f64 = 9.81;
const RATE: f64 = 200.0;

/// One synthetic sample: (gyroscope, accelerometer) readings.
type Reading = ([f64; 3], [f64; 3]);

/// `seconds` of motion (`moving`) or rest, the gyroscope distorted by `I + s`, an extra
/// specific force `extra(t)` (NED, m/s²) added to the accelerometer.
fn simulate(
    seconds: f64,
    moving: bool,
    s: [[f64; 3]; 3],
    extra: impl Fn(f64) -> [f64; 3],
) -> Vec<Reading> {
    let dt = 1.0 / RATE;
    let mut q = [1.0, 0.0, 0.0, 0.0];
    let mut out = Vec::new();
    let n = (seconds * RATE) as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        // a tumble about every body axis, back and forth at incommensurate frequencies
        let w_b = if moving {
            [
                2.5 * (0.7 * t).sin(),
                2.5 * (0.53 * t + 1.0).sin(),
                2.5 * (0.37 * t + 2.0).sin(),
            ]
        } else {
            [0.0; 3]
        };
        let e = extra(t);
        let f_b = rotate_inverse(q, [e[0], e[1], e[2] - G]);
        let mut g = [0.0; 3];
        for i in 0..3 {
            g[i] = w_b[i] + s[i][0] * w_b[0] + s[i][1] * w_b[1] + s[i][2] * w_b[2];
        }
        out.push((g, f_b));
        q = multiply(q, exponential(w_b, dt));
    }
    out
}

fn run<T: Real>(config: &AhrsConfig, data: &[Reading]) -> Ahrs<T> {
    let mut f = Ahrs::<T>::new(config).unwrap();
    let dt = T::from_f64(1.0 / RATE);
    // fixed point carries the accelerometer in g
    let unit = if T::INVALID_PROPAGATES { 1.0 } else { 1.0 / G };
    for (g, a) in data {
        let g = g.map(T::from_f64);
        let a = a.map(|x| T::from_f64(x * unit));
        f.update(g, a, None, dt).unwrap();
    }
    f
}

fn online() -> AhrsConfig {
    let mut c = AhrsConfig::default();
    c.gyro_online_calibration = true;
    c
}

/// `(1 %, −1.5 %, 2 %)` scale factors.
const S: [[f64; 3]; 3] = [[0.01, 0.0, 0.0], [0.0, -0.015, 0.0], [0.0, 0.0, 0.02]];

/// At rest, and at rest under a horizontal acceleration (a 2 m/s² shake), nothing is learnt:
/// the regressor is exactly zero without rotation, so the estimate stays exactly at the prior.
#[test]
fn does_not_move_at_rest_or_under_accelerations() {
    for shake in [0.0, 2.0] {
        let data = simulate(120.0, false, S, |t| {
            [shake * (7.0 * t).sin(), shake * (5.0 * t).cos(), 0.0]
        });
        let f = run::<f32>(&online(), &data);
        let est = f.gyro_calibration();
        assert_eq!(est.estimate, [[0.0; 3]; 3], "shake {shake}");
        assert_eq!(est.applied, [[false; 3]; 3]);
        let fixed = run::<I8F24>(&online(), &data);
        let est = fixed.gyro_calibration();
        assert!(est.estimate.iter().flatten().all(|x| x.to_f64() == 0.0));
    }
}

/// A known calibration `A = (I + S)⁻¹` (rad/s) makes the distorted gyroscope as good as an
/// ideal one: the orientation after the motion equals the undistorted run's within 0.01°
/// (f64; the inverse is exact to 1e-12).
#[test]
fn known_calibration_undoes_the_distortion() {
    let inverse = invert(&add_identity(&S));
    let mut config = AhrsConfig::default();
    config.gyro_calibration = Some(Calibration {
        a: inverse,
        b: [0.0; 3],
    });
    let distorted = simulate(60.0, true, S, |_| [0.0; 3]);
    let clean = simulate(60.0, true, [[0.0; 3]; 3], |_| [0.0; 3]);
    let a = run::<f64>(&config, &distorted).quaternion();
    let b = run::<f64>(&AhrsConfig::default(), &clean).quaternion();
    let dot = (a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z)
        .abs()
        .min(1.0);
    let angle = 2.0 * dot.acos().to_degrees();
    assert!(angle < 0.01, "{angle}°");
    // and without it the distortion matters
    let c = run::<f64>(&AhrsConfig::default(), &distorted).quaternion();
    let dot = (c.w * b.w + c.x * b.x + c.y * b.y + c.z * b.z)
        .abs()
        .min(1.0);
    assert!(2.0 * dot.acos().to_degrees() > 0.1);
}

/// A saved state restores the estimate; invalid states are refused and leave it unchanged.
#[test]
fn state_round_trip_and_invalid_state() {
    let data = simulate(100.0, true, S, |_| [0.0; 3]);
    let f = run::<f32>(&online(), &data);
    let saved = f.gyro_calibration_state();
    let mut g = Ahrs::<f32>::new(&online()).unwrap();
    g.set_gyro_calibration(&saved).unwrap();
    assert_eq!(g.gyro_calibration_state(), saved);
    assert_eq!(g.gyro_calibration().estimate, f.gyro_calibration().estimate);
    let mut bad = saved;
    bad.parameters[4] = f32::NAN;
    assert!(g.set_gyro_calibration(&bad).is_err());
    let mut negative: GyroCalibrationState<f32> = saved;
    negative.variances[0] = -1.0;
    assert!(g.set_gyro_calibration(&negative).is_err());
    assert_eq!(g.gyro_calibration_state(), saved);
}

fn add_identity(s: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = *s;
    for (i, row) in m.iter_mut().enumerate() {
        row[i] += 1.0;
    }
    m
}

fn invert(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c = |i: usize, j: usize| {
        let (a, b) = ((i + 1) % 3, (i + 2) % 3);
        let (x, y) = ((j + 1) % 3, (j + 2) % 3);
        m[a][x] * m[b][y] - m[a][y] * m[b][x]
    };
    let det: f64 = (0..3).map(|j| m[0][j] * c(0, j)).sum();
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = c(j, i) / det;
        }
    }
    out
}

/// Converges on motion that observes every scale factor: each within 0.2 % (the bound)
/// of `S (I + S)⁻¹` after 300 s, in every scalar type. (f64 reaches 0.03 %: the rest of the bound is
/// the regression's second-order model error on a drift up to 0.3 rad per segment, and
/// I8F24's resolution of the regressor.)
#[test]
fn converges_to_the_scale_factors() {
    let data = simulate(300.0, true, S, |_| [0.0; 3]);
    let check = |name: &str, est: [[f64; 3]; 3]| {
        for i in 0..3 {
            let truth = S[i][i] / (1.0 + S[i][i]);
            assert!(
                (est[i][i] - truth).abs() < 0.002,
                "{name}: E[{i}][{i}] = {:.5}, truth {truth:.5}; {est:?}",
                est[i][i]
            );
        }
    };
    let f = run::<f32>(&online(), &data).gyro_calibration();
    check("f32", f.estimate.map(|r| r.map(f64::from)));
    let x = run::<I8F24>(&online(), &data).gyro_calibration();
    check("I8F24", x.estimate.map(|r| r.map(|v| v.to_f64())));
    let d = run::<f64>(&online(), &data).gyro_calibration();
    check("f64", d.estimate);
    let w = run::<I16F48>(&online(), &data).gyro_calibration();
    check("I16F48", w.estimate.map(|r| r.map(|v| v.to_f64())));
}

/// With ±0.3 % misalignment besides the scale factors, every entry of `E = S (I + S)⁻¹` within
/// 0.2 % after 300 s (f32).
#[test]
fn converges_with_misalignment() {
    let s = [
        [0.01, 0.003, -0.003],
        [-0.003, -0.015, 0.003],
        [0.003, -0.003, 0.02],
    ];
    let inverse = invert(&add_identity(&s));
    let data = simulate(300.0, true, s, |_| [0.0; 3]);
    let est = run::<f32>(&online(), &data).gyro_calibration();
    for i in 0..3 {
        for j in 0..3 {
            // E = I − (I + S)⁻¹
            let truth = if i == j { 1.0 } else { 0.0 } - inverse[i][j];
            let got = f64::from(est.estimate[i][j]);
            assert!(
                (got - truth).abs() < 0.002,
                "E[{i}][{j}] = {got:.5}, truth {truth:.5}; {:?}",
                est.estimate
            );
        }
    }
}
