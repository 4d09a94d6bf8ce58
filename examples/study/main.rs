//! `cargo run --release --example study` — the precision study on built-in simulated data.
//!
//! Runs the course trajectory (`attitude::sim::CourseTrajectory`) through every integrator ×
//! scalar type, open loop, and prints one table: mean and standard deviation of the wrapped Euler
//! error per axis (statistics over `t ≥ --from` seconds, default 15 s as in the course), and the
//! maximum orthonormality error `‖RᵀR − I‖_F` over the run.
//!
//! By default both data sets run: noise-free (the integrators' own error) and noisy (gyro bias
//! ±5 °/s and noise: the drift that makes closed-loop correction necessary).
//!
//! Options: `--noise-free` or `--noisy` (one set only), `--seed N`, `--duration SECONDS` (repeats the 66.6 s cycle; progress
//! is shown on stderr for long runs), `--from SECONDS`, `--json`.

use attitude::integrate::{Exponential, ForwardEuler, Integrator, Propagator, RenormPolicy};
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::sim::{CourseSample, CourseTrajectory};
use attitude::so3::{orthonormality_error, Euler, Matrix3, Vector3};
use attitude::Real;
use std::io::Write;

struct Options {
    /// Data sets to run: noise-free and/or noisy.
    sets: Vec<bool>,
    seed: u64,
    duration: Option<f64>,
    from: f64,
    json: bool,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        sets: vec![false, true],
        seed: 167,
        duration: None,
        from: 15.0,
        json: false,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or_else(|| format!("{name} needs a value"));
        match a.as_str() {
            "--noise-free" => o.sets = vec![false],
            "--noisy" => o.sets = vec![true],
            "--json" => o.json = true,
            "--seed" => {
                o.seed = value("--seed")?
                    .parse()
                    .map_err(|e| format!("--seed: {e}"))?
            }
            "--duration" => {
                let d: f64 = value("--duration")?
                    .parse()
                    .map_err(|e| format!("--duration: {e}"))?;
                if !(d > 0.0 && d.is_finite()) {
                    return Err("--duration must be positive".into());
                }
                o.duration = Some(d);
            }
            "--from" => {
                o.from = value("--from")?
                    .parse()
                    .map_err(|e| format!("--from: {e}"))?
            }
            "-h" | "--help" => {
                println!(
                    "usage: study [--noise-free] [--seed N] [--duration S] [--from S] [--json]"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown option {other} (try --help)")),
        }
    }
    Ok(o)
}

/// Running mean / sample standard deviation (Welford).
#[derive(Clone, Copy, Default)]
struct Stat {
    n: u64,
    mean: f64,
    m2: f64,
}
impl Stat {
    fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }
    fn std(&self) -> f64 {
        if self.n > 1 {
            (self.m2 / (self.n - 1) as f64).sqrt()
        } else {
            0.0
        }
    }
}

/// One row of the table.
struct Row {
    scalar: &'static str,
    integrator: &'static str,
    mode: &'static str,
    err: [Stat; 3],
    max_orth: f64,
    rejected: u64,
}

fn to_t<T: Real>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(T::from_f64)
}
fn to_f64m<T: Real>(m: &Matrix3<T>) -> Matrix3<f64> {
    m.map(|x| x.to_f64())
}

