//! `attitude replay`: an estimator over a recording (or a folder of them), the estimates out.
//!
//! Estimators: by default [`attitude::ahrs::Ahrs`] with `AhrsConfig::default()` (the accurate
//! one); [`Preset::Complementary`] runs the complementary filter with its real-IMU defaults and
//! [`Preset::Course`] the course's configuration. When the file has ground-truth columns
//! `qw, qx, qy, qz` (BROAD's `q_ES`, sensor → ENU) and `movement`, the summary gives the BROAD
//! metrics (RMSE of total, heading and inclination error over `movement == 1`) of the run and of
//! a 6D run alongside.
//!
//! `Δt` comes from consecutive timestamps (`t_i − t_{i−1}`; the first row uses `t_1 − t_0`). A
//! sample the estimator (or the conversion to the scalar type) rejects is counted and reported,
//! and its row still gets the current estimate. A malformed file is an error naming the line
//! (see [`crate::recording`]).

use crate::estimators::{Estimator, GyroCalibration, MagCalibration};
use crate::recording::{RecordingError, SampleReader};
use attitude::ahrs::AhrsConfig;
use attitude::broad::BroadAccumulator;
use attitude::filter::Config;
use attitude::report::{write_decimal, DECIMALS};
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::{Error, Real};
use std::fmt;
use std::io::{self, Read, Write};

/// The scalar type the estimator runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "lower")]
pub enum ScalarKind {
    /// `f64`.
    F64,
    /// `f32`.
    F32,
    /// Q8.24 fixed point.
    I8F24,
    /// Q16.16 fixed point.
    I16F16,
    /// Q16.48 fixed point.
    I16F48,
}

/// Which estimator and configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// `attitude::ahrs::Ahrs` with `AhrsConfig::default()` (the default).
    Ahrs,
    /// The complementary filter with `Config::default()`: a real IMU (specific force, dip from
    /// the data, TRIAD start).
    Complementary,
    /// `Config::course()`: the UCSC ECE 167 lab, reproduces the course's file E.
    Course,
}

/// Output frame of the quaternion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Frame {
    /// `q_NB`: body → NED (the crate's quaternion, `Rᵀ`).
    Ned,
    /// `q_ES = q_EN ⊗ q_NS` with `q_EN = [0, 1/√2, 1/√2, 0]`: sensor → ENU (BROAD's convention).
    Enu,
}

/// Replay options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Scalar type.
    pub scalar: ScalarKind,
    /// Estimator preset.
    pub preset: Preset,
    /// Ignore the magnetometer (6D).
    pub no_mag: bool,
    /// Write `t,yaw_deg,pitch_deg,roll_deg` of R before each update (course indexing) instead of
    /// `t,qw,qx,qy,qz` after each update.
    pub euler: bool,
    /// Quaternion frame.
    pub frame: Frame,
    /// Override of the longest accepted gap (s).
    pub max_gap: Option<f64>,
    /// The `Ahrs` configuration (`--mag-cal`: a known magnetometer calibration, the online one
    /// on or off); its `max_dt` is the gap rule's.
    pub ahrs: AhrsConfig,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            scalar: ScalarKind::F64,
            preset: Preset::Ahrs,
            no_mag: false,
            euler: false,
            frame: Frame::Ned,
            max_gap: None,
            ahrs: AhrsConfig::default(),
        }
    }
}

/// A replay error: a malformed file (with its 1-based line and column), an I/O error or a bad
/// configuration.
#[derive(Debug)]
pub struct ReplayError {
    /// 1-based line number in the input, when the error is about a line.
    pub line: Option<usize>,
    /// 1-based column number, when the error is about one field.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
    /// The output was closed by its reader (`attitude replay FILE | head`): not a failure of the
    /// replay, the reader has what it wanted.
    pub closed_output: bool,
}

