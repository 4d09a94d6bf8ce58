//! Ellipsoid calibration against the course reference outputs (files H, copied to
//! tests/data/course; see tests/data/course/README.md), noise-free synthetic ellipsoids, and the
//! real BNO055 tumble data.
//!
//! The BNO055 test reads `../shared/data/bno055` (no license, not copied here); it prints a note
//! and returns when that folder is absent.

use crate::support::recording::{shared_data, Table};
use attitude::calibration::ellipsoid::{
    calibrate_ellipsoid, norm_stats, EllipsoidCalibration, NormStats, DEFAULT_ITERATIONS,
};
use attitude::so3::{frobenius_norm, norm, orthogonalize, rexp, Matrix3, Vector3};
use attitude::{Error, Real};

fn data(name: &str) -> Vec<Vec<f64>> {
    Table::course(name).rows
}

struct HRef {
    adist: Matrix3<f64>,
    bdist: Vector3<f64>,
    at: Matrix3<f64>,
    bt: Vector3<f64>,
}

fn h_ref(name: &str) -> HRef {
    let r = &data(name)[0];
    HRef {
        adist: Matrix3::from_column_slice(&r[0..9]),
        bdist: Vector3::new(r[9], r[10], r[11]),
        at: Matrix3::from_column_slice(&r[12..21]),
        bt: Vector3::new(r[21], r[22], r[23]),
    }
}

/// The H tumble data: accelerometer in g (counts / 16383.5), magnetometer in uT (counts · 0.15).
fn h_points<T: Real>() -> (Vec<Vector3<T>>, Vec<Vector3<T>>) {
    let rows = data("H_tumble_raw_counts.csv");
    let acc = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]).map(|x| T::from_f64(x / 16383.5)))
        .collect();
    let mag = rows
        .iter()
        .map(|r| Vector3::new(r[3], r[4], r[5]).map(|x| T::from_f64(x * 0.15)))
        .collect();
    (acc, mag)
}

fn f64_cal<T: Real>(c: &EllipsoidCalibration<T>) -> EllipsoidCalibration<f64> {
    EllipsoidCalibration {
        a: c.a.map(|x| x.to_f64()),
        b: c.b.map(|x| x.to_f64()),
    }
}

fn stats_f64<T: Real>(s: NormStats<T>) -> (f64, f64) {
    (s.mean.to_f64(), s.std.to_f64())
}

/// f64, K = 20: `Ã`, `B̃` reproduce the course's to 1e-12 (README: an independent replay within
/// 7e-15); the norm statistics reproduce the README's printed digits; and the README's derived
/// figures (`‖A_dist Ã − I‖_F`, the bias-bug offset check, the 1.094° rotation the fit cannot
/// see) follow.
#[test]
fn h_reproduces_course_f64() {
    let (acc, mag) = h_points::<f64>();
    let ra = h_ref("H_calibration_accel.csv");
    let rm = h_ref("H_calibration_mag.csv");
    let ca = calibrate_ellipsoid(&acc, DEFAULT_ITERATIONS).unwrap();
    let cm = calibrate_ellipsoid(&mag, DEFAULT_ITERATIONS).unwrap();
    let (da, dba) = ((ca.a - ra.at).abs().max(), (ca.b - ra.bt).abs().max());
    let (dm, dbm) = ((cm.a - rm.at).abs().max(), (cm.b - rm.bt).abs().max());
    println!("accel: max|A - A_ref| {da:.2e} max|B - B_ref| {dba:.2e}");
    println!("mag:   max|A - A_ref| {dm:.2e} max|B - B_ref| {dbm:.2e}");
    assert!(da <= 1e-12 && dba <= 1e-12 && dm <= 1e-12 && dbm <= 1e-12);

    let before = stats_f64(norm_stats(&acc, None).unwrap());
    let after = stats_f64(norm_stats(&acc, Some(&ca)).unwrap());
    println!("accel norm before {before:?} after {after:?}");
    assert!((before.0 - 1.1474).abs() < 5e-5 && (before.1 - 0.4101).abs() < 5e-5);
    assert!((after.0 - 0.99732).abs() < 5e-6 && (after.1 - 0.05175).abs() < 5e-6);
    let before = stats_f64(norm_stats(&mag, None).unwrap());
    let after = stats_f64(norm_stats(&mag, Some(&cm)).unwrap());
    println!("mag norm before {before:?} after {after:?}");
    assert!((before.0 - 53.764).abs() < 5e-4 && (before.1 - 19.909).abs() < 5e-4);
    assert!((after.0 - 0.99756).abs() < 5e-6 && (after.1 - 0.04939).abs() < 5e-6);

    // Derived figures of the README.
    let e = frobenius_norm(&(ra.adist * ca.a - Matrix3::identity()));
    assert!((e - 3.159e-2).abs() < 5e-6, "{e}");
    let bug = ca.b + ca.a * Vector3::repeat(ra.bdist.sum());
    assert!((norm(&(ca.b + ca.a * ra.bdist)) - 0.5805).abs() < 5e-5);
    assert!((norm(&bug) - 5.55e-3).abs() < 5e-6, "{}", norm(&bug));
    let he = norm(&Vector3::new(22.770, 5.329, 41.5102));
    let em = frobenius_norm(&(rm.adist * cm.a * he - Matrix3::identity()));
    assert!((em - 3.129e-2).abs() < 5e-6, "{em}");
    // What the fit cannot see: the orthogonal part of A_dist Ã is a rotation of about 1.094 deg.
    let q = orthogonalize(&(ra.adist * ca.a)).unwrap();
    let angle = attitude::so3::rotation_angle_between(&q, &Matrix3::identity()).to_degrees();
    println!("rotation part of A_dist A: {angle:.4} deg");
    assert!((angle - 1.094).abs() < 5e-4);
}

