//! `attitude calibrate`: sensor calibration from a file of readings.
//!
//! The file holds one reading per line, whitespace- or comma-separated (read by
//! [`crate::recording::read_readings`]).
//!
//! * [`ellipsoid`]: the first three columns are one 3-axis sensor (any unit). Gives
//!   `x̂ = A x + B` (Dorveaux iterated least squares, K = 20 by default) and the norm mean/std
//!   before and after. JSON: `{"a": [[..],[..],[..]], "b": [..], "norm_before": {"mean": m,
//!   "std": s}, "norm_after": {"mean": m, "std": s}}`.
//! * [`field_norm`]: the first three columns are a magnetometer stream without a gyroscope;
//!   the online field-norm calibration run over it in order. Gives its final `x̂ = A x + B`, the
//!   hard iron and its sigma, and the norm statistics before and after. JSON: as printed, with
//!   `a` and `b` loadable into `attitude replay --mag-cal`.
//! * [`misalignment`]: columns 1–3 are the primary (accelerometer) body readings, 4–6 the
//!   secondary (magnetometer). The references are the inertial directions of both (any scale;
//!   only their angle matters) or a dip angle, which means primary `[0, 0, 1]` (gravity
//!   *direction*, down, the course's convention) and secondary `[cos dip, 0, sin dip]`; an
//!   accelerometer that measures specific force (reads up at rest) needs the primary reference
//!   `0,0,-1`. Gives `R_mis` (measured secondary = `R_mis` · true; align with `R_misᵀ m`), the
//!   iterations, the RMS dip residual, and the dip-angle error statistics before and after.
//!   JSON: `{"r_mis": [[..],[..],[..]] (row-major), "iterations": n, "residual": x}`.

use crate::recording::read_readings;
use attitude::calibration::ellipsoid::{calibrate_ellipsoid, norm_stats, DEFAULT_ITERATIONS};
use attitude::calibration::misalignment::{
    dip_residual_rms, references_from_dip, solve_gauss_newton, solve_iterated, MisalignmentConfig,
};
use attitude::so3::{normalize, Matrix3, Vector3};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// `writeln!` into a `String` (which cannot fail).
macro_rules! out {
    ($o:expr, $($t:tt)*) => {{
        let _ = writeln!($o, $($t)*);
    }};
}

/// The inertial reference directions of the misalignment problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum References {
    /// Gravity down `[0, 0, 1]` and a field of this dip (degrees, strictly between −90 and 90).
    Dip(f64),
    /// The primary and secondary directions.
    Vectors(Vector3<f64>, Vector3<f64>),
}

/// The misalignment solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Solver {
    /// The course's iterated solver (per-sample two-vector Wahba, then one n-vector Wahba).
    Iterated,
    /// Gauss–Newton on the same problem (faster).
    GaussNewton,
}

/// Parses `X,Y,Z` (three finite numbers).
///
/// # Errors
/// A message quoting the text.
pub fn parse_vector(s: &str) -> Result<Vector3<f64>, String> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
            Ok(Vector3::new(v[0], v[1], v[2]))
        }
        _ => Err(format!("expected X,Y,Z (three finite numbers), got '{s}'")),
    }
}

/// Parses a dip angle in degrees, strictly between −90 and 90.
///
/// # Errors
/// A message quoting the text.
pub fn parse_dip(s: &str) -> Result<f64, String> {
    let d: f64 = s.parse().map_err(|_| format!("not a number: '{s}'"))?;
    if !d.is_finite() || d.abs() >= 90.0 {
        return Err(format!("must be strictly between -90 and 90 deg, got {s}"));
    }
    Ok(d)
}

/// A 3×3 matrix as rows.
fn matrix_rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
}

/// Norm statistics in the JSON output.
#[derive(Serialize)]
struct NormJson {
    mean: f64,
    std: f64,
}

/// `calibrate ellipsoid --json`.
#[derive(Serialize)]
struct EllipsoidJson {
    a: [[f64; 3]; 3],
    b: [f64; 3],
    norm_before: NormJson,
    norm_after: NormJson,
}

/// `calibrate misalignment --json`.
#[derive(Serialize)]
struct MisalignmentJson {
    r_mis: [[f64; 3]; 3],
    iterations: usize,
    residual: f64,
}

fn json<T: Serialize>(value: &T) -> Result<String, String> {
    crate::json::to_string(value).map_err(|e| format!("cannot write JSON: {e}"))
}

