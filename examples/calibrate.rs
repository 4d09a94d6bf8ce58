//! Sensor calibration from a file of readings.
//!
//! ```text
//! cargo run --release --example calibrate -- ellipsoid FILE [--iterations K] [--json]
//! cargo run --release --example calibrate -- misalignment FILE
//!     (--dip DEG | --primary-ref X,Y,Z --secondary-ref X,Y,Z) [--iterations N] [--json]
//! ```
//!
//! FILE holds one reading per line, whitespace- or comma-separated; an optional header line
//! (the first line, if it is not numeric), blank lines and `#` comments are skipped.
//!
//! * `ellipsoid`: the first three columns are one 3-axis sensor (any unit). Prints `x̂ = A x + B`
//!   (Dorveaux iterated least squares, K = 20 by default) and the norm mean/std before and after.
//!   JSON: `{"a": [[..],[..],[..]], "b": [..], "norm_before": {"mean": m, "std": s},
//!   "norm_after": {"mean": m, "std": s}}`.
//! * `misalignment`: columns 1–3 are the primary (accelerometer) body readings, 4–6 the secondary
//!   (magnetometer). The references are the inertial directions of both (any scale; only their
//!   angle matters) or `--dip DEG`, which means primary `[0, 0, 1]` (gravity *direction*, down,
//!   the course's convention) and secondary `[cos dip, 0, sin dip]`; an accelerometer that
//!   measures specific force (reads up at rest) needs `--primary-ref 0,0,-1`. `--iterations` is
//!   the iteration cap (default 1000). Prints `R_mis` (measured secondary = `R_mis` · true; align
//!   with `R_misᵀ m`), the iterations, the RMS dip residual, and the dip-angle error statistics
//!   before and after. JSON: `{"r_mis": [[..],[..],[..]] (row-major), "iterations": n,
//!   "residual": x}`. `--solver gauss-newton` uses the faster Gauss–Newton solver of the same
//!   problem instead of the course's iterated one (default `iterated`).

use attitude::calibration::ellipsoid::{calibrate_ellipsoid, norm_stats, DEFAULT_ITERATIONS};
use attitude::calibration::misalignment::{
    dip_residual_rms, references_from_dip, solve_gauss_newton, solve_iterated, MisalignmentConfig,
};
use attitude::so3::{normalize, Matrix3, Vector3};
use std::fmt::Write as _;
use std::process::ExitCode;

/// `writeln!` into a `String` (which cannot fail).
macro_rules! out {
    ($o:expr, $($t:tt)*) => {{
        let _ = writeln!($o, $($t)*);
    }};
}

const USAGE: &str = "usage:
  calibrate ellipsoid FILE [--iterations K] [--json]
  calibrate misalignment FILE (--dip DEG | --primary-ref X,Y,Z --secondary-ref X,Y,Z) [--iterations N] [--solver iterated|gauss-newton] [--json]";

struct Args {
    mode: String,
    file: String,
    iterations: Option<usize>,
    json: bool,
    dip: Option<f64>,
    primary_ref: Option<Vector3<f64>>,
    secondary_ref: Option<Vector3<f64>>,
    gauss_newton: bool,
}

fn parse_vec(s: &str, what: &str) -> Result<Vector3<f64>, String> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
            Ok(Vector3::new(v[0], v[1], v[2]))
        }
        _ => Err(format!(
            "{what}: expected X,Y,Z (three finite numbers), got '{s}'"
        )),
    }
}