impl ReplayError {
    fn plain(message: impl Into<String>) -> Self {
        ReplayError {
            line: None,
            column: None,
            message: message.into(),
            closed_output: false,
        }
    }
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "line {l}, column {c}: {}", self.message),
            (Some(l), None) => write!(f, "line {l}: {}", self.message),
            _ => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for ReplayError {}

impl From<io::Error> for ReplayError {
    fn from(e: io::Error) -> Self {
        ReplayError {
            closed_output: e.kind() == io::ErrorKind::BrokenPipe,
            ..ReplayError::plain(format!("I/O error: {e}"))
        }
    }
}

impl From<RecordingError> for ReplayError {
    fn from(e: RecordingError) -> Self {
        ReplayError {
            line: e.line,
            column: e.column,
            message: e.message,
            closed_output: false,
        }
    }
}

/// Why samples were rejected, counted.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Rejections {
    /// Timestamp not finite, repeating or going backwards (`Δt ≤ 0`).
    pub bad_timestamp: usize,
    /// Gap longer than the filter's `max_dt`.
    pub long_gap: usize,
    /// NaN / infinite values, or values outside the scalar type's range.
    pub non_finite: usize,
    /// Zero accelerometer or magnetometer vector.
    pub zero_vector: usize,
    /// Parallel accelerometer and magnetometer at the TRIAD initialisation.
    pub parallel: usize,
    /// The update would saturate (fixed point) or overflow.
    pub saturated: usize,
    /// Any other error.
    pub other: usize,
    /// The first few rejected lines (1-based), with the reason.
    pub first: Vec<(usize, Error)>,
}

impl Rejections {
    /// Total count.
    pub fn total(&self) -> usize {
        self.bad_timestamp
            + self.long_gap
            + self.non_finite
            + self.zero_vector
            + self.parallel
            + self.saturated
            + self.other
    }
}

/// What a run did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// BROAD metrics `[total, heading, inclination]` (deg) of the run and of a 6D run alongside,
    /// when the file has ground truth.
    pub broad: Option<BroadMetrics>,
    /// Data rows read.
    pub rows: usize,
    /// Accepted updates.
    pub accepted: usize,
    /// Rejected samples by reason.
    pub rejected: Rejections,
    /// Accepted samples whose accelerometer reading was invalid or out of the type's range and
    /// counted as absent (the gyroscope was still integrated).
    pub acc_absent: usize,
    /// Accepted samples whose magnetometer reading counted as absent.
    pub mag_absent: usize,
    /// The file has magnetometer columns but they were not used (or it has none).
    pub used_mag: bool,
    /// The online gyroscope calibration learnt by the end of the run (`Ahrs` only).
    pub gyro_calibration: Option<GyroCalibration>,
    /// The online magnetometer calibration learnt by the end of the run (`Ahrs` only).
    pub mag_calibration: Option<MagCalibration>,
}

/// BROAD RMSEs (deg) over the evaluated rows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BroadMetrics {
    /// `[total, heading, inclination]` of the run as configured (9D when the magnetometer is used).
    pub run: [f64; 3],
    /// `[total, heading, inclination]` of a 6D run of the same estimator (heading arbitrary).
    pub six_d: [f64; 3],
    /// Evaluated rows.
    pub rows: usize,
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(b) = &self.broad {
            writeln!(
                f,
                "BROAD RMSE over {} movement rows [deg]: {}D total {:.4}, heading {:.4}, inclination {:.4}; 6D inclination {:.4}",
                b.rows,
                if self.used_mag { 9 } else { 6 },
                b.run[0],
                b.run[1],
                b.run[2],
                b.six_d[2]
            )?;
        }
        if let Some(m) = &self.mag_calibration {
            writeln!(f, "{m}")?;
        }
        if let Some(g) = &self.gyro_calibration {
            writeln!(f, "{g}")?;
        }
        let r = &self.rejected;
        write!(
            f,
            "{} rows, {} updates accepted, {} samples rejected ({}D)",
            self.rows,
            self.accepted,
            r.total(),
            if self.used_mag { 9 } else { 6 }
        )?;
        if self.acc_absent + self.mag_absent > 0 {
            write!(
                f,
                "; readings counted as absent (gyroscope integrated): {} accelerometer, {} magnetometer",
                self.acc_absent, self.mag_absent
            )?;
        }
        if r.total() > 0 {
            write!(
                f,
                ": {} bad timestamp (repeating/backwards/non-finite), {} gap > max_dt, {} non-finite or out of range, {} zero vector, {} parallel acc/mag, {} saturated, {} other",
                r.bad_timestamp, r.long_gap, r.non_finite, r.zero_vector, r.parallel, r.saturated, r.other
            )?;
            let lines: Vec<String> = r
                .first
                .iter()
                .map(|(l, e)| format!("{l} ({e:?})"))
                .collect();
            write!(f, "; first rejected lines: {}", lines.join(", "))?;
        }
        Ok(())
    }
}

