//! The course's closed-loop lab reproduced: `Config::course()` fed with the course's noisy
//! trajectory (`C_trajectory_noise1.csv`) against the course's own output (`E_closedloop_noisy.csv`),
//! in f64 (to the README's 1e-9° tolerance) and in f32, I8F24, I16F48 and I16F16 (within measured,
//! asserted bounds; see `FIXED_BOUNDS` below for the reasoning).

use crate::support::budget::{budget, Budget};
use crate::support::recording::*;
use crate::support::tolerance::{mean_std, vec3, wrap_deg};
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::so3::{orthonormality_error, rotation_angle_between, Matrix3};
use attitude::Real;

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
    let e = Table::course("E_closedloop_noisy.csv");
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

/// Bounds for the other scalar types, derived from the type's resolution ε (machine epsilon or
/// one LSB), against our own f64 run (attitude angle, `rotation_angle_between`) and against file
/// E (Euler angles, bias).
///
/// * Steady state (t > 15 s). The closed loop is contracting: an attitude deviation decays by
///   `1 − Kp λ Δt` per update, slowest for λ = 0.129 (`1 − 0.0258`: a memory of ~39 updates). A
///   per-update rounding of at most `k ε` (k = 4 for floats: the 3×3 products and `Rexp`; k = 8
///   for fixed point, which also rounds `ωΔt` and every product to ½ LSB, with a bias) that is
///   fully systematic accumulates to at most `39 k ε` rad. Random rounding gives ~`4.4 k ε`.
/// * Orthonormality. The loop corrects rotation, not shape: without renormalisation
///   `‖RᵀR − I‖` grows by at most ~ε per update for floats (random walk in practice: √N ε), and
///   by a biased ~0.6 LSB per update in fixed point: bound `N ε` (floats) and `2 N ε` (fixed),
///   N = 3330.
/// * Euler angles vs E: the trajectory reaches pitch 82.4°, where yaw and roll individually
///   amplify an attitude error by up to `1/cos 82.4° = 7.6`, and the extraction from a
///   non-orthonormal `R` adds its orthonormality error: bound `8 (angle bound + measured
///   orthonormality error)` (the latter itself asserted against its bound).
/// * Statistics after 15 s (mean and std of 2579 errors) move by at most the steady-state
///   attitude bound (averages of deviations of which only a few samples are amplified).
/// * The whole run includes the convergence from the ~170° initial error (R0 = I), where the
///   feedback `|â × R g| ~ sin(error)` is small, the loop contracts weakly and a rounding
///   difference is carried longer: measured up to ~120× the steady-state deviation (I16F48),
///   bound 200×.
/// * Bias (deg/s): empirical, 10× the largest value measured with two implementations of `Rexp`
///   (they moved the f32 figures by up to 3×): see the numbers next to each test.
struct Bounds {
    late_angle_deg: f64,
    orth: f64,
    stats_deg: f64,
    angle_deg: f64,
    bias_dps: f64,
}

impl Bounds {
    fn derived<T: Real>(fixed_point: bool, bias_dps: f64) -> Bounds {
        let eps = T::EPSILON_F64;
        let k = if fixed_point { 8.0 } else { 4.0 };
        let late = 39.0 * k * eps;
        let orth = if fixed_point { 2.0 } else { 1.0 } * 3330.0 * eps;
        Bounds {
            late_angle_deg: late.to_degrees(),
            orth,
            stats_deg: late.to_degrees(),
            angle_deg: (200.0 * late).to_degrees(),
            bias_dps,
        }
    }
}