/// The accel norm std against the number of iterations (README/extras: K = 1, 2, 5, 20 give
/// 0.06708, 0.05968, 0.05288, 0.05175).
#[test]
fn h_iteration_profile() {
    let (acc, _) = h_points::<f64>();
    for (k, want) in [(1, 0.06708), (2, 0.05968), (5, 0.05288), (20, 0.05175)] {
        let c = calibrate_ellipsoid(&acc, k).unwrap();
        let s = norm_stats(&acc, Some(&c)).unwrap();
        println!("K = {k}: std {:.5}", s.std);
        assert!((s.std - want).abs() < 5e-6);
    }
}

/// f32 on the H data. Bound: the normal equations accumulate 1000 points (relative rounding
/// ≈ √1000 ε ≈ 4e-6) and their condition number after Jacobi scaling is O(10), so `Ã` (relative
/// to `max|Ã|`) and `B̃` (output units, |B̃| ≈ 0.5–1) are good to ~4e-5; asserted 5e-5 on both and
/// 1e-5 on the norm std. Measured: 2.4e-7 / 5.9e-8 (accel), 1.5e-7 / 5.4e-8 (mag), std < 1e-6.
#[test]
fn h_f32() {
    let (acc64, mag64) = h_points::<f64>();
    let (acc, mag) = h_points::<f32>();
    for (name, p64, p32) in [("accel", &acc64, &acc), ("mag", &mag64, &mag)] {
        let c64 = calibrate_ellipsoid(p64, 20).unwrap();
        let c32 = f64_cal(&calibrate_ellipsoid(p32, 20).unwrap());
        let scale = c64.a.abs().max();
        let da = (c32.a - c64.a).abs().max() / scale;
        let db = (c32.b - c64.b).abs().max();
        let s64 = norm_stats(p64, Some(&c64)).unwrap();
        let s32 = norm_stats(p64, Some(&c32)).unwrap();
        println!(
            "f32 {name}: rel max|A - A64| {da:.2e}, max|B - B64| {db:.2e}, std {:.6} (f64 {:.6})",
            s32.std, s64.std
        );
        assert!(da <= 5e-5 && db <= 5e-5);
        assert!((s32.std - s64.std).abs() <= 1e-5);
    }
}