fn wrap_deg(d: f64) -> f64 {
    let w = (d + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

/// Error statistics of an estimate against the truth of the sample.
fn record(err: &mut [Stat; 3], est: &Matrix3<f64>, s: &CourseSample) {
    let e = Euler::from_dcm(est).unwrap_or_default().to_degrees_f64();
    let t = s.euler_true.to_degrees_f64();
    for k in 0..3 {
        err[k].push(wrap_deg(e[k] - t[k]));
    }
}

fn open_loop<T: Real, I: Integrator>(
    traj: &CourseTrajectory,
    from: f64,
    progress: &mut Progress,
) -> Row {
    let mut p = Propagator::new(to_t::<T>(&traj.r0), I::default(), RenormPolicy::never());
    let dt = T::from_f64(traj.dt);
    let mut err = [Stat::default(); 3];
    let mut max_orth = 0f64;
    let mut rejected = 0;
    for s in traj.iter() {
        let r = to_f64m(p.dcm());
        if s.t >= from {
            record(&mut err, &r, &s);
        }
        max_orth = max_orth.max(orthonormality_error(&r));
        let g = s.gyro_rad_s();
        let w = Vector3::new(T::from_f64(g.x), T::from_f64(g.y), T::from_f64(g.z));
        if p.step(&w, dt).is_err() {
            rejected += 1;
        }
        progress.tick();
    }
    Row {
        scalar: T::NAME,
        integrator: I::NAME,
        mode: "open loop",
        err,
        max_orth,
        rejected,
    }
}

/// Progress on stderr for long runs (more than a million samples in all).
struct Progress {
    total: u64,
    done: u64,
    last_pct: u64,
    enabled: bool,
}
impl Progress {
    fn tick(&mut self) {
        self.done += 1;
        if self.enabled {
            let pct = self.done * 100 / self.total.max(1);
            if pct != self.last_pct {
                self.last_pct = pct;
                eprint!("\r[{:<50}] {pct:3}%", "#".repeat((pct / 2) as usize));
                let _ = std::io::stderr().flush();
                if pct == 100 {
                    eprintln!();
                }
            }
        }
    }
}

fn main() {
    let o = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("study: {e}");
            std::process::exit(2);
        }
    };
    let mut out = Vec::new();
    for &noisy in &o.sets {
        let mut traj = CourseTrajectory::new(o.seed, noisy);
        if let Some(d) = o.duration {
            let n = (d / traj.dt).round() as usize;
            traj = traj.with_samples(n);
        }
        let runs = 10u64;
        let total = runs * traj.len() as u64;
        let mut progress = Progress {
            total,
            done: 0,
            last_pct: 0,
            enabled: total > 1_000_000,
        };
        let mut rows = Vec::new();
        macro_rules! both {
            ($t:ty) => {
                rows.push(open_loop::<$t, ForwardEuler>(&traj, o.from, &mut progress));
                rows.push(open_loop::<$t, Exponential>(&traj, o.from, &mut progress));
            };
        }
        both!(f64);
        both!(f32);
        both!(I16F48);
        both!(I8F24);
        both!(I16F16);
        out.push((noisy, traj, rows));
    }
    if o.json {
        let parts: Vec<String> = out
            .iter()
            .map(|(noisy, traj, rows)| json_set(&o, *noisy, traj, rows))
            .collect();
        println!("{{\"sets\":[{}]}}", parts.join(","));
    } else {
        for (noisy, traj, rows) in &out {
            print_table(&o, *noisy, traj, rows);
            println!();
        }
    }
}

fn print_table(o: &Options, noisy: bool, traj: &CourseTrajectory, rows: &[Row]) {
    println!(
        "course trajectory: {} samples at {} Hz ({:.1} s), {}, seed {}; statistics over t >= {} s; errors wrapped to [-180, 180) deg",
        traj.len(),
        1.0 / traj.dt,
        traj.len() as f64 * traj.dt,
        if noisy { "noisy (gyro bias, noise)" } else { "noise-free" },
        o.seed,
        o.from
    );
    println!(
        "| {:<7} | {:<11} | {:<9} | {:>26} | {:>26} | {:>10} |",
        "scalar",
        "integrator",
        "mode",
        "mean error y/p/r (deg)",
        "std error y/p/r (deg)",
        "max orth"
    );
    println!(
        "|{:-<9}|{:-<13}|{:-<11}|{:-<28}|{:-<28}|{:-<12}|",
        "", "", "", "", "", ""
    );
    for r in rows {
        println!(
            "| {:<7} | {:<11} | {:<9} | {:>8.3} {:>8.3} {:>8.3} | {:>8.3} {:>8.3} {:>8.3} | {:>10.3e} |{}",
            r.scalar,
            r.integrator,
            r.mode,
            r.err[0].mean,
            r.err[1].mean,
            r.err[2].mean,
            r.err[0].std(),
            r.err[1].std(),
            r.err[2].std(),
            r.max_orth,
            if r.rejected > 0 { format!(" {} steps rejected", r.rejected) } else { String::new() }
        );
    }
}

fn json_set(o: &Options, noisy: bool, traj: &CourseTrajectory, rows: &[Row]) -> String {
    let mut s = format!(
        "{{\"samples\":{},\"dt\":{},\"noisy\":{},\"seed\":{},\"from\":{},\"rows\":[",
        traj.len(),
        traj.dt,
        noisy,
        o.seed,
        o.from
    );
    for (i, r) in rows.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        s.push_str(&format!(
            "{{\"scalar\":\"{}\",\"integrator\":\"{}\",\"mode\":\"{}\",\"mean_deg\":[{},{},{}],\"std_deg\":[{},{},{}],\"max_orth\":{},\"rejected\":{}}}",
            r.scalar,
            r.integrator,
            r.mode,
            r.err[0].mean,
            r.err[1].mean,
            r.err[2].mean,
            r.err[0].std(),
            r.err[1].std(),
            r.err[2].std(),
            r.max_orth,
            r.rejected
        ));
    }
    s.push_str("]}");
    s
}
