//! `Ahrs` with its default parameters on the three BROAD trials in `tests/data/broad`
//! (real IMU, optical ground truth), scored with the BROAD metric exactly as the peers were.
//!
//! Bounds: the VQF figures of `tests/data/broad/peer_results.json` (vqf 2.1.2, defaults), on
//! every metric of every trial (the target). Cross-type tolerances from the issue: f64
//! within 0.01° of f32, I8F24 within 0.05° of f32, on every metric (the measured differences are
//! below 0.002°: the filters differ only by rounding).

use crate::support::budget::{budget, Budget};
use crate::support::recording::Broad;
use attitude::ahrs::{enu_from_ned, Ahrs, AhrsConfig};
use attitude::broad::BroadAccumulator;
use attitude::scalar::I8F24;
use attitude::{Estimator, Real};

/// `[9D total, 9D heading, 9D inclination, 6D inclination]` in degrees.
fn score<T: Real>(rec: &Broad) -> [f64; 4] {
    score_counted::<T>(rec).0
}

/// [`score`] and the 9D run's count of accelerometer readings counted as absent; every sample
/// must be accepted.
fn score_counted<T: Real>(rec: &Broad) -> ([f64; 4], usize) {
    let mut absent = 0;
    let c = |v: &[f64]| [v[0], v[1], v[2]];
    let mut f9 = Ahrs::<T>::new(&AhrsConfig::default()).unwrap();
    let mut f6 = Ahrs::<T>::new(&AhrsConfig::default()).unwrap();
    let (mut a9, mut a6) = (BroadAccumulator::default(), BroadAccumulator::default());
    let arr = |q: attitude::so3::Quaternion<T>| {
        let e = enu_from_ned(&q);
        [e.w.to_f64(), e.x.to_f64(), e.y.to_f64(), e.z.to_f64()]
    };
    for (i, s) in rec.imu.iter().enumerate() {
        // readings in their own units (m/s², µT): the estimator converts them into `T`
        let s9 = f9.sample_from_f64(c(&s[0..3]), c(&s[3..6]), Some(c(&s[6..9])), rec.dt);
        let s6 = f6.sample_from_f64(c(&s[0..3]), c(&s[3..6]), None, rec.dt);
        absent += usize::from(f9.update_sample(&s9).unwrap().acc_rejected);
        f6.update_sample(&s6).unwrap();
        if rec.movement[i] {
            a9.push(arr(f9.quaternion()), rec.q[i]);
            a6.push(arr(f6.quaternion()), rec.q[i]);
        }
    }
    let (r9, r6) = (a9.rmse_deg(), a6.rmse_deg());
    (
        [r9.total, r9.heading, r9.inclination, r6.inclination],
        absent,
    )
}

fn check(name: &str, bound: [f64; 4]) {
    let rec = Broad::load(name);
    let s32 = score::<f32>(&rec);
    let s64 = score::<f64>(&rec);
    let sfx = score::<I8F24>(&rec);
    println!(
        "{name}: [9D total, heading, incl, 6D incl] f32 {s32:.4?} f64 {s64:.4?} I8F24 {sfx:.4?}"
    );
    for k in 0..4 {
        assert!(
            s32[k] <= bound[k],
            "{name} metric {k}: f32 {} > bound {}",
            s32[k],
            bound[k]
        );
        assert!(
            (s64[k] - s32[k]).abs() <= budget::<f64>(Budget::BroadAgainstF32),
            "{name} metric {k}: f64 {} vs f32 {}",
            s64[k],
            s32[k]
        );
        assert!(
            (sfx[k] - s32[k]).abs() <= budget::<I8F24>(Budget::BroadAgainstF32),
            "{name} metric {k}: I8F24 {} vs f32 {}",
            sfx[k],
            s32[k]
        );
    }
}

/// Trial 02 (slow rotation): every metric ≤ VQF (1.3817, 1.3134, 0.4288, 0.4288).
#[test]
fn trial_02_undisturbed_slow_rotation() {
    check(
        "02_undisturbed_slow_rotation_B",
        [1.3817, 1.3134, 0.4288, 0.4288],
    );
}

/// Trial 16 (|acc| up to 97 m/s²): every metric ≤ VQF (0.7425, 0.5101, 0.5395, 0.5395).
#[test]
fn trial_16_undisturbed_fast_translation() {
    check(
        "16_undisturbed_fast_translation_B",
        [0.7425, 0.5101, 0.5395, 0.5395],
    );
}

