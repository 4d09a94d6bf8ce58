//! The module functions: `attitude.wahba`, `attitude.broad`, `attitude.study` and the
//! top-level helpers (`attitude.calibration` is in [`crate::calibration`]).

use crate::classes::parse_scalar;
use crate::convert::{
    array, bool_array, data, err, float_array, matrix_out, rows, to_t, value_error, vec3, vector_in,
};
use crate::estimator::{bench_engine_ahrs, bench_native_ahrs, NativeInput, OutputType, ScalarKind};
use crate::with_scalar;
use attitude::broad::{broad_error, BroadAccumulator};
use attitude::integrate::{Exponential, ForwardEuler, RenormMethod, RenormPolicy};
use attitude::precision::{
    drift_table as drift_table_rs, DriftRow, RateInput, DEFAULT_CHECKPOINTS,
};
use attitude::so3::Vector3;
use attitude::wahba::{self, Anchor, VectorPair, WeightedPair};
use attitude::{Error, Real};
use numpy::{PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn parse_anchor(s: &str) -> PyResult<Anchor> {
    match s {
        "first" => Ok(Anchor::First),
        "second" => Ok(Anchor::Second),
        _ => Err(value_error(
            "anchor",
            format!("expected 'first' or 'second', got {s:?}"),
        )),
    }
}

/// TRIAD: the rotation matrix R (NED -> body, b = R r) from two vector observations.
///
/// `first_body`, `first_reference`, `second_body`, `second_reference`: 3-vectors (any length;
/// normalised). `anchor` ('first' or 'second') is matched exactly. Computed in `scalar`.
/// Returns R, shape (3, 3). AttitudeError for zero, non-finite or parallel vectors.
#[pyfunction]
#[pyo3(signature = (first_body, first_reference, second_body, second_reference, anchor="first", scalar="f64"))]
pub fn triad<'py>(
    py: Python<'py>,
    first_body: &Bound<'py, PyAny>,
    first_reference: &Bound<'py, PyAny>,
    second_body: &Bound<'py, PyAny>,
    second_reference: &Bound<'py, PyAny>,
    anchor: &str,
    scalar: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let s = parse_scalar(scalar)?;
    let anchor = parse_anchor(anchor)?;
    let (a, b, c, d) = (
        vec3(first_body, "first_body")?,
        vec3(first_reference, "first_reference")?,
        vec3(second_body, "second_body")?,
        vec3(second_reference, "second_reference")?,
    );
    let r = with_scalar!(s, T => {
        (|| -> Result<Vec<f64>, Error> {
            let p1 = VectorPair::new(vector_in::<T>(&a)?, vector_in::<T>(&b)?);
            let p2 = VectorPair::new(vector_in::<T>(&c)?, vector_in::<T>(&d)?);
            Ok(matrix_out(&wahba::triad(&p1, &p2, anchor)?))
        })()
    })
    .map_err(err)?;
    array(py, r, &[3, 3])
}

fn pairs<T: Real>(
    body: &[f64],
    reference: &[f64],
    w: &[f64],
) -> Result<Vec<WeightedPair<T>>, Error> {
    let (b, r, w) = (to_t::<T>(body)?, to_t::<T>(reference)?, to_t::<T>(w)?);
    Ok((0..w.len())
        .map(|k| {
            WeightedPair::new(
                Vector3::new(b[3 * k], b[3 * k + 1], b[3 * k + 2]),
                Vector3::new(r[3 * k], r[3 * k + 1], r[3 * k + 2]),
                w[k],
            )
        })
        .collect())
}

fn wahba_inputs(
    body: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    weights: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let (b, n) = rows(body, "body", 3, None, false)?;
    let (r, _) = rows(reference, "reference", 3, Some((n, "body")), false)?;
    let w = match weights {
        None => vec![1.0; n],
        Some(w) => {
            let a = float_array(w, "weights")?;
            if a.shape() != [n] {
                return Err(value_error(
                    "weights",
                    format!(
                        "expected shape ({n},) (the length of body), got {:?}",
                        a.shape()
                    ),
                ));
            }
            data(&a, "weights")?.to_vec()
        }
    };
    Ok((
        data(&b, "body")?.to_vec(),
        data(&r, "reference")?.to_vec(),
        w,
    ))
}