fn print_matrix(o: &mut String, name: &str, m: &Matrix3<f64>) {
    for i in 0..3 {
        let lead = if i == 0 { name } else { "" };
        out!(
            o,
            "{lead:>8} [{:>15.9}, {:>15.9}, {:>15.9}]",
            m[(i, 0)],
            m[(i, 1)],
            m[(i, 2)]
        );
    }
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = if v.len() > 1 {
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    (m, s)
}

/// The ellipsoid calibration of the readings in `file` (`iterations`: K, default 20), as text or
/// JSON.
///
/// # Errors
/// A message naming the file (unreadable, malformed, or a degenerate set of readings).
pub fn ellipsoid(file: &Path, iterations: Option<usize>, as_json: bool) -> Result<String, String> {
    let name = file.display();
    let mut o = String::new();
    let rows = read_readings(file, 3)?;
    let pts: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let k = iterations.unwrap_or(DEFAULT_ITERATIONS);
    let cal =
        calibrate_ellipsoid(&pts, k).map_err(|e| format!("{name}: calibration failed: {e}"))?;
    let before = norm_stats(&pts, None).map_err(|e| e.to_string())?;
    let after = norm_stats(&pts, Some(&cal)).map_err(|e| e.to_string())?;
    if as_json {
        let norm = |s: &attitude::calibration::ellipsoid::NormStats<f64>| NormJson {
            mean: s.mean,
            std: s.std,
        };
        let value = EllipsoidJson {
            a: matrix_rows(&cal.a),
            b: [cal.b.x, cal.b.y, cal.b.z],
            norm_before: norm(&before),
            norm_after: norm(&after),
        };
        out!(o, "{}", json(&value)?);
    } else {
        out!(
            o,
            "ellipsoid calibration of {} ({} readings, {k} iterations): x^ = A x + B",
            name,
            pts.len()
        );
        print_matrix(&mut o, "A", &cal.a);
        out!(
            o,
            "{:>8} [{:>15.9}, {:>15.9}, {:>15.9}]",
            "B",
            cal.b.x,
            cal.b.y,
            cal.b.z
        );
        out!(
            o,
            "norm before: mean {:.6} std {:.6}",
            before.mean,
            before.std
        );
        out!(
            o,
            "norm after:  mean {:.6} std {:.6}",
            after.mean,
            after.std
        );
    }
    Ok(o)
}

/// Per-sample dip-angle error in degrees: angle(p_b, Rᵀ s_b) − angle(p_n, s_n).
fn dip_errors(
    pb: &[Vector3<f64>],
    sb: &[Vector3<f64>],
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    r: &Matrix3<f64>,
) -> Vec<f64> {
    let ang =
        |a: &Vector3<f64>, b: &Vector3<f64>| a.cross(b).dot(&a.cross(b)).sqrt().atan2(a.dot(b));
    let reference = ang(p, s);
    pb.iter()
        .zip(sb)
        .map(|(a, b)| (ang(a, &(r.transpose() * b)) - reference).to_degrees())
        .collect()
}

/// The misalignment of the secondary sensor in `file` against the primary one, as text or JSON
/// (`iterations`: the cap, default 1000).
///
/// # Errors
/// A message naming the file (unreadable, malformed, or a degenerate set of readings).
pub fn misalignment(
    file: &Path,
    references: References,
    iterations: Option<usize>,
    solver: Solver,
    as_json: bool,
) -> Result<String, String> {
    let name = file.display();
    let mut o = String::new();
    let rows = read_readings(file, 6)?;
    let pb: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let sb: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[3], r[4], r[5]))
        .collect();
    let (p, s) = match references {
        References::Dip(d) => references_from_dip(d.to_radians()),
        References::Vectors(p, s) => (p, s),
    };
    let mut cfg = MisalignmentConfig::default();
    if let Some(n) = iterations {
        cfg.max_iterations = n;
    }
    let fail = |e: attitude::Error| format!("{name}: misalignment failed: {e}");
    let m = if solver == Solver::GaussNewton {
        solve_gauss_newton(&pb, &sb, &p, &s, &cfg)
    } else {
        solve_iterated(&pb, &sb, &p, &s, &cfg)
    }
    .map_err(fail)?;
    if as_json {
        let value = MisalignmentJson {
            r_mis: matrix_rows(&m.r_mis),
            iterations: m.iterations,
            residual: m.residual,
        };
        out!(o, "{}", json(&value)?);
        return Ok(o);
    }
    let before = dip_residual_rms(&pb, &sb, &p, &s, &Matrix3::identity()).map_err(fail)?;
    let (pu, su) = (normalize(&p).map_err(fail)?, normalize(&s).map_err(fail)?);
    out!(
        o,
        "misalignment of {} ({} samples; reference angle {:.4} deg, dip {:.4} deg)",
        name,
        pb.len(),
        pu.dot(&su).clamp(-1.0, 1.0).acos().to_degrees(),
        90.0 - pu.dot(&su).clamp(-1.0, 1.0).acos().to_degrees()
    );
    print_matrix(&mut o, "R_mis", &m.r_mis);
    out!(
        o,
        "iterations {} ({}; last step {:.3e})",
        m.iterations,
        if m.converged {
            "converged"
        } else {
            "iteration cap reached"
        },
        m.last_step
    );
    let angle = attitude::so3::rotation_angle_between(&m.r_mis, &Matrix3::identity()).to_degrees();
    out!(o, "rotation angle of R_mis {angle:.4} deg");
    let (mb, sdb) = mean_std(&dip_errors(&pb, &sb, &p, &s, &Matrix3::identity()));
    let (ma, sda) = mean_std(&dip_errors(&pb, &sb, &p, &s, &m.r_mis));
    out!(
        o,
        "dip residual RMS (cosine): before {before:.6e} after {:.6e}",
        m.residual
    );
    out!(
        o,
        "dip angle error before: mean {mb:.5} deg std {sdb:.5} deg"
    );
    out!(
        o,
        "dip angle error after:  mean {ma:.5} deg std {sda:.5} deg"
    );
    Ok(o)
}

