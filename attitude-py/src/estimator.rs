//! The only file that calls the estimators ([`Ahrs`], [`ComplementaryFilter`]) and names their
//! configuration fields. The Python classes see them through [`Engine`], a small object-safe
//! trait over the scalar type; the estimators themselves are reached through the library's
//! [`Estimator`] trait.
//!
//! Every sample goes through exactly what the Rust replay tool (`attitude replay`,
//! `attitude-cli/src/replay.rs`) does with one row, so that a batch is bit-identical to it:
//! 1. `dt` NaN or `≤ 0` → [`Error::InvalidTimeStep`];
//! 2. the readings and `dt` converted by the estimator's
//!    [`Estimator::sample_from_f64`] (fixed point carries the accelerometer in g; a reading
//!    out of the type's range counts as absent for that sample, and the status says so);
//! 3. the estimator's `update`, with its own gap rule (`max_dt`);
//! 4. the output quaternion is the estimator's (`w ≥ 0`) converted to `f64`, and in the ENU frame
//!    `q_EN ⊗ q` computed in `f64` by the replay's formula ([`enu`]);
//! 5. the outputs handed to NumPy in the estimator's output type ([`OutputType`]): float64,
//!    exactly the replay's values, or float32, each of them rounded once (exact for an `f32`
//!    estimator in the NED frame).
//!
//! A rejected sample leaves the state untouched and keeps the previous estimate and flags.

use attitude::ahrs::mag_calibration::{Calibration, MagCalibrationEstimate};
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::{Exponential, RenormMethod, RenormPolicy};
use attitude::so3::{Euler, Matrix3, Quaternion, Vector3};
use attitude::wahba::Anchor;
use attitude::{BatchOutput, Error, Estimator, Real, Status};

/// The scalar types the Python package exposes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarKind {
    /// `f32`.
    F32,
    /// `f64`.
    F64,
    /// Q8.24 fixed point (32 bits).
    I8F24,
    /// Q16.48 fixed point (64 bits).
    I16F48,
}

impl ScalarKind {
    /// Parses `"f32" | "f64" | "i8f24" | "i16f48"` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_lowercase().as_str() {
            "f32" => ScalarKind::F32,
            "f64" => ScalarKind::F64,
            "i8f24" => ScalarKind::I8F24,
            "i16f48" => ScalarKind::I16F48,
            _ => return None,
        })
    }

    /// The name [`ScalarKind::parse`] accepts.
    pub fn name(self) -> &'static str {
        match self {
            ScalarKind::F32 => "f32",
            ScalarKind::F64 => "f64",
            ScalarKind::I8F24 => "i8f24",
            ScalarKind::I16F48 => "i16f48",
        }
    }
}

/// Runs `$body` with the type alias `$t` bound to the scalar type of `$kind`.
#[macro_export]
macro_rules! with_scalar {
    ($kind:expr, $t:ident => $body:expr) => {
        match $kind {
            $crate::estimator::ScalarKind::F32 => {
                type $t = f32;
                $body
            }
            $crate::estimator::ScalarKind::F64 => {
                type $t = f64;
                $body
            }
            $crate::estimator::ScalarKind::I8F24 => {
                type $t = attitude::scalar::I8F24;
                $body
            }
            $crate::estimator::ScalarKind::I16F48 => {
                type $t = attitude::scalar::I16F48;
                $body
            }
        }
    };
}

/// The frame of the output quaternion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Sensor → NED (the crate's quaternion).
    Ned,
    /// Sensor → ENU, `q_ES = q_EN ⊗ q_NS` (BROAD's convention).
    Enu,
}

impl Frame {
    /// Parses `"ned" | "enu"` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "ned" => Some(Frame::Ned),
            "enu" => Some(Frame::Enu),
            _ => None,
        }
    }
}

/// A configuration value as given from Python.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `None`.
    None,
    /// A boolean.
    Bool(bool),
    /// A number (integers arrive as floats too).
    Float(f64),
    /// A 3-vector.
    Vec3([f64; 3]),
    /// A 3×3 matrix, row-major.
    Mat3([[f64; 3]; 3]),
    /// A string.
    Str(String),
    /// A calibration `x̂ = A x + B` (`{"a": (3, 3), "b": (3,)}`).
    Calibration([[f64; 3]; 3], [f64; 3]),
}

/// Why a configuration keyword was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigError {
    /// No such keyword.
    Unknown(String),
    /// The keyword exists, the value has the wrong type or shape (the message says what it needs).
    BadValue(String, &'static str),
}

/// The longest accepted step of [`Ahrs`] in the replay (`Config::default().max_dt`, s).
pub const AHRS_DEFAULT_MAX_DT: f64 = 1.0;

/// The keywords of `attitude.Ahrs` (the fields of [`AhrsConfig`], then `max_dt`).
pub const AHRS_KEYWORDS: &[&str] = &[
    "gravity",
    "tau_acc",
    "tau_mag",
    "mag_min_rate",
    "rest_th_gyr",
    "rest_th_acc",
    "rest_filter_tau",
    "rest_min_time",
    "tau_bias_rest",
    "tau_bias_motion",
    "bias_clip",
    "mag_norm_th",
    "mag_dip_th",
    "tau_mag_ref",
    "mag_min_undisturbed_time",
    "mag_new_time",
    "mag_new_first_time",
    "mag_new_min_gyr",
    "mag_max_rejection_time",
    "mag_rejection_factor",
    "mag_field",
    "correction_interval",
    "mounting",
    "mag_calibration",
    "acc_calibration",
    "mag_online_calibration",
    "gyro_calibration",
    "gyro_online_calibration",
    "max_dt",
];

/// The configuration of an `attitude.Ahrs`: [`AhrsConfig`] and the gap rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AhrsSpec {
    /// The estimator's configuration.
    pub config: AhrsConfig,
    /// A step longer than this (s) is rejected, not integrated.
    pub max_dt: f64,
}

impl Default for AhrsSpec {
    fn default() -> Self {
        AhrsSpec {
            config: AhrsConfig::default(),
            max_dt: AHRS_DEFAULT_MAX_DT,
        }
    }
}

