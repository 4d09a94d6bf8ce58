//! The course's closed-loop lab reproduced: `Config::course()` fed with the course's noisy
//! trajectory (`C_trajectory_noise1.csv`) against the course's own output (`E_closedloop_noisy.csv`),
//! in f64 (to the README's 1e-9° tolerance) and in f32, I8F24, I16F48 and I16F16 (within measured,
//! asserted bounds; see `FIXED_BOUNDS` below for the reasoning).

mod common_course;

use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::so3::{orthonormality_error, rotation_angle_between, Matrix3};
use attitude::Real;
use common_course::*;

/// What the filter holds before each update (the course's indexing), in f64.
struct Run {
    euler_deg: Vec<[f64; 3]>,
    bias_dps: Vec<[f64; 3]>,
    dcm: Vec<Matrix3<f64>>,
}

fn run_course<T: Real>() -> Run {
    let data = course_trajectory("C_trajectory_noise1.csv");
    let mut f = ComplementaryFilter::<T, Exponential>::course().expect("course preset valid");
    let mut run = Run {
        euler_deg: Vec::new(),
        bias_dps: Vec::new(),
        dcm: Vec::new(),
    };
    for s in &data {
        run.euler_deg.push(f.euler().to_degrees_f64());
        run.bias_dps
            .push([0, 1, 2].map(|k| f.bias()[k].to_f64().to_degrees()));
        run.dcm.push(f.dcm().map(|e| e.to_f64()));
        f.update(
            vec3(s.gyro),
            vec3(s.acc),
            Some(vec3(s.mag)),
            T::from_f64(DT),
        )
        .unwrap_or_else(|e| panic!("{}: update rejected: {e}", T::NAME));
    }
    run
}

/// Largest differences of a run from file E: Euler (deg, wrapped), bias (deg/s), and the
/// rotation angle between the run's DCM and the f64 run's (deg).
struct Deviation {
    euler_deg: f64,
    bias_dps: f64,
    angle_vs_f64_deg: f64,
    orth: f64,
}

fn deviation(
    run: &Run,
    e: &Table,
    reference: Option<&Run>,
    rows: std::ops::Range<usize>,
) -> Deviation {
    let mut d = Deviation {
        euler_deg: 0.0,
        bias_dps: 0.0,
        angle_vs_f64_deg: 0.0,
        orth: 0.0,
    };
    for i in rows {
        let ee = e.v3(i, ["yaw_deg", "pitch_deg", "roll_deg"]);
        let eb = e.v3(i, ["bias_x_dps", "bias_y_dps", "bias_z_dps"]);
        for k in 0..3 {
            d.euler_deg = d.euler_deg.max(wrap_deg(run.euler_deg[i][k] - ee[k]).abs());
            d.bias_dps = d.bias_dps.max((run.bias_dps[i][k] - eb[k]).abs());
        }
        if let Some(r) = reference {
            let a = rotation_angle_between(&run.dcm[i], &r.dcm[i]).to_degrees();
            d.angle_vs_f64_deg = d.angle_vs_f64_deg.max(a);
        }
        d.orth = d.orth.max(orthonormality_error(&run.dcm[i]));
    }
    d
}

/// Mean and std of the wrapped Euler error over t > 15 s (rows 751..), per axis.
fn stats(run: &Run, truth: &[CourseSample]) -> ([f64; 3], [f64; 3]) {
    let mut mean = [0.0; 3];
    let mut std = [0.0; 3];
    for k in 0..3 {
        let err: Vec<f64> = (751..truth.len())
            .map(|i| wrap_deg(run.euler_deg[i][k] - truth[i].truth_deg[k]))
            .collect();
        assert_eq!(err.len(), 2579);
        (mean[k], std[k]) = mean_std(&err);
    }
    (mean, std)
}

const MEAN_DEG: [f64; 3] = [-0.0097, -0.1515, 0.0305];
const STD_DEG: [f64; 3] = [1.5365, 0.3746, 0.3676];
const FINAL_BIAS_DPS: [f64; 3] = [4.6320, 2.7358, 2.2503];

