//! `attitude study`: the precision study on built-in simulated data, and `Ahrs` on it and on
//! the shipped BROAD trials.
//!
//! Runs the course trajectory (`attitude::sim::CourseTrajectory`) through every scalar type
//! (f64, f32, I16F48, I8F24, I16F16) × mode — open loop with both integrators, and the course's
//! closed loop (Kp 10, Ki 1, `R0 = I`) with the accelerometer only or both sensors, with and
//! without bias estimation — and gives one table per data set: mean and standard deviation of
//! the wrapped Euler error per axis (statistics over `t ≥ from` seconds, default 15 s as in the
//! course), the final bias error, and the maximum orthonormality error `‖RᵀR − I‖_F`. Plots (SVG)
//! go to a folder: Euler error over time per scalar type, orthonormality error over steps, bias
//! estimate over time.
//!
//! Then `attitude::ahrs::Ahrs` (`AhrsConfig::default()`) runs per scalar type (f64, f32, I16F48,
//! I8F24) on the same course data (against the truth referenced to magnetic north, as `Ahrs`
//! is) and on each shipped BROAD trial (`tests/data/broad`), 9D and 6D: the BROAD metric (RMSE of
//! the total, heading and inclination error).
//!
//! [`precision`] gives the drift table (orthonormality and attitude error at 10², 10³, … N steps
//! for every type × integrator × renormalisation × input, from `attitude::precision::drift_table`).

use crate::estimators::{ahrs_gravity, Estimator};
use crate::plot::{line_chart, Scale, Series};
use crate::recording::Recording;
use attitude::ahrs::enu_from_ned;
use attitude::broad::BroadAccumulator;
use attitude::filter::Config;
use attitude::integrate::{Exponential, ForwardEuler, Propagator, RenormPolicy};
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::sim::{CourseSample, CourseTrajectory};
use attitude::so3::{orthonormality_error, Euler, Matrix3, Quaternion, Vector3};
use attitude::Real;
use indicatif::ProgressBar;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `writeln!` into a `String` (which cannot fail).
macro_rules! emit {
    ($o:expr, $($t:tt)*) => {{
        let _ = writeln!($o, $($t)*);
    }};
}

/// The folder of the shipped BROAD trials in the repository.
pub const SHIPPED_BROAD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/broad");

/// What the study runs.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyOptions {
    /// Data sets to run: `false` noise-free, `true` noisy.
    pub sets: Vec<bool>,
    /// Seed of the course trajectory.
    pub seed: u64,
    /// Length of the run (s; repeats the 66.6 s cycle); `None`: one cycle.
    pub duration: Option<f64>,
    /// Statistics over `t ≥ from` (s).
    pub from: f64,
    /// JSON instead of tables.
    pub json: bool,
    /// Folder of the SVG plots; `None`: no plots.
    pub plots: Option<PathBuf>,
    /// Folder of BROAD recordings (`*.csv.gz`) for `Ahrs`; `None`: none.
    pub broad: Option<PathBuf>,
}

impl Default for StudyOptions {
    fn default() -> Self {
        StudyOptions {
            sets: vec![false, true],
            seed: 167,
            duration: None,
            from: 15.0,
            json: false,
            plots: Some(PathBuf::from("target/study")),
            broad: Some(PathBuf::from(SHIPPED_BROAD)),
        }
    }
}

/// What `precision` runs.
#[derive(Clone, Debug, PartialEq)]
pub struct PrecisionOptions {
    /// The largest step count (at least 100).
    pub max_steps: u64,
    /// Seed of the random and course inputs.
    pub seed: u64,
    /// JSON instead of the table.
    pub json: bool,
    /// Folder of the SVG plot; `None`: no plot.
    pub plots: Option<PathBuf>,
}

/// A progress bar on standard error for long runs (hidden for short ones, and when standard
/// error is not a terminal).
fn progress_bar(total: u64, visible: bool) -> ProgressBar {
    if visible {
        ProgressBar::new(total)
    } else {
        ProgressBar::hidden()
    }
}

