//! The Python classes `attitude.Ahrs` and `attitude.ComplementaryFilter` (over
//! [`crate::estimator::Engine`]).

use crate::convert::{
    array, batch_array, batch_rows, bool_array, data, err, float_array, output_type, typed_array,
    value_error, BatchArray,
};
use crate::estimator::{
    new_ahrs, new_complementary, AhrsSpec, BatchIn, BatchOut, CfSpec, ConfigError, Engine, Frame,
    OutputType, Outputs, Sample, ScalarKind, StatusValue, Steps, Value, AHRS_KEYWORDS, CF_KEYWORDS,
};
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

/// The `scalar` argument as a [`ScalarKind`] (ValueError naming `scalar` otherwise).
pub fn parse_scalar(s: &str) -> PyResult<ScalarKind> {
    ScalarKind::parse(s).ok_or_else(|| {
        value_error(
            "scalar",
            format!("expected 'f32', 'f64', 'i8f24' or 'i16f48', got {s:?}"),
        )
    })
}

fn parse_frame(s: &str) -> PyResult<Frame> {
    Frame::parse(s)
        .ok_or_else(|| value_error("frame", format!("expected 'ned' or 'enu', got {s:?}")))
}

/// A Python configuration value as a [`Value`].
fn to_value(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::None);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if let Ok(s) = obj.downcast::<PyString>() {
        return Ok(Value::Str(s.to_cow()?.to_ascii_lowercase()));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    if let Ok(d) = obj.downcast::<PyDict>() {
        // a calibration x^ = A x + B: {"a": (3, 3), "b": (3,)}
        let part = |key: &str, shape: &[usize]| -> PyResult<Vec<f64>> {
            let item = d.get_item(key)?.ok_or_else(|| {
                value_error(
                    name,
                    format!("expected the keys 'a' and 'b', '{key}' is missing"),
                )
            })?;
            let a = float_array(&item, name)?;
            if a.shape() != shape {
                return Err(value_error(
                    name,
                    format!("'{key}' must have shape {shape:?}, got {:?}", a.shape()),
                ));
            }
            Ok(data(&a, name)?.to_vec())
        };
        let (a, b) = (part("a", &[3, 3])?, part("b", &[3])?);
        return Ok(Value::Calibration(
            [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[3 * i + j])),
            [b[0], b[1], b[2]],
        ));
    }
    let a = float_array(obj, name)?;
    let d = data(&a, name)?;
    match a.shape() {
        [3] => Ok(Value::Vec3([d[0], d[1], d[2]])),
        [3, 3] => Ok(Value::Mat3(
            [0, 1, 2].map(|i| [0, 1, 2].map(|j| d[3 * i + j])),
        )),
        s => Err(value_error(name, format!("unsupported shape {s:?}"))),
    }
}

fn from_value<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::None => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Float(x) => x.into_pyobject(py)?.into_any(),
        Value::Str(s) => PyString::new(py, s).into_any(),
        Value::Vec3(v) => array(py, v.to_vec(), &[3])?,
        Value::Mat3(m) => array(py, m.iter().flatten().copied().collect(), &[3, 3])?,
        Value::Calibration(a, b) => {
            let d = PyDict::new(py);
            d.set_item(
                "a",
                array(py, a.iter().flatten().copied().collect(), &[3, 3])?,
            )?;
            d.set_item("b", array(py, b.to_vec(), &[3])?)?;
            d.into_any()
        }
    })
}

fn config_error(e: ConfigError, known: &[&str]) -> PyErr {
    match e {
        ConfigError::Unknown(n) => PyTypeError::new_err(format!(
            "unexpected keyword argument {n:?} (the configuration keywords are: {})",
            known.join(", ")
        )),
        ConfigError::BadValue(n, what) => PyValueError::new_err(format!("{n}: expected {what}")),
    }
}

