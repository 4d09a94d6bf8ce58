//! `cargo run --release --example study` — the precision study on built-in simulated data.
//!
//! Runs the course trajectory (`attitude::sim::CourseTrajectory`) through every scalar type
//! (f64, f32, I16F48, I8F24, I16F16) × mode — open loop with both integrators, and the course's
//! closed loop (Kp 10, Ki 1, `R0 = I`) with the accelerometer only or both sensors, with and
//! without bias estimation — and prints one table per data set: mean and standard deviation of the
//! wrapped Euler error per axis (statistics over `t ≥ --from` seconds, default 15 s as in the
//! course), the final bias error, and the maximum orthonormality error `‖RᵀR − I‖_F`. Plots (SVG)
//! go to `--plots DIR` (default `target/study`): Euler error over time per scalar type,
//! orthonormality error over steps, bias estimate over time.
//!
//! By default both data sets run: noise-free (the integrators' own error) and noisy (gyro bias
//! ±5 °/s and noise: the drift that makes closed-loop correction necessary).
//!
//! `study precision [--max-steps N]` prints the drift table (orthonormality and attitude error
//! at 10², 10³, … N steps for every type × integrator × renormalisation × input, from
//! `attitude::precision::drift_table`) and plots the orthonormality curves.
//!
//! Options: `--noise-free` or `--noisy` (one set only), `--seed N`, `--duration SECONDS` (repeats
//! the 66.6 s cycle; progress is shown on stderr for long runs), `--from SECONDS`, `--json`,
//! `--plots DIR`, `--no-plots`.

mod svg;

use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::{Exponential, ForwardEuler, Propagator, RenormPolicy};
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::sim::{CourseSample, CourseTrajectory};
use attitude::so3::{orthonormality_error, Euler, Matrix3, Vector3};
use attitude::Real;
use std::io::Write;
use svg::{line_chart, Scale, Series};

struct Options {
    /// Data sets to run: noise-free and/or noisy.
    sets: Vec<bool>,
    seed: u64,
    duration: Option<f64>,
    from: f64,
    json: bool,
    plots: Option<String>,
    /// `precision` mode: the drift table up to this many steps.
    precision: Option<u64>,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        sets: vec![false, true],
        seed: 167,
        duration: None,
        from: 15.0,
        json: false,
        plots: Some("target/study".into()),
        precision: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or_else(|| format!("{name} needs a value"));
        match a.as_str() {
            "--noise-free" => o.sets = vec![false],
            "--noisy" => o.sets = vec![true],
            "--json" => o.json = true,
            "precision" => o.precision = Some(o.precision.unwrap_or(100_000)),
            "--max-steps" => {
                let n: u64 = value("--max-steps")?
                    .parse()
                    .map_err(|e| format!("--max-steps: {e}"))?;
                o.precision = Some(n.max(100));
            }
            "--no-plots" => o.plots = None,
            "--plots" => o.plots = Some(value("--plots")?),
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
                println!("usage: study [precision [--max-steps N]] [--noise-free | --noisy] [--seed N] [--duration S] [--from S] [--json] [--plots DIR | --no-plots]");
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

/// What a run does.
#[derive(Clone, Copy, PartialEq)]
enum Mode {
    OpenForward,
    OpenExponential,
    /// Course closed loop (exponential integration); `mag`: use the magnetometer; `bias`: Ki = 1.
    Closed {
        mag: bool,
        bias: bool,
    },
}

impl Mode {
    const ALL: [Mode; 6] = [
        Mode::OpenForward,
        Mode::OpenExponential,
        Mode::Closed {
            mag: false,
            bias: false,
        },
        Mode::Closed {
            mag: false,
            bias: true,
        },
        Mode::Closed {
            mag: true,
            bias: false,
        },
        Mode::Closed {
            mag: true,
            bias: true,
        },
    ];
    fn name(self) -> &'static str {
        match self {
            Mode::OpenForward => "open loop, forward",
            Mode::OpenExponential => "open loop, exponential",
            Mode::Closed {
                mag: false,
                bias: false,
            } => "closed, acc, no bias est.",
            Mode::Closed {
                mag: false,
                bias: true,
            } => "closed, acc, bias est.",
            Mode::Closed {
                mag: true,
                bias: false,
            } => "closed, acc+mag, no bias est.",
            Mode::Closed {
                mag: true,
                bias: true,
            } => "closed, acc+mag, bias est.",
        }
    }
}

/// One row of the table, and the time series for the plots.
struct Row {
    scalar: &'static str,
    mode: Mode,
    err: [Stat; 3],
    max_orth: f64,
    /// Final bias estimate minus the true bias, °/s (closed loop with bias estimation only).
    bias_err: Option<[f64; 3]>,
    rejected: u64,
    /// (t, total attitude error in degrees), decimated.
    err_series: Vec<(f64, f64)>,
    /// (step, orthonormality error), decimated.
    orth_series: Vec<(f64, f64)>,
    /// (t, bias estimate °/s per axis), decimated.
    bias_series: Vec<(f64, [f64; 3])>,
}

fn to_t<T: Real>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(T::from_f64)
}
fn to_f64m<T: Real>(m: &Matrix3<T>) -> Matrix3<f64> {
    m.map(|x| x.to_f64())
}
fn vec_t<T: Real>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(T::from_f64)
}

