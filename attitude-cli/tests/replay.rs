//! `attitude replay`'s logic (`attitude_cli::replay`): the course file E reproduced through the
//! CSV path, rejected samples, malformed files, gzip input and the output format.

use attitude_cli::recording::open_reader;
use attitude_cli::replay::*;
use std::collections::HashMap;
use std::io::{Cursor, Write};

fn data_path(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/course")
        .join(name)
}

/// A course reference table: columns by name.
struct Table {
    columns: HashMap<String, usize>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn load(name: &str) -> Table {
        let mut reader = csv::Reader::from_path(data_path(name)).unwrap();
        let columns = reader
            .headers()
            .unwrap()
            .iter()
            .enumerate()
            .map(|(i, n)| (n.trim().to_string(), i))
            .collect();
        let rows = reader
            .records()
            .map(|r| {
                r.unwrap()
                    .iter()
                    .map(|f| f.trim().parse().unwrap())
                    .collect()
            })
            .collect();
        Table { columns, rows }
    }
    fn get(&self, row: usize, name: &str) -> f64 {
        self.rows[row][self.columns[name]]
    }
}

/// An angle difference wrapped to [-180, 180).
fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

fn replay(text: &[u8], opts: &Options) -> Result<(Summary, String), ReplayError> {
    let mut out = Vec::new();
    let s = run(open_reader(Cursor::new(text)).unwrap(), &mut out, opts)?;
    Ok((s, String::from_utf8(out).unwrap()))
}

fn parse_output(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect()
}

fn course_opts(scalar: ScalarKind) -> Options {
    Options {
        scalar,
        preset: Preset::Course,
        euler: true,
        ..Options::default()
    }
}

/// `--preset course --euler` on the course's noisy trajectory (gyro in counts) writes file E's
/// angles: 1e-9 deg as in the library test, plus the output rounding (9 decimals, 5e-10).
#[test]
fn course_preset_euler_output_reproduces_file_e() {
    let input = std::fs::read(data_path("C_trajectory_noise1.csv")).unwrap();
    let (summary, text) = replay(&input, &course_opts(ScalarKind::F64)).unwrap();
    assert_eq!(summary.rows, 3330);
    assert_eq!(summary.accepted, 3330);
    assert_eq!(summary.rejected.total(), 0);
    assert!(summary.used_mag);
    assert!(text.starts_with("t,yaw_deg,pitch_deg,roll_deg\n"));
    let rows = parse_output(&text);
    let e = Table::load("E_closedloop_noisy.csv");
    assert_eq!(rows.len(), e.rows.len());
    let mut worst = 0.0f64;
    for (i, r) in rows.iter().enumerate() {
        assert!((r[0] - e.get(i, "t")).abs() < 5e-10);
        for (k, n) in ["yaw_deg", "pitch_deg", "roll_deg"].iter().enumerate() {
            worst = worst.max(wrap_deg(r[k + 1] - e.get(i, n)).abs());
        }
    }
    println!("replay --preset course --euler vs E: max {worst:.3e} deg");
    assert!(worst <= 1e-9 + 5e-10, "{worst}");
}

/// The other scalar types run the same file without rejections (bounds: tests/filter_course.rs).
#[test]
fn every_scalar_type_replays_the_course_file() {
    let input = std::fs::read(data_path("C_trajectory_noise1.csv")).unwrap();
    for s in [
        ScalarKind::F32,
        ScalarKind::I8F24,
        ScalarKind::I16F16,
        ScalarKind::I16F48,
    ] {
        let (summary, text) = replay(&input, &course_opts(s)).unwrap();
        assert_eq!((summary.rows, summary.accepted), (3330, 3330), "{s:?}");
        assert_eq!(text.lines().count(), 3331);
    }
}

/// Output is deterministic: the same bytes for the same input and type, and quaternions have
/// unit norm with w ≥ 0.
#[test]
fn quaternion_output_is_deterministic_and_unit() {
    let input = std::fs::read(data_path("C_trajectory_noise1.csv")).unwrap();
    let opts = Options {
        scalar: ScalarKind::F32,
        preset: Preset::Course,
        ..Options::default()
    };
    let (_, a) = replay(&input, &opts).unwrap();
    let (_, b) = replay(&input, &opts).unwrap();
    assert_eq!(a, b);
    assert!(a.starts_with("t,qw,qx,qy,qz\n"));
    for r in parse_output(&a) {
        let n = (r[1] * r[1] + r[2] * r[2] + r[3] * r[3] + r[4] * r[4]).sqrt();
        assert!((n - 1.0).abs() < 1e-5 && r[1] >= 0.0, "{r:?}");
    }
}

