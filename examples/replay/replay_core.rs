//! The replay tool's logic (CSV parsing, filter run, output), shared by `examples/replay/main.rs`
//! and the tests (`tests/replay.rs` includes this file with `#[path]`).
//!
//! Input: CSV with a header. Columns are found by name: `t` (s), gyro `gyr_x, gyr_y, gyr_z`
//! (rad/s) or, if those are absent, the course's `gyro_x_counts, gyro_y_counts, gyro_z_counts`
//! (`rad/s = counts / 131.068 · π / 180`), `acc_x..z`, optional `mag_x..z`; other columns are
//! ignored. `Δt` comes from consecutive timestamps (`t_i − t_{i−1}`; the first row uses
//! `t_1 − t_0`).
//!
//! Estimators: by default [`attitude::ahrs::Ahrs`] with `AhrsConfig::default()` (the accurate
//! one); `--preset complementary` runs the complementary filter with its real-IMU defaults and
//! `--preset course` the course's configuration. When the file has ground-truth columns
//! `qw, qx, qy, qz` (BROAD's `q_ES`, sensor → ENU) and `movement`, the summary gives the BROAD
//! metrics (RMSE of total, heading and inclination error over `movement == 1`) of the 9D run and
//! of a 6D run alongside.
//!
//! A sample the filter (or the conversion to the scalar type) rejects is counted and reported,
//! and its row still gets the current estimate. A malformed file (wrong number of columns, text
//! that is not a number, missing required columns) is an error naming the line.

#![allow(dead_code)]

use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::broad::BroadAccumulator;
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::report::{write_decimal, DECIMALS};
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::{Error, Estimator, Real};
use std::fmt;
use std::io::{self, BufRead, Write};

/// Course gyro scale: counts per deg/s.
pub const COURSE_COUNTS_PER_DPS: f64 = 131.068;

/// The scalar type the filter runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

impl ScalarKind {
    /// Parses `f64|f32|i8f24|i16f16|i16f48` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_lowercase().as_str() {
            "f64" => ScalarKind::F64,
            "f32" => ScalarKind::F32,
            "i8f24" => ScalarKind::I8F24,
            "i16f16" => ScalarKind::I16F16,
            "i16f48" => ScalarKind::I16F48,
            _ => return None,
        })
    }
}

/// Which filter configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// [`attitude::ahrs::Ahrs`] with `AhrsConfig::default()` (the default).
    Ahrs,
    /// The complementary filter with `Config::default()`: a real IMU (specific force, dip from
    /// the data, TRIAD start).
    Complementary,
    /// `Config::course()`: the UCSC ECE 167 lab, reproduces the course's file E.
    Course,
}

/// Output frame of the quaternion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
    /// Filter preset.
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
        }
    }
}

/// A replay error: a malformed file (with its 1-based line number), an I/O error or a bad
/// configuration.
#[derive(Debug)]
pub struct ReplayError {
    /// 1-based line number in the input, when the error is about a line.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
    /// The output was closed by its reader (`replay FILE | head`): not a failure of the replay,
    /// the reader has what it wanted.
    pub closed_output: bool,
}

impl ReplayError {
    fn at(line: usize, message: impl Into<String>) -> Self {
        ReplayError {
            line: Some(line),
            message: message.into(),
            closed_output: false,
        }
    }
    fn plain(message: impl Into<String>) -> Self {
        ReplayError {
            line: None,
            message: message.into(),
            closed_output: false,
        }
    }
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl From<io::Error> for ReplayError {
    fn from(e: io::Error) -> Self {
        ReplayError {
            closed_output: e.kind() == io::ErrorKind::BrokenPipe,
            ..ReplayError::plain(format!("I/O error: {e}"))
        }
    }
}

/// How the gyro columns are given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GyroColumns {
    /// `gyr_x..z` in rad/s.
    RadPerSec([usize; 3]),
    /// `gyro_x..z_counts`, course scale.
    CourseCounts([usize; 3]),
}

/// Column indices found in the header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Columns {
    /// Number of columns every row must have.
    pub count: usize,
    /// `t`.
    pub t: usize,
    /// Gyro.
    pub gyro: GyroColumns,
    /// `acc_x..z`.
    pub acc: [usize; 3],
    /// `mag_x..z`, if present.
    pub mag: Option<[usize; 3]>,
    /// Ground truth `qw, qx, qy, qz` and `movement`, if present.
    pub truth: Option<([usize; 4], usize)>,
}

