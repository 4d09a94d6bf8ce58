//! The one reader of recordings, used by every subcommand and by the tests.
//!
//! A recording is CSV with a header, plain or gzip-compressed (recognised by its magic bytes, so
//! `.csv.gz` works whatever the file is called). Columns are found by name, extra columns are
//! ignored, and two layouts are understood:
//!
//! * **BROAD**: `t` (s), `gyr_x, gyr_y, gyr_z` (rad/s), `acc_x..z`, optional `mag_x..z`, and the
//!   optional ground truth `qw, qx, qy, qz` (BROAD's `q_ES`, sensor → ENU) with `movement`
//!   (1 for the evaluated rows);
//! * **course**: the same with the gyroscope as `gyro_x_counts, gyro_y_counts, gyro_z_counts`
//!   (`rad/s = counts / 131.068 · π / 180`).
//!
//! `nan` and `inf` are numbers (the estimator rejects such a sample, not the reader). A
//! malformed file (a wrong number of fields, a field that is not a number, a missing column, text
//! that is not UTF-8) is a [`RecordingError`] naming the line and, where there is one, the
//! column.
//!
//! The same module reads the two other tables the tools take: estimate files (`t,qw,qx,qy,qz`,
//! what `attitude replay` writes) and the headerless reading tables of `attitude calibrate`.

use serde::Deserialize;
use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, Read};
use std::path::Path;

/// Course gyro scale: counts per deg/s.
pub const COURSE_COUNTS_PER_DPS: f64 = 131.068;

/// A malformed or unreadable recording.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordingError {
    /// 1-based line number in the input, when the error is about a line.
    pub line: Option<usize>,
    /// 1-based column number, when the error is about one field.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl RecordingError {
    /// An error about a whole line.
    pub fn at_line(line: usize, message: impl Into<String>) -> Self {
        RecordingError {
            line: Some(line),
            column: None,
            message: message.into(),
        }
    }

    /// An error about the file as a whole (it cannot be opened, say).
    pub fn plain(message: impl Into<String>) -> Self {
        RecordingError {
            line: None,
            column: None,
            message: message.into(),
        }
    }

    /// Converts a `csv` error, keeping its line and field.
    fn from_csv(error: &csv::Error, expected_fields: usize) -> Self {
        let line = error
            .position()
            .map(|p| usize::try_from(p.line()).unwrap_or(usize::MAX));
        match error.kind() {
            csv::ErrorKind::UnequalLengths { len, .. } => RecordingError {
                line,
                column: None,
                message: format!("expected {expected_fields} columns, found {len}"),
            },
            csv::ErrorKind::Deserialize { err, .. } => RecordingError {
                line,
                column: err
                    .field()
                    .map(|f| usize::try_from(f).unwrap_or(usize::MAX - 1) + 1),
                message: match err.kind() {
                    csv::DeserializeErrorKind::ParseFloat(_) => "not a number".to_string(),
                    other => other.to_string(),
                },
            },
            csv::ErrorKind::Utf8 { err, .. } => RecordingError {
                line,
                column: Some(err.field() + 1),
                message: "not UTF-8 text".to_string(),
            },
            csv::ErrorKind::Io(e) => RecordingError {
                line,
                column: None,
                message: format!("cannot read: {e}"),
            },
            _ => RecordingError {
                line,
                column: None,
                message: error.to_string(),
            },
        }
    }
}

impl fmt::Display for RecordingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "line {l}, column {c}: {}", self.message),
            (Some(l), None) => write!(f, "line {l}: {}", self.message),
            _ => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for RecordingError {}

/// Wraps a byte source in a buffered reader, decompressing it when it starts with the gzip
/// magic bytes `1f 8b`.
///
/// # Errors
/// An I/O error while peeking at the first bytes.
pub fn open_reader<'a, R: Read + 'a>(raw: R) -> io::Result<Box<dyn BufRead + 'a>> {
    let mut reader = io::BufReader::new(raw);
    let magic = reader.fill_buf()?;
    if magic.len() >= 2 && magic[0] == 0x1f && magic[1] == 0x8b {
        Ok(Box::new(io::BufReader::new(
            flate2::bufread::MultiGzDecoder::new(reader),
        )))
    } else {
        Ok(Box::new(reader))
    }
}

