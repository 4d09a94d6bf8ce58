//! The replay loop, generic over the scalar type: CSV rows in, quaternion rows out.
//!
//! It follows the host replay (`examples/replay/replay_core.rs`, `run_typed`, default options)
//! step for step, so both write the same bytes:
//! * `Δt` is the backward difference `t_i − t_{i−1}` of the timestamps (in `f64`); the first row
//!   looks ahead (`t_1 − t_0`); a non-finite `t` is not used as the previous time.
//! * `Δt ≤ 0` (or NaN) is rejected before conversion; the readings and `Δt` are converted by
//!   the estimator's [`Estimator::sample_from_f64`] (a reading out of the type's range counts
//!   as absent for that sample; an invalid gyroscope or `Δt` rejects it).
//! * Every row gets one output line `t,qw,qx,qy,qz` (body → NED) with the state after its
//!   update, or the unchanged state if the sample was rejected; numbers are written by
//!   [`attitude::report::write_decimal`] with [`attitude::report::DECIMALS`] decimals.
//!
//! The filter update of each row is bracketed by the instruction-counter markers of
//! [`crate::bench`]; the conversions before and the output after are not counted.

use crate::bench::{attitude_bench_start, attitude_bench_stop};
use crate::csv::{is_blank, ByteSource, Columns, CsvError, LineReader, Row};
use attitude::report::{write_decimal, DECIMALS};
use attitude::so3::Quaternion;
use attitude::{Error, Estimator, Real, Sample, Status};
use core::fmt::Write;
use core::hint::black_box;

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
    /// Accepted updates.
    pub accepted: u32,
    /// Rejected samples (their rows still get the current estimate).
    pub rejected: u32,
    /// The magnetometer was used (9D).
    pub used_mag: bool,
}

fn next_row<S: ByteSource, const N: usize>(
    input: &mut LineReader<S, N>,
    cols: &Columns,
) -> Result<Option<Row>, CsvError> {
    while let Some((n, line)) = input.next_line()? {
        if is_blank(line) {
            continue;
        }
        return cols.parse_row(line, n).map(Some);
    }
    Ok(None)
}

/// Writes `t,qw,qx,qy,qz\n` like the host replay.
pub fn write_row<T: Real, W: Write>(out: &mut W, t: f64, q: &Quaternion<T>) -> core::fmt::Result {
    write_decimal(out, t, DECIMALS)?;
    for c in q.to_array() {
        out.write_char(',')?;
        write_decimal(out, c.to_f64(), DECIMALS)?;
    }
    out.write_char('\n')
}

/// One update between the counter's markers.
#[inline(always)]
fn counted_update<T: Real, E: Estimator<T>>(est: &mut E, sample: Sample<T>) -> Result<(), Error> {
    let sample = black_box(sample);
    attitude_bench_start();
    let r = update_through_pointer(est, &sample);
    attitude_bench_stop();
    black_box(r).map(|_| ())
}

/// The update called through a pointer to the estimator, as a board's control loop does:
/// inlined into the replay loop, whose frame holds kilobytes of buffers, every state access
/// would first need an address computation.
#[inline(never)]
fn update_through_pointer<T: Real, E: Estimator<T>>(
    est: &mut E,
    sample: &Sample<T>,
) -> Result<Status, Error> {
    est.update_sample(sample)
}

/// Runs `est` over every row of `input` and writes the header and one line per row to `out`.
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
    let use_mag = cols.has_mag();
    out.write_str("t,qw,qx,qy,qz\n")?;

    // Calibration interval: an empty marker pair, so the counter can subtract the overhead.
    attitude_bench_start();
    attitude_bench_stop();

    let mut summary = Summary {
        used_mag: use_mag,
        ..Summary::default()
    };
    let mut current = next_row(input, &cols)?;
    let mut prev_t: Option<f64> = None;
    while let Some(s) = current {
        let next = next_row(input, &cols)?;
        summary.rows += 1;
        let dt = match (prev_t, &next) {
            (Some(p), _) => Some(s.t - p),
            (None, Some(n)) => Some(n.t - s.t),
            (None, None) => None,
        };
        if let Some(dt) = dt {
            let result = if !(dt > 0.0) {
                Err(Error::InvalidTimeStep)
            } else {
                // the host's conversion: readings in their units into `T`, a reading out of the
                // type's range counts as absent for that sample
                let m = if use_mag { s.mag } else { None };
                counted_update(est, est.sample_from_f64(s.gyr, s.acc, m, dt))
            };
            match result {
                Ok(()) => summary.accepted += 1,
                Err(_) => summary.rejected += 1,
            }
        }
        write_row(out, s.t, &est.quaternion())?;
        if s.t.is_finite() {
            prev_t = Some(s.t);
        }
        current = next;
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::default_filter;

    mod heapless_string {
        pub struct Buf(pub [u8; 4096], pub usize);
        impl core::fmt::Write for Buf {
            fn write_str(&mut self, s: &str) -> core::fmt::Result {
                let b = s.as_bytes();
                if self.1 + b.len() > self.0.len() {
                    return Err(core::fmt::Error);
                }
                self.0[self.1..self.1 + b.len()].copy_from_slice(b);
                self.1 += b.len();
                Ok(())
            }
        }
    }

    #[test]
    fn rows_rejections_and_format() {
        // Row 3 repeats the timestamp (rejected), row 4 has a zero accelerometer (accepted: the
        // estimator takes it as a reading without a direction).
        let text = b"t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n\
0.00,0.01,0,0,0,0,-9.8,20,0,40\n0.01,0.01,0,0,0,0,-9.8,20,0,40\n0.01,0,0,0,0,0,-9.8,20,0,40\n\
0.02,0,0,0,0,0,0,20,0,40\n0.03,0,0,0,0,0,-9.8,20,0,40\n";
        let mut r: LineReader<&[u8], 128> = LineReader::new(&text[..]);
        let mut f = default_filter::<f32>().unwrap();
        let mut out = heapless_string::Buf([0; 4096], 0);
        let s = run::<f32, _, _, _, 128>(&mut r, &mut f, &mut out).unwrap();
        assert_eq!((s.rows, s.accepted, s.rejected), (5, 4, 1));
        let text = core::str::from_utf8(&out.0[..out.1]).unwrap();
        let lines: [&str; 7] = core::array::from_fn(|i| text.lines().nth(i).unwrap_or(""));
        assert_eq!(lines[0], "t,qw,qx,qy,qz");
        assert!(lines[1].starts_with("0.000000000,"));
        // a rejected row repeats the previous estimate
        assert_eq!(
            lines[2].split_once(',').unwrap().1,
            lines[3].split_once(',').unwrap().1
        );
        assert!(lines[4].starts_with("0.020000000,"));
        assert_eq!(lines[6], "");
    }
}
