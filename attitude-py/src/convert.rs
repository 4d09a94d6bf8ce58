//! Python ↔ Rust conversions: the error mapping, array validation (shape, dtype, length, each
//! message naming the argument) and array outputs.

use crate::estimator::{OutputType, ScalarKind, Values};
use attitude::so3::{Matrix3, Vector3};
use attitude::{Error, Real};
use numpy::{
    PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(
    attitude,
    AttitudeError,
    PyValueError,
    "An error of the attitude library (its `attitude::Error`), with the library's message.\n\n\
     Subclass of ValueError. The attribute `kind` names the Rust variant (e.g. 'NonFinite',\n\
     'ZeroVector', 'ParallelVectors', 'InvalidConfig')."
);

/// The Rust variant's name.
fn kind(e: Error) -> &'static str {
    match e {
        Error::NonFinite => "NonFinite",
        Error::ZeroVector => "ZeroVector",
        Error::ParallelVectors => "ParallelVectors",
        Error::InvalidWeight => "InvalidWeight",
        Error::TooFewObservations => "TooFewObservations",
        Error::LengthMismatch => "LengthMismatch",
        Error::InvalidTimeStep => "InvalidTimeStep",
        Error::NotARotation => "NotARotation",
        Error::Saturated => "Saturated",
        Error::Degenerate => "Degenerate",
        Error::NotConverged => "NotConverged",
        Error::InvalidConfig => "InvalidConfig",
        _ => "Other",
    }
}

/// `attitude::Error` → `AttitudeError(message)` with `kind` set.
pub fn err(e: Error) -> PyErr {
    let pe = AttitudeError::new_err(e.to_string());
    Python::with_gil(|py| {
        // setting an attribute on a fresh exception object cannot fail in practice; if it
        // does, the exception keeps its message without the attribute
        let _ = pe.value(py).setattr("kind", kind(e));
    });
    pe
}

/// A `ValueError` about argument `name`.
pub fn value_error(name: &str, what: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {what}"))
}

/// `obj` as a C-contiguous float64 array: float64 and float32 NumPy arrays of any strides
/// (copied only when needed); other array dtypes are refused; other objects (lists, tuples,
/// scalars) go through `numpy.asarray(obj, dtype=float64)`.
pub fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    if let Ok(a) = obj.downcast::<PyUntypedArray>() {
        let d = a.dtype();
        let ok = d.kind() == b'f' && (d.itemsize() == 4 || d.itemsize() == 8);
        if !ok {
            return Err(value_error(
                name,
                format!("dtype must be float64 or float32, got {}", d.str()?),
            ));
        }
    }
    let kw = PyDict::new(py);
    kw.set_item("dtype", "float64")?;
    let c = np
        .call_method("ascontiguousarray", (obj,), Some(&kw))
        .map_err(|e| value_error(name, format!("not convertible to a float64 array ({e})")))?;
    let arr = c
        .downcast_into::<PyArrayDyn<f64>>()
        .map_err(|_| value_error(name, "not convertible to a float64 array"))?;
    Ok(arr.readonly())
}

fn shape_str(s: &[usize]) -> String {
    match s {
        [a] => format!("({a},)"),
        _ => format!(
            "({})",
            s.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// An `(N, k)` array (or `(k,)` when `allow_1d`, as N = 1); `n` the required N, if any.
/// Returns the array (data via `as_slice`) and N.
pub fn rows<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    k: usize,
    n: Option<(usize, &str)>,
    allow_1d: bool,
) -> PyResult<(PyReadonlyArrayDyn<'py, f64>, usize)> {
    let a = float_array(obj, name)?;
    let m = rows_of(a.shape(), name, k, n, allow_1d)?;
    Ok((a, m))
}

/// N of an array of `shape` that must be `(N, k)` (or `(k,)` when `allow_1d`, as N = 1), `n`
/// the required N, if any (ValueError naming `name` otherwise).
fn rows_of(
    shape: &[usize],
    name: &str,
    k: usize,
    n: Option<(usize, &str)>,
    allow_1d: bool,
) -> PyResult<usize> {
    let got = match shape {
        [m, kk] if *kk == k => Some(*m),
        [kk] if allow_1d && *kk == k => Some(1),
        _ => None,
    };
    let want = match n {
        Some((n, _)) => format!("({n}, {k})"),
        None => format!("(N, {k})"),
    };
    let Some(m) = got else {
        return Err(value_error(
            name,
            format!("expected shape {want}, got {}", shape_str(shape)),
        ));
    };
    if let Some((n, other)) = n {
        if m != n {
            return Err(value_error(
                name,
                format!(
                    "expected shape {want} (the length of {other}), got {}",
                    shape_str(shape)
                ),
            ));
        }
    }
    Ok(m)
}

/// An input array of a batch, C-contiguous: float32 arrays as they are (no float64 copy),
/// everything else as [`float_array`] makes it.
pub enum BatchArray<'py> {
    /// float64 (or converted to it).
    F64(PyReadonlyArrayDyn<'py, f64>),
    /// float32 in the machine's byte order.
    F32(PyReadonlyArrayDyn<'py, f32>),
}

impl BatchArray<'_> {
    /// The array's shape.
    pub fn shape(&self) -> &[usize] {
        match self {
            BatchArray::F64(a) => a.shape(),
            BatchArray::F32(a) => a.shape(),
        }
    }

    /// The contiguous data.
    pub fn values(&self, name: &str) -> PyResult<Values<'_>> {
        let not_contiguous = |_| value_error(name, "array is not contiguous");
        Ok(match self {
            BatchArray::F64(a) => Values::F64(a.as_slice().map_err(not_contiguous)?),
            BatchArray::F32(a) => Values::F32(a.as_slice().map_err(not_contiguous)?),
        })
    }
}

/// `obj` as a [`BatchArray`]: a float32 NumPy array stays float32 (made C-contiguous if it is
/// not); anything else goes through [`float_array`] (the same dtype rules and messages).
pub fn batch_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<BatchArray<'py>> {
    if let Ok(a) = obj.downcast::<PyUntypedArray>() {
        let d = a.dtype();
        if d.kind() == b'f' && d.itemsize() == 4 {
            let np = obj.py().import("numpy")?;
            let c = np.call_method1("ascontiguousarray", (obj,))?;
            // a float32 array in the other byte order is not a PyArrayDyn<f32>: converted
            if let Ok(c) = c.downcast_into::<PyArrayDyn<f32>>() {
                return Ok(BatchArray::F32(c.readonly()));
            }
        }
    }
    float_array(obj, name).map(BatchArray::F64)
}