fn wrap_deg(d: f64) -> f64 {
    let w = (d + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

/// Euler errors (deg, wrapped) of an estimate against the truth of the sample.
fn euler_error(est: &Matrix3<f64>, s: &CourseSample) -> [f64; 3] {
    let e = Euler::from_dcm(est).unwrap_or_default().to_degrees_f64();
    let t = s.euler_true.to_degrees_f64();
    [
        wrap_deg(e[0] - t[0]),
        wrap_deg(e[1] - t[1]),
        wrap_deg(e[2] - t[2]),
    ]
}

/// The estimator under study: an open-loop propagator or the course filter.
enum Estimator<T: Real> {
    Forward(Propagator<T, ForwardEuler>),
    Exponential(Propagator<T, Exponential>),
    Filter(Box<ComplementaryFilter<T, Exponential>>, bool),
}

fn run<T: Real>(traj: &CourseTrajectory, mode: Mode, from: f64, progress: &mut Progress) -> Row {
    let mut est = match mode {
        Mode::OpenForward => Estimator::Forward(Propagator::new(
            to_t::<T>(&traj.r0),
            ForwardEuler,
            RenormPolicy::never(),
        )),
        Mode::OpenExponential => Estimator::Exponential(Propagator::new(
            to_t::<T>(&traj.r0),
            Exponential,
            RenormPolicy::never(),
        )),
        Mode::Closed { mag, bias } => {
            let mut c = Config::<T>::course();
            if !mag {
                c = c.without_mag();
            }
            if !bias {
                c = c.without_bias_estimation();
            }
            Estimator::Filter(
                Box::new(ComplementaryFilter::new(c).expect("the course configuration is valid")),
                mag,
            )
        }
    };
    let dt = T::from_f64(traj.dt);
    let stride = (traj.len() / 1500).max(1);
    let mut row = Row {
        scalar: T::NAME,
        mode,
        err: [Stat::default(); 3],
        max_orth: 0.0,
        bias_err: None,
        rejected: 0,
        err_series: Vec::new(),
        orth_series: Vec::new(),
        bias_series: Vec::new(),
    };
    let to_dps = 180.0 / std::f64::consts::PI;
    for (i, s) in traj.iter().enumerate() {
        let (r, b) = match &est {
            Estimator::Forward(p) => (to_f64m(p.dcm()), None),
            Estimator::Exponential(p) => (to_f64m(p.dcm()), None),
            Estimator::Filter(f, _) => (
                to_f64m(f.dcm()),
                Some(f.bias().map(|x| x.to_f64() * to_dps)),
            ),
        };
        let e = euler_error(&r, &s);
        if s.t >= from {
            for (stat, x) in row.err.iter_mut().zip(e) {
                stat.push(x);
            }
        }
        let orth = orthonormality_error(&r);
        row.max_orth = row.max_orth.max(orth);
        if i % stride == 0 {
            let total = attitude::so3::rotation_angle_between(&r, &s.r_true).to_degrees();
            row.err_series.push((s.t, total));
            row.orth_series.push(((i + 1) as f64, orth));
            if let Some(b) = b {
                row.bias_series.push((s.t, [b.x, b.y, b.z]));
            }
        }
        let gyro = vec_t::<T>(&s.gyro_rad_s());
        let ok = match &mut est {
            Estimator::Forward(p) => p.step(&gyro, dt).is_ok(),
            Estimator::Exponential(p) => p.step(&gyro, dt).is_ok(),
            Estimator::Filter(f, mag) => {
                let m = if *mag { Some(vec_t::<T>(&s.mag)) } else { None };
                f.update(gyro, vec_t::<T>(&s.acc), m, dt).is_ok()
            }
        };
        if !ok {
            row.rejected += 1;
        }
        progress.tick();
    }
    if let (Estimator::Filter(f, _), Mode::Closed { bias: true, .. }) = (&est, mode) {
        let b = f.bias().map(|x| x.to_f64() * to_dps);
        let t = traj.gyro_bias_dps;
        row.bias_err = Some([b.x - t.x, b.y - t.y, b.z - t.z]);
    }
    row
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

fn run_all(traj: &CourseTrajectory, from: f64, progress: &mut Progress) -> Vec<Row> {
    let mut rows = Vec::new();
    for mode in Mode::ALL {
        rows.push(run::<f64>(traj, mode, from, progress));
        rows.push(run::<f32>(traj, mode, from, progress));
        rows.push(run::<I16F48>(traj, mode, from, progress));
        rows.push(run::<I8F24>(traj, mode, from, progress));
        rows.push(run::<I16F16>(traj, mode, from, progress));
    }
    rows
}

const TYPES: usize = 5;

fn main() {
    let o = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("study: {e}");
            std::process::exit(2);
        }
    };
    if let Some(max) = o.precision {
        precision_mode(&o, max);
        return;
    }
    let mut out = Vec::new();
    let mut trajs = Vec::new();
    for &noisy in &o.sets {
        let mut traj = CourseTrajectory::new(o.seed, noisy);
        if let Some(d) = o.duration {
            let n = (d / traj.dt).round() as usize;
            traj = traj.with_samples(n);
        }
        trajs.push((noisy, traj));
    }
    let total: u64 = trajs
        .iter()
        .map(|(_, t)| (Mode::ALL.len() * TYPES) as u64 * t.len() as u64)
        .sum();
    let mut progress = Progress {
        total,
        done: 0,
        last_pct: 0,
        enabled: total > 2_000_000,
    };
    for (noisy, traj) in trajs {
        let rows = run_all(&traj, o.from, &mut progress);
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
    if let Some(dir) = &o.plots {
        match write_plots(dir, &out) {
            Ok(files) => {
                if !o.json {
                    println!("plots: {}", files.join(", "));
                }
            }
            Err(e) => {
                eprintln!("study: cannot write plots to {dir}: {e}");
                std::process::exit(1);
            }
        }
    }
}

fn write_plots(
    dir: &str,
    out: &[(bool, CourseTrajectory, Vec<Row>)],
) -> std::io::Result<Vec<String>> {
    std::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    for (noisy, traj, rows) in out {
        let tag = if *noisy { "noisy" } else { "noise-free" };
        let mut save = |name: &str,
                        title: &str,
                        x: &str,
                        y: &str,
                        series: Vec<Series>,
                        scale: Scale|
         -> std::io::Result<()> {
            let path = format!("{dir}/{name}-{tag}.svg");
            line_chart(
                &path,
                &format!("{title} ({tag} course trajectory)"),
                x,
                y,
                &series,
                scale,
            )?;
            files.push(path);
            Ok(())
        };
        let pick = |mode: Mode| rows.iter().filter(move |r| r.mode == mode);
        let course = Mode::Closed {
            mag: true,
            bias: true,
        };
        let series = pick(course)
            .map(|r| Series::new(r.scalar, r.err_series.clone()))
            .collect();
        save(
            "euler-error",
            "Closed loop (course gains): total attitude error",
            "t (s)",
            "error (deg)",
            series,
            Scale::Log10,
        )?;
        let series = pick(Mode::OpenExponential)
            .map(|r| Series::new(r.scalar, r.orth_series.clone()))
            .collect();
        save(
            "orthonormality",
            "Open loop, exponential: orthonormality error",
            "step",
            "|R^T R - I|_F",
            series,
            Scale::Log10,
        )?;
        if *noisy {
            // one colour per axis: the f64 estimate solid, the true bias dashed (the other types
            // are indistinguishable from f64 at this scale; the table gives their final errors)
            let mut series = Vec::new();
            for (c, r) in pick(course).filter(|r| r.scalar == "f64").enumerate() {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let points = r.bias_series.iter().map(|(t, b)| (*t, b[k])).collect();
                    let mut ser = Series::new(format!("{} b_{axis}", r.scalar), points);
                    ser.color = Some(k + 3 * c);
                    series.push(ser);
                }
            }
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                let b = traj.gyro_bias_dps[k];
                let mut ser = Series::new(
                    format!("true b_{axis}"),
                    vec![(0.0, b), (traj.len() as f64 * traj.dt, b)],
                );
                ser.color = Some(k);
                ser.dashed = true;
                series.push(ser);
            }
            save(
                "bias",
                "Closed loop (course gains): gyro bias estimate",
                "t (s)",
                "bias (deg/s)",
                series,
                Scale::Linear,
            )?;
        }
    }
    Ok(files)
}