/// Applies every `**config` keyword through `set` (TypeError for an unknown one, listing
/// `known`).
fn apply_config(
    config: Option<&Bound<'_, PyDict>>,
    known: &[&str],
    mut set: impl FnMut(&str, &Value) -> Result<(), ConfigError>,
) -> PyResult<()> {
    if let Some(c) = config {
        for (k, v) in c.iter() {
            let name: String = k.extract()?;
            let val = to_value(&name, &v)?;
            set(&name, &val).map_err(|e| config_error(e, known))?;
        }
    }
    Ok(())
}

fn frame_name(f: Frame) -> &'static str {
    match f {
        Frame::Ned => "ned",
        Frame::Enu => "enu",
    }
}

/// The shared state of both classes.
struct Core {
    engine: Box<dyn Engine>,
    scalar: ScalarKind,
    frame: Frame,
    /// The dtype of the estimate arrays (`update_batch`'s, `quaternion`, `euler`, `bias`).
    output: OutputType,
}

/// `dt` of a batch: a float or an `(N,)` array.
pub(crate) enum DtArg<'py> {
    Constant(f64),
    Each(BatchArray<'py>),
}

/// `dt` as a float or an `(N,)` array (ValueError naming `dt` otherwise).
pub(crate) fn dt_arg<'py>(dt: &Bound<'py, PyAny>, n: usize) -> PyResult<DtArg<'py>> {
    if let Ok(x) = dt.extract::<f64>() {
        return Ok(DtArg::Constant(x));
    }
    let a = batch_array(dt, "dt")?;
    if a.shape() != [n] {
        return Err(value_error(
            "dt",
            format!(
                "expected a float or shape ({n},) (the length of gyr), got shape {:?}",
                a.shape()
            ),
        ));
    }
    Ok(DtArg::Each(a))
}

/// `update_batch`'s dict of arrays from the batch's `n` outputs (no copy): the arrays
/// `out.selected` names, in the order of [`Outputs::NAMES`].
fn batch_dict<F: numpy::Element>(
    py: Python<'_>,
    out: BatchOut<F>,
    n: usize,
) -> PyResult<Bound<'_, PyDict>> {
    let dict = PyDict::new(py);
    let selected = out.selected;
    if selected.quaternion {
        let quaternion = out.quaternion.into_flattened();
        dict.set_item("quaternion", array(py, quaternion, &[n, 4])?)?;
    }
    if selected.bias {
        dict.set_item("bias", array(py, out.bias.into_flattened(), &[n, 3])?)?;
    }
    if selected.rest {
        dict.set_item("rest", bool_array(py, out.rest))?;
    }
    if selected.mag_disturbed {
        dict.set_item("mag_disturbed", bool_array(py, out.mag_disturbed))?;
    }
    if selected.rejected {
        dict.set_item("rejected", bool_array(py, out.rejected))?;
    }
    Ok(dict)
}

/// `update_batch`'s `outputs` keyword: `None` for every array, a name, or an iterable of
/// names from [`Outputs::NAMES`] (repeats allowed). `ValueError` naming `outputs` for another
/// name or type.
fn outputs_arg(outputs: Option<&Bound<'_, PyAny>>) -> PyResult<Outputs> {
    let Some(obj) = outputs else {
        return Ok(Outputs::ALL);
    };
    let known = || Outputs::NAMES.map(|n| format!("'{n}'")).join(", ");
    let add = |set: Outputs, item: &Bound<'_, PyAny>| -> PyResult<Outputs> {
        let name: String = item.extract().map_err(|_| {
            value_error(
                "outputs",
                format!(
                    "expected names of arrays ({}), got {}",
                    known(),
                    item.repr()
                        .map_or_else(|_| "?".to_string(), |r| r.to_string())
                ),
            )
        })?;
        set.with(&name).ok_or_else(|| {
            value_error(
                "outputs",
                format!("unknown array '{name}': expected one of {}", known()),
            )
        })
    };
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return add(Outputs::NONE, obj);
    }
    let items = obj.try_iter().map_err(|_| {
        value_error(
            "outputs",
            format!("expected None, a name or a sequence of names ({})", known()),
        )
    })?;
    let mut set = Outputs::NONE;
    for item in items {
        set = add(set, &item?)?;
    }
    Ok(set)
}

