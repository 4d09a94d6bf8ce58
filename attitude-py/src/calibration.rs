//! `attitude.calibration`: the calibrations of recorded readings, offline.
//!
//! * [`ellipsoid`]: the iterated least-squares ellipsoid fit of readings in a constant field;
//! * [`misalignment`]: the rotation between the accelerometer's and the magnetometer's axes;
//! * [`gyro_aided`]: the magnetometer's hard and soft iron from a recording with a gyroscope
//!   (the online model of `Ahrs` run over the whole recording);
//! * [`field_norm`]: the magnetometer's hard and soft iron from its readings alone (the online
//!   field-norm calibration run over them in order).

use crate::classes::{dt_arg, parse_scalar, DtArg};
use crate::convert::{array, data, err, matrix_out, rows, to_t, value_error, vec3, vector_in};
use crate::estimator::Values;
use crate::with_scalar;
use attitude::ahrs::mag_calibration::{BlockOutcome, FieldNormCalibration, MagCalibrationEstimate};
use attitude::calibration::ellipsoid::calibrate_ellipsoid;
use attitude::calibration::gyro_aided::{calibrate_gyro_aided, GyroMagSample};
use attitude::calibration::misalignment::{solve_gauss_newton, solve_iterated, MisalignmentConfig};
use attitude::so3::Vector3;
use attitude::{Error, Real};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Ellipsoid calibration (Dorveaux et al. 2009, the course's iterated least squares): finds A,
/// B with |A x + B| close to 1 for the readings `points` (shape (N, 3), N >= 4, taken in a
/// constant field while tumbling). Returns {"a": (3, 3), "b": (3,)}; apply as
/// `points @ a.T + b`.
#[pyfunction]
#[pyo3(signature = (points, iterations=20, scalar="f64"))]
pub fn ellipsoid<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    iterations: usize,
    scalar: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let s = parse_scalar(scalar)?;
    let (p, n) = rows(points, "points", 3, None, false)?;
    let p = data(&p, "points")?;
    let (a, b) = with_scalar!(s, T => {
        (|| -> Result<(Vec<f64>, Vec<f64>), Error> {
            let pts: Vec<Vector3<T>> = (0..n).map(|k| vector_in::<T>(&p[3 * k..3 * k + 3])).collect::<Result<_, _>>()?;
            let c = calibrate_ellipsoid(&pts, iterations)?;
            Ok((matrix_out(&c.a), vec![c.b.x.to_f64(), c.b.y.to_f64(), c.b.z.to_f64()]))
        })()
    })
    .map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("a", array(py, a, &[3, 3])?)?;
    d.set_item("b", array(py, b, &[3])?)?;
    Ok(d)
}