/// `study precision [--max-steps N]`: the drift table of `attitude::precision::drift_table` for
/// every scalar type × integrator × renormalisation policy × input, at 10², 10³, … steps up to
/// N (default 10⁵; 10⁶ takes a few minutes), and one plot of the orthonormality curves.
fn precision_mode(o: &Options, max: u64) {
    use attitude::integrate::{Integrator, RenormMethod};
    use attitude::precision::{drift_table, DriftRow, RateInput, COURSE_CONSTANT_RATE};
    let mut checkpoints: Vec<u64> = Vec::new();
    let mut n = 100u64;
    while n <= max {
        checkpoints.push(n);
        n *= 10;
    }
    let dense: Vec<u64> = {
        let mut v = Vec::new();
        let mut k = 1.0f64;
        while (k as u64) <= max {
            v.push(k as u64);
            k *= 1.25;
        }
        v.dedup();
        v
    };
    let inputs = [
        RateInput::Constant(COURSE_CONSTANT_RATE),
        RateInput::Random {
            seed: o.seed,
            max_rate: 1.0,
        },
        RateInput::Course { seed: o.seed },
    ];
    let policies = [
        ("never", RenormPolicy::never()),
        (
            "premerlani/10",
            RenormPolicy::every(10, RenormMethod::PremerlaniBizard),
        ),
        (
            "orthogonal/10",
            RenormPolicy::every(10, RenormMethod::Orthogonal),
        ),
    ];
    struct Line {
        scalar: &'static str,
        integrator: &'static str,
        input: &'static str,
        policy: &'static str,
        rows: Vec<DriftRow>,
    }
    fn one<T: Real, I: Integrator>(
        input: &RateInput<'_>,
        policy: (&'static str, RenormPolicy),
        cps: &[u64],
    ) -> Line {
        let mut rows = Vec::new();
        drift_table::<T, I>(input, 0.02, policy.1, cps, |r| rows.push(*r));
        Line {
            scalar: T::NAME,
            integrator: I::NAME,
            input: input.name(),
            policy: policy.0,
            rows,
        }
    }
    let mut lines = Vec::new();
    for input in &inputs {
        for policy in policies {
            macro_rules! types {
                ($i:ty) => {
                    lines.push(one::<f64, $i>(input, policy, &checkpoints));
                    lines.push(one::<f32, $i>(input, policy, &checkpoints));
                    lines.push(one::<I16F48, $i>(input, policy, &checkpoints));
                    lines.push(one::<I8F24, $i>(input, policy, &checkpoints));
                    lines.push(one::<I16F16, $i>(input, policy, &checkpoints));
                };
            }
            types!(Exponential);
            if policy.0 == "never" {
                types!(ForwardEuler);
            }
        }
        eprintln!("precision: input {} done", input.name());
    }
    if o.json {
        let rows: Vec<String> = lines
            .iter()
            .map(|l| {
                let pts: Vec<String> = l
                    .rows
                    .iter()
                    .map(|r| format!("{{\"steps\":{},\"orthonormality\":{},\"attitude_error\":{},\"f64_error\":{},\"valid\":{}}}", r.steps, json_num(r.orthonormality), json_num(r.attitude_error), json_num(r.f64_error), r.valid))
                    .collect();
                format!("{{\"scalar\":\"{}\",\"integrator\":\"{}\",\"input\":\"{}\",\"renorm\":\"{}\",\"rows\":[{}]}}", l.scalar, l.integrator, l.input, l.policy, pts.join(","))
            })
            .collect();
        println!("{{\"dt\":0.02,\"precision\":[{}]}}", rows.join(","));
    } else {
        println!("drift table: dt = 0.02 s from R0 = I; columns: steps; cells: |R^T R - I|_F / attitude error vs truth (rad); 'sat' = the run saturated or overflowed");
        let head: Vec<String> = checkpoints
            .iter()
            .map(|c| format!("{:>19}", format!("N = {c}")))
            .collect();
        println!(
            "| {:<6} | {:<11} | {:<8} | {:<13} | {} |",
            "scalar",
            "integrator",
            "input",
            "renorm",
            head.join(" | ")
        );
        for l in &lines {
            let cells: Vec<String> = l
                .rows
                .iter()
                .map(|r| {
                    if r.valid {
                        format!("{:>9.2e}/{:<9.2e}", r.orthonormality, r.attitude_error)
                    } else {
                        format!("{:>19}", "sat")
                    }
                })
                .collect();
            println!(
                "| {:<6} | {:<11} | {:<8} | {:<13} | {} |",
                l.scalar,
                l.integrator,
                l.input,
                l.policy,
                cells.join(" | ")
            );
        }
    }
    if let Some(dir) = &o.plots {
        // dense curve: exponential, no renormalisation, constant rate, per scalar type
        let mut series = Vec::new();
        macro_rules! curve {
            ($t:ty) => {{
                let mut pts = Vec::new();
                drift_table::<$t, Exponential>(
                    &inputs[0],
                    0.02,
                    RenormPolicy::never(),
                    &dense,
                    |r| {
                        if r.valid {
                            pts.push((r.steps as f64, r.orthonormality.max(1e-17)));
                        }
                    },
                );
                series.push(Series::new(<$t as Real>::NAME, pts));
            }};
        }
        curve!(f64);
        curve!(f32);
        curve!(I16F48);
        curve!(I8F24);
        curve!(I16F16);
        let path = format!("{dir}/precision-orthonormality.svg");
        let res = std::fs::create_dir_all(dir).and_then(|_| {
            line_chart(
                &path,
                "Exponential integration, constant rate, no renormalisation",
                "steps",
                "|R^T R - I|_F",
                &series,
                Scale::Log10,
            )
        });
        match res {
            Ok(()) => {
                if !o.json {
                    println!("plot: {path}");
                }
            }
            Err(e) => {
                eprintln!("study: cannot write {path}: {e}");
                std::process::exit(1);
            }
        }
    }
}

fn json_num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}