/// Runs the replay over `input` (the whole CSV text, header first) and writes the estimates to
/// `out`.
///
/// # Errors
/// A [`ReplayError`] for a malformed file or an I/O error; rejected samples are not errors.
pub fn run<R: Read, W: Write>(
    mut input: R,
    mut out: W,
    opts: &Options,
) -> Result<Summary, ReplayError> {
    run_any(&mut input, &mut out, opts)
}

/// [`run`] through trait objects: the estimators are instantiated once, here, for every
/// reader and writer type its callers use (the binary and the tests do not compile their own
/// copies).
fn run_any(
    input: &mut dyn Read,
    out: &mut dyn Write,
    opts: &Options,
) -> Result<Summary, ReplayError> {
    match opts.scalar {
        ScalarKind::F64 => run_typed::<f64>(input, out, opts),
        ScalarKind::F32 => run_typed::<f32>(input, out, opts),
        ScalarKind::I8F24 => run_typed::<I8F24>(input, out, opts),
        ScalarKind::I16F16 => run_typed::<I16F16>(input, out, opts),
        ScalarKind::I16F48 => run_typed::<I16F48>(input, out, opts),
    }
}

/// The configuration a preset and options give.
pub fn config_for<T: Real>(opts: &Options) -> Config<T> {
    let mut c = match opts.preset {
        Preset::Ahrs | Preset::Complementary => Config::default(),
        Preset::Course => Config::course(),
    };
    if let Some(g) = opts.max_gap {
        c.max_dt = T::from_f64(g);
    }
    c
}

/// One output row: `t` and the numbers, comma separated, [`DECIMALS`] decimals each.
fn write_row<W: Write>(out: &mut W, t: f64, values: &[f64]) -> io::Result<()> {
    let mut s = String::with_capacity(16 * (values.len() + 1));
    // writing to a String cannot fail
    let _ = write_decimal(&mut s, t, DECIMALS);
    for &v in values {
        s.push(',');
        let _ = write_decimal(&mut s, v, DECIMALS);
    }
    s.push('\n');
    out.write_all(s.as_bytes())
}

/// Hamilton product of `[w, x, y, z]` quaternions (f64, output only).
fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The ENU quaternion of a body → NED one: `q_ES = q_EN ⊗ q_NS`, `w ≥ 0`.
pub fn enu(q: [f64; 4]) -> [f64; 4] {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let e = qmul([0.0, h, h, 0.0], q);
    if e[0] < 0.0 {
        e.map(|c| -c)
    } else {
        e
    }
}