fn json<T: Serialize>(value: &T) -> Result<String, String> {
    crate::json::to_string(value).map_err(|e| format!("cannot write JSON: {e}"))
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

/// What a study row runs: an open-loop propagator or the course filter.
enum Subject<T: Real> {
    Forward(Propagator<T, ForwardEuler>),
    Exponential(Propagator<T, Exponential>),
    Filter(Box<Estimator<T>>, bool),
}

fn run<T: Real>(
    traj: &CourseTrajectory,
    mode: Mode,
    from: f64,
    progress: &ProgressBar,
) -> Result<Row, String> {
    let mut est = match mode {
        Mode::OpenForward => Subject::Forward(Propagator::new(
            to_t::<T>(&traj.r0),
            ForwardEuler,
            RenormPolicy::never(),
        )),
        Mode::OpenExponential => Subject::Exponential(Propagator::new(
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
            let filter = Estimator::complementary(c)
                .map_err(|e| format!("the course configuration is invalid: {e}"))?;
            Subject::Filter(Box::new(filter), mag)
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
            Subject::Forward(p) => (to_f64m(p.dcm()), None),
            Subject::Exponential(p) => (to_f64m(p.dcm()), None),
            Subject::Filter(f, _) => (f.dcm(), Some(f.bias().map(|x| x * to_dps))),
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
                row.bias_series.push((s.t, b));
            }
        }
        let gyro = vec_t::<T>(&s.gyro_rad_s());
        let ok = match &mut est {
            Subject::Forward(p) => p.step(&gyro, dt).is_ok(),
            Subject::Exponential(p) => p.step(&gyro, dt).is_ok(),
            Subject::Filter(f, mag) => {
                let m = if *mag { Some(vec_t::<T>(&s.mag)) } else { None };
                f.update_exact(gyro, vec_t::<T>(&s.acc), m, dt).is_ok()
            }
        };
        if !ok {
            row.rejected += 1;
        }
        if i % 1024 == 1023 {
            progress.inc(1024);
        }
    }
    if let (Subject::Filter(f, _), Mode::Closed { bias: true, .. }) = (&est, mode) {
        let b = f.bias().map(|x| x * to_dps);
        let t = traj.gyro_bias_dps;
        row.bias_err = Some([b[0] - t.x, b[1] - t.y, b[2] - t.z]);
    }
    progress.inc(traj.len() as u64 % 1024);
    Ok(row)
}
fn run_all(traj: &CourseTrajectory, from: f64, progress: &ProgressBar) -> Result<Vec<Row>, String> {
    let mut rows = Vec::new();
    for mode in Mode::ALL {
        rows.push(run::<f64>(traj, mode, from, progress)?);
        rows.push(run::<f32>(traj, mode, from, progress)?);
        rows.push(run::<I16F48>(traj, mode, from, progress)?);
        rows.push(run::<I8F24>(traj, mode, from, progress)?);
        rows.push(run::<I16F16>(traj, mode, from, progress)?);
    }
    Ok(rows)
}

const TYPES: usize = 5;

/// One row of the `Ahrs` table: the BROAD metric of a 9D and a 6D run (degrees).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AhrsRow {
    /// The data: `course noise-free`, `course noisy` or a BROAD trial's name.
    pub data: String,
    /// The scalar type.
    pub scalar: &'static str,
    /// 9D RMSE `[total, heading, inclination]`.
    pub nine_d: [f64; 3],
    /// 6D RMSE of the inclination (its heading is arbitrary).
    pub six_d_inclination: f64,
    /// Samples evaluated.
    pub evaluated: usize,
    /// Updates the estimator rejected (9D and 6D).
    pub rejected: usize,
}

/// One input sample of an `Ahrs` run, with its ENU ground truth when it is evaluated.
#[derive(Clone, Copy, Debug)]
struct AhrsInput {
    gyro: [f64; 3],
    acc: [f64; 3],
    mag: [f64; 3],
    dt: f64,
    truth: Option<[f64; 4]>,
}

/// Runs `Ahrs` in `T` over the inputs, 9D and 6D. `before_update`: a sample's truth is the
/// attitude before its gyroscope reading is integrated (the course's indexing), else after it
/// (BROAD's, as `attitude replay` writes it).
fn ahrs_run<T: Real>(
    data: &str,
    inputs: &[AhrsInput],
    before_update: bool,
) -> Result<AhrsRow, String> {
    let invalid = |e: attitude::Error| format!("Ahrs: invalid default configuration: {e}");
    let mut nine = Estimator::<T>::ahrs().map_err(invalid)?;
    let mut six = Estimator::<T>::ahrs().map_err(invalid)?;
    let (mut metric9, mut metric6) = (BroadAccumulator::default(), BroadAccumulator::default());
    let mut rejected = 0;
    let mut evaluated = 0;
    for s in inputs {
        let mut score = |nine: &Estimator<T>, six: &Estimator<T>| {
            if let Some(truth) = s.truth {
                metric9.push(crate::replay::enu(nine.quaternion()), truth);
                metric6.push(crate::replay::enu(six.quaternion()), truth);
                evaluated += 1;
            }
        };
        if before_update {
            score(&nine, &six);
        }
        // readings in their units: the estimator converts them into `T`
        rejected += usize::from(nine.update(s.gyro, s.acc, Some(s.mag), s.dt).is_err());
        rejected += usize::from(six.update(s.gyro, s.acc, None, s.dt).is_err());
        if !before_update {
            score(&nine, &six);
        }
    }
    let (r9, r6) = (metric9.rmse_deg(), metric6.rmse_deg());
    Ok(AhrsRow {
        data: data.to_string(),
        scalar: T::NAME,
        nine_d: [r9.total, r9.heading, r9.inclination],
        six_d_inclination: r6.inclination,
        evaluated,
        rejected,
    })
}