/// Opens a file (`-` is standard input) through [`open_reader`].
///
/// # Errors
/// A [`RecordingError`] naming the file when it cannot be opened.
pub fn open_path(path: &Path) -> Result<Box<dyn BufRead>, RecordingError> {
    let cannot =
        |e: io::Error| RecordingError::plain(format!("cannot open {}: {e}", path.display()));
    let raw: Box<dyn Read> = if path == Path::new("-") {
        Box::new(io::stdin())
    } else {
        Box::new(File::open(path).map_err(cannot)?)
    };
    open_reader(raw).map_err(cannot)
}

/// How the gyro columns are given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GyroUnit {
    /// `gyr_x..z` in rad/s (BROAD).
    RadiansPerSecond,
    /// `gyro_x..z_counts`, the course's scale.
    CourseCounts,
}

/// What a header holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of fields every row must have.
    pub fields: usize,
    /// How the gyroscope is given.
    pub gyro: GyroUnit,
    /// The file has `mag_x..z`.
    pub magnetometer: bool,
    /// The file has the ground truth `qw, qx, qy, qz` and `movement`.
    pub truth: bool,
}

impl Layout {
    /// Finds the columns by name in the header (line 1).
    ///
    /// # Errors
    /// A [`RecordingError`] naming line 1 when `t`, the accelerometer or the gyro columns are
    /// missing.
    pub fn from_header(names: &[&str]) -> Result<Self, RecordingError> {
        let has = |n: &str| names.contains(&n);
        let all = |ns: &[&str]| ns.iter().all(|n| has(n));
        if !has("t") {
            return Err(RecordingError::at_line(1, "header has no `t` column"));
        }
        let gyro = if all(&["gyr_x", "gyr_y", "gyr_z"]) {
            GyroUnit::RadiansPerSecond
        } else if all(&["gyro_x_counts", "gyro_y_counts", "gyro_z_counts"]) {
            GyroUnit::CourseCounts
        } else {
            return Err(RecordingError::at_line(
                1,
                "header has neither gyr_x,gyr_y,gyr_z nor gyro_x_counts,gyro_y_counts,gyro_z_counts",
            ));
        };
        if !all(&["acc_x", "acc_y", "acc_z"]) {
            return Err(RecordingError::at_line(
                1,
                "header has no acc_x,acc_y,acc_z columns",
            ));
        }
        Ok(Layout {
            fields: names.len(),
            gyro,
            magnetometer: all(&["mag_x", "mag_y", "mag_z"]),
            truth: all(&["qw", "qx", "qy", "qz", "movement"]),
        })
    }
}

/// One row as the CSV holds it; absent columns are `None`.
#[derive(Debug, Deserialize)]
struct RawRow {
    t: f64,
    gyr_x: Option<f64>,
    gyr_y: Option<f64>,
    gyr_z: Option<f64>,
    gyro_x_counts: Option<f64>,
    gyro_y_counts: Option<f64>,
    gyro_z_counts: Option<f64>,
    acc_x: f64,
    acc_y: f64,
    acc_z: f64,
    mag_x: Option<f64>,
    mag_y: Option<f64>,
    mag_z: Option<f64>,
    qw: Option<f64>,
    qx: Option<f64>,
    qy: Option<f64>,
    qz: Option<f64>,
    movement: Option<f64>,
}

/// One parsed row, in f64 (gyro already in rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// 1-based line number.
    pub line: usize,
    /// Time (s).
    pub t: f64,
    /// Gyroscope (rad/s).
    pub gyro: [f64; 3],
    /// Accelerometer.
    pub acc: [f64; 3],
    /// Magnetometer, when the file has one.
    pub mag: Option<[f64; 3]>,
    /// Ground truth `q_ES` and whether the row is evaluated (`movement == 1`).
    pub truth: Option<([f64; 4], bool)>,
}

