//! Runs [`attitude::ahrs::Ahrs`] over a BROAD recording (`.csv` or `.csv.gz`, the layout of
//! `../shared/data/broad/README.md`) and prints the BROAD metrics (9D total / heading /
//! inclination RMSE, 6D inclination RMSE and the "6D total*" figure) and the time per sample.
//!
//! ```text
//! cargo run --release --example broad -- FILE.csv.gz [--scalar f32|f64|i8f24] [--frame enu]
//!     [--out FILE] [--6d]
//! ```
//! `--frame enu --out FILE` writes `t,qw,qx,qy,qz` (sensor frame relative to ENU, BROAD's
//! `q_ES`) of the 9D run (6D with `--6d`).

use attitude::ahrs::{enu_from_ned, Ahrs, AhrsConfig};
use attitude::broad::{remove_heading, signed_heading_error, BroadAccumulator, HeadingOffset};
use attitude::scalar::I8F24;
use attitude::Real;
use std::io::{BufRead, BufReader, Read, Write};
use std::time::Instant;

/// One recording: inputs and ground truth.
struct Rec {
    t: Vec<f64>,
    gyr: Vec<[f64; 3]>,
    acc: Vec<[f64; 3]>,
    mag: Vec<[f64; 3]>,
    q: Vec<[f64; 4]>,
    movement: Vec<bool>,
}

