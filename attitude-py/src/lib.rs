//! Python bindings of the `attitude` crate (PyO3, NumPy), imported as `attitude` (the native
//! module is `attitude._attitude`; the pure-Python package in `python/attitude` re-exports it
//! with the submodules `attitude.wahba`, `attitude.calibration`, `attitude.broad` and
//! `attitude.study`).
//!
//! * [`estimator`]: the one file that calls the Rust estimators, behind a trait over the scalar
//!   type.
//! * [`classes`]: `attitude.Ahrs`, `attitude.ComplementaryFilter`.
//! * [`functions`]: the module functions.
//! * [`calibration`]: the functions of `attitude.calibration`.
//! * [`convert`]: argument validation, the error mapping, array outputs.

#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate: it is true for NaN, which is what input checks need (as in the
// library).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod calibration;
pub mod classes;
pub mod convert;
pub mod estimator;
pub mod functions;

use pyo3::prelude::*;

fn submodule<'py>(
    parent: &Bound<'py, PyModule>,
    name: &str,
    doc: &str,
    add: impl FnOnce(&Bound<'py, PyModule>) -> PyResult<()>,
) -> PyResult<()> {
    let m = PyModule::new(parent.py(), name)?;
    m.setattr("__doc__", doc)?;
    add(&m)?;
    parent.add_submodule(&m)
}

/// The native module; see the `attitude` package for the documentation.
#[pymodule]
fn _attitude(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AttitudeError", py.get_type::<convert::AttitudeError>())?;
    m.add_class::<classes::PyAhrs>()?;
    m.add_class::<classes::PyComplementary>()?;
    m.add_function(wrap_pyfunction!(functions::dt_from_timestamps, m)?)?;
    m.add_function(wrap_pyfunction!(functions::_bench_rust_loop, m)?)?;
    submodule(
        m,
        "wahba",
        "Wahba's problem: TRIAD, SVD and q-method.",
        |s| {
            s.add_function(wrap_pyfunction!(functions::triad, s)?)?;
            s.add_function(wrap_pyfunction!(functions::solve_svd, s)?)?;
            s.add_function(wrap_pyfunction!(functions::solve_q_method, s)?)
        },
    )?;
    submodule(
        m,
        "calibration",
        "Sensor calibration: ellipsoid fit, accelerometer-magnetometer misalignment, and the \
         magnetometer's hard and soft iron (gyro-aided, or from its readings alone).",
        |s| {
            s.add_function(wrap_pyfunction!(calibration::ellipsoid, s)?)?;
            s.add_function(wrap_pyfunction!(calibration::misalignment, s)?)?;
            s.add_function(wrap_pyfunction!(calibration::gyro_aided, s)?)?;
            s.add_function(wrap_pyfunction!(calibration::field_norm, s)?)
        },
    )?;
    submodule(
        m,
        "broad",
        "The BROAD benchmark's orientation error metric.",
        |s| {
            s.add_function(wrap_pyfunction!(functions::rmse, s)?)?;
            s.add_function(wrap_pyfunction!(functions::errors, s)?)
        },
    )?;
    submodule(m, "study", "The precision study's drift tables.", |s| {
        s.add_function(wrap_pyfunction!(functions::drift_table, s)?)
    })?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