impl AhrsSpec {
    /// Sets keyword `name` to `v`.
    ///
    /// # Errors
    /// [`ConfigError`] for an unknown keyword or a value of the wrong kind.
    pub fn set(&mut self, name: &str, v: &Value) -> Result<(), ConfigError> {
        let c = &mut self.config;
        let slot: &mut f64 = match name {
            "gravity" => &mut c.gravity,
            "tau_acc" => &mut c.tau_acc,
            "tau_mag" => &mut c.tau_mag,
            "mag_min_rate" => &mut c.mag_min_rate,
            "rest_th_gyr" => &mut c.rest_th_gyr,
            "rest_th_acc" => &mut c.rest_th_acc,
            "rest_filter_tau" => &mut c.rest_filter_tau,
            "rest_min_time" => &mut c.rest_min_time,
            "tau_bias_rest" => &mut c.tau_bias_rest,
            "tau_bias_motion" => &mut c.tau_bias_motion,
            "bias_clip" => &mut c.bias_clip,
            "mag_norm_th" => &mut c.mag_norm_th,
            "mag_dip_th" => &mut c.mag_dip_th,
            "tau_mag_ref" => &mut c.tau_mag_ref,
            "mag_min_undisturbed_time" => &mut c.mag_min_undisturbed_time,
            "mag_new_time" => &mut c.mag_new_time,
            "mag_new_first_time" => &mut c.mag_new_first_time,
            "mag_new_min_gyr" => &mut c.mag_new_min_gyr,
            "mag_max_rejection_time" => &mut c.mag_max_rejection_time,
            "mag_rejection_factor" => &mut c.mag_rejection_factor,
            "correction_interval" => &mut c.correction_interval,
            "max_dt" => &mut self.max_dt,
            "mag_online_calibration" | "gyro_online_calibration" => {
                let on = match v {
                    Value::Bool(b) => *b,
                    _ => return Err(ConfigError::BadValue(name.into(), "True or False")),
                };
                if name == "mag_online_calibration" {
                    c.mag_online_calibration = on;
                } else {
                    c.gyro_online_calibration = on;
                }
                return Ok(());
            }
            "mag_calibration" | "acc_calibration" | "gyro_calibration" => {
                let k = match v {
                    Value::None => None,
                    Value::Calibration(a, b) => Some(Calibration { a: *a, b: *b }),
                    _ => {
                        return Err(ConfigError::BadValue(
                            name.into(),
                            "None or a dict {'a': (3, 3), 'b': (3,)} of x^ = A x + B",
                        ))
                    }
                };
                match name {
                    "mag_calibration" => c.mag_calibration = k,
                    "acc_calibration" => c.acc_calibration = k,
                    _ => c.gyro_calibration = k,
                }
                return Ok(());
            }
            "mounting" => {
                c.mounting = match v {
                    Value::None => None,
                    Value::Mat3(m) => Some(*m),
                    _ => {
                        return Err(ConfigError::BadValue(
                            name.into(),
                            "None or a 3 x 3 rotation matrix (sensor -> body)",
                        ))
                    }
                };
                return Ok(());
            }
            "mag_field" => {
                c.mag_field = match v {
                    Value::None => None,
                    Value::Vec3(f) => Some(*f),
                    _ => {
                        return Err(ConfigError::BadValue(
                            name.into(),
                            "None or a sequence of 3 numbers",
                        ))
                    }
                };
                return Ok(());
            }
            _ => return Err(ConfigError::Unknown(name.into())),
        };
        match v {
            Value::Float(x) => {
                *slot = *x;
                Ok(())
            }
            _ => Err(ConfigError::BadValue(name.into(), "a number")),
        }
    }

    /// The value of keyword `name` (for `repr` and the `config` property).
    pub fn get(&self, name: &str) -> Option<Value> {
        let c = &self.config;
        Some(Value::Float(match name {
            "gravity" => c.gravity,
            "tau_acc" => c.tau_acc,
            "tau_mag" => c.tau_mag,
            "mag_min_rate" => c.mag_min_rate,
            "rest_th_gyr" => c.rest_th_gyr,
            "rest_th_acc" => c.rest_th_acc,
            "rest_filter_tau" => c.rest_filter_tau,
            "rest_min_time" => c.rest_min_time,
            "tau_bias_rest" => c.tau_bias_rest,
            "tau_bias_motion" => c.tau_bias_motion,
            "bias_clip" => c.bias_clip,
            "mag_norm_th" => c.mag_norm_th,
            "mag_dip_th" => c.mag_dip_th,
            "tau_mag_ref" => c.tau_mag_ref,
            "mag_min_undisturbed_time" => c.mag_min_undisturbed_time,
            "mag_new_time" => c.mag_new_time,
            "mag_new_first_time" => c.mag_new_first_time,
            "mag_new_min_gyr" => c.mag_new_min_gyr,
            "mag_max_rejection_time" => c.mag_max_rejection_time,
            "mag_rejection_factor" => c.mag_rejection_factor,
            "correction_interval" => c.correction_interval,
            "max_dt" => self.max_dt,
            "mag_field" => return Some(c.mag_field.map_or(Value::None, Value::Vec3)),
            "mounting" => return Some(c.mounting.map_or(Value::None, Value::Mat3)),
            "mag_online_calibration" => return Some(Value::Bool(c.mag_online_calibration)),
            "gyro_online_calibration" => return Some(Value::Bool(c.gyro_online_calibration)),
            "mag_calibration" | "acc_calibration" | "gyro_calibration" => {
                let k = match name {
                    "mag_calibration" => c.mag_calibration,
                    "acc_calibration" => c.acc_calibration,
                    _ => c.gyro_calibration,
                };
                return Some(k.map_or(Value::None, |k| Value::Calibration(k.a, k.b)));
            }
            _ => return None,
        }))
    }
}

/// The keywords of `attitude.ComplementaryFilter` (the fields of [`Config`]; the
/// renormalisation policy as `renorm_every` and `renorm_method`).
pub const CF_KEYWORDS: &[&str] = &[
    "kp_acc",
    "ki_acc",
    "kp_mag",
    "ki_mag",
    "acc_reference",
    "mag_reference",
    "misalignment",
    "initial_dcm",
    "initial_bias",
    "triad_init",
    "triad_anchor",
    "estimate_dip",
    "max_dt",
    "renorm_every",
    "renorm_method",
];

/// The configuration of an `attitude.ComplementaryFilter`: a preset and keyword overrides,
/// applied in the scalar type when the filter is built (so defaults are bit-identical to
/// [`Config::default`] / [`Config::course`] in that type).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct CfSpec {
    /// `Config::course()` instead of `Config::default()`.
    pub course: bool,
    /// Keyword overrides, validated by [`CfSpec::set`].
    pub overrides: Vec<(String, Value)>,
}

impl CfSpec {
    /// Records keyword `name = v` after checking its kind.
    ///
    /// # Errors
    /// [`ConfigError`] for an unknown keyword or a value of the wrong kind.
    pub fn set(&mut self, name: &str, v: &Value) -> Result<(), ConfigError> {
        let bad = |what| Err(ConfigError::BadValue(name.into(), what));
        match (name, v) {
            ("kp_acc" | "ki_acc" | "kp_mag" | "ki_mag" | "max_dt", Value::Float(_)) => {}
            ("kp_acc" | "ki_acc" | "kp_mag" | "ki_mag" | "max_dt", _) => return bad("a number"),
            ("acc_reference" | "mag_reference" | "initial_bias", Value::Vec3(_)) => {}
            ("acc_reference" | "mag_reference" | "initial_bias", _) => {
                return bad("a sequence of 3 numbers")
            }
            ("misalignment" | "initial_dcm", Value::Mat3(_)) => {}
            ("misalignment" | "initial_dcm", _) => return bad("a 3x3 array"),
            ("triad_init" | "estimate_dip", Value::Bool(_)) => {}
            ("triad_init" | "estimate_dip", _) => return bad("a bool"),
            ("triad_anchor", Value::Str(s)) if s == "first" || s == "second" => {}
            ("triad_anchor", _) => return bad("'first' (accelerometer) or 'second'"),
            ("renorm_every", Value::Float(x)) if *x >= 0.0 && x.fract() == 0.0 && *x < 4e9 => {}
            ("renorm_every", _) => return bad("a non-negative integer (0: never)"),
            ("renorm_method", Value::Str(s)) if s == "premerlani_bizard" || s == "orthogonal" => {}
            ("renorm_method", _) => return bad("'premerlani_bizard' or 'orthogonal'"),
            _ => return Err(ConfigError::Unknown(name.into())),
        }
        self.overrides.retain(|(n, _)| n != name);
        self.overrides.push((name.into(), v.clone()));
        Ok(())
    }