/// Reads the samples of a recording one at a time (memory does not grow with the file).
pub struct SampleReader<R: Read> {
    reader: csv::Reader<R>,
    headers: csv::StringRecord,
    record: csv::StringRecord,
    layout: Layout,
}

impl<R: Read> SampleReader<R> {
    /// Reads the header and prepares to read the rows.
    ///
    /// # Errors
    /// A [`RecordingError`] naming line 1 for an empty file or a header without the required
    /// columns.
    pub fn new(input: R) -> Result<Self, RecordingError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(input);
        let headers = reader
            .headers()
            .map_err(|e| RecordingError::from_csv(&e, 0))?
            .clone();
        if headers.iter().all(str::is_empty) {
            return Err(RecordingError::at_line(1, "empty file (no header)"));
        }
        let names: Vec<&str> = headers.iter().collect();
        let layout = Layout::from_header(&names)?;
        Ok(SampleReader {
            reader,
            headers,
            record: csv::StringRecord::new(),
            layout,
        })
    }

    /// The layout the header gave.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The next sample, `None` at the end of the file.
    ///
    /// # Errors
    /// A [`RecordingError`] naming the line (and column) of a malformed row.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, RecordingError> {
        let layout = self.layout;
        let more = self
            .reader
            .read_record(&mut self.record)
            .map_err(|e| RecordingError::from_csv(&e, layout.fields))?;
        if !more {
            return Ok(None);
        }
        let line = self
            .record
            .position()
            .map_or(0, |p| usize::try_from(p.line()).unwrap_or(usize::MAX));
        let raw: RawRow =
            self.record
                .deserialize(Some(&self.headers))
                .map_err(|e| RecordingError {
                    line: Some(line),
                    ..RecordingError::from_csv(&e, layout.fields)
                })?;
        let missing = |what: &str| RecordingError::at_line(line, format!("empty {what} field"));
        let three = |x: Option<f64>, y: Option<f64>, z: Option<f64>, what: &str| {
            Ok::<_, RecordingError>([
                x.ok_or_else(|| missing(what))?,
                y.ok_or_else(|| missing(what))?,
                z.ok_or_else(|| missing(what))?,
            ])
        };
        let gyro = match layout.gyro {
            GyroUnit::RadiansPerSecond => three(raw.gyr_x, raw.gyr_y, raw.gyr_z, "gyroscope")?,
            GyroUnit::CourseCounts => three(
                raw.gyro_x_counts,
                raw.gyro_y_counts,
                raw.gyro_z_counts,
                "gyroscope",
            )?
            .map(|x| x / COURSE_COUNTS_PER_DPS * std::f64::consts::PI / 180.0),
        };
        let mag = if layout.magnetometer {
            Some(three(raw.mag_x, raw.mag_y, raw.mag_z, "magnetometer")?)
        } else {
            None
        };
        let truth = if layout.truth {
            let q = [
                raw.qw.ok_or_else(|| missing("ground truth"))?,
                raw.qx.ok_or_else(|| missing("ground truth"))?,
                raw.qy.ok_or_else(|| missing("ground truth"))?,
                raw.qz.ok_or_else(|| missing("ground truth"))?,
            ];
            Some((q, raw.movement.ok_or_else(|| missing("movement"))? == 1.0))
        } else {
            None
        };
        Ok(Some(Sample {
            line,
            t: raw.t,
            gyro,
            acc: [raw.acc_x, raw.acc_y, raw.acc_z],
            mag,
            truth,
        }))
    }
}

/// A whole recording in memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// The samples in file order.
    pub samples: Vec<Sample>,
    /// The file has magnetometer columns.
    pub magnetometer: bool,
    /// The file has ground-truth columns.
    pub truth: bool,
}

impl Recording {
    /// Reads every sample of `input`.
    ///
    /// # Errors
    /// The first [`RecordingError`] of the file.
    pub fn read<R: Read>(input: R) -> Result<Self, RecordingError> {
        let mut reader = SampleReader::new(input)?;
        let layout = reader.layout();
        let mut samples = Vec::new();
        while let Some(s) = reader.next_sample()? {
            samples.push(s);
        }
        Ok(Recording {
            samples,
            magnetometer: layout.magnetometer,
            truth: layout.truth,
        })
    }

