//! `attitude calibrate`'s logic (`attitude_cli::calibrate`) and the reading-table reader: errors
//! naming the line and column, the JSON layouts and their numbers, degenerate files.

use attitude::calibration::ellipsoid::{calibrate_ellipsoid, norm_stats};
use attitude::so3::{Matrix3, Vector3};
use attitude_cli::calibrate::{ellipsoid, misalignment, References, Solver};
use attitude_cli::recording::read_readings;
use std::path::Path;

fn tmp(name: &str, text: &str) -> String {
    let p = std::env::temp_dir().join(format!("calibrate-test-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn data(name: &str) -> String {
    format!("{}/../tests/data/course/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Extracts every number of a JSON text in order (enough to check our flat layouts).
fn numbers(json: &str) -> Vec<f64> {
    json.split(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .filter(|t| !t.is_empty() && t.chars().any(|c| c.is_ascii_digit()))
        .map(|t| t.parse().unwrap())
        .collect()
}

#[test]
fn reader_errors_name_the_line() {
    let f = tmp("a", "x,y,z\n1,2,3\n\n4 5 abc\n");
    assert_eq!(
        read_readings(Path::new(&f), 3).unwrap_err(),
        format!("{f}:4: column 3: not a number: 'abc'")
    );
    let f = tmp("b", "1 2 3\n4, 5\n");
    assert_eq!(
        read_readings(Path::new(&f), 3).unwrap_err(),
        format!("{f}:2: expected at least 3 columns, found 2")
    );
    let f = tmp("c", "1 2 3 4 5 6\n1 2 3 4 5 6 7\n");
    assert!(read_readings(Path::new(&f), 6)
        .unwrap_err()
        .starts_with(&format!("{f}:2: 7 columns")));
    let f = tmp("d", "# comment\n1 2 inf\n");
    assert!(read_readings(Path::new(&f), 3)
        .unwrap_err()
        .starts_with(&format!("{f}:2: value is not finite")));
    let f = tmp("e", "a b c\n");
    assert_eq!(
        read_readings(Path::new(&f), 3).unwrap_err(),
        format!("{f}: no data lines")
    );
    // Header, commas and whitespace mixed.
    let f = tmp("f", "acc_x acc_y acc_z\n1, 2,3\n 4\t5 6 \n");
    assert_eq!(
        read_readings(Path::new(&f), 3).unwrap(),
        vec![vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]]
    );
    assert!(read_readings(Path::new("/nonexistent/file.csv"), 3).is_err());
}

/// `--json` for ellipsoid: the key layout of the issue, numbers equal to the library's.
#[test]
fn ellipsoid_json() {
    let f = tmp(
        "h",
        &std::fs::read_to_string(data("H_tumble_raw_counts.csv")).unwrap(),
    );
    let out = ellipsoid(Path::new(&f), None, true).unwrap();
    let keys: Vec<&str> = out.split('"').skip(1).step_by(2).collect();
    assert_eq!(
        keys,
        [
            "a",
            "b",
            "norm_before",
            "mean",
            "std",
            "norm_after",
            "mean",
            "std"
        ]
    );
    assert!(out.starts_with("{\"a\": [[") && out.trim_end().ends_with("}}"));
    let rows = read_readings(Path::new(&f), 3).unwrap();
    let pts: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let c = calibrate_ellipsoid(&pts, 20).unwrap();
    let after = norm_stats(&pts, Some(&c)).unwrap();
    let n = numbers(&out);
    assert_eq!(n.len(), 16);
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(n[3 * i + j], c.a[(i, j)]); // row-major
        }
    }
    assert_eq!(&n[9..12], c.b.as_slice());
    assert_eq!((n[14], n[15]), (after.mean, after.std));
    // The text output has the statistics too.
    let text = ellipsoid(Path::new(&f), None, false).unwrap();
    assert!(text.contains("norm before") && text.contains("norm after"));
}

/// `--json` for misalignment on the course's noise-free data: the key layout, a row-major
/// `r_mis` equal to the true misalignment (1e-14), and the iteration count.
#[test]
fn misalignment_json() {
    let f = data("G_misalignment_data_sigma0.csv");
    let refs = References::Vectors(
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(
            0.477_917_769_071_174_1,
            0.111_849_968_879_239_65,
            0.871_254_377_588_856,
        ),
    );
    let f = Path::new(&f);
    let out = misalignment(f, refs, None, Solver::Iterated, true).unwrap();
    let keys: Vec<&str> = out.split('"').skip(1).step_by(2).collect();
    assert_eq!(keys, ["r_mis", "iterations", "residual"]);
    let n = numbers(&out);
    assert_eq!(n.len(), 11);
    let r_true = rexp_true();
    for i in 0..3 {
        for j in 0..3 {
            assert!((n[3 * i + j] - r_true[(i, j)]).abs() < 1e-14);
        }
    }
    assert!(n[9] > 100.0 && n[9] < 200.0 && n[10] < 1e-14);
    // The cap is honoured.
    let capped = misalignment(f, refs, Some(5), Solver::Iterated, true).unwrap();
    assert_eq!(numbers(&capped)[9], 5.0);
    // Gauss–Newton: the same answer on noise-free data, in a few iterations.
    let n = numbers(&misalignment(f, refs, None, Solver::GaussNewton, true).unwrap());
    for i in 0..3 {
        for j in 0..3 {
            assert!((n[3 * i + j] - r_true[(i, j)]).abs() < 1e-14);
        }
    }
    assert!(n[9] < 10.0);
    // --dip text mode runs and reports before/after.
    let text = misalignment(f, References::Dip(60.6), None, Solver::Iterated, false).unwrap();
    assert!(text.contains("dip angle error before") && text.contains("after"));
}

fn rexp_true() -> Matrix3<f64> {
    let r = [2f64, -3.0, 5.0].map(|x| x.to_radians());
    attitude::so3::rexp(&Vector3::new(-r[0], -r[1], -r[2]), 1.0)
}

/// A degenerate file (all readings equal) is an error, not a panic.
#[test]
fn degenerate_file() {
    let f = tmp(
        "g",
        "1 2 3 4 5 6\n1 2 3 4 5 6\n1 2 3 4 5 6\n1 2 3 4 5 6\n1 2 3 4 5 6\n",
    );
    let f = Path::new(&f);
    let e = misalignment(f, References::Dip(60.0), None, Solver::Iterated, false).unwrap_err();
    assert!(e.contains("misalignment failed"), "{e}");
    let e = ellipsoid(f, None, false).unwrap_err();
    assert!(e.contains("calibration failed"), "{e}");
}

/// `field-norm` on the course tumble's magnetometer (columns 4-6 of file H, 1000 readings in
/// their order, no gyroscope): determined and applied, the relative norm spread of all readings
/// with its final calibration within 1.5x that of the offline ellipsoid fit on all of them, and
/// the JSON's `a`, `b` load as a known calibration.
#[test]
fn field_norm_json() {
    let text = std::fs::read_to_string(data("H_tumble_raw_counts.csv")).unwrap();
    let mag: String = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(3).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    let f = tmp("h-mag", &mag);
    let out = attitude_cli::calibrate::field_norm(Path::new(&f), true).unwrap();
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["determined"], true, "{out}");
    assert_eq!(v["applied"], true, "{out}");
    assert_eq!(v["readings"], 1000);
    let rel = |k: &str| v[k]["std"].as_f64().unwrap() / v[k]["mean"].as_f64().unwrap();
    let rows = read_readings(Path::new(&f), 3).unwrap();
    let pts: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let offline = norm_stats(&pts, Some(&calibrate_ellipsoid(&pts, 20).unwrap())).unwrap();
    let offline = offline.std / offline.mean;
    println!(
        "course H magnetometer: raw {:.4}, field-norm {:.4}, ellipsoid {offline:.4} (relative spreads), {} readings accepted",
        rel("norm_before"),
        rel("norm_after"),
        v["accepted"]
    );
    assert!(rel("norm_after") < 1.5 * offline && rel("norm_before") > 5.0 * offline);
    let known = attitude_cli::calibrate::parse_calibration_json(&out).unwrap();
    for i in 0..3 {
        assert_eq!(known.b[i], v["b"][i].as_f64().unwrap());
        for j in 0..3 {
            assert_eq!(known.a[i][j], v["a"][i][j].as_f64().unwrap());
        }
    }
    let text = attitude_cli::calibrate::field_norm(Path::new(&f), false).unwrap();
    assert!(text.contains("determined, applied") && text.contains("norm after"));
}