    fn build<T: Real>(&self) -> Result<Config<T>, Error> {
        let mut c = if self.course {
            Config::<T>::course()
        } else {
            Config::<T>::default()
        };
        let t = |x: f64| T::try_from_f64(x).ok_or(Error::InvalidConfig);
        let v3 = |v: &[f64; 3]| Ok::<_, Error>(Vector3::new(t(v[0])?, t(v[1])?, t(v[2])?));
        let m3 = |m: &[[f64; 3]; 3]| {
            let mut r = Matrix3::<T>::zeros();
            for (i, row) in m.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    r[(i, j)] = t(*x)?;
                }
            }
            Ok::<_, Error>(r)
        };
        for (name, v) in &self.overrides {
            match (name.as_str(), v) {
                ("kp_acc", Value::Float(x)) => c.kp_acc = t(*x)?,
                ("ki_acc", Value::Float(x)) => c.ki_acc = t(*x)?,
                ("kp_mag", Value::Float(x)) => c.kp_mag = t(*x)?,
                ("ki_mag", Value::Float(x)) => c.ki_mag = t(*x)?,
                ("max_dt", Value::Float(x)) => c.max_dt = t(*x)?,
                ("acc_reference", Value::Vec3(x)) => c.acc_reference = v3(x)?,
                ("mag_reference", Value::Vec3(x)) => c.mag_reference = v3(x)?,
                ("initial_bias", Value::Vec3(x)) => c.initial_bias = v3(x)?,
                ("misalignment", Value::Mat3(m)) => c.misalignment = m3(m)?,
                ("initial_dcm", Value::Mat3(m)) => c.initial_dcm = m3(m)?,
                ("triad_init", Value::Bool(b)) => c.triad_init = *b,
                ("estimate_dip", Value::Bool(b)) => c.estimate_dip = *b,
                ("triad_anchor", Value::Str(s)) => {
                    c.triad_anchor = if s == "second" {
                        Anchor::Second
                    } else {
                        Anchor::First
                    }
                }
                ("renorm_every", Value::Float(x)) => c.renorm.every = *x as u32,
                ("renorm_method", Value::Str(s)) => {
                    c.renorm.method = if s == "orthogonal" {
                        RenormMethod::Orthogonal
                    } else {
                        RenormMethod::PremerlaniBizard
                    }
                }
                // `set` admits nothing else
                _ => return Err(Error::InvalidConfig),
            }
        }
        Ok(c)
    }

    /// The effective configuration in `f64` (for the `config` property), keyword by keyword.
    ///
    /// # Errors
    /// As building the filter in `f64` ([`Error::InvalidConfig`]).
    pub fn values(&self) -> Result<Vec<(&'static str, Value)>, Error> {
        let c = self.build::<f64>()?;
        let v3 = |v: &Vector3<f64>| Value::Vec3([v.x, v.y, v.z]);
        let m3 = |m: &Matrix3<f64>| Value::Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| m[(i, j)])));
        let RenormPolicy { every, method } = c.renorm;
        Ok(vec![
            ("kp_acc", Value::Float(c.kp_acc)),
            ("ki_acc", Value::Float(c.ki_acc)),
            ("kp_mag", Value::Float(c.kp_mag)),
            ("ki_mag", Value::Float(c.ki_mag)),
            ("acc_reference", v3(&c.acc_reference)),
            ("mag_reference", v3(&c.mag_reference)),
            ("misalignment", m3(&c.misalignment)),
            ("initial_dcm", m3(&c.initial_dcm)),
            ("initial_bias", v3(&c.initial_bias)),
            ("triad_init", Value::Bool(c.triad_init)),
            (
                "triad_anchor",
                Value::Str(match c.triad_anchor {
                    Anchor::First => "first".into(),
                    Anchor::Second => "second".into(),
                }),
            ),
            ("estimate_dip", Value::Bool(c.estimate_dip)),
            ("max_dt", Value::Float(c.max_dt)),
            ("renorm_every", Value::Float(f64::from(every))),
            (
                "renorm_method",
                Value::Str(match method {
                    RenormMethod::PremerlaniBizard => "premerlani_bizard".into(),
                    RenormMethod::Orthogonal => "orthogonal".into(),
                }),
            ),
        ])
    }
}

/// One sample as given (f64; gyroscope in rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Gyroscope (rad/s).
    pub gyr: [f64; 3],
    /// Accelerometer.
    pub acc: [f64; 3],
    /// Magnetometer (`None`: a 6D update).
    pub mag: Option<[f64; 3]>,
    /// Step since the previous sample (s).
    pub dt: f64,
}

/// One input column of a batch as NumPy holds it: float64, or float32 (widened to `f64` a
/// chunk at a time, exactly, so the samples are those of the same values in float64).
#[derive(Clone, Copy, Debug)]
pub enum Values<'a> {
    /// float64 values.
    F64(&'a [f64]),
    /// float32 values.
    F32(&'a [f32]),
}

impl<'a> Values<'a> {
    /// The number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::F32(v) => v.len(),
        }
    }

    /// No values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Values `lo .. hi`.
    fn range(&self, lo: usize, hi: usize) -> Values<'a> {
        match self {
            Values::F64(v) => Values::F64(&v[lo..hi]),
            Values::F32(v) => Values::F32(&v[lo..hi]),
        }
    }

    /// The values in `f64`: float64 as they are, float32 widened into `buffer` (at least as
    /// long as the values).
    #[inline(always)]
    fn widen<'b>(&'b self, buffer: &'b mut [f64]) -> &'b [f64] {
        match self {
            Values::F64(v) => v,
            Values::F32(v) => {
                let buffer = &mut buffer[..v.len()];
                for (w, x) in buffer.iter_mut().zip(v.iter()) {
                    *w = f64::from(*x);
                }
                buffer
            }
        }
    }
}

/// The time steps of a batch.
#[derive(Clone, Copy, Debug)]
pub enum Steps<'a> {
    /// The same step for every sample.
    Constant(f64),
    /// One step per sample.
    Each(Values<'a>),
}

/// The inputs of a batch: flat row-major `(N, 3)` columns (length `3N`).
#[derive(Clone, Copy, Debug)]
pub struct BatchIn<'a> {
    /// Gyroscope, `3N`.
    pub gyr: Values<'a>,
    /// Accelerometer, `3N`.
    pub acc: Values<'a>,
    /// Magnetometer, `3N`, or `None` (6D).
    pub mag: Option<Values<'a>>,
    /// Steps.
    pub dt: Steps<'a>,
}

impl<'a> BatchIn<'a> {
    /// The number of samples: the rows that every input has (all have `N` when built as
    /// documented; extra rows of a longer one are ignored).
    pub fn len(&self) -> usize {
        let mut n = (self.gyr.len() / 3).min(self.acc.len() / 3);
        if let Some(m) = self.mag {
            n = n.min(m.len() / 3);
        }
        if let Steps::Each(d) = self.dt {
            n = n.min(d.len());
        }
        n
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Rows `start .. start + len` (clamped to [`BatchIn::len`]).
    pub fn rows(&self, start: usize, len: usize) -> BatchIn<'a> {
        let n = self.len();
        let (lo, hi) = (start.min(n), start.saturating_add(len).min(n));
        let values = |v: Values<'a>| v.range(3 * lo, 3 * hi);
        BatchIn {
            gyr: values(self.gyr),
            acc: values(self.acc),
            mag: self.mag.map(values),
            dt: match self.dt {
                Steps::Each(d) => Steps::Each(d.range(lo, hi)),
                Steps::Constant(x) => Steps::Constant(x),
            },
        }
    }