#[test]
fn course_preset_f64_reproduces_file_e() {
    let e = Table::load("E_closedloop_noisy.csv");
    let truth = course_trajectory("C_trajectory_noise1.csv");
    let run = run_course::<f64>();
    assert_eq!(run.euler_deg.len(), e.rows.len());
    let d = deviation(&run, &e, None, 0..e.rows.len());
    println!(
        "f64 vs E: max Euler {:.3e} deg, max bias {:.3e} deg/s, max orthonormality {:.3e}",
        d.euler_deg, d.bias_dps, d.orth
    );
    // README of the course data: an independent f64 replay matched to 1.5e-11 deg and 1.2e-12
    // deg/s; 1e-9 deg and 1e-10 deg/s are its stated safe f64 tolerances.
    assert!(d.euler_deg <= 1e-9, "{}", d.euler_deg);
    assert!(d.bias_dps <= 1e-10, "{}", d.bias_dps);
    // E: max orthonormality error 1.384e-14 (no renormalisation); ours is the same order.
    let e_orth = (0..e.rows.len())
        .map(|i| e.get(i, "orth_err_frob"))
        .fold(0.0, f64::max);
    assert!((e_orth - 1.384e-14).abs() < 1e-17);
    assert!(d.orth <= 4.0 * e_orth, "{}", d.orth);

    // statistics after 15 s: the printed figures (4 decimals) ...
    let (mean, std) = stats(&run, &truth);
    for k in 0..3 {
        assert!(
            (mean[k] - MEAN_DEG[k]).abs() <= 5e-5,
            "mean {k}: {}",
            mean[k]
        );
        assert!((std[k] - STD_DEG[k]).abs() <= 5e-5, "std {k}: {}", std[k]);
    }
    // ... and the same statistics computed from E's own error columns, to 1e-9 deg
    for (k, name) in ["yaw_err_deg", "pitch_err_deg", "roll_err_deg"]
        .iter()
        .enumerate()
    {
        let col: Vec<f64> = (751..e.rows.len()).map(|i| e.get(i, name)).collect();
        let (m, s) = mean_std(&col);
        assert!((m - mean[k]).abs() <= 1e-9 && (s - std[k]).abs() <= 1e-9);
    }
    // final bias (the last row, before its update)
    let last = run.bias_dps.last().unwrap();
    for k in 0..3 {
        assert!(
            (last[k] - FINAL_BIAS_DPS[k]).abs() <= 5e-5,
            "bias {k}: {}",
            last[k]
        );
    }
}

/// Bounds for the other scalar types, against file E (f64 Octave) and against our own f64 run.
///
/// Why bounded at all, and why these numbers: the closed loop is contracting — every attitude
/// error decays with the loop's time constants (0.04, 0.06, 0.74 s; see `filter_behaviour.rs`)
/// and the bias integrator's slow mode — so rounding errors do not accumulate over the run; the
/// deviation is a stationary response to per-step rounding (a few ε of the type per step, times
/// the number of steps within the slowest time constant, ~37 at 50 Hz, times the condition of
/// the Euler extraction near pitch ±90°, where yaw and roll individually amplify an attitude
/// error). The bound is the measured maximum (printed by the test; measured values in the
/// comments) times about 3, so an unrelated change in operation order passes, while a real
/// precision regression (a lost term, a wrong rounding mode, a series threshold in the wrong
/// place) of an order of magnitude fails.
struct Bounds {
    euler_deg: f64,
    bias_dps: f64,
    angle_vs_f64_deg: f64,
    orth: f64,
    stats_deg: f64,
    late_euler_deg: f64,
    late_angle_vs_f64_deg: f64,
}