impl Core {
    fn update(
        &mut self,
        gyr: &Bound<'_, PyAny>,
        acc: &Bound<'_, PyAny>,
        mag: Option<&Bound<'_, PyAny>>,
        dt: f64,
    ) -> PyResult<()> {
        let one = |obj: &Bound<'_, PyAny>, name: &str| -> PyResult<[f64; 3]> {
            let a = float_array(obj, name)?;
            if a.shape() != [3] {
                return Err(value_error(
                    name,
                    format!("expected shape (3,), got {:?}", a.shape()),
                ));
            }
            let d = data(&a, name)?;
            Ok([d[0], d[1], d[2]])
        };
        let s = Sample {
            gyr: one(gyr, "gyr")?,
            acc: one(acc, "acc")?,
            mag: mag.map(|m| one(m, "mag")).transpose()?,
            dt,
        };
        self.engine.update(&s).map_err(err)
    }

    fn update_batch<'py>(
        &mut self,
        py: Python<'py>,
        gyr: &Bound<'py, PyAny>,
        acc: &Bound<'py, PyAny>,
        mag: Option<&Bound<'py, PyAny>>,
        dt: &Bound<'py, PyAny>,
        outputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let selected = outputs_arg(outputs)?;
        let (g, n) = batch_rows(gyr, "gyr", 3, None)?;
        let (a, _) = batch_rows(acc, "acc", 3, Some((n, "gyr")))?;
        let m = mag
            .map(|m| batch_rows(m, "mag", 3, Some((n, "gyr"))))
            .transpose()?;
        let d = dt_arg(dt, n)?;
        let inp_g = g.values("gyr")?;
        let inp_a = a.values("acc")?;
        let inp_m = match &m {
            Some((m, _)) => Some(m.values("mag")?),
            None => None,
        };
        let steps = match &d {
            DtArg::Constant(x) => Steps::Constant(*x),
            DtArg::Each(arr) => Steps::Each(arr.values("dt")?),
        };
        let inp = BatchIn {
            gyr: inp_g,
            acc: inp_a,
            mag: inp_m,
            dt: steps,
        };
        let engine = &mut self.engine;
        match self.output {
            OutputType::F64 => {
                let mut out = BatchOut::<f64>::new(selected);
                py.allow_threads(|| engine.update_batch(&inp, &mut out));
                batch_dict(py, out, n)
            }
            OutputType::F32 => {
                let mut out = BatchOut::<f32>::new(selected);
                py.allow_threads(|| engine.update_batch_f32(&inp, &mut out));
                batch_dict(py, out, n)
            }
        }
    }

    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.engine.status() {
            match v {
                StatusValue::Bool(b) => d.set_item(k, b)?,
                StatusValue::Count(c) => d.set_item(k, c)?,
            }
        }
        Ok(d)
    }
}