/// 32- and 64-bit fixed point on the H accelerometer data (in g, so the normal equations are of
/// order one and fit I8F24's ±128). Bound: each term of the normal equations rounds by about one
/// LSB (block sums keep every term's bits; CORDIC square roots 1–2 LSB), random over 1000 terms:
/// √1000 ≈ 32 LSB in the means, through a system of condition O(few): asserted 200 LSB on `Ã`,
/// `B̃` (I8F24 1.2e-5, I16F48 7e-13) and on the norm std computed in the type. Measured: I8F24
/// 31 / 17 LSB, I16F48 26 / 15 LSB.
#[test]
fn h_fixed_point() {
    use attitude::scalar::{I16F48, I8F24};
    let (acc64, _) = h_points::<f64>();
    let c64 = calibrate_ellipsoid(&acc64, 20).unwrap();
    let s64 = norm_stats(&acc64, Some(&c64)).unwrap();
    fn go<T: Real>(c64: &EllipsoidCalibration<f64>, s64: &NormStats<f64>) {
        let (acc, _) = h_points::<T>();
        let c = f64_cal(&calibrate_ellipsoid(&acc, 20).unwrap());
        let (acc64, _) = h_points::<f64>();
        let s = norm_stats(&acc64, Some(&c)).unwrap();
        let st =
            stats_f64(norm_stats(&acc, Some(&calibrate_ellipsoid(&acc, 20).unwrap())).unwrap());
        let da = (c.a - c64.a).abs().max();
        let db = (c.b - c64.b).abs().max();
        let lsb = T::EPSILON_F64;
        println!(
            "{} accel: max|A - A64| {da:.2e} ({:.0} LSB), max|B - B64| {db:.2e} ({:.0} LSB), std {:.6} (f64 {:.6}; computed in {} {:.6})",
            T::NAME, da / lsb, db / lsb, s.std, s64.std, T::NAME, st.1
        );
        assert!(da <= 200.0 * lsb && db <= 200.0 * lsb);
        assert!((s.std - s64.std).abs() <= 200.0 * lsb && (st.1 - s64.std).abs() <= 200.0 * lsb);
    }
    go::<I8F24>(&c64, &s64);
    go::<I16F48>(&c64, &s64);
}

/// Points of a noise-free ellipsoid (a Fibonacci sphere through a known distortion and offset,
/// including a rotation): after calibration `|A x + B| = 1` to 1e-9 (the iteration converges
/// linearly; 60 iterations are ample, 20 reach the course's 6e-10 on its own data). The rotation
/// is not recovered: `A_dist Ã` is orthogonal (to 1e-9), not the identity.
#[test]
fn noise_free_ellipsoids() {
    let cases = [
        (
            Matrix3::new(1.3, 0.05, -0.02, 0.0, 0.8, 0.1, 0.03, 0.0, 1.1),
            Vector3::new(0.4, -0.3, 0.2),
        ),
        (
            rexp(&Vector3::new(0.2, -0.1, 0.3), 1.0)
                * Matrix3::from_diagonal(&Vector3::new(40.0, 45.0, 38.0)),
            Vector3::new(25.0, -10.0, 40.0),
        ),
    ];
    for (dist, off) in cases {
        let n = 500;
        let pts: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let t = i as f64 * 2.399_963_229_728_653;
                let f = (1.0 - 2.0 * (i as f64 + 0.5) / n as f64).acos();
                dist * Vector3::new(f.sin() * t.cos(), f.sin() * t.sin(), f.cos()) + off
            })
            .collect();
        let c = calibrate_ellipsoid(&pts, 60).unwrap();
        let worst = pts
            .iter()
            .map(|p| (norm(&c.apply(p)) - 1.0).abs())
            .fold(0.0, f64::max);
        // The true sphere points are Q u for a rotation Q: Ã dist = Q, so Ã dist is orthogonal.
        let m = c.a * dist;
        let orth = frobenius_norm(&(m.transpose() * m - Matrix3::identity()));
        println!("noise-free: max ||Ax+B| - 1| {worst:.2e}, orthogonality of A dist {orth:.2e}");
        assert!(worst <= 1e-9 && orth <= 1e-9);
        // 20 iterations: within 1e-6 already.
        let c20 = calibrate_ellipsoid(&pts, 20).unwrap();
        let w20 = pts
            .iter()
            .map(|p| (norm(&c20.apply(p)) - 1.0).abs())
            .fold(0.0, f64::max);
        println!("  K = 20: {w20:.2e}");
    }
}

/// Bad inputs: typed errors, no panic.
#[test]
fn bad_inputs() {
    let p = [Vector3::new(1.0, 0.0, 0.0); 3];
    assert_eq!(
        calibrate_ellipsoid(&p, 20).err(),
        Some(Error::TooFewObservations)
    );
    // Coplanar points: the fit is singular.
    let ring: Vec<_> = (0..50)
        .map(|i| {
            let t = i as f64 * 0.3;
            Vector3::new(t.cos(), t.sin(), 0.0)
        })
        .collect();
    assert_eq!(
        calibrate_ellipsoid(&ring, 20).err(),
        Some(Error::Degenerate)
    );
    let mut bad = ring.clone();
    bad[3].z = 1.0;
    bad[4].x = f64::NAN;
    assert_eq!(calibrate_ellipsoid(&bad, 20).err(), Some(Error::NonFinite));
    assert_eq!(
        norm_stats::<f64>(&[], None).err(),
        Some(Error::TooFewObservations)
    );
    // Fixed point: raw magnetometer readings in uT (squares up to 1e4) overflow Q8.24 (±128).
    let (_, mag) = h_points::<attitude::scalar::I8F24>();
    assert_eq!(calibrate_ellipsoid(&mag, 20).err(), Some(Error::Saturated));
}