    /// Reads a file (plain or gzip).
    ///
    /// # Errors
    /// A [`RecordingError`].
    pub fn read_path(path: &Path) -> Result<Self, RecordingError> {
        Recording::read(open_path(path)?)
    }

    /// `Δt` of each sample: the backward difference, the first sample looking ahead (as the
    /// replay does).
    pub fn time_steps(&self) -> Vec<f64> {
        let t: Vec<f64> = self.samples.iter().map(|s| s.t).collect();
        (0..t.len())
            .map(|i| match i {
                0 if t.len() > 1 => t[1] - t[0],
                0 => f64::NAN,
                _ => t[i] - t[i - 1],
            })
            .collect()
    }
}

/// One row of an estimate file, `t,qw,qx,qy,qz`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
pub struct EstimateRow {
    /// Time (s).
    pub t: f64,
    /// Quaternion, scalar part.
    pub qw: f64,
    /// Quaternion, x.
    pub qx: f64,
    /// Quaternion, y.
    pub qy: f64,
    /// Quaternion, z.
    pub qz: f64,
}

impl EstimateRow {
    /// `[w, x, y, z]`.
    pub fn quaternion(&self) -> [f64; 4] {
        [self.qw, self.qx, self.qy, self.qz]
    }
}

/// Reads an estimate file (`t,qw,qx,qy,qz` with a header, plain or gzip; other columns
/// ignored).
///
/// # Errors
/// A [`RecordingError`] naming the line and column of a malformed row.
pub fn read_estimates<R: Read>(input: R) -> Result<Vec<EstimateRow>, RecordingError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let fields = reader
        .headers()
        .map_err(|e| RecordingError::from_csv(&e, 0))?
        .len();
    reader
        .into_deserialize()
        .map(|r| r.map_err(|e| RecordingError::from_csv(&e, fields)))
        .collect()
}

/// Reads a table of readings for calibration: one reading per line, whitespace- or
/// comma-separated, at least `min_columns` numbers a line and the same number on every line; an
/// optional header (the first line, if it is not numeric), blank lines and `#` comments are
/// skipped. Plain or gzip.
///
/// # Errors
/// A message naming the file, the line and (for a bad field) the column.
pub fn read_readings(path: &Path, min_columns: usize) -> Result<Vec<Vec<f64>>, String> {
    let name = path.display();
    let mut text = String::new();
    open_path(path)
        .map_err(|e| e.message)?
        .read_to_string(&mut text)
        .map_err(|e| format!("{name}: {e}"))?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut seen_line = false;
    let mut width = None;
    for (i, line) in text.lines().enumerate() {
        let number = i + 1;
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
        let values = match parsed {
            Ok(v) => v,
            Err(_) if first => continue, // header line
            Err(_) => {
                let (column, bad) = fields
                    .iter()
                    .enumerate()
                    .find(|(_, f)| f.parse::<f64>().is_err())
                    .map_or((0, ""), |(c, f)| (c + 1, *f));
                return Err(format!(
                    "{name}:{number}: column {column}: not a number: '{bad}'"
                ));
            }
        };
        if let Some(x) = values.iter().find(|x| !x.is_finite()) {
            return Err(format!("{name}:{number}: value is not finite: {x}"));
        }
        if values.len() < min_columns {
            return Err(format!(
                "{name}:{number}: expected at least {min_columns} columns, found {}",
                values.len()
            ));
        }
        match width {
            None => width = Some(values.len()),
            Some(w) if w != values.len() => {
                return Err(format!(
                    "{name}:{number}: {} columns, but the first data line has {w}",
                    values.len()
                ))
            }
            _ => {}
        }
        rows.push(values);
    }
    if rows.is_empty() {
        return Err(format!("{name}: no data lines"));
    }
    Ok(rows)
}