/// Finds the columns by name in the header line (line 1).
///
/// # Errors
/// A [`ReplayError`] naming line 1 when `t`, the accelerometer or the gyro columns are missing.
pub fn parse_header(line: &str) -> Result<Columns, ReplayError> {
    let names: Vec<&str> = line
        .trim_end_matches(['\r', '\n'])
        .split(',')
        .map(str::trim)
        .collect();
    let find = |n: &str| names.iter().position(|c| *c == n);
    let three =
        |a: &str, b: &str, c: &str| -> Option<[usize; 3]> { Some([find(a)?, find(b)?, find(c)?]) };
    let t = find("t").ok_or_else(|| ReplayError::at(1, "header has no `t` column"))?;
    let gyro = if let Some(g) = three("gyr_x", "gyr_y", "gyr_z") {
        GyroColumns::RadPerSec(g)
    } else if let Some(g) = three("gyro_x_counts", "gyro_y_counts", "gyro_z_counts") {
        GyroColumns::CourseCounts(g)
    } else {
        return Err(ReplayError::at(
            1,
            "header has neither gyr_x,gyr_y,gyr_z nor gyro_x_counts,gyro_y_counts,gyro_z_counts",
        ));
    };
    let acc = three("acc_x", "acc_y", "acc_z")
        .ok_or_else(|| ReplayError::at(1, "header has no acc_x,acc_y,acc_z columns"))?;
    let mag = three("mag_x", "mag_y", "mag_z");
    let truth = (|| {
        Some((
            [find("qw")?, find("qx")?, find("qy")?, find("qz")?],
            find("movement")?,
        ))
    })();
    Ok(Columns {
        truth,
        count: names.len(),
        t,
        gyro,
        acc,
        mag,
    })
}

/// One parsed row, in f64 (gyro already in rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// 1-based line number.
    pub line: usize,
    /// Time (s).
    pub t: f64,
    /// Gyro (rad/s).
    pub gyro: [f64; 3],
    /// Accelerometer.
    pub acc: [f64; 3],
    /// Magnetometer.
    pub mag: Option<[f64; 3]>,
    /// Ground truth `q_ES` and whether the row is evaluated (`movement == 1`).
    pub truth: Option<([f64; 4], bool)>,
}

