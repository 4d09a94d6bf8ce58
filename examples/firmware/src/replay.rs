//! The replay loop, generic over the scalar type: CSV rows in, quaternion rows out.
//!
//! The same function runs on the host (unit tests) and on the target; only the byte source and
//! the writer differ. The filter update of each row is bracketed by the instruction-counter
//! markers of [`crate::bench`].

use crate::bench::{attitude_bench_start, attitude_bench_stop};
use crate::csv::{ByteSource, Columns, CsvError, LineReader};
use crate::format;
use attitude::so3::{Matrix3, Quaternion, Vector3};
use attitude::{Error, Real};
use core::fmt::Write;
use core::hint::black_box;

/// What the replay needs from an attitude filter.
pub trait Estimator<T: Real> {
    /// One update with body rate `gyr` (rad/s), accelerometer `acc`, optional magnetometer `mag`
    /// and time step `dt` (s).
    fn update(
        &mut self,
        gyr: &Vector3<T>,
        acc: &Vector3<T>,
        mag: Option<&Vector3<T>>,
        dt: T,
    ) -> Result<(), Error>;
    /// The current estimate (body → NED, scalar first, `w ≥ 0`).
    fn quaternion(&self) -> Quaternion<T>;
    /// The current DCM `R` (NED → body).
    fn dcm(&self) -> Matrix3<T>;
}

/// Why a replay stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayError {
    /// The recording could not be read.
    Csv(CsvError),
    /// The output could not be written.
    Write,
}

impl From<CsvError> for ReplayError {
    fn from(e: CsvError) -> Self {
        ReplayError::Csv(e)
    }
}
impl From<core::fmt::Error> for ReplayError {
    fn from(_: core::fmt::Error) -> Self {
        ReplayError::Write
    }
}

/// Counts of a finished replay.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Summary {
    /// Data rows read.
    pub rows: u32,
    /// Updates the filter rejected (its state stayed unchanged; the row is still written).
    pub rejected: u32,
}

fn vec3<T: Real>(a: &[f64; 3]) -> Vector3<T> {
    Vector3::new(T::from_f64(a[0]), T::from_f64(a[1]), T::from_f64(a[2]))
}

/// Runs `est` over every row of `input` and writes the header and one line per row to `out`.
///
/// The time step of row `k > 0` is `t_k − t_{k−1}` (computed in `f64`, then converted); the first
/// row is used with the step of the second... see the module docs of the host replay: both use
/// the same rule.
pub fn run<T, E, S, W, const N: usize>(
    input: &mut LineReader<S, N>,
    est: &mut E,
    out: &mut W,
) -> Result<Summary, ReplayError>
where
    T: Real,
    E: Estimator<T>,
    S: ByteSource,
    W: Write,
{
    let (_, header) = input.next_line()?.ok_or(CsvError::Empty)?;
    let cols = Columns::from_header(header)?;
    out.write_str(format::HEADER)?;

    // Calibration interval: an empty marker pair, so the counter can subtract the overhead.
    attitude_bench_start();
    attitude_bench_stop();

    let mut summary = Summary::default();
    let mut t_prev: Option<f64> = None;
    while let Some((n, line)) = input.next_line()? {
        if line.is_empty() {
            continue;
        }
        let row = cols.parse_row(line, n)?;
        summary.rows += 1;
        let dt = match t_prev {
            Some(tp) => row.t - tp,
            None => 0.0,
        };
        t_prev = Some(row.t);
        let gyr = black_box(vec3::<T>(&row.gyr));
        let acc = black_box(vec3::<T>(&row.acc));
        let mag = black_box(row.mag.as_ref().map(vec3::<T>));
        let dt = black_box(T::from_f64(dt));
        attitude_bench_start();
        let r = est.update(&gyr, &acc, mag.as_ref(), dt);
        attitude_bench_stop();
        if black_box(r).is_err() {
            summary.rejected += 1;
        }
        format::write_row(out, row.t, &est.quaternion())?;
    }
    Ok(summary)
}