/// The misalignment R_mis between a primary (accelerometer) and a secondary (magnetometer)
/// sensor: measured secondary = R_mis @ true secondary; align a reading with `R_mis.T @ m`.
///
/// `primary`, `secondary`: simultaneous readings, shape (N, 3); `p_ref`, `s_ref`: the inertial
/// reference directions (only their angle, the dip, matters). `method`: 'gauss_newton'
/// (default, 4-8 iterations) or 'iterated' (the course's iterated Wahba solver).
/// `tolerance`: default the type's (1e-15 in f64, 16 eps otherwise). Returns {"r_mis": (3, 3),
/// "iterations", "converged", "last_step", "residual"}.
#[pyfunction]
#[pyo3(signature = (primary, secondary, p_ref, s_ref, method="gauss_newton", tolerance=None, max_iterations=1000, scalar="f64"))]
#[allow(clippy::too_many_arguments)]
pub fn misalignment<'py>(
    py: Python<'py>,
    primary: &Bound<'py, PyAny>,
    secondary: &Bound<'py, PyAny>,
    p_ref: &Bound<'py, PyAny>,
    s_ref: &Bound<'py, PyAny>,
    method: &str,
    tolerance: Option<f64>,
    max_iterations: usize,
    scalar: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let s = parse_scalar(scalar)?;
    let gn = match method {
        "gauss_newton" => true,
        "iterated" => false,
        _ => {
            return Err(value_error(
                "method",
                format!("expected 'gauss_newton' or 'iterated', got {method:?}"),
            ))
        }
    };
    let (p, n) = rows(primary, "primary", 3, None, false)?;
    let (q, _) = rows(secondary, "secondary", 3, Some((n, "primary")), false)?;
    let (pr, sr) = (vec3(p_ref, "p_ref")?, vec3(s_ref, "s_ref")?);
    let (p, q) = (data(&p, "primary")?, data(&q, "secondary")?);
    let r = with_scalar!(s, T => {
        (|| -> Result<(Vec<f64>, usize, bool, f64, f64), Error> {
            let conv = |v: &[f64]| -> Result<Vec<Vector3<T>>, Error> {
                (0..n).map(|k| vector_in::<T>(&v[3 * k..3 * k + 3])).collect()
            };
            let (pp, qq) = (conv(p)?, conv(q)?);
            let (a, b) = (vector_in::<T>(&pr)?, vector_in::<T>(&sr)?);
            let mut cfg = MisalignmentConfig::<T>::default();
            if let Some(t) = tolerance {
                cfg.tolerance = T::try_from_f64(t).ok_or(Error::InvalidConfig)?;
            }
            cfg.max_iterations = max_iterations;
            let m = if gn {
                solve_gauss_newton(&pp, &qq, &a, &b, &cfg)?
            } else {
                solve_iterated(&pp, &qq, &a, &b, &cfg)?
            };
            Ok((matrix_out(&m.r_mis), m.iterations, m.converged, m.last_step.to_f64(), m.residual.to_f64()))
        })()
    })
    .map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("r_mis", array(py, r.0, &[3, 3])?)?;
    d.set_item("iterations", r.1)?;
    d.set_item("converged", r.2)?;
    d.set_item("last_step", r.3)?;
    d.set_item("residual", r.4)?;
    Ok(d)
}

/// A magnetometer calibration's estimate in `f64`.
struct Estimate {
    a: Vec<f64>,
    b: Vec<f64>,
    hard_iron: Vec<f64>,
    hard_iron_sigma: Vec<f64>,
    determined: bool,
    applied: bool,
}

impl Estimate {
    fn from<T: Real>(e: &MagCalibrationEstimate<T>) -> Self {
        let f = |v: &[T; 3]| v.iter().map(|x| x.to_f64()).collect::<Vec<f64>>();
        Estimate {
            a: e.calibration.a.iter().flat_map(&f).collect(),
            b: f(&e.calibration.b),
            hard_iron: f(&e.hard_iron),
            hard_iron_sigma: f(&e.hard_iron_sigma),
            determined: e.determined,
            applied: e.applied,
        }
    }

    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("a", array(py, self.a, &[3, 3])?)?;
        d.set_item("b", array(py, self.b, &[3])?)?;
        d.set_item("hard_iron", array(py, self.hard_iron, &[3])?)?;
        d.set_item("hard_iron_sigma", array(py, self.hard_iron_sigma, &[3])?)?;
        d.set_item("determined", self.determined)?;
        d.set_item("applied", self.applied)?;
        Ok(d)
    }
}

