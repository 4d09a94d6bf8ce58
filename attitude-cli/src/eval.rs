//! `attitude eval`: the BROAD metric of an estimate file against a recording with ground truth.
//!
//! The estimate file is what `attitude replay` writes (`t,qw,qx,qy,qz`, one row per recording
//! row). The metric (`attitude::broad`) is the RMSE of the total, heading and
//! inclination error over the rows with `movement == 1`; `total*` is the total error after
//! removing one constant heading offset (the circular mean of the signed heading error), the
//! figure a 6D estimate is judged by (its heading is arbitrary).

use crate::recording::{open_path, read_estimates, Recording, RecordingError};
use crate::replay::{enu, Frame};
use attitude::broad::{remove_heading, signed_heading_error, BroadAccumulator, HeadingOffset};
use serde::Serialize;
use std::path::Path;

/// The BROAD figures of one estimate (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Rows of the recording (and of the estimate file).
    pub rows: usize,
    /// Rows evaluated (`movement == 1`).
    pub evaluated: usize,
    /// RMSE of the total attitude error.
    pub total: f64,
    /// RMSE of the heading error.
    pub heading: f64,
    /// RMSE of the inclination error.
    pub inclination: f64,
    /// RMSE of the total error after removing one constant heading offset.
    pub total_heading_corrected: f64,
}

/// Scores `estimates` (ENU quaternions, one per sample) against the ground truth of
/// `recording`.
///
/// # Errors
/// A message when the recording has no ground truth, no evaluated rows, or a different number
/// of rows.
pub fn evaluate(recording: &Recording, estimates: &[[f64; 4]]) -> Result<Evaluation, String> {
    if !recording.truth {
        return Err("the recording has no ground truth (qw,qx,qy,qz,movement)".into());
    }
    if recording.samples.len() != estimates.len() {
        return Err(format!(
            "the recording has {} rows, the estimates {}",
            recording.samples.len(),
            estimates.len()
        ));
    }
    let evaluated: Vec<([f64; 4], [f64; 4])> = recording
        .samples
        .iter()
        .zip(estimates)
        .filter_map(|(s, e)| match s.truth {
            Some((q, true)) => Some((*e, q)),
            _ => None,
        })
        .collect();
    if evaluated.is_empty() {
        return Err("the recording has no evaluated rows (movement == 1)".into());
    }
    let mut metric = BroadAccumulator::default();
    let mut offset = HeadingOffset::default();
    for (e, q) in &evaluated {
        metric.push(*e, *q);
        offset.push(signed_heading_error(*e, *q));
    }
    let mean_offset = offset.mean();
    let mut corrected = BroadAccumulator::default();
    for (e, q) in &evaluated {
        corrected.push(remove_heading(*e, mean_offset), *q);
    }
    let r = metric.rmse_deg();
    Ok(Evaluation {
        rows: estimates.len(),
        evaluated: evaluated.len(),
        total: r.total,
        heading: r.heading,
        inclination: r.inclination,
        total_heading_corrected: corrected.rmse_deg().total,
    })
}

/// Reads a recording and an estimate file (quaternions in `frame`) and scores them.
///
/// # Errors
/// A message naming the file and line of a malformed input, or why the files cannot be scored.
pub fn evaluate_files(
    recording: &Path,
    estimates: &Path,
    frame: Frame,
) -> Result<Evaluation, String> {
    let rec =
        Recording::read_path(recording).map_err(|e| format!("{}: {e}", recording.display()))?;
    let named = |e: RecordingError| format!("{}: {e}", estimates.display());
    let rows = read_estimates(open_path(estimates).map_err(named)?).map_err(named)?;
    let quaternions: Vec<[f64; 4]> = rows
        .iter()
        .map(|r| match frame {
            Frame::Enu => r.quaternion(),
            Frame::Ned => enu(r.quaternion()),
        })
        .collect();
    evaluate(&rec, &quaternions)
}

/// The text report of an evaluation.
pub fn report(recording: &Path, estimates: &Path, e: &Evaluation) -> String {
    format!(
        "recording {}  estimates {}  rows {}  evaluated {}\n\
         total {:.4}  heading {:.4}  inclination {:.4}  total* {:.4}  [deg]\n",
        recording.display(),
        estimates.display(),
        e.rows,
        e.evaluated,
        e.total,
        e.heading,
        e.inclination,
        e.total_heading_corrected
    )
}