/// `Ahrs` per scalar type (f64, f32, I16F48, I8F24) on the inputs.
fn ahrs_all_types(
    data: &str,
    inputs: &[AhrsInput],
    before_update: bool,
) -> Result<Vec<AhrsRow>, String> {
    Ok(vec![
        ahrs_run::<f64>(data, inputs, before_update)?,
        ahrs_run::<f32>(data, inputs, before_update)?,
        ahrs_run::<I16F48>(data, inputs, before_update)?,
        ahrs_run::<I8F24>(data, inputs, before_update)?,
    ])
}

/// `Ahrs` on the course trajectory. The course's accelerometer reads the gravity direction
/// (down), `Ahrs` the specific force: it gets `−g · acc` (m/s²). `Ahrs` references heading to
/// magnetic north, so the truth is rotated by the field's declination; samples with
/// `t ≥ from` are evaluated, each against the estimate before its update (the course's
/// indexing). The noisy set's gyro bias (up to 4.8 °/s) is beyond the default's
/// `bias_clip` (2 °/s), so there the table shows what an unmodelled bias does.
///
/// # Errors
/// A message if `Ahrs` rejects its default configuration.
pub fn ahrs_on_course(
    traj: &CourseTrajectory,
    noisy: bool,
    from: f64,
) -> Result<Vec<AhrsRow>, String> {
    let field = traj.field_ned;
    let declination = field.y.atan2(field.x);
    let (s, c) = declination.sin_cos();
    // v_m = C3(δ) v_n: the frame whose x axis is the horizontal field
    let c3 = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let g = ahrs_gravity();
    let inputs: Vec<AhrsInput> = traj
        .iter()
        .map(|s| {
            let truth = if s.t >= from {
                let r = s.r_true * c3.transpose();
                Quaternion::from_dcm(&r)
                    .ok()
                    .map(|q| enu_from_ned(&q).to_array())
            } else {
                None
            };
            AhrsInput {
                gyro: s.gyro_rad_s().into(),
                acc: (-g * s.acc).into(),
                mag: s.mag.into(),
                dt: traj.dt,
                truth,
            }
        })
        .collect();
    let data = if noisy {
        "course noisy"
    } else {
        "course noise-free"
    };
    ahrs_all_types(data, &inputs, true)
}

/// `Ahrs` on a BROAD recording (the rows with `movement == 1` evaluated).
///
/// # Errors
/// A message if the recording has no ground truth or magnetometer.
pub fn ahrs_on_recording(name: &str, recording: &Recording) -> Result<Vec<AhrsRow>, String> {
    if !recording.truth || !recording.magnetometer {
        return Err(format!("{name}: needs a magnetometer and ground truth"));
    }
    let inputs: Vec<AhrsInput> = recording
        .samples
        .iter()
        .zip(recording.time_steps())
        .map(|(s, dt)| AhrsInput {
            gyro: s.gyro,
            acc: s.acc,
            mag: s.mag.unwrap_or([0.0; 3]),
            dt,
            truth: match s.truth {
                Some((q, true)) => Some(q),
                _ => None,
            },
        })
        .collect();
    ahrs_all_types(name, &inputs, false)
}

/// The BROAD recordings of a folder (`*.csv.gz`, sorted), with their names (the file name
/// without `.csv.gz`).
///
/// # Errors
/// The folder cannot be read.
pub fn broad_trials(dir: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut trials = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(stem) = name.strip_suffix(".csv.gz") {
            trials.push((stem.to_string(), path));
        }
    }
    trials.sort();
    Ok(trials)
}

/// `Ahrs` on every BROAD trial of a folder.
///
/// # Errors
/// A message naming a trial that cannot be read.
pub fn ahrs_on_broad(dir: &Path) -> Result<Vec<AhrsRow>, String> {
    let mut rows = Vec::new();
    for (name, path) in broad_trials(dir)? {
        let recording =
            Recording::read_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        rows.extend(ahrs_on_recording(&name, &recording)?);
    }
    Ok(rows)
}