    /// These rows (at most [`CHUNK`]) in `f64`, float32 columns widened into `buffers`.
    #[inline(always)]
    fn widen<'b>(&'b self, buffers: &'b mut Widened) -> Rows<'b> {
        let Widened { gyr, acc, mag, dt } = buffers;
        Rows {
            gyr: self.gyr.widen(gyr),
            acc: self.acc.widen(acc),
            mag: self.mag.as_ref().map(|m| m.widen(mag)),
            dt: match &self.dt {
                Steps::Each(d) => RowSteps::Each(d.widen(dt)),
                Steps::Constant(x) => RowSteps::Constant(*x),
            },
        }
    }
}

/// Room for a chunk's float32 columns widened to `f64` ([`BatchIn::widen`]).
struct Widened {
    gyr: [f64; 3 * CHUNK],
    acc: [f64; 3 * CHUNK],
    mag: [f64; 3 * CHUNK],
    dt: [f64; CHUNK],
}

impl Widened {
    fn new() -> Self {
        Widened {
            gyr: [0.0; 3 * CHUNK],
            acc: [0.0; 3 * CHUNK],
            mag: [0.0; 3 * CHUNK],
            dt: [0.0; CHUNK],
        }
    }
}

/// Rows of a batch in `f64`, what [`convert_rows`] reads.
struct Rows<'a> {
    gyr: &'a [f64],
    acc: &'a [f64],
    mag: Option<&'a [f64]>,
    dt: RowSteps<'a>,
}

/// The steps of [`Rows`].
#[derive(Clone, Copy)]
enum RowSteps<'a> {
    Constant(f64),
    Each(&'a [f64]),
}

/// A floating type the Python outputs come in: NumPy's float32 or float64
/// ([`OutputType::default_for`] names the default of each scalar type).
pub trait OutputFloat: Copy + Send + 'static {
    /// `x` rounded to this type (exact for `f64`, and for any value an `f32` holds).
    fn from_f64(x: f64) -> Self;
}

impl OutputFloat for f32 {
    #[inline(always)]
    fn from_f64(x: f64) -> f32 {
        x as f32
    }
}

impl OutputFloat for f64 {
    #[inline(always)]
    fn from_f64(x: f64) -> f64 {
        x
    }
}

/// The floating type of an estimator's outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputType {
    /// NumPy float32.
    F32,
    /// NumPy float64.
    F64,
}

impl OutputType {
    /// The default for `scalar`: float32 for `f32`, whose every output value a float32 holds
    /// exactly in the NED frame (in the ENU frame, the frame change computed in `f64` rounded
    /// once), and float64 for the other types (`f64` and the fixed-point types, whose values
    /// need more than the 24 significant bits of a float32).
    pub fn default_for(scalar: ScalarKind) -> Self {
        match scalar {
            ScalarKind::F32 => OutputType::F32,
            ScalarKind::F64 | ScalarKind::I8F24 | ScalarKind::I16F48 => OutputType::F64,
        }
    }

    /// Parses NumPy's dtype name, `"float32" | "float64"`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "float32" => Some(OutputType::F32),
            "float64" => Some(OutputType::F64),
            _ => None,
        }
    }

    /// NumPy's name of the type.
    pub fn name(self) -> &'static str {
        match self {
            OutputType::F32 => "float32",
            OutputType::F64 => "float64",
        }
    }
}

/// The arrays a batch returns ([`BatchOut::selected`]): `update_batch`'s `outputs` keyword.
/// The library always computes the quaternion; the bias and the sample's outcome (from which
/// the flags come) are written only when one of them is asked for, and an array not asked for
/// is neither converted nor allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// `"quaternion"`, `(N, 4)`.
    pub quaternion: bool,
    /// `"bias"`, `(N, 3)`.
    pub bias: bool,
    /// `"rest"`, `(N,)`.
    pub rest: bool,
    /// `"mag_disturbed"`, `(N,)`.
    pub mag_disturbed: bool,
    /// `"rejected"`, `(N,)`.
    pub rejected: bool,
}

impl Outputs {
    /// Every array (the default).
    pub const ALL: Outputs = Outputs {
        quaternion: true,
        bias: true,
        rest: true,
        mag_disturbed: true,
        rejected: true,
    };
    /// No array: the batch only advances the state.
    pub const NONE: Outputs = Outputs {
        quaternion: false,
        bias: false,
        rest: false,
        mag_disturbed: false,
        rejected: false,
    };
    /// The names, in the order of the dict.
    pub const NAMES: [&'static str; 5] =
        ["quaternion", "bias", "rest", "mag_disturbed", "rejected"];

    /// This set with the array `name` added; `None` for an unknown name.
    pub fn with(mut self, name: &str) -> Option<Self> {
        match name {
            "quaternion" => self.quaternion = true,
            "bias" => self.bias = true,
            "rest" => self.rest = true,
            "mag_disturbed" => self.mag_disturbed = true,
            "rejected" => self.rejected = true,
            _ => return None,
        }
        Some(self)
    }

    /// Whether any flag is asked for (the library then writes each sample's outcome).
    pub fn flags(self) -> bool {
        self.rest || self.mag_disturbed || self.rejected
    }
}

/// The outputs of a batch in the float type `F`: [`Engine::update_batch`] appends one row per
/// sample to each array [`BatchOut::selected`] names, and leaves the others empty. Vectors,
/// not slices, so the Python call hands fresh memory to NumPy without zeroing it first
/// (`Vec::with_capacity`, filled by `extend` from iterators of known length, then
/// `Vec::into_flattened` and `PyArray::from_vec`, neither of which copies).
#[derive(Debug)]
pub struct BatchOut<F> {
    /// The arrays written.
    pub selected: Outputs,
    /// Quaternions, `N`.
    pub quaternion: Vec<[F; 4]>,
    /// Bias estimates, `N`.
    pub bias: Vec<[F; 3]>,
    /// Rest detected, `N`.
    pub rest: Vec<bool>,
    /// Magnetometer judged disturbed, `N`.
    pub mag_disturbed: Vec<bool>,
    /// The sample was rejected (state untouched), `N`.
    pub rejected: Vec<bool>,
}

impl<F> Default for BatchOut<F> {
    /// Every array.
    fn default() -> Self {
        BatchOut::new(Outputs::ALL)
    }
}

impl<F> BatchOut<F> {
    /// Empty outputs that will hold the arrays `selected` names.
    pub fn new(selected: Outputs) -> Self {
        BatchOut {
            selected,
            quaternion: Vec::new(),
            bias: Vec::new(),
            rest: Vec::new(),
            mag_disturbed: Vec::new(),
            rejected: Vec::new(),
        }
    }