fn fmt3(v: [f64; 3], w: usize, p: usize) -> String {
    format!("{:>w$.p$} {:>w$.p$} {:>w$.p$}", v[0], v[1], v[2])
}

fn print_table(o: &Options, noisy: bool, traj: &CourseTrajectory, rows: &[Row]) {
    println!(
        "course trajectory: {} samples at {} Hz ({:.1} s), {}, seed {}; statistics over t >= {} s; errors wrapped to [-180, 180) deg",
        traj.len(),
        1.0 / traj.dt,
        traj.len() as f64 * traj.dt,
        if noisy {
            format!("noisy (gyro bias [{:.3}, {:.3}, {:.3}] deg/s, noise)", traj.gyro_bias_dps.x, traj.gyro_bias_dps.y, traj.gyro_bias_dps.z)
        } else {
            "noise-free".to_string()
        },
        o.seed,
        o.from
    );
    println!(
        "| {:<29} | {:<6} | {:>26} | {:>26} | {:>26} | {:>9} |",
        "mode",
        "scalar",
        "mean error y/p/r (deg)",
        "std error y/p/r (deg)",
        "final bias error (deg/s)",
        "max orth"
    );
    println!(
        "|{:-<31}|{:-<8}|{:-<28}|{:-<28}|{:-<28}|{:-<11}|",
        "", "", "", "", "", ""
    );
    for r in rows {
        let mean = [r.err[0].mean, r.err[1].mean, r.err[2].mean];
        let std = [r.err[0].std(), r.err[1].std(), r.err[2].std()];
        let bias = r
            .bias_err
            .map(|b| fmt3(b, 8, 4))
            .unwrap_or_else(|| format!("{:>26}", "-"));
        println!(
            "| {:<29} | {:<6} | {} | {} | {} | {:>9.2e} |{}",
            r.mode.name(),
            r.scalar,
            fmt3(mean, 8, 4),
            fmt3(std, 8, 4),
            bias,
            r.max_orth,
            if r.rejected > 0 {
                format!(" {} updates rejected", r.rejected)
            } else {
                String::new()
            }
        );
    }
}