/// The `Ahrs` table (Markdown).
pub fn ahrs_table(rows: &[AhrsRow]) -> String {
    let mut out = String::new();
    emit!(
        out,
        "Ahrs (AhrsConfig::default()): RMSE over the evaluated samples (deg); course: t >= the statistics start, truth referenced to magnetic north; BROAD: movement phase"
    );
    emit!(
        out,
        "| {:<34} | {:<6} | {:>8} | {:>10} | {:>14} | {:>14} |",
        "data",
        "scalar",
        "9D total",
        "9D heading",
        "9D inclination",
        "6D inclination"
    );
    emit!(
        out,
        "|{:-<36}|{:-<8}|{:-<10}|{:-<12}|{:-<16}|{:-<16}|",
        "",
        "",
        "",
        "",
        "",
        ""
    );
    for r in rows {
        emit!(
            out,
            "| {:<34} | {:<6} | {:>8.4} | {:>10.4} | {:>14.4} | {:>14.4} |{}",
            r.data,
            r.scalar,
            r.nine_d[0],
            r.nine_d[1],
            r.nine_d[2],
            r.six_d_inclination,
            if r.rejected > 0 {
                format!(" {} updates rejected", r.rejected)
            } else {
                String::new()
            }
        );
    }
    out
}

/// One data set of the JSON output.
#[derive(Serialize)]
struct SetJson<'a> {
    samples: usize,
    dt: f64,
    noisy: bool,
    seed: u64,
    from: f64,
    true_bias_dps: [f64; 3],
    rows: Vec<RowJson<'a>>,
}

/// One row of the JSON output.
#[derive(Serialize)]
struct RowJson<'a> {
    mode: &'a str,
    scalar: &'a str,
    mean_deg: [f64; 3],
    std_deg: [f64; 3],
    final_bias_error_dps: Option<[f64; 3]>,
    max_orth: f64,
    rejected: u64,
}

/// The study's JSON output.
#[derive(Serialize)]
struct StudyJson<'a> {
    sets: Vec<SetJson<'a>>,
    ahrs: &'a [AhrsRow],
}

/// The drift table's JSON output.
#[derive(Serialize)]
struct PrecisionJson {
    dt: f64,
    precision: Vec<PrecisionLineJson>,
}

/// One line of the drift table.
#[derive(Serialize)]
struct PrecisionLineJson {
    scalar: &'static str,
    integrator: &'static str,
    input: &'static str,
    renorm: &'static str,
    rows: Vec<DriftJson>,
}

/// One checkpoint of a drift line.
#[derive(Serialize)]
struct DriftJson {
    steps: u64,
    orthonormality: f64,
    attitude_error: f64,
    f64_error: f64,
    valid: bool,
}

/// Runs the study and returns its report (tables, or JSON); writes the plots.
///
/// # Errors
/// A message when the plots cannot be written or a BROAD trial cannot be read.
pub fn study(o: &StudyOptions) -> Result<String, String> {
    let mut trajectories = Vec::new();
    for &noisy in &o.sets {
        let mut traj = CourseTrajectory::new(o.seed, noisy);
        if let Some(d) = o.duration {
            let n = (d / traj.dt).round() as usize;
            traj = traj.with_samples(n);
        }
        trajectories.push((noisy, traj));
    }
    let total: u64 = trajectories
        .iter()
        .map(|(_, t)| (Mode::ALL.len() * TYPES) as u64 * t.len() as u64)
        .sum();
    let progress = progress_bar(total, total > 2_000_000);
    let mut results = Vec::new();
    let mut ahrs = Vec::new();
    for (noisy, traj) in trajectories {
        let rows = run_all(&traj, o.from, &progress)?;
        ahrs.extend(ahrs_on_course(&traj, noisy, o.from)?);
        results.push((noisy, traj, rows));
    }
    progress.finish_and_clear();
    let mut broad_note = None;
    if let Some(dir) = &o.broad {
        if dir.is_dir() {
            ahrs.extend(ahrs_on_broad(dir)?);
        } else {
            broad_note = Some(format!(
                "no BROAD trials: {} is not a folder (--broad DIR)",
                dir.display()
            ));
        }
    }
    let mut out = String::new();
    if o.json {
        let sets = results
            .iter()
            .map(|(noisy, traj, rows)| SetJson {
                samples: traj.len(),
                dt: traj.dt,
                noisy: *noisy,
                seed: o.seed,
                from: o.from,
                true_bias_dps: traj.gyro_bias_dps.into(),
                rows: rows
                    .iter()
                    .map(|r| RowJson {
                        mode: r.mode.name(),
                        scalar: r.scalar,
                        mean_deg: [r.err[0].mean, r.err[1].mean, r.err[2].mean],
                        std_deg: [r.err[0].std(), r.err[1].std(), r.err[2].std()],
                        final_bias_error_dps: r.bias_err,
                        max_orth: r.max_orth,
                        rejected: r.rejected,
                    })
                    .collect(),
            })
            .collect();
        emit!(out, "{}", json(&StudyJson { sets, ahrs: &ahrs })?);
    } else {
        for (noisy, traj, rows) in &results {
            print_table(&mut out, o, *noisy, traj, rows);
            out.push('\n');
        }
        out.push_str(&ahrs_table(&ahrs));
        if let Some(note) = &broad_note {
            emit!(out, "{note}");
        }
        out.push('\n');
    }
    if let Some(dir) = &o.plots {
        let files = write_plots(dir, &results)?;
        if !o.json {
            emit!(out, "plots: {}", files.join(", "));
        }
    }
    Ok(out)
}