/// `calibrate gyro-aided --json`: `a` and `b` load into `AhrsConfig::mag_calibration`
/// (`attitude replay --mag-cal FILE`).
#[derive(Serialize)]
struct GyroAidedJson {
    a: [[f64; 3]; 3],
    b: [f64; 3],
    hard_iron: [f64; 3],
    hard_iron_sigma: [f64; 3],
    determined: bool,
}

/// The gyro-aided hard- and soft-iron calibration of the magnetometer of a recording with a
/// gyroscope (BROAD or course layout; `attitude::calibration::gyro_aided`), as text or JSON:
/// `x̂ = A x + B`, the hard iron and its standard deviation, and whether the motion determined
/// it.
///
/// # Errors
/// A message naming the file (unreadable, malformed, no magnetometer, or too few samples).
pub fn gyro_aided(file: &Path, as_json: bool) -> Result<String, String> {
    use attitude::calibration::gyro_aided::{calibrate_gyro_aided, GyroMagSample};
    let name = file.display();
    let rec = crate::recording::Recording::read_path(file).map_err(|e| format!("{name}: {e}"))?;
    if !rec.magnetometer {
        return Err(format!("{name}: the recording has no magnetometer columns"));
    }
    let steps = rec.time_steps();
    let samples: Vec<GyroMagSample<f64>> = rec
        .samples
        .iter()
        .zip(&steps)
        .skip(1)
        .filter_map(|(s, &dt)| {
            s.mag.map(|mag| GyroMagSample {
                gyr: s.gyro,
                mag,
                dt,
            })
        })
        .collect();
    let e = calibrate_gyro_aided(&samples, 0.04)
        .map_err(|e| format!("{name}: calibration failed: {e}"))?;
    let a = Matrix3::from_fn(|i, j| e.calibration.a[i][j]);
    let b = e.calibration.b;
    let mut o = String::new();
    if as_json {
        let value = GyroAidedJson {
            a: matrix_rows(&a),
            b,
            hard_iron: e.hard_iron,
            hard_iron_sigma: e.hard_iron_sigma,
            determined: e.determined,
        };
        out!(o, "{}", json(&value)?);
    } else {
        out!(
            o,
            "gyro-aided calibration of {} ({} samples): x^ = A x + B",
            name,
            samples.len()
        );
        print_matrix(&mut o, "A", &a);
        out!(
            o,
            "{:>8} [{:>15.9}, {:>15.9}, {:>15.9}]",
            "B",
            b[0],
            b[1],
            b[2]
        );
        let (h, sd) = (e.hard_iron, e.hard_iron_sigma);
        out!(
            o,
            "hard iron b = [{:.6}, {:.6}, {:.6}] +- [{:.6}, {:.6}, {:.6}] (1 sigma){}",
            h[0],
            h[1],
            h[2],
            sd[0],
            sd[1],
            sd[2],
            if e.determined {
                ""
            } else {
                "; NOT determined (too little rotation)"
            }
        );
    }
    Ok(o)
}

/// `calibrate field-norm --json`: `a` and `b` load into `AhrsConfig::mag_calibration`
/// (`attitude replay --mag-cal FILE`).
#[derive(Serialize)]
struct FieldNormJson {
    a: [[f64; 3]; 3],
    b: [f64; 3],
    hard_iron: [f64; 3],
    hard_iron_sigma: [f64; 3],
    field_norm: Option<f64>,
    readings: usize,
    accepted: usize,
    determined: bool,
    applied: bool,
    norm_before: NormJson,
    norm_after: NormJson,
}