/// Trial 29 (magnet near the path): every metric ≤ VQF (2.3821, 2.1320, 1.0627, 1.0627).
#[test]
fn trial_29_disturbed_stationary_magnet() {
    check(
        "29_disturbed_stationary_magnet_B",
        [2.3821, 2.1320, 1.0627, 1.0627],
    );
}

/// Taps of 16 g: trial 16 with 11 single-sample spikes of 157 m/s² (16 g, beyond I8F24's ±128
/// if it were carried in m/s²) added to the accelerometer during the movement. Readings go in
/// through `sample_from_f64`, which carries the accelerometer in g in fixed point: no sample is
/// dropped or loses its accelerometer, and I8F24 stays within 0.05° of f32 on every metric.
#[test]
fn taps_of_16_g_keep_every_sample_in_fixed_point() {
    let mut rec = Broad::load("16_undisturbed_fast_translation_B");
    let moving: Vec<usize> = (0..rec.imu.len()).filter(|&i| rec.movement[i]).collect();
    for k in 0..11 {
        let i = moving[moving.len() * (2 * k + 1) / 22];
        let axis = 3 + k % 3;
        rec.imu[i][axis] += if k % 2 == 0 { 157.0 } else { -157.0 };
    }
    let (s32, absent32) = score_counted::<f32>(&rec);
    let (sfx, absent_fx) = score_counted::<I8F24>(&rec);
    println!("16 g taps: f32 {s32:.4?} I8F24 {sfx:.4?}");
    assert_eq!((absent32, absent_fx), (0, 0));
    for k in 0..4 {
        assert!(
            (sfx[k] - s32[k]).abs() <= budget::<I8F24>(Budget::BroadAgainstF32),
            "metric {k}: {sfx:?} vs {s32:?}"
        );
    }
}

/// The mounting rotation (sensor → body) on BROAD's z-up sensor: without it the FRD Euler
/// angles of the resting start show roll ≈ ±180°; with `M = diag(1, −1, −1)` the body is FRD
/// and roll is near 0. Oracle: the mounted estimator equals one fed `M v` by hand (f64, to
/// rounding: 1e-12 on every quaternion component), and a mounting that is not a rotation is
/// refused.
#[test]
fn mounting_rotates_the_sensor_into_the_body() {
    let rec = Broad::load("02_undisturbed_slow_rotation_B");
    let m = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
    let mut cfg = AhrsConfig::default();
    cfg.mounting = Some(m);
    let mut mounted = Ahrs::<f64>::new(&cfg).unwrap();
    let mut plain = Ahrs::<f64>::new(&AhrsConfig::default()).unwrap();
    let mut by_hand = Ahrs::<f64>::new(&AhrsConfig::default()).unwrap();
    let turn = |v: &[f64]| -> [f64; 3] {
        core::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
    };
    let c = |v: &[f64]| [v[0], v[1], v[2]];
    for s in rec.imu.iter().take(2000) {
        mounted
            .update(c(&s[0..3]), c(&s[3..6]), Some(c(&s[6..9])), rec.dt)
            .unwrap();
        plain
            .update(c(&s[0..3]), c(&s[3..6]), Some(c(&s[6..9])), rec.dt)
            .unwrap();
        let (g, a, mg) = (turn(&s[0..3]), turn(&s[3..6]), turn(&s[6..9]));
        by_hand.update(g, a, Some(mg), rec.dt).unwrap();
        let (p, q) = (
            mounted.quaternion().to_array(),
            by_hand.quaternion().to_array(),
        );
        assert!((0..4).all(|k| (p[k] - q[k]).abs() < 1e-12), "{p:?} {q:?}");
    }
    let roll_plain = plain.euler().roll.to_degrees();
    let roll_mounted = mounted.euler().roll.to_degrees();
    println!("roll: sensor frame {roll_plain:.2}°, mounted {roll_mounted:.2}°");
    assert!(roll_plain.abs() > 170.0, "{roll_plain}");
    assert!(roll_mounted.abs() < 10.0, "{roll_mounted}");
    let mut skew = AhrsConfig::default();
    skew.mounting = Some([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    assert_eq!(
        Ahrs::<f32>::new(&skew).err(),
        Some(attitude::Error::InvalidConfig)
    );
    let mut mirror = AhrsConfig::default();
    mirror.mounting = Some([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]);
    assert_eq!(
        Ahrs::<f32>::new(&mirror).err(),
        Some(attitude::Error::InvalidConfig)
    );
}