fn write_plots(
    dir: &Path,
    out: &[(bool, CourseTrajectory, Vec<Row>)],
) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for (noisy, traj, rows) in out {
        let tag = if *noisy { "noisy" } else { "noise-free" };
        let mut save = |name: &str,
                        title: &str,
                        x: &str,
                        y: &str,
                        series: Vec<Series>,
                        scale: Scale|
         -> Result<(), String> {
            let path = dir.join(format!("{name}-{tag}.svg"));
            line_chart(
                &path,
                &format!("{title} ({tag} course trajectory)"),
                x,
                y,
                &series,
                scale,
            )?;
            files.push(path.display().to_string());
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
pub fn precision(o: &PrecisionOptions) -> Result<String, String> {
    let mut out = String::new();
    let max = o.max_steps.max(100);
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
    let progress = progress_bar(inputs.len() as u64, true);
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
        progress.inc(1);
    }
    progress.finish_and_clear();
    if o.json {
        let value = PrecisionJson {
            dt: 0.02,
            precision: lines
                .iter()
                .map(|l| PrecisionLineJson {
                    scalar: l.scalar,
                    integrator: l.integrator,
                    input: l.input,
                    renorm: l.policy,
                    rows: l
                        .rows
                        .iter()
                        .map(|r| DriftJson {
                            steps: r.steps,
                            orthonormality: r.orthonormality,
                            attitude_error: r.attitude_error,
                            f64_error: r.f64_error,
                            valid: r.valid,
                        })
                        .collect(),
                })
                .collect(),
        };
        emit!(out, "{}", json(&value)?);
    } else {
        emit!(out, "drift table: dt = 0.02 s from R0 = I; columns: steps; cells: |R^T R - I|_F / attitude error vs truth (rad); 'sat' = the run saturated or overflowed");
        let head: Vec<String> = checkpoints
            .iter()
            .map(|c| format!("{:>19}", format!("N = {c}")))
            .collect();
        emit!(
            out,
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
            emit!(
                out,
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
        let path = dir.join("precision-orthonormality.svg");
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        line_chart(
            &path,
            "Exponential integration, constant rate, no renormalisation",
            "steps",
            "|R^T R - I|_F",
            &series,
            Scale::Log10,
        )?;
        if !o.json {
            emit!(out, "plot: {}", path.display());
        }
    }
    Ok(out)
}
fn fmt3(v: [f64; 3], w: usize, p: usize) -> String {
    format!("{:>w$.p$} {:>w$.p$} {:>w$.p$}", v[0], v[1], v[2])
}
fn print_table(
    out: &mut String,
    o: &StudyOptions,
    noisy: bool,
    traj: &CourseTrajectory,
    rows: &[Row],
) {
    emit!(out,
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
    emit!(
        out,
        "| {:<29} | {:<6} | {:>26} | {:>26} | {:>26} | {:>9} |",
        "mode",
        "scalar",
        "mean error y/p/r (deg)",
        "std error y/p/r (deg)",
        "final bias error (deg/s)",
        "max orth"
    );
    emit!(
        out,
        "|{:-<31}|{:-<8}|{:-<28}|{:-<28}|{:-<28}|{:-<11}|",
        "",
        "",
        "",
        "",
        "",
        ""
    );
    for r in rows {
        let mean = [r.err[0].mean, r.err[1].mean, r.err[2].mean];
        let std = [r.err[0].std(), r.err[1].std(), r.err[2].std()];
        let bias = r
            .bias_err
            .map(|b| fmt3(b, 8, 4))
            .unwrap_or_else(|| format!("{:>26}", "-"));
        emit!(
            out,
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