/// The methods both classes share (a second `#[pymethods]` block: feature
/// `multiple-pymethods`).
macro_rules! common_methods {
    ($ty:ident) => {
        #[pymethods]
        impl $ty {
            /// One sample: `gyr` (rad/s), `acc` and `mag` (any unit; `mag=None` for a 6D update),
            /// each a sequence of 3 numbers in the sensor frame, `dt` the step since the previous
            /// sample (s). Raises AttitudeError (a ValueError) with the library's message when the
            /// sample is rejected (a NaN/infinite or out-of-range gyroscope, `dt <= 0` or above
            /// `max_dt`); the state is then unchanged. An invalid accelerometer or magnetometer
            /// reading counts as absent (see `status`). ValueError for a wrong shape or dtype.
            #[pyo3(signature = (gyr, acc, mag=None, *, dt))]
            fn update(
                &mut self,
                gyr: &Bound<'_, PyAny>,
                acc: &Bound<'_, PyAny>,
                mag: Option<&Bound<'_, PyAny>>,
                dt: f64,
            ) -> PyResult<()> {
                self.core.update(gyr, acc, mag, dt)
            }

            /// Every sample of arrays `gyr`, `acc` (and `mag`, or None for 6D), shape (N, 3),
            /// float64 or float32, any strides; `dt` a float or shape (N,). The loop runs in Rust
            /// with the GIL released, and the result is bit-identical to calling `update` per
            /// sample (and to the Rust replay tool).
            ///
            /// Returns a dict of arrays: "quaternion" (N, 4) and "bias" (N, 3), the estimate
            /// after each sample in the estimator's `dtype`; "rest", "mag_disturbed" and
            /// "rejected" (N,) bool. `outputs` (default None: all five) names the arrays to
            /// return, a name or a sequence of names: the others are not computed, which
            /// saves time and memory (outputs="quaternion" writes 16 bytes per sample in
            /// float32 instead of 31; outputs=() only advances the state). A rejected sample
            /// never raises: it is flagged, leaves the state unchanged and gets the current
            /// estimate. ValueError (naming the argument) for a wrong shape, dtype or length,
            /// or an unknown output name.
            #[pyo3(signature = (gyr, acc, mag=None, *, dt, outputs=None))]
            fn update_batch<'py>(
                &mut self,
                py: Python<'py>,
                gyr: &Bound<'py, PyAny>,
                acc: &Bound<'py, PyAny>,
                mag: Option<&Bound<'py, PyAny>>,
                dt: &Bound<'py, PyAny>,
                outputs: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, PyDict>> {
                self.core.update_batch(py, gyr, acc, mag, dt, outputs)
            }

            /// The orientation quaternion [w, x, y, z] (w >= 0), shape (4,), in the estimator's
            /// `dtype`: sensor -> NED (frame="ned") or sensor -> ENU (frame="enu", BROAD's q_ES).
            #[getter]
            fn quaternion<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                let q = self.core.engine.quaternion();
                typed_array(py, &q, &[4], self.core.output)
            }

            /// Euler angles 3-2-1 [yaw, pitch, roll] in radians of the NED orientation, shape
            /// (3,), in the estimator's `dtype` (at gimbal lock yaw is 0).
            #[getter]
            fn euler<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                let e = self.core.engine.euler().map_err(err)?;
                typed_array(py, &e, &[3], self.core.output)
            }

            /// The gyroscope bias estimate (rad/s, sensor frame), shape (3,), in the
            /// estimator's `dtype`.
            #[getter]
            fn bias<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                let b = self.core.engine.bias();
                typed_array(py, &b, &[3], self.core.output)
            }

            /// The NumPy dtype of the estimate arrays, 'float32' or 'float64' (the
            /// constructor's `dtype`; by default float32 for scalar='f32', float64 otherwise).
            #[getter]
            fn dtype(&self) -> &'static str {
                self.core.output.name()
            }

            /// The status of the last accepted update, as a dict.
            #[getter]
            fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                self.core.status(py)
            }

            /// The scalar type: 'f32', 'f64', 'i8f24' or 'i16f48'.
            #[getter]
            fn scalar(&self) -> &'static str {
                self.core.scalar.name()
            }

            /// The output frame: 'ned' or 'enu'.
            #[getter]
            fn frame(&self) -> &'static str {
                frame_name(self.core.frame)
            }

            /// Back to the initial state (same configuration).
            fn reset(&mut self) {
                self.core.engine.reset();
            }
        }
    };
}