/// Parses one data row. `nan`, `inf` are numbers (the sample is then rejected by the filter,
/// not the file).
///
/// # Errors
/// A [`ReplayError`] naming the line for a wrong number of columns or a field that is not a
/// number.
pub fn parse_row(text: &str, line: usize, cols: &Columns) -> Result<Sample, ReplayError> {
    let fields: Vec<&str> = text.trim_end_matches(['\r', '\n']).split(',').collect();
    if fields.len() != cols.count {
        return Err(ReplayError::at(
            line,
            format!("expected {} columns, found {}", cols.count, fields.len()),
        ));
    }
    let num = |i: usize| -> Result<f64, ReplayError> {
        let f = fields[i].trim();
        f.parse::<f64>()
            .map_err(|_| ReplayError::at(line, format!("column {} is not a number: {f:?}", i + 1)))
    };
    let v3 = |c: [usize; 3]| -> Result<[f64; 3], ReplayError> {
        Ok([num(c[0])?, num(c[1])?, num(c[2])?])
    };
    let gyro = match cols.gyro {
        GyroColumns::RadPerSec(c) => v3(c)?,
        GyroColumns::CourseCounts(c) => {
            let k = v3(c)?;
            k.map(|x| x / COURSE_COUNTS_PER_DPS * std::f64::consts::PI / 180.0)
        }
    };
    Ok(Sample {
        line,
        t: num(cols.t)?,
        gyro,
        acc: v3(cols.acc)?,
        mag: cols.mag.map(v3).transpose()?,
        truth: match cols.truth {
            Some((q, m)) => Some((
                [num(q[0])?, num(q[1])?, num(q[2])?, num(q[3])?],
                num(m)? == 1.0,
            )),
            None => None,
        },
    })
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
    /// counted as absent.
    pub acc_absent: usize,
    /// Accepted samples whose magnetometer reading counted as absent.
    pub mag_absent: usize,
    /// The file has magnetometer columns but they were not used (or it has none).
    pub used_mag: bool,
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
pub fn run<R: BufRead, W: Write>(input: R, out: W, opts: &Options) -> Result<Summary, ReplayError> {
    match opts.scalar {
        ScalarKind::F64 => run_typed::<f64, R, W>(input, out, opts),
        ScalarKind::F32 => run_typed::<f32, R, W>(input, out, opts),
        ScalarKind::I8F24 => run_typed::<I8F24, R, W>(input, out, opts),
        ScalarKind::I16F16 => run_typed::<I16F16, R, W>(input, out, opts),
        ScalarKind::I16F48 => run_typed::<I16F48, R, W>(input, out, opts),
    }
}

/// Reads the data rows one at a time, skipping empty lines.
struct Rows<R> {
    lines: io::Lines<R>,
    line: usize,
    cols: Columns,
}

impl<R: BufRead> Rows<R> {
    fn next(&mut self) -> Result<Option<Sample>, ReplayError> {
        loop {
            let Some(text) = self.lines.next() else {
                return Ok(None);
            };
            self.line += 1;
            let text = text.map_err(|e| ReplayError::at(self.line, format!("cannot read: {e}")))?;
            if text.trim().is_empty() {
                continue;
            }
            return parse_row(&text, self.line, &self.cols).map(Some);
        }
    }
}

/// Wraps a byte source in a line reader, decompressing it when it starts with the gzip magic
/// bytes `1f 8b` (so `.csv.gz` works whatever the file is called).
///
/// # Errors
/// An I/O error while peeking at the first bytes.
pub fn open_reader<'a, R: io::Read + 'a>(raw: R) -> io::Result<Box<dyn BufRead + 'a>> {
    let mut r = io::BufReader::new(raw);
    let magic = r.fill_buf()?;
    if magic.len() >= 2 && magic[0] == 0x1f && magic[1] == 0x8b {
        Ok(Box::new(io::BufReader::new(
            flate2::bufread::MultiGzDecoder::new(r),
        )))
    } else {
        Ok(Box::new(r))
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

/// The estimator's quaternion as `f64`.
fn quaternion_f64<T: Real>(e: &dyn Estimator<T>) -> [f64; 4] {
    e.quaternion().to_array().map(|c| c.to_f64())
}

/// `q_ES = q_EN ⊗ q_NS`, `w ≥ 0`.
fn enu(q: [f64; 4]) -> [f64; 4] {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let e = qmul([0.0, h, h, 0.0], q);
    if e[0] < 0.0 {
        e.map(|c| -c)
    } else {
        e
    }
}

fn run_typed<T: Real, R: BufRead, W: Write>(
    input: R,
    mut out: W,
    opts: &Options,
) -> Result<Summary, ReplayError> {
    let mut lines = input.lines();
    let header = match lines.next() {
        Some(h) => h.map_err(|e| ReplayError::at(1, format!("cannot read: {e}")))?,
        None => return Err(ReplayError::at(1, "empty file (no header)")),
    };
    let cols = parse_header(&header)?;
    let config = config_for::<T>(opts);
    let bad = |e: Error| ReplayError::plain(format!("invalid filter configuration: {e}"));
    let max_dt = config.max_dt.to_f64();
    let new_estimator = || -> Result<Box<dyn Estimator<T>>, ReplayError> {
        Ok(match opts.preset {
            Preset::Ahrs => {
                let mut c = AhrsConfig::default();
                c.max_dt = max_dt;
                Box::new(Ahrs::new(&c).map_err(bad)?)
            }
            _ => Box::new(ComplementaryFilter::<T, Exponential>::new(config).map_err(bad)?),
        })
    };
    let mut filter = new_estimator()?;
    let use_mag = cols.mag.is_some() && !opts.no_mag;
    // the 6D twin for the BROAD metrics, and the accumulators
    let mut twin = match (cols.truth, use_mag) {
        (Some(_), true) => Some(new_estimator()?),
        _ => None,
    };
    let mut acc_run = BroadAccumulator::default();
    let mut acc_6d = BroadAccumulator::default();
    let mut evaluated = 0usize;
    let has_truth = cols.truth.is_some();
    let mut rows = Rows {
        lines,
        line: 1,
        cols,
    };
    let mut summary = Summary {
        used_mag: use_mag,
        ..Summary::default()
    };
    out.write_all(if opts.euler {
        b"t,yaw_deg,pitch_deg,roll_deg\n"
    } else {
        b"t,qw,qx,qy,qz\n"
    })?;

    let mut current = rows.next()?;
    let mut prev_t: Option<f64> = None;
    while let Some(s) = current {
        let next = rows.next()?;
        summary.rows += 1;
        // Δt: backward difference; the first row looks ahead.
        let dt = match (prev_t, &next) {
            (Some(p), _) => Some(s.t - p),
            (None, Some(n)) => Some(n.t - s.t),
            (None, None) => None,
        };
        if opts.euler {
            let e = filter.euler().to_degrees_f64();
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
                    let _ = tw.update_sample(&tw.sample_from_f64(s.gyro, s.acc, None, dt));
                }
                filter.update_sample(&filter.sample_from_f64(s.gyro, s.acc, mag, dt))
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
            let q = enu(quaternion_f64(filter.as_ref()));
            acc_run.push(q, q_ref);
            let q6 = twin.as_ref().map_or(q, |t| enu(quaternion_f64(t.as_ref())));
            acc_6d.push(q6, q_ref);
            evaluated += 1;
        }
        if !opts.euler {
            let q = quaternion_f64(filter.as_ref());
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