fn check_type<T: Real>(b: &Bounds) {
    let e = Table::course("E_closedloop_noisy.csv");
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
    let late_euler_bound = 8.0 * (b.late_angle_deg + d.orth.to_degrees());
    let euler_bound = 8.0 * (b.angle_deg + d.orth.to_degrees());
    println!(
        "{}: vs f64 run: attitude angle {:.3e} deg (t > 15 s: {:.3e}; bounds {:.1e} / {:.1e}), \
         stats {:.3e} deg (bound {:.1e}); vs E: Euler {:.3e} deg (t > 15 s: {:.3e}; bounds {:.1e} / {:.1e}), \
         bias {:.3e} deg/s (bound {:.1e}); orthonormality {:.3e} (bound {:.1e}); mean {:?} std {:?}",
        T::NAME,
        d.angle_vs_f64_deg,
        late.angle_vs_f64_deg,
        b.angle_deg,
        b.late_angle_deg,
        stats_dev,
        b.stats_deg,
        d.euler_deg,
        late.euler_deg,
        euler_bound,
        late_euler_bound,
        d.bias_dps,
        b.bias_dps,
        d.orth,
        b.orth,
        mean,
        std
    );
    let n = T::NAME;
    assert!(
        late.angle_vs_f64_deg <= b.late_angle_deg,
        "{n}: late angle {}",
        late.angle_vs_f64_deg
    );
    assert!(
        d.angle_vs_f64_deg <= b.angle_deg,
        "{n}: angle {}",
        d.angle_vs_f64_deg
    );
    assert!(d.orth <= b.orth, "{n}: orthonormality {}", d.orth);
    assert!(
        late.euler_deg <= late_euler_bound,
        "{n}: late Euler {}",
        late.euler_deg
    );
    assert!(d.euler_deg <= euler_bound, "{n}: Euler {}", d.euler_deg);
    assert!(stats_dev <= b.stats_deg, "{n}: stats {stats_dev}");
    assert!(d.bias_dps <= b.bias_dps, "{n}: bias {}", d.bias_dps);
}

// Measured (printed by the tests), before / after main's change of the Rexp evaluation:
// f32:    angle vs f64 3.77e-3 / 2.56e-4 deg (t > 15 s: 6.0e-5 / 1.03e-4), Euler vs E 3.78e-3 /
//         1.18e-3 deg (t > 15 s: 3.8e-4 / 1.18e-3), stats 8.5e-6 / 2.4e-5 deg, bias 2.9e-4 /
//         2.1e-5 deg/s, orthonormality 7.6e-6 / 8.3e-6.
// I8F24:  angle 9.28e-3 / 1.22e-2 deg (t > 15 s: 4.1e-4 / 2.5e-4), Euler 9.3e-3 / 1.22e-2 deg
//         (t > 15 s: 5.0e-3 / 2.2e-3), stats 1.1e-4 / 9.1e-5 deg, bias 7.1e-4 / 9.4e-4 deg/s,
//         orthonormality 1.19e-4 / 1.24e-4.
// I16F48: angle 1.22e-9 / 8.5e-10 deg (t > 15 s: 1.0e-11 / 9.6e-12), bias 9.3e-11 / 6.9e-11.
// I16F16: angle 8.19 / 5.33 deg (t > 15 s: 0.129 / 0.108), bias 0.64 / 0.41 deg/s,
//         orthonormality 4.6e-2 / 4.7e-2 (LSB 1.5e-5 rad is coarser than a typical per-update
//         correction: supported, not recommended).

#[test]
fn course_preset_f32_within_bounds() {
    check_type::<f32>(&Bounds::derived::<f32>(false, 3e-3));
}

#[test]
fn course_preset_i8f24_within_bounds() {
    check_type::<I8F24>(&Bounds::derived::<I8F24>(true, 1e-2));
}

#[test]
fn course_preset_i16f48_within_bounds() {
    check_type::<I16F48>(&Bounds::derived::<I16F48>(true, 1e-9));
}

#[test]
fn course_preset_i16f16_within_bounds() {
    check_type::<I16F16>(&Bounds::derived::<I16F16>(true, 6.0));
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

/// Renormalising every 8 updates keeps the DCM orthonormal within its budget
/// (`Budget::RenormalisedOrthonormality`), and without it the error grows several times larger.
#[test]
fn renormalisation_bounds_orthonormality() {
    for (name, with, without, bound) in [
        (
            "f32",
            orthonormality_over_long_run::<f32>(true),
            orthonormality_over_long_run::<f32>(false),
            budget::<f32>(Budget::RenormalisedOrthonormality),
        ),
        (
            "I8F24",
            orthonormality_over_long_run::<I8F24>(true),
            orthonormality_over_long_run::<I8F24>(false),
            budget::<I8F24>(Budget::RenormalisedOrthonormality),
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