fn check_type<T: Real>(b: &Bounds) {
    let e = Table::load("E_closedloop_noisy.csv");
    let truth = course_trajectory("C_trajectory_noise1.csv");
    let reference = run_course::<f64>();
    let run = run_course::<T>();
    let d = deviation(&run, &e, Some(&reference), 0..e.rows.len());
    let late = deviation(&run, &e, Some(&reference), 751..e.rows.len());
    let (mean, std) = stats(&run, &truth);
    let (mean64, std64) = stats(&reference, &truth);
    let stats_dev = (0..3)
        .map(|k| (mean[k] - mean64[k]).abs().max((std[k] - std64[k]).abs()))
        .fold(0.0, f64::max);
    println!(
        "{} vs E: max Euler {:.3e} deg (t > 15 s: {:.3e}), max bias {:.3e} deg/s (t > 15 s: {:.3e}); \
         vs f64 run: max attitude angle {:.3e} deg (t > 15 s: {:.3e}), stats {:.3e} deg; \
         max orthonormality {:.3e}; mean {:?} std {:?}",
        T::NAME,
        d.euler_deg,
        late.euler_deg,
        d.bias_dps,
        late.bias_dps,
        d.angle_vs_f64_deg,
        late.angle_vs_f64_deg,
        stats_dev,
        d.orth,
        mean,
        std
    );
    assert!(
        d.euler_deg <= b.euler_deg,
        "{}: Euler {}",
        T::NAME,
        d.euler_deg
    );
    assert!(d.bias_dps <= b.bias_dps, "{}: bias {}", T::NAME, d.bias_dps);
    assert!(
        d.angle_vs_f64_deg <= b.angle_vs_f64_deg,
        "{}: angle {}",
        T::NAME,
        d.angle_vs_f64_deg
    );
    assert!(d.orth <= b.orth, "{}: orthonormality {}", T::NAME, d.orth);
    assert!(stats_dev <= b.stats_deg, "{}: stats {}", T::NAME, stats_dev);
    assert!(
        late.euler_deg <= b.late_euler_deg,
        "{}: Euler t > 15 s {}",
        T::NAME,
        late.euler_deg
    );
    assert!(
        late.angle_vs_f64_deg <= b.late_angle_vs_f64_deg,
        "{}: angle t > 15 s {}",
        T::NAME,
        late.angle_vs_f64_deg
    );
}

// Measured (this test prints them): max over the run / over t > 15 s.
// f32:    Euler vs E 3.78e-3 / 3.80e-4 deg, bias 2.94e-4 deg/s, angle vs f64 3.77e-3 / 6.00e-5 deg,
//         stats 8.5e-6 deg, orthonormality 7.6e-6 (no renormalisation in the course preset; a
//         random walk of ~ε per step: √3330·1.2e-7 = 6.9e-6).
// I8F24:  9.31e-3 / 5.00e-3 deg, 7.06e-4 deg/s, 9.28e-3 / 4.07e-4 deg, 1.13e-4 deg, 1.19e-4
//         (≈ N·LSB/2 = 1.0e-4: fixed-point rounding of the matrix product is not zero-mean).
// I16F48: 1.21e-9 / 5.5e-11 deg, 9.3e-11 deg/s, 1.22e-9 / 1.04e-11 deg, 3.7e-12 deg, 5.1e-13.
// I16F16: 8.17 / 0.618 deg, 0.637 deg/s, 8.19 / 0.129 deg, 3.1e-2 deg, 4.6e-2 (LSB 1.5e-5 rad
//         is coarser than a typical per-step rotation correction: supported, not recommended).
// The largest deviations occur at t = 4–8 s, while the estimate converges from its ~170°
// initial error (R0 = I): near 180° the feedback |â × R g| ~ sin(error) is small, the loop
// contracts weakly and a rounding difference lives longer. After 15 s the deviation is the
// stationary one (a few ε per step over the slowest time constant, 0.74 s = 37 steps).

#[test]
fn course_preset_f32_within_bounds() {
    check_type::<f32>(&Bounds {
        euler_deg: 1e-2,
        bias_dps: 1e-3,
        angle_vs_f64_deg: 1e-2,
        orth: 2.5e-5,
        stats_deg: 3e-5,
        late_euler_deg: 1.2e-3,
        late_angle_vs_f64_deg: 2e-4,
    });
}