fn run_typed<T: Real>(
    input: &mut dyn Read,
    mut out: &mut dyn Write,
    opts: &Options,
) -> Result<Summary, ReplayError> {
    let mut rows = SampleReader::new(input)?;
    let layout = rows.layout();
    let config = config_for::<T>(opts);
    let bad = |e: Error| ReplayError::plain(format!("invalid filter configuration: {e}"));
    let max_dt = config.max_dt.to_f64();
    let new_estimator = || -> Result<Estimator<T>, ReplayError> {
        match opts.preset {
            Preset::Ahrs => {
                let mut c = opts.ahrs;
                c.max_dt = max_dt;
                Estimator::ahrs_with_config(&c)
            }
            _ => Estimator::complementary(config),
        }
        .map_err(bad)
    };
    let mut filter = new_estimator()?;
    let use_mag = layout.magnetometer && !opts.no_mag;
    // the 6D twin for the BROAD metrics, and the accumulators
    let mut twin = match (layout.truth, use_mag) {
        (true, true) => Some(new_estimator()?),
        _ => None,
    };
    let mut acc_run = BroadAccumulator::default();
    let mut acc_6d = BroadAccumulator::default();
    let mut evaluated = 0usize;
    let has_truth = layout.truth;
    let mut summary = Summary {
        used_mag: use_mag,
        ..Summary::default()
    };
    out.write_all(if opts.euler {
        b"t,yaw_deg,pitch_deg,roll_deg\n"
    } else {
        b"t,qw,qx,qy,qz\n"
    })?;

    let mut current = rows.next_sample()?;
    let mut prev_t: Option<f64> = None;
    while let Some(s) = current {
        let next = rows.next_sample()?;
        summary.rows += 1;
        // Δt: backward difference; the first row looks ahead.
        let dt = match (prev_t, &next) {
            (Some(p), _) => Some(s.t - p),
            (None, Some(n)) => Some(n.t - s.t),
            (None, None) => None,
        };
        if opts.euler {
            let e = filter.euler_degrees();
            write_row(&mut out, s.t, &e)?;
        }
        if let Some(dt) = dt {
            let result = if dt.is_nan() || dt <= 0.0 {
                Err(Error::InvalidTimeStep)
            } else {
                // the estimator converts the readings from their units into the scalar type;
                // a reading out of its range counts as absent for that sample
                let mag = if use_mag { s.mag } else { None };
                if let Some(tw) = twin.as_mut() {
                    let _ = tw.update(s.gyro, s.acc, None, dt);
                }
                filter.update(s.gyro, s.acc, mag, dt)
            };
            match result {
                Ok(status) => {
                    summary.accepted += 1;
                    summary.acc_absent += usize::from(status.acc_rejected);
                    summary.mag_absent += usize::from(status.mag_rejected);
                }
                Err(e) => {
                    let r = &mut summary.rejected;
                    match e {
                        Error::InvalidTimeStep if dt > max_dt => r.long_gap += 1,
                        Error::InvalidTimeStep => r.bad_timestamp += 1,
                        Error::NonFinite => r.non_finite += 1,
                        Error::ZeroVector => r.zero_vector += 1,
                        Error::ParallelVectors => r.parallel += 1,
                        Error::Saturated => r.saturated += 1,
                        _ => r.other += 1,
                    }
                    if r.first.len() < 10 {
                        r.first.push((s.line, e));
                    }
                }
            }
        }
        if let Some((q_ref, true)) = s.truth {
            let q = enu(filter.quaternion());
            acc_run.push(q, q_ref);
            let q6 = twin.as_ref().map_or(q, |t| enu(t.quaternion()));
            acc_6d.push(q6, q_ref);
            evaluated += 1;
        }
        if !opts.euler {
            let q = filter.quaternion();
            let q = match opts.frame {
                Frame::Ned => q,
                Frame::Enu => enu(q),
            };
            write_row(&mut out, s.t, &q)?;
        }
        if s.t.is_finite() {
            prev_t = Some(s.t);
        }
        current = next;
    }
    out.flush()?;
    if opts.ahrs.gyro_online_calibration {
        summary.gyro_calibration = filter.gyro_calibration();
    }
    if opts.ahrs.mag_online_calibration && summary.used_mag {
        summary.mag_calibration = filter.mag_calibration();
    }
    if has_truth {
        let (a, b) = (acc_run.rmse_deg(), acc_6d.rmse_deg());
        summary.broad = Some(BroadMetrics {
            run: [a.total, a.heading, a.inclination],
            six_d: [b.total, b.heading, b.inclination],
            rows: evaluated,
        });
    }
    Ok(summary)
}