/// The optimal rotation R (NED -> body) minimising sum w_k |body_k - R reference_k|^2, by a
/// 3x3 SVD of the attitude profile matrix.
///
/// `body`, `reference`: shape (N, 3); `weights`: shape (N,) (positive; default all 1).
/// Computed in `scalar`. Returns R, shape (3, 3).
#[pyfunction]
#[pyo3(signature = (body, reference, weights=None, scalar="f64"))]
pub fn solve_svd<'py>(
    py: Python<'py>,
    body: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    scalar: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let s = parse_scalar(scalar)?;
    let (b, r, w) = wahba_inputs(body, reference, weights)?;
    let m = with_scalar!(s, T => {
        pairs::<T>(&b, &r, &w).and_then(|p| wahba::solve_svd(&p)).map(|m| matrix_out(&m))
    })
    .map_err(err)?;
    array(py, m, &[3, 3])
}

/// Davenport's q-method for the same problem as `solve_svd`: returns the quaternion
/// [w, x, y, z] (w >= 0) of the optimal attitude in the crate's convention (it rotates body
/// vectors into NED; its DCM is the R of `solve_svd`), shape (4,).
#[pyfunction]
#[pyo3(signature = (body, reference, weights=None, scalar="f64"))]
pub fn solve_q_method<'py>(
    py: Python<'py>,
    body: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    scalar: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let s = parse_scalar(scalar)?;
    let (b, r, w) = wahba_inputs(body, reference, weights)?;
    let q = with_scalar!(s, T => {
        pairs::<T>(&b, &r, &w)
            .and_then(|p| wahba::solve_q_method(&p))
            .map(|q| q.to_array().map(|c| c.to_f64()).to_vec())
    })
    .map_err(err)?;
    array(py, q, &[4])
}

fn quats(
    obj: &Bound<'_, PyAny>,
    name: &str,
    n: Option<(usize, &str)>,
) -> PyResult<(Vec<[f64; 4]>, usize)> {
    let (a, n) = rows(obj, name, 4, n, false)?;
    let d = data(&a, name)?;
    Ok((
        (0..n)
            .map(|k| [d[4 * k], d[4 * k + 1], d[4 * k + 2], d[4 * k + 3]])
            .collect(),
        n,
    ))
}

/// The BROAD benchmark's RMSE (Laidig et al. 2021, `calculateRMSE`): `q_est`, `q_ref` shape
/// (N, 4) scalar-first quaternions in the same frame (BROAD: sensor -> ENU, e.g.
/// `Ahrs(frame="enu")`), `movement` shape (N,) (bool, or numbers: rows equal to 1 are
/// evaluated). NaN errors are skipped per metric. Returns {"total", "heading", "inclination"}
/// in degrees and "rows", the number of evaluated rows.
#[pyfunction]
pub fn rmse<'py>(
    py: Python<'py>,
    q_est: &Bound<'py, PyAny>,
    q_ref: &Bound<'py, PyAny>,
    movement: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let (e, n) = quats(q_est, "q_est", None)?;
    let (r, _) = quats(q_ref, "q_ref", Some((n, "q_est")))?;
    let m = if let Ok(b) = movement.downcast::<numpy::PyArrayDyn<bool>>() {
        let b = b.readonly();
        if b.shape() != [n] {
            return Err(value_error(
                "movement",
                format!(
                    "expected shape ({n},) (the length of q_est), got {:?}",
                    b.shape()
                ),
            ));
        }
        b.as_array()
            .iter()
            .map(|&x| if x { 1.0 } else { 0.0 })
            .collect::<Vec<f64>>()
    } else {
        let a = float_array(movement, "movement")?;
        if a.shape() != [n] {
            return Err(value_error(
                "movement",
                format!(
                    "expected shape ({n},) (the length of q_est), got {:?}",
                    a.shape()
                ),
            ));
        }
        data(&a, "movement")?.to_vec()
    };
    let mut acc = BroadAccumulator::default();
    let mut rows_n = 0usize;
    for k in 0..n {
        if m[k] == 1.0 {
            acc.push(e[k], r[k]);
            rows_n += 1;
        }
    }
    let x = acc.rmse_deg();
    let d = PyDict::new(py);
    d.set_item("total", x.total)?;
    d.set_item("heading", x.heading)?;
    d.set_item("inclination", x.inclination)?;
    d.set_item("rows", rows_n)?;
    Ok(d)
}

/// The BROAD per-sample errors (radians) of `q_est` against `q_ref` (both (N, 4)), shape
/// (N, 3): columns total, heading, inclination (NaN where a quaternion is NaN or zero).
#[pyfunction]
pub fn errors<'py>(
    py: Python<'py>,
    q_est: &Bound<'py, PyAny>,
    q_ref: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (e, n) = quats(q_est, "q_est", None)?;
    let (r, _) = quats(q_ref, "q_ref", Some((n, "q_est")))?;
    let out: Vec<f64> = e
        .iter()
        .zip(&r)
        .flat_map(|(a, b)| {
            let x = broad_error(*a, *b);
            [x.total, x.heading, x.inclination]
        })
        .collect();
    array(py, out, &[n, 3])
}