/// The accurate estimator (gyroscope bias, rest detection, acceleration and magnetic
/// disturbance rejection), running in the scalar type `scalar` ('f32', 'f64', 'i8f24' or
/// 'i16f48'). The quaternions are sensor -> NED (frame='ned') or sensor -> ENU (frame='enu',
/// BROAD's convention).
///
/// `dtype` is the NumPy type of the estimate arrays (update_batch's quaternion and bias, the
/// quaternion, euler and bias properties): None, the estimator's own precision (float32 for
/// scalar='f32', whose values a float32 holds exactly, in the ENU frame each rounded once from
/// the frame change computed in float64; float64 for the other types), or 'float32' /
/// 'float64' (anything numpy.dtype takes).
///
/// Configuration keywords: the fields of the Rust `AhrsConfig`, in SI units, with its defaults
/// (gravity=9.81, tau_acc=3.0, tau_mag=9.0, mag_min_rate=pi/2, rest_th_gyr=2 deg/s,
/// rest_th_acc=0.5/9.81, rest_filter_tau=0.5, rest_min_time=1.5, tau_bias_rest=3.0,
/// tau_bias_motion=60.0, bias_clip=2 deg/s, mag_norm_th=0.1, mag_dip_th=10 deg,
/// tau_mag_ref=20.0, mag_min_undisturbed_time=0.5, mag_new_time=20.0, mag_new_first_time=5.0,
/// mag_new_min_gyr=20 deg/s, mag_max_rejection_time=60.0, mag_rejection_factor=2.0,
/// mag_field=None, correction_interval=0.04, mounting=None (a 3 x 3 sensor -> body rotation),
/// mag_calibration=None, acc_calibration=None, gyro_calibration=None (known calibrations
/// x^ = A x + B as dicts {'a': (3, 3), 'b': (3,)}, the form attitude.calibration.ellipsoid
/// returns; the gyroscope's in rad/s), mag_online_calibration=True,
/// gyro_online_calibration=False), and max_dt=1.0: a step longer than this (s) is rejected (the
/// Rust replay's gap rule). The `config` property lists the values in force.
///
/// An unknown keyword raises TypeError; a value the library refuses raises AttitudeError.
#[pyclass(name = "Ahrs", module = "attitude")]
pub struct PyAhrs {
    core: Core,
    spec: AhrsSpec,
}

#[pymethods]
impl PyAhrs {
    #[new]
    #[pyo3(signature = (scalar="f64", frame="ned", dtype=None, **config))]
    fn new(
        scalar: &str,
        frame: &str,
        dtype: Option<&Bound<'_, PyAny>>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (scalar, frame) = (parse_scalar(scalar)?, parse_frame(frame)?);
        let output = output_type(dtype, scalar)?;
        let mut spec = AhrsSpec::default();
        apply_config(config, AHRS_KEYWORDS, |n, v| spec.set(n, v))?;
        let engine = new_ahrs(scalar, &spec, frame).map_err(err)?;
        Ok(PyAhrs {
            core: Core {
                engine,
                scalar,
                frame,
                output,
            },
            spec,
        })
    }

    /// The configuration in force, as a dict of the constructor's keywords.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for k in AHRS_KEYWORDS {
            if let Some(v) = self.spec.get(k) {
                d.set_item(*k, from_value(py, &v)?)?;
            }
        }
        Ok(d)
    }

    /// The online magnetometer calibration's current estimate (see the keyword
    /// `mag_online_calibration`): a dict with "a" (3, 3) and "b" (3,) of x^ = A x + B (the form
    /// `attitude.calibration.ellipsoid` returns), "hard_iron" and "hard_iron_sigma" (3,) in the
    /// reading's units, and the flags "determined" and "applied".
    #[getter]
    fn mag_calibration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(e) = self.core.engine.mag_calibration() {
            d.set_item(
                "a",
                array(
                    py,
                    e.calibration.a.iter().flatten().copied().collect(),
                    &[3, 3],
                )?,
            )?;
            d.set_item("b", array(py, e.calibration.b.to_vec(), &[3])?)?;
            d.set_item("hard_iron", array(py, e.hard_iron.to_vec(), &[3])?)?;
            d.set_item(
                "hard_iron_sigma",
                array(py, e.hard_iron_sigma.to_vec(), &[3])?,
            )?;
            d.set_item("determined", e.determined)?;
            d.set_item("applied", e.applied)?;
        }
        Ok(d)
    }

    /// The online gyroscope calibration's current estimate (see the keyword
    /// `gyro_online_calibration`): a dict with "correction" (3, 3), the matrix A applied to
    /// the bias-corrected rate (w = A w_m), "estimate" and "sigma" (3, 3), the estimate of
    /// E = I - A (fractions, determined or not) and its standard deviations, and "applied"
    /// (3, 3) booleans, the entries applied.
    #[getter]
    fn gyro_calibration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(e) = self.core.engine.gyro_calibration() {
            let m = |x: [[f64; 3]; 3]| array(py, x.iter().flatten().copied().collect(), &[3, 3]);
            d.set_item("correction", m(e.correction)?)?;
            d.set_item("estimate", m(e.estimate)?)?;
            d.set_item("sigma", m(e.sigma)?)?;
            let applied: Vec<Vec<bool>> = e.applied.iter().map(|r| r.to_vec()).collect();
            d.set_item(
                "applied",
                numpy::PyArray2::from_vec2(py, &applied)
                    .map_err(|e| value_error("applied", e.to_string()))?,
            )?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "attitude.Ahrs(scalar={:?}, frame={:?}, dtype={:?})",
            self.core.scalar.name(),
            frame_name(self.core.frame),
            self.core.output.name()
        )
    }
}