const HEADER: &str = "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,extra\n";
const GOOD: &str = "0.001,-0.002,0.0005,0.1,0.2,-9.8,20,1,40,7";

fn row(t: f64, rest: &str) -> String {
    format!("{t},{rest}\n")
}

/// Rejected samples are counted by reason, every row still gets the current estimate (the
/// previous row's, for the quaternion written after the update), and the run succeeds. Zero
/// readings are not rejected by the default estimator (`Ahrs`: a reading without a direction,
/// the row's gyroscope is still integrated).
#[test]
fn rejected_samples_are_counted_and_keep_the_estimate() {
    let mut text = String::from(HEADER);
    let mut t = 0.0;
    for _ in 0..20 {
        text += &row(t, GOOD);
        t += 0.01;
    }
    let bad_rows = [
        "nan,0,0,0,0,-9.8,20,1,40,7", // non-finite gyro
        "0,0,0,0,inf,-9.8,20,1,40,7", // non-finite acc: accepted, acc absent
        "0,0,0,0,0,0,20,1,40,7",      // zero acc: accepted
        "0,0,0,0.1,0.2,-9.8,0,0,0,7", // zero mag: accepted
    ];
    for b in bad_rows {
        text += &row(t, b);
        t += 0.01;
    }
    text += &row(t - 0.01, GOOD); // repeated timestamp
    text += &row(t - 0.05, GOOD); // backwards
    t += 5.0;
    text += &row(t, GOOD); // gap of 5 s > max_dt = 1 s
    text += &row(f64::NAN, GOOD); // non-finite timestamp
    for _ in 0..5 {
        t += 0.01;
        text += &row(t, GOOD);
    }
    let (summary, out) = replay(text.as_bytes(), &Options::default()).unwrap();
    let r = &summary.rejected;
    println!("{summary}");
    assert_eq!(summary.rows, 33);
    assert_eq!(r.non_finite, 1);
    assert_eq!(summary.acc_absent, 1);
    assert_eq!(r.zero_vector, 0);
    assert_eq!(r.bad_timestamp, 3, "repeated, backwards, NaN");
    assert_eq!(r.long_gap, 1);
    assert_eq!(r.total(), 5);
    assert_eq!(summary.accepted, 33 - 5);
    let q = parse_output(&out);
    assert_eq!(q.len(), 33);
    // rows 20 and 24..=27 (0-based) are rejected: each repeats the previous row's quaternion
    for i in [20, 24, 25, 26, 27] {
        assert_eq!(q[i][1..], q[i - 1][1..], "row {i}");
    }
    assert_eq!(
        r.first[0].0, 22,
        "line numbers are 1-based and count the header"
    );
    assert!(summary.to_string().contains("5 samples rejected"));
}

/// A malformed file is an error naming the line (and the column of a bad field); nothing
/// panics.
#[test]
fn malformed_files_name_the_line() {
    let opts = Options::default();
    let ok = format!("{HEADER}{}{}", row(0.0, GOOD), row(0.01, GOOD));
    assert!(replay(ok.as_bytes(), &opts).is_ok());

    let short = format!("{HEADER}{}{}0.02,1,2\n", row(0.0, GOOD), row(0.01, GOOD));
    let e = replay(short.as_bytes(), &opts).unwrap_err();
    assert_eq!(e.line, Some(4));
    assert!(
        e.to_string()
            .starts_with("line 4: expected 11 columns, found 3"),
        "{e}"
    );

    let text = format!(
        "{HEADER}{}0.01,abc,0,0,0,0,-9.8,20,1,40,7\n",
        row(0.0, GOOD)
    );
    let e = replay(text.as_bytes(), &opts).unwrap_err();
    assert_eq!((e.line, e.column), (Some(3), Some(2)));
    assert!(
        e.to_string().starts_with("line 3, column 2: not a number"),
        "{e}"
    );

    let e = replay(
        b"t,gyr_x,gyr_y,gyr_z,mag_x,mag_y,mag_z\n0,0,0,0,1,2,3\n",
        &opts,
    )
    .unwrap_err();
    assert_eq!(e.line, Some(1));
    assert!(e.to_string().contains("acc_x"), "{e}");
    let e = replay(b"", &opts).unwrap_err();
    assert_eq!(e.line, Some(1));
    let e = replay(b"time,gyr_x\n", &opts).unwrap_err();
    assert_eq!(e.line, Some(1));
    // not UTF-8
    let e = replay(&[b't', b'\n', 0xff, 0xfe, b'\n'], &opts).unwrap_err();
    assert!(e.line.is_some());
}