/// The precision study's drift table: integrates a rate sequence from R0 = I in `scalar` with
/// `integrator` ('exponential' or 'forward') and renormalisation (`renorm_every` steps, 0 =
/// never, `renorm_method` 'premerlani_bizard' or 'orthogonal'), and reports at each of
/// `checkpoints` (ascending step counts; default 1e2 ... 1e6).
///
/// `input`: 'constant' (rate `rate`, rad/s, default the course's (10, -20, 30) deg/s),
/// 'random' (uniform in +-`max_rate` per axis, seeded by `seed`) or 'course' (the course
/// trajectory's true rates, seed `seed`). `dt` in s. The GIL is released while it runs.
///
/// Returns a dict of arrays, one entry per checkpoint: "steps", "orthonormality"
/// (|R^T R - I|_F), "attitude_error" (rad, against the truth), "f64_error" (rad, against the
/// same run in f64), "closed_form_orthonormality" (forward Euler on a constant rate without
/// renormalisation, else NaN), "valid" (bool) and "stopped_at" (-1 if the run did not stop).
#[pyfunction]
#[pyo3(signature = (scalar="f64", integrator="exponential", input="constant", dt=0.02, checkpoints=None, renorm_every=0, renorm_method="premerlani_bizard", seed=0, max_rate=1.0, rate=None))]
#[allow(clippy::too_many_arguments)]
pub fn drift_table<'py>(
    py: Python<'py>,
    scalar: &str,
    integrator: &str,
    input: &str,
    dt: f64,
    checkpoints: Option<Vec<u64>>,
    renorm_every: u32,
    renorm_method: &str,
    seed: u64,
    max_rate: f64,
    rate: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = parse_scalar(scalar)?;
    let forward = match integrator {
        "exponential" => false,
        "forward" => true,
        _ => {
            return Err(value_error(
                "integrator",
                format!("expected 'exponential' or 'forward', got {integrator:?}"),
            ))
        }
    };
    let method = match renorm_method {
        "premerlani_bizard" => RenormMethod::PremerlaniBizard,
        "orthogonal" => RenormMethod::Orthogonal,
        _ => {
            return Err(value_error(
                "renorm_method",
                format!("expected 'premerlani_bizard' or 'orthogonal', got {renorm_method:?}"),
            ))
        }
    };
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(value_error("dt", "must be positive and finite"));
    }
    let w = match rate {
        Some(r) => vec3(r, "rate")?,
        None => attitude::precision::COURSE_CONSTANT_RATE,
    };
    // (built inside the GIL-free closure: a RateInput may hold a non-Sync closure)
    let kind = match input {
        "constant" => 0,
        "random" => 1,
        "course" => 2,
        _ => {
            return Err(value_error(
                "input",
                format!("expected 'constant', 'random' or 'course', got {input:?}"),
            ))
        }
    };
    let policy = if renorm_every == 0 {
        RenormPolicy::never()
    } else {
        RenormPolicy::every(renorm_every, method)
    };
    let cps = checkpoints.unwrap_or_else(|| DEFAULT_CHECKPOINTS.to_vec());
    let out: Vec<DriftRow> = py.allow_threads(|| {
        let inp = match kind {
            0 => RateInput::Constant(w),
            1 => RateInput::Random { seed, max_rate },
            _ => RateInput::Course { seed },
        };
        let mut out = Vec::with_capacity(cps.len());
        let push = |r: &DriftRow| out.push(*r);
        with_scalar!(s, T => {
            if forward {
                drift_table_rs::<T, ForwardEuler>(&inp, dt, policy, &cps, push)
            } else {
                drift_table_rs::<T, Exponential>(&inp, dt, policy, &cps, push)
            }
        });
        out
    });
    let col = |f: fn(&DriftRow) -> f64| out.iter().map(f).collect::<Vec<f64>>();
    let n = out.len();
    let d = PyDict::new(py);
    d.set_item(
        "steps",
        numpy::PyArray1::from_vec(py, out.iter().map(|r| r.steps).collect::<Vec<u64>>()),
    )?;
    d.set_item(
        "orthonormality",
        array(py, col(|r| r.orthonormality), &[n])?,
    )?;
    d.set_item(
        "attitude_error",
        array(py, col(|r| r.attitude_error), &[n])?,
    )?;
    d.set_item("f64_error", array(py, col(|r| r.f64_error), &[n])?)?;
    d.set_item(
        "closed_form_orthonormality",
        array(
            py,
            col(|r| r.closed_form_orthonormality.unwrap_or(f64::NAN)),
            &[n],
        )?,
    )?;
    d.set_item(
        "valid",
        bool_array(py, out.iter().map(|r| r.valid).collect()),
    )?;
    d.set_item(
        "stopped_at",
        numpy::PyArray1::from_vec(
            py,
            out.iter()
                .map(|r| r.stopped_at.map_or(-1, |k| k as i64))
                .collect::<Vec<i64>>(),
        ),
    )?;
    Ok(d)
}