/// Gyro-aided magnetometer calibration of a recording (the online model of `Ahrs`, run over
/// the whole recording): in a constant field the reading minus the hard iron turns with the
/// gyroscope, which gives the hard iron and the soft iron as far as the motion observes them.
///
/// `gyr` (rad/s) and `mag` (any unit): shape (N, 3); `dt` (s): a float or shape (N,); `block`:
/// the averaging block (s). Returns {"a": (3, 3), "b": (3,), "hard_iron": (3,),
/// "hard_iron_sigma": (3,), "determined", "applied"}: `mag @ a.T + b` is the calibrated field
/// (the form `Ahrs(mag_calibration=...)` takes), `hard_iron` the offset in reading units and its
/// standard deviation per axis. Raises AttitudeError (`TooFewObservations` when nothing turned
/// enough, `NonFinite`, `InvalidTimeStep`).
#[pyfunction]
#[pyo3(signature = (gyr, mag, dt, block=0.04, scalar="f64"))]
pub fn gyro_aided<'py>(
    py: Python<'py>,
    gyr: &Bound<'py, PyAny>,
    mag: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    block: f64,
    scalar: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let s = parse_scalar(scalar)?;
    let (g, n) = rows(gyr, "gyr", 3, None, false)?;
    let (m, _) = rows(mag, "mag", 3, Some((n, "gyr")), false)?;
    let d = dt_arg(dt, n)?;
    let (g, m) = (data(&g, "gyr")?, data(&m, "mag")?);
    let steps: Vec<f64> = match &d {
        DtArg::Constant(x) => vec![*x; n],
        DtArg::Each(a) => match a.values("dt")? {
            Values::F64(v) => v.to_vec(),
            Values::F32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        },
    };
    let estimate = with_scalar!(s, T => {
        (|| -> Result<Estimate, Error> {
            let samples = (0..n)
                .map(|k| {
                    let dt = T::try_from_f64(steps[k]).ok_or(Error::InvalidTimeStep)?;
                    let (gk, mk) = (to_t::<T>(&g[3 * k..3 * k + 3])?, to_t::<T>(&m[3 * k..3 * k + 3])?);
                    Ok(GyroMagSample { gyr: [gk[0], gk[1], gk[2]], mag: [mk[0], mk[1], mk[2]], dt })
                })
                .collect::<Result<Vec<_>, Error>>()?;
            let block = T::try_from_f64(block).ok_or(Error::InvalidTimeStep)?;
            Ok(Estimate::from(&calibrate_gyro_aided(&samples, block)?))
        })()
    })
    .map_err(err)?;
    estimate.into_dict(py)
}

/// Magnetometer calibration from the readings alone (no gyroscope): the field's norm is
/// constant, so the readings lie on an ellipsoid, fitted recursively with the online gates (a
/// turn of at least 10° between accepted readings, disturbance and chi-square tests) over the
/// readings in their order.
///
/// `mag`: shape (N, 3), any unit. Returns the keys of [`gyro_aided`] plus "field_norm" (the
/// calibrated field's norm in reading units, None before the fit has started) and "accepted"
/// (the number of readings the fit learnt from). Raises ValueError on a bad shape; invalid
/// readings are skipped, as online.
#[pyfunction]
#[pyo3(signature = (mag, scalar="f64"))]
pub fn field_norm<'py>(
    py: Python<'py>,
    mag: &Bound<'py, PyAny>,
    scalar: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let s = parse_scalar(scalar)?;
    let (m, n) = rows(mag, "mag", 3, None, false)?;
    let m = data(&m, "mag")?;
    let (estimate, norm, accepted) = with_scalar!(s, T => {
        {
            let mut cal = FieldNormCalibration::<T>::new();
            let mut accepted = 0usize;
            for k in 0..n {
                // a reading outside the type's range is invalid, as online
                let reading = match to_t::<T>(&m[3 * k..3 * k + 3]) {
                    Ok(r) => [r[0], r[1], r[2]],
                    Err(_) => continue,
                };
                if cal.learn(&reading) == BlockOutcome::Updated {
                    accepted += 1;
                }
            }
            (Estimate::from(&cal.estimate()), cal.field_norm().map(|f| f.to_f64()), accepted)
        }
    });
    let d = estimate.into_dict(py)?;
    d.set_item("field_norm", norm)?;
    d.set_item("accepted", accepted)?;
    Ok(d)
}