/// A batch's `(N, k)` input array (see [`batch_array`]); `n` the required N, if any. Returns
/// the array and N.
pub fn batch_rows<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    k: usize,
    n: Option<(usize, &str)>,
) -> PyResult<(BatchArray<'py>, usize)> {
    let a = batch_array(obj, name)?;
    let m = rows_of(a.shape(), name, k, n, false)?;
    Ok((a, m))
}

/// The contiguous data of an array from [`float_array`].
pub fn data<'a>(a: &'a PyReadonlyArrayDyn<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| value_error(name, "array is not contiguous"))
}

/// Exactly 3 numbers.
pub fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let (a, _) = rows(obj, name, 3, Some((1, "a single vector")), true)?;
    let d = data(&a, name)?;
    Ok([d[0], d[1], d[2]])
}

/// A 3×3 matrix, row-major.
pub fn mat3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[[f64; 3]; 3]> {
    let (a, _) = rows(obj, name, 3, Some((3, "a 3x3 matrix")), false)?;
    let d = data(&a, name)?;
    Ok([0, 1, 2].map(|i| [0, 1, 2].map(|j| d[3 * i + j])))
}

/// `f64` values as `T` (`NonFinite` for NaN, infinities and values outside a fixed range).
pub fn to_t<T: Real>(v: &[f64]) -> Result<Vec<T>, Error> {
    v.iter()
        .map(|&x| T::try_from_f64(x).ok_or(Error::NonFinite))
        .collect()
}

/// Three `f64` values as a vector of `T` (`NonFinite` as [`to_t`]).
pub fn vector_in<T: Real>(v: &[f64]) -> Result<Vector3<T>, Error> {
    let t = to_t::<T>(v)?;
    Ok(Vector3::new(t[0], t[1], t[2]))
}

/// A matrix of `T` as 9 `f64` values, row-major.
pub fn matrix_out<T: Real>(m: &Matrix3<T>) -> Vec<f64> {
    (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)].to_f64())
        .collect()
}

/// A flat vector (float64 or float32) as an array of `shape`, without a copy.
pub fn array<'py, F: numpy::Element>(
    py: Python<'py>,
    v: Vec<F>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_vec(py, v);
    Ok(a.reshape(shape.to_vec())?.into_any())
}

/// `f64` values as an array of `shape` in the output type `t` (float32: each value rounded).
pub fn typed_array<'py>(
    py: Python<'py>,
    v: &[f64],
    shape: &[usize],
    t: OutputType,
) -> PyResult<Bound<'py, PyAny>> {
    match t {
        OutputType::F64 => array(py, v.to_vec(), shape),
        OutputType::F32 => array(py, v.iter().map(|&x| x as f32).collect(), shape),
    }
}

/// The output type named by a `dtype` argument: `None`, the default of `scalar`
/// ([`OutputType::default_for`]); otherwise anything `numpy.dtype` takes that names float32
/// or float64 (`"float32"`, `numpy.float64`, a dtype). ValueError naming `dtype` otherwise.
pub fn output_type(dtype: Option<&Bound<'_, PyAny>>, scalar: ScalarKind) -> PyResult<OutputType> {
    let Some(obj) = dtype.filter(|d| !d.is_none()) else {
        return Ok(OutputType::default_for(scalar));
    };
    let py = obj.py();
    let refused = || {
        value_error(
            "dtype",
            format!("expected None, 'float32' or 'float64', got {obj}"),
        )
    };
    let name = py
        .import("numpy")?
        .getattr("dtype")?
        .call1((obj,))
        .and_then(|d| d.getattr("name"))
        .map_err(|_| refused())?;
    let name: String = name.extract().map_err(|_| refused())?;
    OutputType::parse(&name).ok_or_else(refused)
}

/// A `bool` array.
pub fn bool_array(py: Python<'_>, v: Vec<bool>) -> Bound<'_, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}