fn parse_args(args: impl IntoIterator<Item = String>) -> Result<Args, String> {
    let mut it = args.into_iter();
    let mut pos = Vec::new();
    let mut a = Args {
        mode: String::new(),
        file: String::new(),
        iterations: None,
        json: false,
        dip: None,
        primary_ref: None,
        secondary_ref: None,
        gauss_newton: false,
    };
    while let Some(arg) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--json" => a.json = true,
            "--iterations" => {
                let v = value("--iterations")?;
                a.iterations = Some(
                    v.parse()
                        .map_err(|_| format!("--iterations: not a count: '{v}'"))?,
                );
            }
            "--dip" => {
                let v = value("--dip")?;
                let d: f64 = v
                    .parse()
                    .map_err(|_| format!("--dip: not a number: '{v}'"))?;
                if !d.is_finite() || d.abs() >= 90.0 {
                    return Err(format!(
                        "--dip: must be strictly between -90 and 90 deg, got {v}"
                    ));
                }
                a.dip = Some(d);
            }
            "--primary-ref" => {
                a.primary_ref = Some(parse_vec(&value("--primary-ref")?, "--primary-ref")?)
            }
            "--secondary-ref" => {
                a.secondary_ref = Some(parse_vec(&value("--secondary-ref")?, "--secondary-ref")?)
            }
            "--solver" => match value("--solver")?.as_str() {
                "iterated" => a.gauss_newton = false,
                "gauss-newton" => a.gauss_newton = true,
                v => return Err(format!("--solver: iterated or gauss-newton, got '{v}'")),
            },
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with("--") => return Err(format!("unknown option {s}")),
            _ => pos.push(arg),
        }
    }
    if pos.len() != 2 {
        return Err("expected a mode and a FILE".into());
    }
    a.mode = pos[0].clone();
    a.file = pos[1].clone();
    match a.mode.as_str() {
        "ellipsoid" => {
            if a.dip.is_some() || a.primary_ref.is_some() || a.secondary_ref.is_some() {
                return Err("ellipsoid takes no references".into());
            }
            if a.gauss_newton {
                return Err("--solver applies to misalignment only".into());
            }
        }
        "misalignment" => {
            match (a.dip, a.primary_ref, a.secondary_ref) {
                (Some(_), None, None) | (None, Some(_), Some(_)) => {}
                _ => return Err(
                    "misalignment needs either --dip DEG or both --primary-ref and --secondary-ref"
                        .into(),
                ),
            }
        }
        m => return Err(format!("unknown mode '{m}' (ellipsoid or misalignment)")),
    }
    Ok(a)
}

/// Reads rows of at least `min_cols` numbers; errors name the file and line.
fn read_rows(path: &str, min_cols: usize) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut seen_line = false;
    let mut width = None;
    for (i, line) in text.lines().enumerate() {
        let ln = i + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let parsed: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        let first = !seen_line;
        seen_line = true;
        let vals = match parsed {
            Ok(v) => v,
            Err(_) if first => continue, // header line
            Err(_) => {
                let bad = fields
                    .iter()
                    .find(|f| f.parse::<f64>().is_err())
                    .unwrap_or(&"");
                return Err(format!("{path}:{ln}: not a number: '{bad}'"));
            }
        };
        if let Some(x) = vals.iter().find(|x| !x.is_finite()) {
            return Err(format!("{path}:{ln}: value is not finite: {x}"));
        }
        if vals.len() < min_cols {
            return Err(format!(
                "{path}:{ln}: expected at least {min_cols} columns, found {}",
                vals.len()
            ));
        }
        match width {
            None => width = Some(vals.len()),
            Some(w) if w != vals.len() => {
                return Err(format!(
                    "{path}:{ln}: {} columns, but the first data line has {w}",
                    vals.len()
                ))
            }
            _ => {}
        }
        rows.push(vals);
    }
    if rows.is_empty() {
        return Err(format!("{path}: no data lines"));
    }
    Ok(rows)
}