fn load(path: &str) -> Rec {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let r: Box<dyn Read> = if path.ends_with(".gz") {
        Box::new(flate2::read::GzDecoder::new(f))
    } else {
        Box::new(f)
    };
    let mut lines = BufReader::new(r).lines();
    let header = lines.next().expect("empty file").expect("read");
    let cols: Vec<&str> = header.trim().split(',').collect();
    let idx = |n: &str| cols.iter().position(|c| *c == n);
    let need = |n: &str| idx(n).unwrap_or_else(|| panic!("column {n} missing"));
    let (it, ig, ia, im) = (need("t"), need("gyr_x"), need("acc_x"), need("mag_x"));
    let iq = idx("qw");
    let imv = idx("movement");
    let mut rec = Rec {
        t: vec![],
        gyr: vec![],
        acc: vec![],
        mag: vec![],
        q: vec![],
        movement: vec![],
    };
    for l in lines {
        let l = l.expect("read");
        let v: Vec<f64> = l
            .trim()
            .split(',')
            .map(|x| x.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        rec.t.push(v[it]);
        rec.gyr.push([v[ig], v[ig + 1], v[ig + 2]]);
        rec.acc.push([v[ia], v[ia + 1], v[ia + 2]]);
        rec.mag.push([v[im], v[im + 1], v[im + 2]]);
        rec.q.push(match iq {
            Some(i) => [v[i], v[i + 1], v[i + 2], v[i + 3]],
            None => [f64::NAN; 4],
        });
        rec.movement.push(imv.map(|i| v[i] == 1.0).unwrap_or(false));
    }
    rec
}

/// Runs the estimator; returns the ENU quaternions (NaN where an update failed) and ns/sample.
fn run<T: Real>(rec: &Rec, nine_d: bool) -> (Vec<[f64; 4]>, f64, usize) {
    let c3 = |v: &[f64; 3]| [T::from_f64(v[0]), T::from_f64(v[1]), T::from_f64(v[2])];
    let gyr: Vec<[T; 3]> = rec.gyr.iter().map(c3).collect();
    let acc: Vec<[T; 3]> = rec.acc.iter().map(c3).collect();
    let mag: Vec<[T; 3]> = rec.mag.iter().map(c3).collect();
    let n = gyr.len();
    let mut dts = Vec::with_capacity(n);
    for i in 0..n {
        let dt = if i == 0 {
            rec.t[1] - rec.t[0]
        } else {
            rec.t[i] - rec.t[i - 1]
        };
        dts.push(T::from_f64(dt));
    }
    let cfg = AhrsConfig::default();
    let mut f = Ahrs::<T>::new(&cfg).expect("config");
    let mut nrest = 0usize;
    let mut nmagdist = 0usize;
    let mut out = vec![attitude::so3::Quaternion::<T>::identity(); n];
    let mut errors = 0;
    let t0 = Instant::now();
    for i in 0..n {
        let r = if nine_d {
            f.update(gyr[i], acc[i], Some(mag[i]), dts[i])
        } else {
            f.update_6d(gyr[i], acc[i], dts[i])
        };
        match r {
            Err(_) => errors += 1,
            Ok(st) => {
                nrest += st.rest as usize;
                nmagdist += st.mag_disturbed as usize;
            }
        }
        out[i] = f.quaternion();
    }
    let ns = t0.elapsed().as_nanos() as f64 / n as f64;
    if verbose() {
        eprintln!(
            "{} rest samples {nrest}, mag-disturbed samples {nmagdist}, final bias [deg/s] {:?}, mag reference (norm, dip deg) {:?}",
            if nine_d { "9D" } else { "6D" },
            f.bias().map(|b| b.to_f64().to_degrees()),
            f.mag_reference()
                .map(|(a, b)| (a.to_f64(), b.to_f64().to_degrees()))
        );
    }
    let q = out
        .iter()
        .map(|q| {
            let e = enu_from_ned(q);
            [e.w.to_f64(), e.x.to_f64(), e.y.to_f64(), e.z.to_f64()]
        })
        .collect();
    (q, ns, errors)
}

struct Metrics {
    total: f64,
    heading: f64,
    inclination: f64,
    total_star: f64,
}

fn metrics(rec: &Rec, est: &[[f64; 4]]) -> Metrics {
    let mut acc = BroadAccumulator::default();
    let mut off = HeadingOffset::default();
    for (i, e) in est.iter().enumerate() {
        if rec.movement[i] {
            acc.push(*e, rec.q[i]);
            off.push(signed_heading_error(*e, rec.q[i]));
        }
    }
    let d0 = off.mean();
    let mut star = BroadAccumulator::default();
    for (i, e) in est.iter().enumerate() {
        if rec.movement[i] {
            star.push(remove_heading(*e, d0), rec.q[i]);
        }
    }
    let r = acc.rmse_deg();
    Metrics {
        total: r.total,
        heading: r.heading,
        inclination: r.inclination,
        total_star: star.rmse_deg().total,
    }
}

fn verbose() -> bool {
    std::env::args().any(|a| a == "--verbose")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut file = None;
    let mut scalar = "f32".to_string();
    let mut frame_enu = false;
    let mut out_path = None;
    let mut six = false;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--scalar" => {
                i += 1;
                scalar = args[i].to_lowercase();
            }
            "--frame" => {
                i += 1;
                frame_enu = args[i] == "enu";
            }
            "--out" => {
                i += 1;
                out_path = Some(args[i].clone());
            }
            "--6d" => six = true,
            "--verbose" => {}
            a => file = Some(a.to_string()),
        }
        i += 1;
    }
    let file = file.expect(
        "usage: broad FILE.csv[.gz] [--scalar f32|f64|i8f24] [--frame enu --out FILE] [--6d]",
    );
    let rec = load(&file);
    let go = |nine: bool| match scalar.as_str() {
        "f64" => run::<f64>(&rec, nine),
        "i8f24" => run::<I8F24>(&rec, nine),
        _ => run::<f32>(&rec, nine),
    };
    let reps: usize = std::env::var("REPEAT")
        .ok()
        .map(|v| v.parse().unwrap())
        .unwrap_or(0);
    for _ in 0..reps {
        std::hint::black_box(go(std::env::var("REPEAT6").is_err()));
    }
    let (q9, ns9, e9) = go(true);
    let (q6, ns6, e6) = go(false);
    let has_gt = rec.q.iter().any(|q| !q[0].is_nan()) && rec.movement.iter().any(|&m| m);
    println!("file {file}  scalar {scalar}  samples {}", rec.t.len());
    if has_gt {
        let m9 = metrics(&rec, &q9);
        let m6 = metrics(&rec, &q6);
        println!(
            "9D  total {:.4}  heading {:.4}  inclination {:.4}  [deg]",
            m9.total, m9.heading, m9.inclination
        );
        println!(
            "6D  inclination {:.4}  total* {:.4}  [deg]",
            m6.inclination, m6.total_star
        );
    }
    println!("ns/sample  9D {ns9:.1}  6D {ns6:.1}  (update + quaternion, one pass)");
    if e9 + e6 > 0 {
        println!("rejected updates: 9D {e9}, 6D {e6}");
    }
    if let Some(p) = out_path {
        let q = if six { &q6 } else { &q9 };
        let mut w = std::io::BufWriter::new(std::fs::File::create(&p).expect("create"));
        writeln!(w, "t,qw,qx,qy,qz").unwrap();
        for (t, q) in rec.t.iter().zip(q) {
            if frame_enu {
                writeln!(w, "{t:.4},{:.9},{:.9},{:.9},{:.9}", q[0], q[1], q[2], q[3]).unwrap();
            } else {
                // back to NED: q_NS = conj(q_EN) ⊗ q_ES = q_EN ⊗ q_ES (q_EN is its own inverse up to sign)
                let a = std::f64::consts::FRAC_1_SQRT_2;
                let n = [
                    -a * (q[1] + q[2]),
                    a * (q[0] + q[3]),
                    a * (q[0] - q[3]),
                    a * (q[2] - q[1]),
                ];
                writeln!(w, "{t:.4},{:.9},{:.9},{:.9},{:.9}", n[0], n[1], n[2], n[3]).unwrap();
            }
        }
    }
}