/// Without magnetometer columns, or with `--no-mag`, the replay runs 6D.
#[test]
fn six_d_without_magnetometer() {
    let text = "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,0,0,0,0,0,-9.8\n0.01,0,0,0,0,0,-9.8\n";
    let (s, _) = replay(text.as_bytes(), &Options::default()).unwrap();
    assert!(!s.used_mag);
    assert_eq!(s.accepted, 2);
    let with = format!("{HEADER}{}{}", row(0.0, GOOD), row(0.01, GOOD));
    let opts = Options {
        no_mag: true,
        ..Options::default()
    };
    let (s, _) = replay(with.as_bytes(), &opts).unwrap();
    assert!(!s.used_mag);
}

/// gzip input is recognised by its magic bytes and gives the same output.
#[test]
fn gzip_input() {
    let input = std::fs::read(data_path("C_trajectory_noise1.csv")).unwrap();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(&input).unwrap();
    let gz = gz.finish().unwrap();
    let opts = course_opts(ScalarKind::F64);
    assert_eq!(
        replay(&gz, &opts).unwrap().1,
        replay(&input, &opts).unwrap().1
    );
}

/// The ENU output frame: a level, magnetic-north-facing sensor whose axes are ENU
/// (x east, y north, z up) has q_ES = identity.
#[test]
fn enu_frame_output() {
    // sensor axes = ENU: specific force along +z, field north (+y) and down (−z)
    let text = "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n0,0,0,0,0,0,9.8,0,20,-40\n0.01,0,0,0,0,0,9.8,0,20,-40\n";
    let opts = Options {
        frame: Frame::Enu,
        ..Options::default()
    };
    let (_, out) = replay(text.as_bytes(), &opts).unwrap();
    for r in parse_output(&out) {
        assert!(
            (r[1] - 1.0).abs() < 1e-9 && r[2..].iter().all(|c| c.abs() < 1e-9),
            "{r:?}"
        );
    }
}

/// The number format the firmware mirrors (`attitude::report::write_decimal`, 9 decimals):
/// the exact binary value correctly rounded, so an f32 value gives the same text everywhere.
#[test]
fn number_format() {
    let f = |x: f64| {
        let mut s = String::new();
        attitude::report::write_decimal(&mut s, x, 9).unwrap();
        s
    };
    assert_eq!(f(0.1f32 as f64), "0.100000001");
    assert_eq!(f(-2.5e-10), "0.000000000");
    assert_eq!(f(-0.0), "0.000000000");
    assert_eq!(f(-5e-9), "-0.000000005");
    assert_eq!(f(123.456), "123.456000000");
    assert_eq!(f(f64::NAN), "nan");
    assert_eq!(f(f64::NEG_INFINITY), "-inf");
    // ties: 0.0000000005 is not exactly representable; its binary value decides
    assert_eq!(f(0.5e-9), "0.000000001");
}

/// An output whose reader went away (`replay FILE | head`: writes fail with `BrokenPipe`) ends
/// the replay with an error marked `closed_output` (the tool exits 0 on it, like other Unix
/// filters); any other write error is a real failure.
#[test]
fn closed_output_is_not_a_failure() {
    struct Closing(usize, std::io::ErrorKind);
    impl Write for Closing {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.0 < b.len() {
                return Err(std::io::Error::new(self.1, "closed"));
            }
            self.0 -= b.len();
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let text = std::fs::read(data_path("C_trajectory_noise1.csv")).unwrap();
    let opts = course_opts(ScalarKind::F64);
    for (kind, closed) in [
        (std::io::ErrorKind::BrokenPipe, true),
        (std::io::ErrorKind::Other, false),
    ] {
        let r = run(
            open_reader(Cursor::new(&text[..])).unwrap(),
            Closing(1000, kind),
            &opts,
        );
        let e = r.expect_err("the writer fails");
        assert_eq!(e.closed_output, closed, "{kind:?}: {e}");
    }
}