    /// Room for `n` more samples in every selected output.
    pub fn reserve(&mut self, n: usize) {
        let s = self.selected;
        let room = |selected: bool| if selected { n } else { 0 };
        self.quaternion.reserve(room(s.quaternion));
        self.bias.reserve(room(s.bias));
        self.rest.reserve(room(s.rest));
        self.mag_disturbed.reserve(room(s.mag_disturbed));
        self.rejected.reserve(room(s.rejected));
    }

    /// Empties every output, keeping its memory.
    pub fn clear(&mut self) {
        self.quaternion.clear();
        self.bias.clear();
        self.rest.clear();
        self.mag_disturbed.clear();
        self.rejected.clear();
    }
}

/// A status value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StatusValue {
    /// A flag.
    Bool(bool),
    /// A count.
    Count(u64),
}

/// What the Python classes need of an estimator, whatever its scalar type.
pub trait Engine: Send + Sync {
    /// One sample (the replay's per-row rules, see the module docs).
    ///
    /// # Errors
    /// The estimator's [`Error`], or the conversion's; the state is untouched then.
    fn update(&mut self, s: &Sample) -> Result<(), Error>;
    /// Every sample of `inp` in order; the estimate after each one is appended to `out` in
    /// float64. Never fails: rejected samples are flagged. Returns the number of rejected
    /// samples.
    fn update_batch(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut<f64>) -> usize;
    /// As [`Engine::update_batch`], the outputs in float32 (each the float64 output rounded).
    fn update_batch_f32(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut<f32>) -> usize;
    /// The orientation quaternion `[w, x, y, z]`, `w ≥ 0`, in the engine's frame.
    fn quaternion(&self) -> [f64; 4];
    /// Euler angles 3-2-1 `[yaw, pitch, roll]` (rad) of the NED orientation.
    ///
    /// # Errors
    /// As [`Euler::from_dcm`].
    fn euler(&self) -> Result<[f64; 3], Error>;
    /// Gyroscope bias estimate (rad/s).
    fn bias(&self) -> [f64; 3];
    /// The status of the last accepted update.
    fn status(&self) -> Vec<(&'static str, StatusValue)>;
    /// Back to the initial state.
    fn reset(&mut self);
    /// The online magnetometer calibration's estimate (`Ahrs` only).
    fn mag_calibration(&self) -> Option<MagCalibrationEstimate<f64>>;
    /// The online gyroscope calibration's estimate (`Ahrs` only).
    fn gyro_calibration(&self) -> Option<GyroCalibrationValues>;
}

/// [`attitude::ahrs::gyro_calibration::GyroCalibrationEstimate`] in `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroCalibrationValues {
    /// The correction `A = I − E` applied to the rate, row-major.
    pub correction: [[f64; 3]; 3],
    /// The estimate of `E` (fractions).
    pub estimate: [[f64; 3]; 3],
    /// The standard deviations of `E`'s entries.
    pub sigma: [[f64; 3]; 3],
    /// The entries applied.
    pub applied: [[bool; 3]; 3],
}

/// An estimator in scalar type `T` and what the library's [`Estimator`] trait does not give:
/// the flags, the readouts and the reset. The per-sample calls go through [`Estimator`]
/// (statically: `Wrapped<K>` is monomorphised per estimator and scalar type).
trait Kernel: Send + Sync {
    type T: Real;
    type E: Estimator<Self::T>;
    fn estimator(&self) -> &Self::E;
    fn estimator_mut(&mut self) -> &mut Self::E;
    /// `(rest, mag_disturbed)` of the last accepted update.
    fn flags(&self) -> (bool, bool);
    fn euler3(&self) -> Result<[f64; 3], Error>;
    fn status_list(&self) -> Vec<(&'static str, StatusValue)>;
    fn reset_state(&mut self);
    fn mag_calibration(&self) -> Option<MagCalibrationEstimate<f64>> {
        None
    }
}

struct AhrsKernel<T: Real> {
    f: Ahrs<T>,
}

impl<T: Real + Send + Sync> Kernel for AhrsKernel<T> {
    type T = T;
    type E = Ahrs<T>;
    #[inline(always)]
    fn estimator(&self) -> &Ahrs<T> {
        &self.f
    }
    #[inline(always)]
    fn estimator_mut(&mut self) -> &mut Ahrs<T> {
        &mut self.f
    }
    #[inline(always)]
    fn flags(&self) -> (bool, bool) {
        let s = self.f.status();
        (s.rest, s.mag_disturbed)
    }
    fn euler3(&self) -> Result<[f64; 3], Error> {
        let e = Euler::from_dcm(&self.f.dcm())?;
        Ok([e.yaw.to_f64(), e.pitch.to_f64(), e.roll.to_f64()])
    }
    fn status_list(&self) -> Vec<(&'static str, StatusValue)> {
        let s = self.f.status();
        vec![
            ("corrected", StatusValue::Bool(s.corrected)),
            ("rest", StatusValue::Bool(s.rest)),
            ("mag_disturbed", StatusValue::Bool(s.mag_disturbed)),
            ("mag_used", StatusValue::Bool(s.mag_used)),
            ("mag_reference", StatusValue::Bool(s.mag_reference)),
            ("acc_rejected", StatusValue::Bool(s.acc_rejected)),
            ("mag_rejected", StatusValue::Bool(s.mag_rejected)),
        ]
    }
    fn reset_state(&mut self) {
        self.f.reset();
    }
    fn mag_calibration(&self) -> Option<MagCalibrationEstimate<f64>> {
        Some(self.f.mag_calibration().to_f64())
    }
}

struct CfKernel<T: Real> {
    f: ComplementaryFilter<T, Exponential>,
}

impl<T: Real + Send + Sync> Kernel for CfKernel<T> {
    type T = T;
    type E = ComplementaryFilter<T, Exponential>;
    #[inline(always)]
    fn estimator(&self) -> &Self::E {
        &self.f
    }
    #[inline(always)]
    fn estimator_mut(&mut self) -> &mut Self::E {
        &mut self.f
    }
    #[inline(always)]
    fn flags(&self) -> (bool, bool) {
        (false, false)
    }
    fn euler3(&self) -> Result<[f64; 3], Error> {
        let e = self.f.euler();
        Ok([e.yaw.to_f64(), e.pitch.to_f64(), e.roll.to_f64()])
    }
    fn status_list(&self) -> Vec<(&'static str, StatusValue)> {
        vec![
            ("initialised", StatusValue::Bool(self.f.is_initialised())),
            ("steps", StatusValue::Count(self.f.steps())),
        ]
    }
    fn reset_state(&mut self) {
        self.f.reset();
    }
}

/// `q_ES = q_EN ⊗ q_NS`, `q_EN = [0, 1/√2, 1/√2, 0]`, `w ≥ 0`, in `f64`: the replay's `enu`,
/// operation for operation (its general Hamilton product), so the bits agree.
#[inline(always)]
pub fn enu(q: [f64; 4]) -> [f64; 4] {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let a = [0.0, h, h, 0.0];
    let b = q;
    let e = [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ];
    if e[0] < 0.0 {
        e.map(|c| -c)
    } else {
        e
    }
}

/// The samples a batch converts, runs and writes out at a time. The three passes over a chunk
/// (the rows converted into [`attitude::Sample`]s, the library's batch path over them, the
/// outputs converted to the output type and appended to the batch's vectors) are each one
/// tight loop, and the chunk's samples and outputs (about 10 kB in `f32`) stay in the L1 cache
/// between the passes.
pub const CHUNK: usize = 128;

/// One chunk in the estimator's scalar type: the converted samples and what the library's
/// batch path ([`Estimator::update_batch_into`]) writes for each.
struct Chunk<T> {
    samples: [attitude::Sample<T>; CHUNK],
    quaternions: [Quaternion<T>; CHUNK],
    biases: [[T; 3]; CHUNK],
    outcomes: [Result<Status, Error>; CHUNK],
    /// The flags of the Python outputs, from the outcomes ([`Wrapped::append`]).
    rest: [bool; CHUNK],
    mag_disturbed: [bool; CHUNK],
    rejected: [bool; CHUNK],
}

impl<T: Real> Chunk<T> {
    fn new() -> Self {
        let zero = [T::from_i32(0); 3];
        Chunk {
            samples: [attitude::Sample::new(zero, zero, None, zero[0]); CHUNK],
            quaternions: [Quaternion::identity(); CHUNK],
            biases: [zero; CHUNK],
            outcomes: [Ok(Status::default()); CHUNK],
            rest: [false; CHUNK],
            mag_disturbed: [false; CHUNK],
            rejected: [false; CHUNK],
        }
    }