/// Real BNO055 tumble data from the course board (`../shared/data/bno055`, README there):
/// the calibrated norm std must be far below the raw one. Reference (README): accel raw
/// 0.99994 ± 0.06219 g → 0.99636 ± 0.06020; mag raw 66.302 ± 19.567 uT → 0.99840 ± 0.04001, with
/// the course's `Ã`, `B̃` printed to 8 digits (reproduced here to 5e-9). Skipped with a note when
/// the folder is absent (the data carry no license and are not copied into the crate).
#[test]
fn bno055_tumble() {
    let Some(dir) = shared_data("bno055") else {
        return;
    };
    let load = |f: &str, scale: f64| -> Vec<Vector3<f64>> {
        Table::read(&dir.join(f))
            .rows
            .iter()
            .map(|r| Vector3::new(r[0], r[1], r[2]) * scale)
            .collect()
    };
    let acc = load("tumble_ACC.csv", 1.0 / 1000.0);
    let mag = load("tumble_MAG.csv", 1.0 / 16.0);
    let ref_acc = (
        Matrix3::new(
            1.00765415,
            -0.00735489,
            0.01587967,
            -0.00790181,
            0.99296656,
            -0.00427918,
            0.01550234,
            -0.00420207,
            0.98741714,
        ),
        Vector3::new(0.01430168, 0.01046249, 0.00058129),
        (0.99994, 0.06219, 0.99636, 0.06020),
    );
    let ref_mag = (
        Matrix3::new(
            0.02361301,
            -0.00013322,
            -0.00006748,
            -0.00022978,
            0.02315820,
            0.00050486,
            0.00005095,
            0.00012293,
            0.02556881,
        ),
        Vector3::new(-0.67608439, -0.38713860, -1.06863606),
        (66.302, 19.567, 0.99840, 0.04001),
    );
    for (name, pts, (a_ref, b_ref, st)) in [("accel", &acc, ref_acc), ("mag", &mag, ref_mag)] {
        let c = calibrate_ellipsoid(pts, DEFAULT_ITERATIONS).unwrap();
        let raw = norm_stats(pts, None).unwrap();
        let cal = norm_stats(pts, Some(&c)).unwrap();
        println!(
            "BNO055 {name} f64: raw {:.5} ± {:.5}, calibrated {:.5} ± {:.5}; max|A - A_ref| {:.1e} max|B - B_ref| {:.1e}",
            raw.mean, raw.std, cal.mean, cal.std,
            (c.a - a_ref).abs().max(), (c.b - b_ref).abs().max()
        );
        assert!((c.a - a_ref).abs().max() <= 5e-9 && (c.b - b_ref).abs().max() <= 5e-9);
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert!(rel(raw.mean, st.0) < 1e-4 && rel(raw.std, st.1) < 1e-3);
        assert!(rel(cal.mean, st.2) < 1e-4 && rel(cal.std, st.3) < 1e-3);
        // Relative spread: calibrated std / mean far below raw (mag 29.5 % → 4.0 %; the accel
        // barely changes, 6.2 % → 6.0 %, since its spread is hand motion, README item 2).
        let (r_raw, r_cal) = (raw.std / raw.mean, cal.std / cal.mean);
        if name == "mag" {
            assert!(r_cal < 0.2 * r_raw);
        } else {
            assert!(r_cal < r_raw);
        }
        // f32 reaches the same statistics.
        let p32: Vec<Vector3<f32>> = pts.iter().map(|p| p.map(|x| x as f32)).collect();
        let c32 = f64_cal(&calibrate_ellipsoid(&p32, DEFAULT_ITERATIONS).unwrap());
        let s32 = norm_stats(pts, Some(&c32)).unwrap();
        println!(
            "BNO055 {name} f32: calibrated {:.5} ± {:.5}",
            s32.mean, s32.std
        );
        assert!((s32.std - cal.std).abs() < 1e-4 && (s32.mean - cal.mean).abs() < 1e-4);
    }
}