fn json_set(o: &Options, noisy: bool, traj: &CourseTrajectory, rows: &[Row]) -> String {
    let mut s = format!(
        "{{\"samples\":{},\"dt\":{},\"noisy\":{},\"seed\":{},\"from\":{},\"true_bias_dps\":[{},{},{}],\"rows\":[",
        traj.len(),
        traj.dt,
        noisy,
        o.seed,
        o.from,
        traj.gyro_bias_dps.x,
        traj.gyro_bias_dps.y,
        traj.gyro_bias_dps.z
    );
    for (i, r) in rows.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let bias = r
            .bias_err
            .map(|b| format!("[{},{},{}]", b[0], b[1], b[2]))
            .unwrap_or_else(|| "null".into());
        s.push_str(&format!(
            "{{\"mode\":\"{}\",\"scalar\":\"{}\",\"mean_deg\":[{},{},{}],\"std_deg\":[{},{},{}],\"final_bias_error_dps\":{},\"max_orth\":{},\"rejected\":{}}}",
            r.mode.name(),
            r.scalar,
            r.err[0].mean,
            r.err[1].mean,
            r.err[2].mean,
            r.err[0].std(),
            r.err[1].std(),
            r.err[2].std(),
            bias,
            r.max_orth,
            r.rejected
        ));
    }
    s.push_str("]}");
    s
}