#[test]
fn course_preset_i8f24_within_bounds() {
    check_type::<I8F24>(&Bounds {
        euler_deg: 3e-2,
        bias_dps: 2e-3,
        angle_vs_f64_deg: 3e-2,
        orth: 4e-4,
        stats_deg: 3.5e-4,
        late_euler_deg: 1.5e-2,
        late_angle_vs_f64_deg: 1.2e-3,
    });
}

#[test]
fn course_preset_i16f48_within_bounds() {
    check_type::<I16F48>(&Bounds {
        euler_deg: 4e-9,
        bias_dps: 3e-10,
        angle_vs_f64_deg: 4e-9,
        orth: 1.5e-12,
        stats_deg: 1.2e-11,
        late_euler_deg: 2e-10,
        late_angle_vs_f64_deg: 3.5e-11,
    });
}

#[test]
fn course_preset_i16f16_within_bounds() {
    check_type::<I16F16>(&Bounds {
        euler_deg: 25.0,
        bias_dps: 2.0,
        angle_vs_f64_deg: 25.0,
        orth: 0.15,
        stats_deg: 0.1,
        late_euler_deg: 2.0,
        late_angle_vs_f64_deg: 0.4,
    });
}

#[test]
fn course_preset_is_accepted_by_every_type() {
    assert!(ComplementaryFilter::<f64, Exponential>::course().is_ok());
    assert!(ComplementaryFilter::<f32, Exponential>::course().is_ok());
    assert!(ComplementaryFilter::<I8F24, Exponential>::course().is_ok());
    assert!(ComplementaryFilter::<I16F16, Exponential>::course().is_ok());
    assert!(ComplementaryFilter::<I16F48, Exponential>::course().is_ok());
    let c = Config::<f64>::course();
    assert_eq!(
        (c.kp_acc, c.ki_acc, c.kp_mag, c.ki_mag),
        (10.0, 1.0, 10.0, 1.0)
    );
}

/// Renormalisation (not in the course) keeps `R` orthonormal over long runs: the course data
/// replayed 10 times (33 300 updates) with Premerlani–Bizard every 8 updates, against the
/// unrenormalised course preset whose orthonormality error grows with the run.
fn orthonormality_over_long_run<T: Real>(renorm: bool) -> f64 {
    let data = course_trajectory("C_trajectory_noise1.csv");
    let mut c = Config::<T>::course();
    if renorm {
        c.renorm = attitude::integrate::RenormPolicy::every(
            8,
            attitude::integrate::RenormMethod::PremerlaniBizard,
        );
    }
    let mut f = ComplementaryFilter::<T, Exponential>::new(c).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..10 {
        for s in &data {
            f.update(
                vec3(s.gyro),
                vec3(s.acc),
                Some(vec3(s.mag)),
                T::from_f64(DT),
            )
            .unwrap();
            worst = worst.max(orthonormality_error(&f.dcm().map(|e| e.to_f64())));
        }
    }
    worst / T::EPSILON_F64
}

/// Measured: f32 6.9 ε with, 533 ε without; I8F24 21 LSB with, 20 497 LSB without (≈ 0.6 LSB
/// per update: fixed-point rounding of the matrix product is biased). Bound with
/// renormalisation: the growth between two renormalisations (8 updates × ~0.2 ε or ~0.6 LSB)
/// plus the rounding of the renormalisation itself (a few ε), times ~2–3: 16 ε (f32), 64 LSB
/// (I8F24).
#[test]
fn renormalisation_bounds_orthonormality() {
    for (name, with, without, bound) in [
        (
            "f32",
            orthonormality_over_long_run::<f32>(true),
            orthonormality_over_long_run::<f32>(false),
            16.0,
        ),
        (
            "I8F24",
            orthonormality_over_long_run::<I8F24>(true),
            orthonormality_over_long_run::<I8F24>(false),
            64.0,
        ),
    ] {
        println!("{name}: max orthonormality error over 33300 updates: {with:.1} ε with renormalisation every 8, {without:.1} ε without");
        assert!(with <= bound, "{name}: {with} ε");
        assert!(
            without > 4.0 * with,
            "{name}: renormalisation made no difference"
        );
    }
}