    /// The library's batch path over the first `len` samples: the quaternions, and the biases
    /// and the outcomes when `selected` asks for the bias or for a flag. Returns the number of
    /// rejected samples.
    #[inline(always)]
    fn run<E: Estimator<T>>(&mut self, e: &mut E, len: usize, selected: Outputs) -> usize {
        let mut out = BatchOutput::new(&mut self.quaternions[..len]);
        out.biases = selected.bias.then(|| &mut self.biases[..len]);
        out.outcomes = selected.flags().then(|| &mut self.outcomes[..len]);
        match e.update_batch_into(&self.samples[..len], out) {
            Ok(counts) => counts.rejected,
            Err(error) => {
                // the slices have the samples' length, so this does not happen; if it did,
                // nothing ran: every sample is reported rejected with the current estimate
                self.outcomes[..len].fill(Err(error));
                self.quaternions[..len].fill(e.quaternion());
                self.biases[..len].fill(e.bias());
                len
            }
        }
    }
}

struct Wrapped<K> {
    k: K,
    frame: Frame,
}

/// The replay's step check, in `f64` before the conversion: a NaN or non-positive `dt` rejects
/// the sample. [`convert_rows`] gives such a sample the step 0, which the estimators reject
/// ([`Error::InvalidTimeStep`], state untouched) in every scalar type (a NaN converted into
/// fixed point would saturate instead, and pass a `max_dt` at the type's largest value).
#[inline(always)]
fn checked_step(dt: f64) -> f64 {
    if dt.is_nan() || dt <= 0.0 {
        0.0
    } else {
        dt
    }
}

impl<K: Kernel> Wrapped<K> {
    /// The replay's handling of one row (see the module docs).
    fn one(&mut self, s: &Sample) -> Result<(), Error> {
        let e = self.k.estimator_mut();
        let sample = e.sample_from_f64(s.gyr, s.acc, s.mag, checked_step(s.dt));
        e.update_sample(&sample).map(|_| ())
    }

    /// The batch loop, chunk by chunk: the chunk's rows converted ([`convert_rows`]), the
    /// library's batch path over them ([`Chunk::run`]), and the outputs converted and appended
    /// to `out` ([`Wrapped::append`]). Returns the number of rejected samples.
    fn run<F: OutputFloat>(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut<F>) -> usize {
        let mut chunk = Chunk::<K::T>::new();
        let mut widened = Widened::new();
        let n = inp.len();
        out.reserve(n);
        let mut flags = self.k.flags();
        let mut rejected = 0;
        for start in (0..n).step_by(CHUNK) {
            let len = CHUNK.min(n - start);
            let part = inp.rows(start, len);
            let rows = part.widen(&mut widened);
            convert_rows(self.k.estimator(), &rows, &mut chunk.samples[..len]);
            rejected += chunk.run(self.k.estimator_mut(), len, out.selected);
            self.append(&mut chunk, len, &mut flags, out);
        }
        rejected
    }

    /// The first `len` outputs of `chunk` appended to the arrays `out` selects: the quaternion
    /// (in the engine's frame, computed in `f64`) and the bias, rounded to `F`; the flags
    /// `rest` and `mag_disturbed` of the last accepted sample (`flags`: those before the chunk,
    /// updated) and `rejected`. The quaternions and biases are extended from maps over the
    /// chunk's slices, whose length is known, so they are written in place without a check per
    /// element; the flags are worked out in one pass into the chunk's rows, then copied.
    #[inline(always)]
    fn append<F: OutputFloat>(
        &self,
        chunk: &mut Chunk<K::T>,
        len: usize,
        flags: &mut (bool, bool),
        out: &mut BatchOut<F>,
    ) {
        let selected = out.selected;
        if selected.quaternion {
            let to_f64 = |q: &Quaternion<K::T>| q.to_array().map(|c| c.to_f64());
            let quaternions = chunk.quaternions[..len].iter().map(to_f64);
            match self.frame {
                Frame::Ned => out
                    .quaternion
                    .extend(quaternions.map(|q| q.map(F::from_f64))),
                Frame::Enu => out
                    .quaternion
                    .extend(quaternions.map(|q| enu(q).map(F::from_f64))),
            }
        }
        if selected.bias {
            let biases = chunk.biases[..len].iter();
            out.bias
                .extend(biases.map(|b| b.map(|c| F::from_f64(c.to_f64()))));
        }
        if !selected.flags() {
            return;
        }
        // the three flags in one pass over the outcomes, into the chunk's flag rows; the last
        // accepted sample's flags carried in a local (a register, not a store and reload per
        // sample through `flags`)
        let flag_rows = chunk.rest.iter_mut().zip(&mut chunk.mag_disturbed);
        let flag_rows = flag_rows.zip(&mut chunk.rejected);
        let mut last = *flags;
        for (((rest, disturbed), rej), o) in flag_rows.zip(&chunk.outcomes[..len]) {
            if let Ok(status) = o {
                last = (status.rest, status.mag_disturbed);
            }
            (*rest, *disturbed, *rej) = (last.0, last.1, o.is_err());
        }
        *flags = last;
        if selected.rest {
            out.rest.extend_from_slice(&chunk.rest[..len]);
        }
        if selected.mag_disturbed {
            out.mag_disturbed
                .extend_from_slice(&chunk.mag_disturbed[..len]);
        }
        if selected.rejected {
            out.rejected.extend_from_slice(&chunk.rejected[..len]);
        }
    }