common_methods!(PyAhrs);

/// Mahony's explicit complementary filter as the UCSC ECE 167 course writes it (exponential
/// integrator), in the scalar type `scalar`. preset='default' is for a real IMU (specific
/// force, dip from the data, TRIAD start); preset='course' reproduces the course lab.
/// `dtype` as for Ahrs.
///
/// Configuration keywords (the fields of the Rust `Config`, overriding the preset): kp_acc,
/// ki_acc, kp_mag, ki_mag (gains, 1/s and 1/s^2), acc_reference, mag_reference (3-vectors in
/// NED), misalignment, initial_dcm (3x3), initial_bias (3-vector, rad/s), triad_init (bool),
/// triad_anchor ('first' = accelerometer, or 'second'), estimate_dip (bool), max_dt (s),
/// renorm_every (int, 0 = never), renorm_method ('premerlani_bizard' or 'orthogonal'). The
/// "rest" and "mag_disturbed" flags of update_batch are always False for this filter.
#[pyclass(name = "ComplementaryFilter", module = "attitude")]
pub struct PyComplementary {
    core: Core,
    spec: CfSpec,
}

#[pymethods]
impl PyComplementary {
    #[new]
    #[pyo3(signature = (scalar="f64", frame="ned", preset="default", dtype=None, **config))]
    fn new(
        scalar: &str,
        frame: &str,
        preset: &str,
        dtype: Option<&Bound<'_, PyAny>>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (scalar, frame) = (parse_scalar(scalar)?, parse_frame(frame)?);
        let output = output_type(dtype, scalar)?;
        let mut spec = CfSpec {
            course: match preset {
                "default" => false,
                "course" => true,
                _ => {
                    return Err(value_error(
                        "preset",
                        format!("expected 'default' or 'course', got {preset:?}"),
                    ))
                }
            },
            overrides: Vec::new(),
        };
        apply_config(config, CF_KEYWORDS, |n, v| spec.set(n, v))?;
        let engine = new_complementary(scalar, &spec, frame).map_err(err)?;
        Ok(PyComplementary {
            core: Core {
                engine,
                scalar,
                frame,
                output,
            },
            spec,
        })
    }

    /// The configuration in force (in float64), as a dict of the constructor's keywords.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.spec.values().map_err(err)? {
            d.set_item(k, from_value(py, &v)?)?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "attitude.ComplementaryFilter(scalar={:?}, frame={:?}, preset={:?}, dtype={:?})",
            self.core.scalar.name(),
            frame_name(self.core.frame),
            if self.spec.course {
                "course"
            } else {
                "default"
            },
            self.core.output.name()
        )
    }
}

common_methods!(PyComplementary);