/// The time steps the Rust replay tool derives from timestamps `t` (s, shape (N,)): the
/// backward difference `t[i] - t[i-1]` from the last finite timestamp, and for the first row
/// `t[1] - t[0]` (NaN where no step is defined). Pass the result as `dt` of `update_batch` to
/// reproduce the replay exactly (a NaN or non-positive step is a rejected sample).
#[pyfunction]
pub fn dt_from_timestamps<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = float_array(t, "t")?;
    if a.shape().len() != 1 {
        return Err(value_error(
            "t",
            format!("expected shape (N,), got {:?}", a.shape()),
        ));
    }
    let t = data(&a, "t")?;
    let n = t.len();
    let mut out = Vec::with_capacity(n);
    let mut prev: Option<f64> = None;
    for i in 0..n {
        out.push(match prev {
            Some(p) => t[i] - p,
            None if i + 1 < n => t[i + 1] - t[i],
            None => f64::NAN,
        });
        if t[i].is_finite() {
            prev = Some(t[i]);
        }
    }
    array(py, out, &[n])
}

/// Measurement helper (not API): seconds per sample of `Ahrs` 9D in `scalar` over the given
/// rows, fastest of `repeats` passes, with the GIL released; returns (seconds_per_sample,
/// checksum). `mode` says what is timed: `"converted"`, the library's batch path
/// (`Estimator::update_batch`) over samples converted to `scalar` beforehand; `"f64"`, the same
/// batch path fed from the f64 rows, the conversion (`sample_from_f64`, chunk by chunk) timed
/// too; `"f64_all"`, as `"f64"` with the bias and the outcome of each sample written too
/// (`Estimator::update_batch_into`, what the bindings ask of the library); `"fresh"`, what a
/// Rust program replaying one recording runs (every row converted into a fresh vector, one
/// `update_batch_into` into fresh vectors of every output); `"engine"`, the
/// bindings' own batch loop (`Engine::update_batch`: conversion, the replay's rules, the
/// quaternion, the bias and the flags in the scalar type's default output dtype; checksum 0)
/// without the Python call; `"engine_f64"`, the same with float64 outputs.
#[pyfunction]
#[pyo3(signature = (gyr, acc, mag, dt, scalar="f32", repeats=5, mode="converted"))]
#[allow(clippy::too_many_arguments)]
pub fn _bench_rust_loop(
    py: Python<'_>,
    gyr: &Bound<'_, PyAny>,
    acc: &Bound<'_, PyAny>,
    mag: &Bound<'_, PyAny>,
    dt: &Bound<'_, PyAny>,
    scalar: &str,
    repeats: usize,
    mode: &str,
) -> PyResult<(f64, f64)> {
    let s: ScalarKind = parse_scalar(scalar)?;
    let input = match mode {
        "converted" => Ok(NativeInput::Converted),
        "f64" => Ok(NativeInput::FromF64),
        "f64_all" => Ok(NativeInput::FromF64AllOutputs),
        "fresh" => Ok(NativeInput::FreshOutputs),
        "engine" => Err(OutputType::default_for(s)),
        "engine_f64" => Err(OutputType::F64),
        _ => {
            return Err(value_error(
                "mode",
                format!(
                    "expected 'converted', 'f64', 'f64_all', 'fresh', 'engine' or 'engine_f64', got {mode:?}"
                ),
            ))
        }
    };
    let (g, n) = rows(gyr, "gyr", 3, None, false)?;
    let (a, _) = rows(acc, "acc", 3, Some((n, "gyr")), false)?;
    let (m, _) = rows(mag, "mag", 3, Some((n, "gyr")), false)?;
    let d = float_array(dt, "dt")?;
    if d.shape() != [n] {
        return Err(value_error("dt", format!("expected shape ({n},)")));
    }
    let (g, a, m, d) = (
        data(&g, "gyr")?,
        data(&a, "acc")?,
        data(&m, "mag")?,
        data(&d, "dt")?,
    );
    py.allow_threads(|| match input {
        Ok(input) => bench_native_ahrs(s, g, a, m, d, repeats, input),
        Err(output) => bench_engine_ahrs(s, g, a, m, d, repeats, output).map(|t| (t, 0.0)),
    })
    .map_err(err)
}