    #[inline(always)]
    fn q_out(&self) -> [f64; 4] {
        let q = self
            .k
            .estimator()
            .quaternion()
            .to_array()
            .map(|c| c.to_f64());
        match self.frame {
            Frame::Ned => q,
            Frame::Enu => enu(q),
        }
    }
}

#[inline(always)]
fn row3(v: &[f64], i: usize) -> [f64; 3] {
    [v[3 * i], v[3 * i + 1], v[3 * i + 2]]
}

/// Exactly three values (a row of a `chunks_exact(3)`).
#[inline(always)]
fn array3(c: &[f64]) -> [f64; 3] {
    [c[0], c[1], c[2]]
}

/// `samples[i]` = row `i` of `rows` converted by the estimator
/// ([`Estimator::sample_from_f64`]), its step through [`checked_step`]. One loop per input
/// layout, chosen once per call: the rows are read through `chunks_exact` of slices, which
/// the compiler turns into an indexed loop without bounds checks.
#[inline(always)]
fn convert_rows<T: Real, E: Estimator<T>>(
    e: &E,
    rows: &Rows<'_>,
    samples: &mut [attitude::Sample<T>],
) {
    let readings = rows.gyr.chunks_exact(3).zip(rows.acc.chunks_exact(3));
    let slots = samples.iter_mut().zip(readings);
    match (rows.mag, rows.dt) {
        (Some(m), RowSteps::Each(d)) => {
            for ((s, (g, a)), (m, &dt)) in slots.zip(m.chunks_exact(3).zip(d)) {
                let dt = checked_step(dt);
                *s = e.sample_from_f64(array3(g), array3(a), Some(array3(m)), dt);
            }
        }
        (Some(m), RowSteps::Constant(dt)) => {
            let dt = checked_step(dt);
            for ((s, (g, a)), m) in slots.zip(m.chunks_exact(3)) {
                *s = e.sample_from_f64(array3(g), array3(a), Some(array3(m)), dt);
            }
        }
        (None, RowSteps::Each(d)) => {
            for ((s, (g, a)), &dt) in slots.zip(d) {
                *s = e.sample_from_f64(array3(g), array3(a), None, checked_step(dt));
            }
        }
        (None, RowSteps::Constant(dt)) => {
            let dt = checked_step(dt);
            for (s, (g, a)) in slots {
                *s = e.sample_from_f64(array3(g), array3(a), None, dt);
            }
        }
    }
}

impl<K: Kernel> Engine for Wrapped<K> {
    fn update(&mut self, s: &Sample) -> Result<(), Error> {
        self.one(s)
    }

    fn update_batch(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut<f64>) -> usize {
        self.run(inp, out)
    }

    fn update_batch_f32(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut<f32>) -> usize {
        self.run(inp, out)
    }

    fn quaternion(&self) -> [f64; 4] {
        self.q_out()
    }
    fn euler(&self) -> Result<[f64; 3], Error> {
        self.k.euler3()
    }
    fn bias(&self) -> [f64; 3] {
        self.k.estimator().bias().map(|c| c.to_f64())
    }
    fn status(&self) -> Vec<(&'static str, StatusValue)> {
        self.k.status_list()
    }
    fn reset(&mut self) {
        self.k.reset_state();
    }
    fn mag_calibration(&self) -> Option<MagCalibrationEstimate<f64>> {
        self.k.mag_calibration()
    }
    fn gyro_calibration(&self) -> Option<GyroCalibrationValues> {
        let e = self.k.estimator().gyro_calibration()?;
        let f = |m: [[K::T; 3]; 3]| m.map(|r| r.map(|x| x.to_f64()));
        Some(GyroCalibrationValues {
            correction: f(e.correction),
            estimate: f(e.estimate),
            sigma: f(e.sigma),
            applied: e.applied,
        })
    }
}

/// A new [`Ahrs`] in `scalar`.
///
/// # Errors
/// [`Error::InvalidConfig`] as [`Ahrs::new`], or for a `max_dt` that is not positive.
pub fn new_ahrs(
    scalar: ScalarKind,
    spec: &AhrsSpec,
    frame: Frame,
) -> Result<Box<dyn Engine>, Error> {
    let mut config = spec.config;
    config.max_dt = spec.max_dt;
    with_scalar!(scalar, T => {
        let f = Ahrs::<T>::new(&config)?;
        Ok(Box::new(Wrapped { k: AhrsKernel { f }, frame }) as Box<dyn Engine>)
    })
}

/// A new [`ComplementaryFilter`] (exponential integrator) in `scalar`.
///
/// # Errors
/// [`Error::InvalidConfig`] for a value the type cannot represent, and the errors of
/// [`ComplementaryFilter::new`].
pub fn new_complementary(
    scalar: ScalarKind,
    spec: &CfSpec,
    frame: Frame,
) -> Result<Box<dyn Engine>, Error> {
    with_scalar!(scalar, T => {
        let f = ComplementaryFilter::<T, Exponential>::new(spec.build::<T>()?)?;
        Ok(Box::new(Wrapped { k: CfKernel { f }, frame }) as Box<dyn Engine>)
    })
}

/// How [`bench_native_ahrs`] feeds the library's batch path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NativeInput {
    /// The samples converted to `T` before the clock starts: the library's batch path alone.
    Converted,
    /// The same `f64` rows the bindings get, converted inside the timed region as the bindings
    /// convert them: chunk by chunk (128 rows, [`Estimator::sample_from_f64`]) into a buffer,
    /// each chunk then run by [`Estimator::update_batch`] into its part of the output.
    FromF64,
    /// As [`NativeInput::FromF64`], each chunk run by [`Estimator::update_batch_into`] with the
    /// bias and the outcome of each sample written too (into a chunk's buffers): what the
    /// bindings ask of the library.
    FromF64AllOutputs,
    /// What a Rust program replaying one recording from these `f64` rows writes: every row
    /// converted ([`Estimator::sample_from_f64`]) into a vector of samples, then one
    /// [`Estimator::update_batch_into`] into vectors of quaternions, biases and outcomes, each
    /// allocated in the timed region (fresh memory, as the Python call's outputs are).
    FreshOutputs,
}

/// The Rust side of the overhead measurement: [`Ahrs`] 9D through the library's batch path
/// ([`attitude::Estimator::update_batch`], the quaternion in `T` written after each sample,
/// output preallocated and written once before the clock starts), fed as `input` says.
/// Returns the seconds per sample of the fastest of `repeats` passes and the sum of the last
/// pass's `w` (so the work cannot be optimised away).
///
/// # Errors
/// [`Error::InvalidConfig`] from [`Ahrs::new`]; [`Error::LengthMismatch`] from
/// [`Estimator::update_batch`] (cannot happen: the lengths agree).
pub fn bench_native_ahrs(
    scalar: ScalarKind,
    gyr: &[f64],
    acc: &[f64],
    mag: &[f64],
    dt: &[f64],
    repeats: usize,
    input: NativeInput,
) -> Result<(f64, f64), Error> {
    fn run<T: Real>(
        gyr: &[f64],
        acc: &[f64],
        mag: &[f64],
        dt: &[f64],
        repeats: usize,
        input: NativeInput,
    ) -> Result<(f64, f64), Error> {
        let n = dt.len();
        let convert = |f: &Ahrs<T>, i: usize| {
            f.sample_from_f64(row3(gyr, i), row3(acc, i), Some(row3(mag, i)), dt[i])
        };
        let probe = Ahrs::<T>::new(&AhrsConfig::default())?;
        let samples: Vec<attitude::Sample<T>> = match input {
            NativeInput::Converted => (0..n).map(|i| convert(&probe, i)).collect(),
            NativeInput::FromF64 | NativeInput::FromF64AllOutputs | NativeInput::FreshOutputs => {
                Vec::new()
            }
        };
        let zero = [T::from_i32(0); 3];
        let mut buffer = [attitude::Sample::new(zero, zero, None, zero[0]); CHUNK];
        let mut chunk = Chunk::<T>::new();
        let mut widened = Widened::new();
        let rows = BatchIn {
            gyr: Values::F64(gyr),
            acc: Values::F64(acc),
            mag: Some(Values::F64(mag)),
            dt: Steps::Each(Values::F64(dt)),
        };
        let mut out = vec![Quaternion::identity(); n];
        let mut best = f64::INFINITY;
        let mut check = 0.0;
        for _ in 0..repeats.max(1) {
            let mut f = Ahrs::<T>::new(&AhrsConfig::default())?;
            let t0 = std::time::Instant::now();
            match input {
                NativeInput::Converted => native_pass_converted(&mut f, &samples, &mut out)?,
                NativeInput::FromF64 => {
                    native_pass_from_f64(&mut f, &rows, &mut buffer, &mut widened, &mut out)?
                }
                NativeInput::FromF64AllOutputs => {
                    native_pass_all_outputs(&mut f, &rows, &mut chunk, &mut widened, &mut out)?
                }
                NativeInput::FreshOutputs => {
                    let fresh = native_pass_fresh(&mut f, [gyr, acc, mag, dt])?;
                    out.copy_from_slice(&fresh);
                }
            }
            let s = t0.elapsed().as_secs_f64() / n.max(1) as f64;
            best = best.min(s);
            check = out.iter().map(|q| q.w.to_f64()).sum();
        }
        Ok((best, check))
    }
    with_scalar!(scalar, T => run::<T>(gyr, acc, mag, dt, repeats, input))
}