fn json_matrix(m: &Matrix3<f64>) -> String {
    let row = |i: usize| format!("[{:?}, {:?}, {:?}]", m[(i, 0)], m[(i, 1)], m[(i, 2)]);
    format!("[{}, {}, {}]", row(0), row(1), row(2))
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

fn ellipsoid(a: &Args) -> Result<String, String> {
    let mut o = String::new();
    let rows = read_rows(&a.file, 3)?;
    let pts: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let k = a.iterations.unwrap_or(DEFAULT_ITERATIONS);
    let cal =
        calibrate_ellipsoid(&pts, k).map_err(|e| format!("{}: calibration failed: {e}", a.file))?;
    let before = norm_stats(&pts, None).map_err(|e| e.to_string())?;
    let after = norm_stats(&pts, Some(&cal)).map_err(|e| e.to_string())?;
    if a.json {
        out!(
            o,
            "{{\"a\": {}, \"b\": [{:?}, {:?}, {:?}], \"norm_before\": {{\"mean\": {:?}, \"std\": {:?}}}, \"norm_after\": {{\"mean\": {:?}, \"std\": {:?}}}}}",
            json_matrix(&cal.a),
            cal.b.x,
            cal.b.y,
            cal.b.z,
            before.mean,
            before.std,
            after.mean,
            after.std
        );
    } else {
        out!(
            o,
            "ellipsoid calibration of {} ({} readings, {k} iterations): x^ = A x + B",
            a.file,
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

fn misalignment(a: &Args) -> Result<String, String> {
    let mut o = String::new();
    let rows = read_rows(&a.file, 6)?;
    let pb: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let sb: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(r[3], r[4], r[5]))
        .collect();
    let (p, s) = match a.dip {
        Some(d) => references_from_dip(d.to_radians()),
        None => (a.primary_ref.unwrap(), a.secondary_ref.unwrap()),
    };
    let mut cfg = MisalignmentConfig::default();
    if let Some(n) = a.iterations {
        cfg.max_iterations = n;
    }
    let fail = |e: attitude::Error| format!("{}: misalignment failed: {e}", a.file);
    let m = if a.gauss_newton {
        solve_gauss_newton(&pb, &sb, &p, &s, &cfg)
    } else {
        solve_iterated(&pb, &sb, &p, &s, &cfg)
    }
    .map_err(fail)?;
    if a.json {
        out!(
            o,
            "{{\"r_mis\": {}, \"iterations\": {}, \"residual\": {:?}}}",
            json_matrix(&m.r_mis),
            m.iterations,
            m.residual
        );
        return Ok(o);
    }
    let before = dip_residual_rms(&pb, &sb, &p, &s, &Matrix3::identity()).map_err(fail)?;
    let (pu, su) = (normalize(&p).map_err(fail)?, normalize(&s).map_err(fail)?);
    out!(
        o,
        "misalignment of {} ({} samples; reference angle {:.4} deg, dip {:.4} deg)",
        a.file,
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

fn run(args: &Args) -> Result<String, String> {
    if args.mode == "ellipsoid" {
        ellipsoid(args)
    } else {
        misalignment(args)
    }
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("error: {e}");
            }
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let r = run(&args);
    match r {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    //! Run by `cargo test` (Cargo.toml sets `test = true` for this example).
    use super::*;

    fn tmp(name: &str, text: &str) -> String {
        let p = std::env::temp_dir().join(format!("calibrate-test-{}-{name}", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    }

    fn args(v: &[&str]) -> Result<Args, String> {
        parse_args(v.iter().map(|s| s.to_string()))
    }

    fn data(name: &str) -> String {
        format!("{}/tests/data/course/{name}", env!("CARGO_MANIFEST_DIR"))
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
            read_rows(&f, 3).unwrap_err(),
            format!("{f}:4: not a number: 'abc'")
        );
        let f = tmp("b", "1 2 3\n4, 5\n");
        assert_eq!(
            read_rows(&f, 3).unwrap_err(),
            format!("{f}:2: expected at least 3 columns, found 2")
        );
        let f = tmp("c", "1 2 3 4 5 6\n1 2 3 4 5 6 7\n");
        assert!(read_rows(&f, 6)
            .unwrap_err()
            .starts_with(&format!("{f}:2: 7 columns")));
        let f = tmp("d", "# comment\n1 2 inf\n");
        assert!(read_rows(&f, 3)
            .unwrap_err()
            .starts_with(&format!("{f}:2: value is not finite")));
        let f = tmp("e", "a b c\n");
        assert_eq!(read_rows(&f, 3).unwrap_err(), format!("{f}: no data lines"));
        // Header, commas and whitespace mixed.
        let f = tmp("f", "acc_x acc_y acc_z\n1, 2,3\n 4\t5 6 \n");
        assert_eq!(
            read_rows(&f, 3).unwrap(),
            vec![vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]]
        );
        assert!(read_rows("/nonexistent/file.csv", 3).is_err());
    }

    #[test]
    fn argument_errors() {
        assert!(args(&["ellipsoid"]).is_err());
        assert!(args(&["misalignment", "f"]).is_err());
        assert!(args(&["misalignment", "f", "--dip", "95"]).is_err());
        assert!(args(&["misalignment", "f", "--primary-ref", "0,0,1"]).is_err());
        assert!(args(&["misalignment", "f", "--dip", "60", "--primary-ref", "0,0,1"]).is_err());
        assert!(args(&[
            "misalignment",
            "f",
            "--primary-ref",
            "0,0",
            "--secondary-ref",
            "1,0,0"
        ])
        .is_err());
        assert!(args(&["ellipsoid", "f", "--iterations", "-3"]).is_err());
        assert!(args(&["ellipsoid", "f", "--dip", "60"]).is_err());
        assert!(args(&["foo", "f"]).is_err());
        assert!(args(&["misalignment", "f", "--dip", "60", "--solver", "newton"]).is_err());
        assert!(args(&["ellipsoid", "f", "--solver", "gauss-newton"]).is_err());
        assert!(args(&[
            "misalignment",
            "f",
            "--dip",
            "60",
            "--iterations",
            "5",
            "--json"
        ])
        .is_ok());
    }

    /// `--json` for ellipsoid: the key layout of the issue, numbers equal to the library's.
    #[test]
    fn ellipsoid_json() {
        let f = tmp(
            "h",
            &std::fs::read_to_string(data("H_tumble_raw_counts.csv")).unwrap(),
        );
        let out = run(&args(&["ellipsoid", &f, "--json"]).unwrap()).unwrap();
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
        let rows = read_rows(&f, 3).unwrap();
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
        let text = run(&args(&["ellipsoid", &f]).unwrap()).unwrap();
        assert!(text.contains("norm before") && text.contains("norm after"));
    }

    /// `--json` for misalignment on the course's noise-free data: the key layout, a row-major
    /// `r_mis` equal to the true misalignment (1e-14), and the iteration count.
    #[test]
    fn misalignment_json() {
        let f = data("G_misalignment_data_sigma0.csv");
        let a = args(&[
            "misalignment",
            &f,
            "--primary-ref",
            "0,0,1",
            "--secondary-ref",
            "0.47791776907117411,0.11184996887923965,0.87125437758885604",
            "--json",
        ])
        .unwrap();
        let out = run(&a).unwrap();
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
        let mut a = a;
        a.iterations = Some(5);
        assert_eq!(numbers(&run(&a).unwrap())[9], 5.0);
        // Gauss–Newton: the same answer on noise-free data, in a few iterations.
        a.iterations = None;
        a.gauss_newton = true;
        let n = numbers(&run(&a).unwrap());
        for i in 0..3 {
            for j in 0..3 {
                assert!((n[3 * i + j] - r_true[(i, j)]).abs() < 1e-14);
            }
        }
        assert!(n[9] < 10.0);
        // --dip text mode runs and reports before/after.
        let text = run(&args(&["misalignment", &f, "--dip", "60.6"]).unwrap()).unwrap();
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
        let e = run(&args(&["misalignment", &f, "--dip", "60"]).unwrap()).unwrap_err();
        assert!(e.contains("misalignment failed"), "{e}");
        let e = run(&args(&["ellipsoid", &f]).unwrap()).unwrap_err();
        assert!(e.contains("calibration failed"), "{e}");
    }
}
