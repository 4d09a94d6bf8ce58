//! The `attitude` binary as a user runs it: help on every subcommand (exit 0), bad flags and
//! values (exit 2 with a message), malformed files (exit 1, the line and column named), never a
//! panic (exit 101); `replay DIR --out DIR` with its summary table, and `eval` agreeing with the
//! replay's own metrics.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn attitude(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_attitude"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn data(path: &str) -> String {
    format!("{}/../tests/data/{path}", env!("CARGO_MANIFEST_DIR"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A fresh scratch folder under the target directory.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn help_on_every_subcommand() {
    for args in [
        &["--help"][..],
        &["study", "--help"],
        &["study", "precision", "--help"],
        &["replay", "--help"],
        &["calibrate", "--help"],
        &["calibrate", "ellipsoid", "--help"],
        &["calibrate", "misalignment", "--help"],
        &["calibrate", "gyro-aided", "--help"],
        &["eval", "--help"],
    ] {
        let o = attitude(args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).contains("Usage: attitude"), "{args:?}");
    }
}

#[test]
fn bad_flags_and_values_exit_2_with_a_message() {
    let file = data("course/C_trajectory_noise1.csv");
    let mis = data("course/G_misalignment_data_sigma0.csv");
    for (args, says) in [
        (&[][..], "Usage"),
        (&["frobnicate"], "unrecognized subcommand"),
        (
            &["replay", "--bogus", &file],
            "unexpected argument '--bogus'",
        ),
        (&["replay", &file, "--scalar"], "a value is required"),
        (&["replay", &file, "--scalar", "f16"], "invalid value 'f16'"),
        (&["replay", &file, "--max-gap", "0"], "positive number"),
        (&["replay", &file, "--frame", "xyz"], "invalid value 'xyz'"),
        (&["replay"], "required"),
        (&["study", "--duration", "0"], "positive number"),
        (&["study", "--noisy", "--noise-free"], "cannot be used with"),
        (&["study", "precision", "--max-steps", "5"], "not in 100"),
        (&["calibrate", "misalignment", &mis], "required"),
        (
            &["calibrate", "misalignment", &mis, "--dip", "95"],
            "strictly between",
        ),
        (
            &["calibrate", "misalignment", &mis, "--primary-ref", "0,0,1"],
            "--secondary-ref",
        ),
        (
            &[
                "calibrate",
                "misalignment",
                &mis,
                "--dip",
                "60",
                "--primary-ref",
                "0,0,1",
                "--secondary-ref",
                "1,0,0",
            ],
            "cannot be used with",
        ),
        (
            &[
                "calibrate",
                "misalignment",
                &mis,
                "--primary-ref",
                "0,0",
                "--secondary-ref",
                "1,0,0",
            ],
            "X,Y,Z",
        ),
        (
            &["calibrate", "ellipsoid", &mis, "--iterations", "-3"],
            "unexpected argument",
        ),
        (
            &["calibrate", "ellipsoid", &mis, "--dip", "60"],
            "unexpected argument",
        ),
        (
            &[
                "calibrate",
                "misalignment",
                &mis,
                "--dip",
                "60",
                "--solver",
                "newton",
            ],
            "invalid value 'newton'",
        ),
        (&["eval", &file], "required"),
    ] {
        let o = attitude(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn malformed_files_name_line_and_column() {
    let dir = scratch("malformed");
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,0,0,0,0,0,9.8\n0.01,0,zero,0,0,0,9.8\n",
    )
    .unwrap();
    let bad = bad.to_str().unwrap();
    let o = attitude(&["replay", bad]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("line 3, column 3: not a number"),
        "{}",
        stderr(&o)
    );
    let o = attitude(&["replay", "/nonexistent/recording.csv"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot open"), "{}", stderr(&o));
    // eval: the recording has no ground truth, the estimates are malformed
    let o = attitude(&["eval", bad, bad]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("line 3, column 3"), "{}", stderr(&o));
    let readings = dir.join("readings.txt");
    std::fs::write(&readings, "1 2 3\n4 five 6\n").unwrap();
    let o = attitude(&["calibrate", "ellipsoid", readings.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(":2: column 2: not a number: 'five'"),
        "{}",
        stderr(&o)
    );
}

/// A folder in, a folder of estimates out (the same bytes as one file at a time), and a
/// summary table with the BROAD metrics per file and their mean.
#[test]
fn replay_folder_writes_estimates_and_a_summary() {
    let dir = scratch("replay-folder");
    let (input, out) = (dir.join("in"), dir.join("out"));
    std::fs::create_dir_all(&input).unwrap();
    let trial = "16_undisturbed_fast_translation_B.csv.gz";
    std::fs::copy(data(&format!("broad/{trial}")), input.join(trial)).unwrap();
    std::fs::copy(
        data("course/C_trajectory_noise1.csv"),
        input.join("course.csv"),
    )
    .unwrap();
    let o = attitude(&[
        "replay",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--scalar",
        "f32",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(
        table.contains("| 16_undisturbed_fast_translation_B.csv.gz | 53392 | 0 | 0.6885 | 0.4522 | 0.5192 | 0.5192 |"),
        "{table}"
    );
    assert!(
        table.contains("| course.csv | 3330 | 0 | – | – | – | – |"),
        "{table}"
    );
    assert!(table.contains("| mean of 1 | | | 0.6885 |"), "{table}");
    let single = dir.join("single.csv");
    let o = attitude(&[
        "replay",
        input.join(trial).to_str().unwrap(),
        "--out",
        single.to_str().unwrap(),
        "--scalar",
        "f32",
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        std::fs::read(single).unwrap(),
        std::fs::read(out.join("16_undisturbed_fast_translation_B.csv")).unwrap()
    );
    assert!(out.join("course.csv").is_file());
    // a folder needs --out
    let o = attitude(&["replay", input.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--out DIR"), "{}", stderr(&o));
}

/// `eval` scores the replay's output file with the figures the replay itself reported
/// (the BROAD f32 figures of trial 02: 1.3090 / 1.2449 / 0.4047), in either frame.
#[test]
fn eval_scores_a_replay_output() {
    let dir = scratch("eval");
    let trial = data("broad/02_undisturbed_slow_rotation_B.csv.gz");
    for frame in ["ned", "enu"] {
        let estimates = dir.join(format!("02-{frame}.csv"));
        let estimates = estimates.to_str().unwrap();
        let o = attitude(&[
            "replay", &trial, "--scalar", "f32", "--frame", frame, "--out", estimates,
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let o = attitude(&["eval", &trial, estimates, "--frame", frame]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(
            stdout(&o).contains("total 1.3090  heading 1.2449  inclination 0.4047"),
            "{}",
            stdout(&o)
        );
        let o = attitude(&["eval", &trial, estimates, "--frame", frame, "--json"]);
        let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(json["rows"], 53240);
        assert_eq!(json["evaluated"], 32280);
        assert!((json["total"].as_f64().unwrap() - 1.3090).abs() < 5e-5);
    }
    // a different number of rows is an error
    let short = dir.join("short.csv");
    std::fs::write(&short, "t,qw,qx,qy,qz\n0,1,0,0,0\n").unwrap();
    let o = attitude(&["eval", &trial, short.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("53240 rows, the estimates 1"),
        "{}",
        stderr(&o)
    );
}

/// `calibrate` through the binary: the text report and valid JSON.
#[test]
fn calibrate_through_the_binary() {
    let file = data("course/H_tumble_raw_counts.csv");
    let o = attitude(&["calibrate", "ellipsoid", &file, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((json["norm_after"]["mean"].as_f64().unwrap() - 0.99732).abs() < 1e-5);
    let file = data("course/G_misalignment_data_sigma0.01.csv");
    let o = attitude(&["calibrate", "misalignment", &file, "--dip", "60.6"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("iterations 160"), "{}", stdout(&o));
}

/// The study's JSON is valid and has every row, and the plots are SVG line charts.
#[test]
fn study_json_is_valid_and_names_every_row() {
    let plots = scratch("study-plots");
    let o = attitude(&[
        "study",
        "--json",
        "--noise-free",
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["sets"].as_array().unwrap().len(), 1);
    assert_eq!(json["sets"][0]["rows"].as_array().unwrap().len(), 30);
    // 4 types on the course set and on each of the 3 shipped trials
    assert_eq!(json["ahrs"].as_array().unwrap().len(), 16);
    for name in [
        "euler-error-noise-free.svg",
        "orthonormality-noise-free.svg",
    ] {
        let svg = std::fs::read_to_string(Path::new(&plots).join(name)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("polyline"),
            "{name}"
        );
    }
}

/// The shipped trial 02: its header and its rows as numbers.
fn trial02_rows() -> (String, Vec<Vec<f64>>) {
    use std::io::BufRead;
    let f = std::fs::File::open(data("broad/02_undisturbed_slow_rotation_B.csv.gz")).unwrap();
    let mut lines = std::io::BufReader::new(flate2::read::GzDecoder::new(f))
        .lines()
        .map(Result::unwrap);
    let header = lines.next().unwrap();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Writes `header` and `rows` (each number in its shortest round-trip form) to `path`.
fn write_rows(path: &Path, header: &str, rows: &[Vec<f64>]) {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(out, "{header}").unwrap();
    for v in rows {
        let text: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        writeln!(out, "{}", text.join(",")).unwrap();
    }
}

/// Issue 13's distortion `m' = S m + b` (`b = [0.20, −0.10, 0.15]·|B|`, `|B|` the mean norm of
/// the first 2000 readings) applied to the shipped trial 02, written to `path`; returns `b`.
fn distorted_trial(path: &Path) -> [f64; 3] {
    let (header, mut rows) = trial02_rows();
    let norms: Vec<f64> = rows[..2000]
        .iter()
        .map(|v| (v[7] * v[7] + v[8] * v[8] + v[9] * v[9]).sqrt())
        .collect();
    let norm = norms.iter().sum::<f64>() / norms.len() as f64;
    let b = [0.20 * norm, -0.10 * norm, 0.15 * norm];
    let s = [[1.10, 0.05, 0.0], [0.05, 0.92, 0.03], [0.0, 0.03, 1.00]];
    for v in &mut rows {
        let m = [v[7], v[8], v[9]];
        for i in 0..3 {
            v[7 + i] = s[i][0] * m[0] + s[i][1] * m[1] + s[i][2] * m[2] + b[i];
        }
    }
    write_rows(path, &header, &rows);
    b
}

/// The gyro-aided offline calibration on a distorted magnetometer, end to end: its hard iron is
/// within 2 % of |B| of the truth, and `replay --mag-cal` with its JSON brings the 9D total
/// back to the undistorted figure (1.309°; 44° uncalibrated) within 0.3°. A bad `--mag-cal`
/// file exits 1 with a message.
#[test]
fn gyro_aided_calibration_loads_into_replay() {
    let dir = scratch("gyro-aided");
    let trial = dir.join("02_distorted.csv");
    let b = distorted_trial(&trial);
    let norm = (b[0] / 0.20).abs();
    let o = attitude(&["calibrate", "gyro-aided", "--json", trial.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let hard: Vec<f64> = (0..3)
        .map(|i| json["hard_iron"][i].as_f64().unwrap())
        .collect();
    let error = ((hard[0] - b[0]).powi(2) + (hard[1] - b[1]).powi(2) + (hard[2] - b[2]).powi(2))
        .sqrt()
        / norm;
    println!("hard iron {hard:?}, truth {b:?}: error {error:.4} |B|");
    assert!(error < 0.02, "hard-iron error {error} |B|");
    let cal = dir.join("cal.json");
    std::fs::write(&cal, stdout(&o)).unwrap();
    let total = |extra: &[&str]| -> f64 {
        let mut args = vec!["replay", "--scalar", "f32", "--frame", "enu"];
        args.extend_from_slice(extra);
        let out = dir.join("estimates.csv");
        args.extend_from_slice(&["--out", out.to_str().unwrap(), trial.to_str().unwrap()]);
        let o = attitude(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let e = stderr(&o);
        let at = e.find("9D total ").expect("BROAD metrics") + 9;
        e[at..].split(',').next().unwrap().trim().parse().unwrap()
    };
    let raw = total(&["--mag-cal", "off"]);
    let calibrated = total(&["--mag-cal", cal.to_str().unwrap()]);
    println!("9D total: uncalibrated {raw:.3}°, with the gyro-aided calibration {calibrated:.3}°");
    assert!(raw > 20.0, "the distortion must matter: {raw}");
    assert!((calibrated - 1.309).abs() < 0.3, "{calibrated}");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"a\": [1, 2]}").unwrap();
    let o = attitude(&[
        "replay",
        "--mag-cal",
        bad.to_str().unwrap(),
        trial.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--mag-cal"), "{}", stderr(&o));
}

/// The online magnetometer calibration (`replay --mag-cal on`, the replay's default) on the
/// same distorted trial 02: it is applied during the movement, so the whole-phase 9D total
/// falls well below the uncalibrated 44° (docs/accuracy.md: 24.1° in f32; issue 13's target,
/// +1° over the undistorted 1.309°, is not met), and on the undistorted trial it is never
/// applied, so the figure is exactly that with it off. I8F24 makes the same gating decisions:
/// within 0.05° of f32 (issue 13's target; measured 24.0840 against 24.0852).
#[test]
fn online_calibration_on_a_distorted_trial() {
    let dir = scratch("online-calibration");
    let trial = dir.join("02_distorted.csv");
    distorted_trial(&trial);
    let total_in = |scalar: &str, extra: &[&str], file: &str| -> f64 {
        let mut args = vec!["replay", "--scalar", scalar, "--frame", "enu"];
        args.extend_from_slice(extra);
        let out = dir.join("estimates.csv");
        args.extend_from_slice(&["--out", out.to_str().unwrap(), file]);
        let o = attitude(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let e = stderr(&o);
        let at = e.find("9D total ").expect("BROAD metrics") + 9;
        e[at..].split(',').next().unwrap().trim().parse().unwrap()
    };
    let total = |extra: &[&str], file: &str| total_in("f32", extra, file);
    let distorted = trial.to_str().unwrap();
    let (off, on) = (
        total(&["--mag-cal", "off"], distorted),
        total(&["--mag-cal", "on"], distorted),
    );
    // the replay's default is on
    assert_eq!(total(&[], distorted), on);
    let clean = data("broad/02_undisturbed_slow_rotation_B.csv.gz");
    let (clean_off, clean_on) = (
        total(&["--mag-cal", "off"], &clean),
        total(&["--mag-cal", "on"], &clean),
    );
    let on_fixed = total_in("i8f24", &["--mag-cal", "on"], distorted);
    println!("distorted: off {off:.3}°, online {on:.3}° (I8F24 {on_fixed:.4}°); undistorted: off {clean_off:.4}°, online {clean_on:.4}°");
    assert!(off > 40.0 && on < 30.0, "{off} {on}");
    assert!(
        (on_fixed - on).abs() < 0.05,
        "I8F24 {on_fixed} against f32 {on}"
    );
    assert_eq!(clean_off, clean_on);
}

/// The learnt magnetometer calibration saved and loaded again, as a device keeps it across
/// power cycles: `replay --mag-cal on --save-mag-cal cal.json` on distorted trial 02 prints the
/// estimate and writes it; `replay --mag-cal cal.json` on the same recording then starts
/// calibrated, so the whole-phase 9D total is within issue 13's +1° of the undistorted 1.309°
/// (against 24° learning from a cold start). Refused: `--save-mag-cal` with `--mag-cal off`,
/// another estimator or a folder input; on the undistorted trial the calibration is never applied, so
/// nothing is written and the exit status is 1.
#[test]
fn saved_mag_calibration_starts_calibrated() {
    let dir = scratch("saved-mag-calibration");
    let trial = dir.join("02_distorted.csv");
    let truth = distorted_trial(&trial);
    let cal = dir.join("cal.json");
    let out = dir.join("estimates.csv");
    let replay = |extra: &[&str], file: &str| {
        let mut args = vec!["replay", "--scalar", "f32", "--frame", "enu"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", out.to_str().unwrap(), file]);
        attitude(&args)
    };
    let total = |o: &std::process::Output| -> f64 {
        let e = stderr(o);
        let at = e.find("9D total ").expect("BROAD metrics") + 9;
        e[at..].split(',').next().unwrap().trim().parse().unwrap()
    };
    let (cal_s, trial_s) = (cal.to_str().unwrap(), trial.to_str().unwrap());
    let learn = replay(&["--mag-cal", "on", "--save-mag-cal", cal_s], trial_s);
    assert_eq!(learn.status.code(), Some(0), "{}", stderr(&learn));
    assert!(stderr(&learn).contains("magnetometer calibration (online, applied): hard iron"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    let norm = (truth[0] / 0.20).abs();
    let error = (0..3)
        .map(|i| (json["hard_iron"][i].as_f64().unwrap() - truth[i]).powi(2))
        .sum::<f64>()
        .sqrt()
        / norm;
    assert!(error < 0.02, "saved hard iron off by {error} |B|");
    let known = replay(&["--mag-cal", cal_s], trial_s);
    assert_eq!(known.status.code(), Some(0), "{}", stderr(&known));
    let (cold, warm) = (total(&learn), total(&known));
    println!("learning from cold {cold:.4}°, from the saved calibration {warm:.4}°, hard iron off by {error:.4} |B|");
    assert!(warm < 1.309 + 1.0 && cold > 20.0, "{cold} {warm}");

    let no_online = replay(&["--mag-cal", "off", "--save-mag-cal", cal_s], trial_s);
    assert_eq!(no_online.status.code(), Some(1));
    assert!(stderr(&no_online).contains("--save-mag-cal needs the online calibration"));
    let folder = attitude(&[
        "replay",
        "--mag-cal",
        "on",
        "--save-mag-cal",
        cal_s,
        "--out",
        dir.to_str().unwrap(),
        dir.to_str().unwrap(),
    ]);
    assert_eq!(folder.status.code(), Some(1));
    assert!(stderr(&folder).contains("takes one recording"));
    let filter = replay(
        &["--preset", "complementary", "--save-mag-cal", cal_s],
        trial_s,
    );
    assert_eq!(filter.status.code(), Some(1));
    assert!(stderr(&filter).contains("needs the Ahrs estimator"));
    let unused = dir.join("unused.json");
    let clean = data("broad/02_undisturbed_slow_rotation_B.csv.gz");
    let never = replay(
        &[
            "--mag-cal",
            "on",
            "--save-mag-cal",
            unused.to_str().unwrap(),
        ],
        &clean,
    );
    assert_eq!(never.status.code(), Some(1), "{}", stderr(&never));
    assert!(stderr(&never).contains("was not applied"));
    assert!(!unused.exists());
}

/// Issue 17's gyroscope distortion `g' = (I + diag(s)) g` applied to the shipped trial 02.
fn gyro_distorted_trial(path: &Path, s: [f64; 3]) {
    let (header, mut rows) = trial02_rows();
    for v in &mut rows {
        for i in 0..3 {
            v[1 + i] *= 1.0 + s[i];
        }
    }
    write_rows(path, &header, &rows);
}

/// The gyroscope calibrations through `replay --gyro-cal` on trial 02 with issue 17's
/// `s = (+2 %, −1.5 %, +0.5 %)`: the known inverse restores the clean figure (1.3090°) within
/// 0.002°; the online estimate (printed) brings the 9D total from 4.24° to within issue 17's
/// 0.3° of the clean figure (1.15° measured, docs/accuracy.md); a bad file is an error.
#[test]
fn gyroscope_calibration_through_replay() {
    let dir = scratch("gyro-calibration");
    let trial = dir.join("02_gyro.csv");
    gyro_distorted_trial(&trial, [0.02, -0.015, 0.005]);
    let known = dir.join("gyro.json");
    let a = |s: f64| 1.0 / (1.0 + s);
    std::fs::write(
        &known,
        format!(
            "{{\"a\": [[{}, 0, 0], [0, {}, 0], [0, 0, {}]], \"b\": [0, 0, 0]}}",
            a(0.02),
            a(-0.015),
            a(0.005)
        ),
    )
    .unwrap();
    let run = |extra: &[&str]| -> (f64, String) {
        let mut args = vec!["replay", "--scalar", "f32", "--frame", "enu"];
        args.extend_from_slice(extra);
        let out = dir.join("estimates.csv");
        args.extend_from_slice(&["--out", out.to_str().unwrap(), trial.to_str().unwrap()]);
        let o = attitude(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let e = stderr(&o);
        let at = e.find("9D total ").expect("BROAD metrics") + 9;
        (
            e[at..].split(',').next().unwrap().trim().parse().unwrap(),
            e,
        )
    };
    let (off, _) = run(&[]);
    let (with_known, _) = run(&["--gyro-cal", known.to_str().unwrap()]);
    let (online, report) = run(&["--gyro-cal", "on"]);
    println!("off {off:.4}°, known {with_known:.4}°, online {online:.4}°");
    assert!(off > 4.0, "{off}");
    assert!((with_known - 1.3090).abs() < 0.002, "{with_known}");
    assert!(online < 1.309 + 0.3, "{online}");
    assert!(report.contains("gyroscope calibration E [%]"), "{report}");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"a\": 1}").unwrap();
    let o = attitude(&[
        "replay",
        "--gyro-cal",
        bad.to_str().unwrap(),
        trial.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--gyro-cal"), "{}", stderr(&o));
}