/// The magnetometer-only online calibration (`attitude::ahrs::mag_calibration::
/// FieldNormCalibration`) over the readings in `file` (the first three columns, in their
/// order, as a stream without a gyroscope), as text or JSON: its final `x̂ = A x + B`, the hard
/// iron and its standard deviation, the field's norm, how many readings passed its gates,
/// whether it is determined and applied, and the norm statistics of all readings before and
/// after the final calibration (`A`'s trace is 3, so the calibrated norm keeps the reading's
/// unit, unlike the ellipsoid fit's unit norm: compare the relative spreads).
///
/// # Errors
/// A message naming the file (unreadable, malformed, or fewer than two readings).
pub fn field_norm(file: &Path, as_json: bool) -> Result<String, String> {
    use attitude::ahrs::mag_calibration::{BlockOutcome, FieldNormCalibration};
    use attitude::calibration::ellipsoid::EllipsoidCalibration;
    let name = file.display();
    let rows = read_readings(file, 3)?;
    let pts: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let mut cal = FieldNormCalibration::<f64>::new();
    let accepted = pts
        .iter()
        .filter(|p| cal.learn(&[p.x, p.y, p.z]) == BlockOutcome::Updated)
        .count();
    let e = cal.estimate();
    let a = Matrix3::from_fn(|i, j| e.calibration.a[i][j]);
    let b = e.calibration.b;
    let fit = EllipsoidCalibration {
        a,
        b: Vector3::new(b[0], b[1], b[2]),
    };
    let before = norm_stats(&pts, None).map_err(|e| format!("{name}: {e}"))?;
    let after = norm_stats(&pts, Some(&fit)).map_err(|e| format!("{name}: {e}"))?;
    let mut o = String::new();
    if as_json {
        let norm = |s: &attitude::calibration::ellipsoid::NormStats<f64>| NormJson {
            mean: s.mean,
            std: s.std,
        };
        let value = FieldNormJson {
            a: matrix_rows(&a),
            b,
            hard_iron: e.hard_iron,
            hard_iron_sigma: e.hard_iron_sigma,
            field_norm: cal.field_norm(),
            readings: pts.len(),
            accepted,
            determined: e.determined,
            applied: e.applied,
            norm_before: norm(&before),
            norm_after: norm(&after),
        };
        out!(o, "{}", json(&value)?);
    } else {
        out!(
            o,
            "field-norm (magnetometer-only, online) calibration of {} ({} readings, {accepted} \
             accepted): x^ = A x + B",
            name,
            pts.len()
        );
        print_matrix(&mut o, "A", &a);
        out!(
            o,
            "{:>8} [{:>15.9}, {:>15.9}, {:>15.9}]",
            "B",
            b[0],
            b[1],
            b[2]
        );
        let (h, sd) = (e.hard_iron, e.hard_iron_sigma);
        out!(
            o,
            "hard iron b = [{:.6}, {:.6}, {:.6}] +- [{:.6}, {:.6}, {:.6}] (1 sigma); {}",
            h[0],
            h[1],
            h[2],
            sd[0],
            sd[1],
            sd[2],
            match (e.determined, e.applied) {
                (true, true) => "determined, applied",
                (true, false) => "determined, not applied (the raw readings are as good)",
                _ => "NOT determined (too little rotation)",
            }
        );
        if let Some(f) = cal.field_norm() {
            out!(o, "field norm {f:.6}");
        }
        for (label, s) in [("before:", &before), ("after: ", &after)] {
            out!(
                o,
                "norm {label} mean {:.6} std {:.6} (relative {:.4})",
                s.mean,
                s.std,
                s.std / s.mean
            );
        }
    }
    Ok(o)
}

/// A known calibration `x̂ = A x + B` from the `a` (3 × 3, row-major) and `b` of a calibrate
/// JSON (ellipsoid, gyro-aided or field-norm).
///
/// # Errors
/// A message for malformed JSON, missing keys or non-finite values.
pub fn parse_calibration_json(
    text: &str,
) -> Result<attitude::ahrs::mag_calibration::Calibration<f64>, String> {
    #[derive(serde::Deserialize)]
    struct Known {
        a: [[f64; 3]; 3],
        b: [f64; 3],
    }
    let k: Known = serde_json::from_str(text).map_err(|e| format!("not a calibration: {e}"))?;
    if !k.a.iter().flatten().chain(&k.b).all(|x| x.is_finite()) {
        return Err("the calibration has non-finite values".into());
    }
    Ok(attitude::ahrs::mag_calibration::Calibration { a: k.a, b: k.b })
}