/// One file of a folder replay.
#[derive(Debug)]
pub struct FileResult {
    /// The input file.
    pub input: std::path::PathBuf,
    /// The estimate file written.
    pub output: std::path::PathBuf,
    /// What the replay did, or why it failed.
    pub result: Result<Summary, ReplayError>,
}

/// The estimate file's name for a recording: `NAME.csv.gz` and `NAME.csv` give `NAME.csv`.
pub fn output_name(input: &std::path::Path) -> String {
    let name = input
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = name.strip_suffix(".gz").unwrap_or(&name);
    let stem = stem.strip_suffix(".csv").unwrap_or(stem);
    format!("{stem}.csv")
}

/// The recordings of a folder: its files ending in `.csv` or `.csv.gz`, sorted by name.
///
/// # Errors
/// The folder cannot be read.
pub fn recordings_in(dir: &std::path::Path) -> io::Result<Vec<std::path::PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        let name = path.to_string_lossy();
        if path.is_file() && (name.ends_with(".csv") || name.ends_with(".csv.gz")) {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// Replays every recording of `files` into `out_dir` (one estimate file each, see
/// [`output_name`]), the files in parallel; `progress` counts the files done.
pub fn replay_files(
    files: &[std::path::PathBuf],
    out_dir: &std::path::Path,
    opts: &Options,
    progress: &indicatif::ProgressBar,
) -> Vec<FileResult> {
    use rayon::prelude::*;
    files
        .par_iter()
        .map(|input| {
            let output = out_dir.join(output_name(input));
            let result = (|| {
                let reader = crate::recording::open_path(input)?;
                let file = std::fs::File::create(&output).map_err(|e| {
                    ReplayError::plain(format!("cannot create {}: {e}", output.display()))
                })?;
                run(reader, io::BufWriter::new(file), opts)
            })();
            progress.inc(1);
            FileResult {
                input: input.clone(),
                output,
                result,
            }
        })
        .collect()
}

/// The summary table of a folder replay (Markdown): per file the rows, rejected samples and,
/// when the file has ground truth, the BROAD metrics; then their mean over the files that have
/// them.
pub fn summary_table(results: &[FileResult]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| file | rows | rejected | total (deg) | heading (deg) | inclination (deg) | 6D inclination (deg) |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    let mut sums = [0.0f64; 4];
    let mut scored = 0usize;
    for r in results {
        let name = r
            .input
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        match &r.result {
            Ok(summary) => {
                let metrics = match &summary.broad {
                    Some(b) => {
                        let v = [b.run[0], b.run[1], b.run[2], b.six_d[2]];
                        for (sum, x) in sums.iter_mut().zip(v) {
                            *sum += x;
                        }
                        scored += 1;
                        format!("{:.4} | {:.4} | {:.4} | {:.4}", v[0], v[1], v[2], v[3])
                    }
                    None => "– | – | – | –".to_string(),
                };
                let _ = writeln!(
                    s,
                    "| {name} | {} | {} | {metrics} |",
                    summary.rows,
                    summary.rejected.total()
                );
            }
            Err(e) => {
                let _ = writeln!(s, "| {name} | error: {e} | | | | | |");
            }
        }
    }
    if scored > 0 {
        let n = scored as f64;
        let _ = writeln!(
            s,
            "| mean of {scored} | | | {:.4} | {:.4} | {:.4} | {:.4} |",
            sums[0] / n,
            sums[1] / n,
            sums[2] / n,
            sums[3] / n
        );
    }
    s
}