/// The timed region of [`bench_native_ahrs`] on converted samples (a function of its own, so
/// that an instruction count can be restricted to it): [`Estimator::update_batch`].
#[inline(never)]
fn native_pass_converted<T: Real>(
    f: &mut Ahrs<T>,
    samples: &[attitude::Sample<T>],
    out: &mut [Quaternion<T>],
) -> Result<(), Error> {
    f.update_batch(samples, out).map(|_| ())
}

/// The timed region of [`bench_native_ahrs`] from `f64` rows: the rows converted as the
/// bindings convert them (chunk by chunk, [`convert_rows`]), each chunk then run by
/// [`Estimator::update_batch`] into its part of `out`.
#[inline(never)]
fn native_pass_from_f64<T: Real>(
    f: &mut Ahrs<T>,
    rows: &BatchIn<'_>,
    buffer: &mut [attitude::Sample<T>; CHUNK],
    widened: &mut Widened,
    out: &mut [Quaternion<T>],
) -> Result<(), Error> {
    for (c, q) in out.chunks_mut(CHUNK).enumerate() {
        let buffer = &mut buffer[..q.len()];
        let part = rows.rows(c * CHUNK, q.len());
        convert_rows(f, &part.widen(widened), buffer);
        f.update_batch(buffer, q)?;
    }
    Ok(())
}

/// The timed region of [`bench_native_ahrs`] from `f64` rows with every output: as
/// [`native_pass_from_f64`], each chunk run by [`Estimator::update_batch_into`], the
/// quaternions into `out`, the bias and the outcome of each sample into the chunk's buffers.
#[inline(never)]
fn native_pass_all_outputs<T: Real>(
    f: &mut Ahrs<T>,
    rows: &BatchIn<'_>,
    chunk: &mut Chunk<T>,
    widened: &mut Widened,
    out: &mut [Quaternion<T>],
) -> Result<(), Error> {
    for (c, q) in out.chunks_mut(CHUNK).enumerate() {
        let len = q.len();
        let part = rows.rows(c * CHUNK, len);
        convert_rows(f, &part.widen(widened), &mut chunk.samples[..len]);
        let outputs = BatchOutput::new(q)
            .with_biases(&mut chunk.biases[..len])
            .with_outcomes(&mut chunk.outcomes[..len]);
        f.update_batch_into(&chunk.samples[..len], outputs)?;
    }
    Ok(())
}

/// The timed region of [`bench_native_ahrs`] as a Rust program replaying one recording: the
/// rows converted ([`Estimator::sample_from_f64`]) and collected into a vector, one
/// [`Estimator::update_batch_into`] into fresh vectors of every output; returns the
/// quaternions (the caller's copy of them is outside the timed region).
#[inline(never)]
fn native_pass_fresh<T: Real>(
    f: &mut Ahrs<T>,
    rows: [&[f64]; 4],
) -> Result<Vec<Quaternion<T>>, Error> {
    let [gyr, acc, mag, dt] = rows;
    let samples: Vec<attitude::Sample<T>> = (0..dt.len())
        .map(|i| f.sample_from_f64(row3(gyr, i), row3(acc, i), Some(row3(mag, i)), dt[i]))
        .collect();
    let n = samples.len();
    let mut quaternions = vec![Quaternion::identity(); n];
    let mut biases = vec![[T::from_i32(0); 3]; n];
    let mut outcomes = vec![Ok(Status::default()); n];
    let outputs = BatchOutput::new(&mut quaternions)
        .with_biases(&mut biases)
        .with_outcomes(&mut outcomes);
    f.update_batch_into(&samples, outputs)?;
    std::hint::black_box((&biases, &outcomes));
    Ok(quaternions)
}

/// The engine's side of the overhead measurement: [`Engine::update_batch`] (float64 outputs) or
/// [`Engine::update_batch_f32`] (float32) of an [`Ahrs`] (NED) over the same inputs, from
/// Rust: the bindings' whole batch loop without the Python call. The outputs' memory is
/// reserved and written once before the clock starts (the Python call gets fresh memory
/// instead). Seconds per sample of the fastest of `repeats` passes.
///
/// # Errors
/// [`Error::InvalidConfig`] from [`Ahrs::new`].
pub fn bench_engine_ahrs(
    scalar: ScalarKind,
    gyr: &[f64],
    acc: &[f64],
    mag: &[f64],
    dt: &[f64],
    repeats: usize,
    output: OutputType,
) -> Result<f64, Error> {
    fn passes<F: OutputFloat>(
        scalar: ScalarKind,
        inp: &BatchIn<'_>,
        repeats: usize,
        run: fn(&mut dyn Engine, &BatchIn<'_>, &mut BatchOut<F>) -> usize,
    ) -> Result<f64, Error> {
        let n = inp.len();
        let mut out = BatchOut::<F>::default();
        run(
            &mut *new_ahrs(scalar, &AhrsSpec::default(), Frame::Ned)?,
            inp,
            &mut out,
        );
        let mut best = f64::INFINITY;
        for _ in 0..repeats.max(1) {
            let mut e = new_ahrs(scalar, &AhrsSpec::default(), Frame::Ned)?;
            out.clear();
            let t0 = std::time::Instant::now();
            run(&mut *e, inp, &mut out);
            best = best.min(t0.elapsed().as_secs_f64() / n.max(1) as f64);
        }
        Ok(best)
    }
    let inp = BatchIn {
        gyr: Values::F64(gyr),
        acc: Values::F64(acc),
        mag: Some(Values::F64(mag)),
        dt: Steps::Each(Values::F64(dt)),
    };
    match output {
        OutputType::F64 => passes::<f64>(scalar, &inp, repeats, |e, i, o| e.update_batch(i, o)),
        OutputType::F32 => passes::<f32>(scalar, &inp, repeats, |e, i, o| e.update_batch_f32(i, o)),
    }
}
