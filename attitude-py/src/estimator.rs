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
//!    `q_EN ⊗ q` computed in `f64` by the replay's formula ([`enu`]).
//!
//! A rejected sample leaves the state untouched and keeps the previous estimate and flags.

use attitude::ahrs::mag_calibration::Calibration;
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::{Exponential, RenormMethod, RenormPolicy};
use attitude::so3::{Euler, Matrix3, Quaternion, Vector3};
use attitude::wahba::Anchor;
use attitude::{Error, Estimator, Real};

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

/// The time steps of a batch.
#[derive(Clone, Copy, Debug)]
pub enum Steps<'a> {
    /// The same step for every sample.
    Constant(f64),
    /// One step per sample.
    Each(&'a [f64]),
}

/// The inputs of a batch: flat row-major `(N, 3)` slices (length `3N`).
#[derive(Clone, Copy, Debug)]
pub struct BatchIn<'a> {
    /// Gyroscope, `3N`.
    pub gyr: &'a [f64],
    /// Accelerometer, `3N`.
    pub acc: &'a [f64],
    /// Magnetometer, `3N`, or `None` (6D).
    pub mag: Option<&'a [f64]>,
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
        let values = |v: &'a [f64]| &v[3 * lo..3 * hi];
        BatchIn {
            gyr: values(self.gyr),
            acc: values(self.acc),
            mag: self.mag.map(values),
            dt: match self.dt {
                Steps::Each(d) => Steps::Each(&d[lo..hi]),
                Steps::Constant(x) => Steps::Constant(x),
            },
        }
    }
}

/// The outputs of a batch (flat row-major): [`Engine::update_batch`] appends one row per
/// sample. Vectors, not slices, so the Python call hands fresh memory to NumPy without zeroing
/// it first (`Vec::with_capacity`, then `PyArray::from_vec`, which does not copy).
#[derive(Debug, Default)]
pub struct BatchOut {
    /// Quaternions, `4N`.
    pub quaternion: Vec<f64>,
    /// Bias estimates, `3N`.
    pub bias: Vec<f64>,
    /// Rest detected, `N`.
    pub rest: Vec<bool>,
    /// Magnetometer judged disturbed, `N`.
    pub mag_disturbed: Vec<bool>,
    /// The sample was rejected (state untouched), `N`.
    pub rejected: Vec<bool>,
}

impl BatchOut {
    /// Room for `n` more samples in every output.
    pub fn reserve(&mut self, n: usize) {
        self.quaternion.reserve(4 * n);
        self.bias.reserve(3 * n);
        self.rest.reserve(n);
        self.mag_disturbed.reserve(n);
        self.rejected.reserve(n);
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
    /// Every sample of `inp` in order; the estimate after each one is appended to `out`. Never
    /// fails: rejected samples are flagged. Returns the number of rejected samples.
    fn update_batch(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut) -> usize;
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
    fn mag_calibration(&self) -> Option<MagCalibrationValues>;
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

/// [`attitude::ahrs::mag_calibration::MagCalibrationEstimate`] in `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagCalibrationValues {
    /// `A` of `x̂ = A x + B`, row-major.
    pub a: [[f64; 3]; 3],
    /// `B`.
    pub b: [f64; 3],
    /// The hard iron (reading units).
    pub hard_iron: [f64; 3],
    /// Its standard deviation per axis.
    pub hard_iron_sigma: [f64; 3],
    /// The calibration is determined.
    pub determined: bool,
    /// It is applied to the heading.
    pub applied: bool,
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
    fn mag_calibration(&self) -> Option<MagCalibrationValues> {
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
    fn mag_calibration(&self) -> Option<MagCalibrationValues> {
        let e = self.f.mag_calibration();
        let v = |x: [T; 3]| x.map(|c| c.to_f64());
        Some(MagCalibrationValues {
            a: e.calibration.a.map(v),
            b: v(e.calibration.b),
            hard_iron: v(e.hard_iron),
            hard_iron_sigma: v(e.hard_iron_sigma),
            determined: e.determined,
            applied: e.applied,
        })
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
/// (the f64 rows converted into [`attitude::Sample`]s, the estimator's loop over them, the
/// outputs appended to the batch's vectors) are each one tight loop, and the chunk's samples
/// and outputs (about 13 kB in `f32`) stay in the L1 cache between the passes.
const CHUNK: usize = 128;

/// The outputs of one chunk, before they are appended to the [`BatchOut`].
struct ChunkOut {
    quaternion: [[f64; 4]; CHUNK],
    bias: [[f64; 3]; CHUNK],
    rest: [bool; CHUNK],
    mag_disturbed: [bool; CHUNK],
    rejected: [bool; CHUNK],
}

/// Where [`Wrapped::run_chunk`] writes the outputs of its samples (one element per sample).
struct ChunkSlices<'a> {
    quaternion: &'a mut [[f64; 4]],
    bias: &'a mut [[f64; 3]],
    rest: &'a mut [bool],
    mag_disturbed: &'a mut [bool],
    rejected: &'a mut [bool],
}

struct Wrapped<K> {
    k: K,
    frame: Frame,
}

/// The replay's step check, in `f64` before the conversion: a NaN or non-positive `dt` rejects
/// the sample.
#[inline(always)]
fn step_is_valid(dt: f64) -> bool {
    !(dt.is_nan() || dt <= 0.0)
}

impl<K: Kernel> Wrapped<K> {
    /// The replay's handling of one row (see the module docs): a chunk of one sample, so the
    /// estimator's update has one caller per estimator and scalar type ([`Wrapped::run_chunk`])
    /// and the compiler inlines it there.
    fn one(&mut self, s: &Sample) -> Result<(), Error> {
        let sample = self
            .k
            .estimator()
            .sample_from_f64(s.gyr, s.acc, s.mag, s.dt);
        let (mut quaternion, mut bias) = ([[0.0; 4]], [[0.0; 3]]);
        let (mut rest, mut mag_disturbed, mut rejected) = ([false], [false], [false]);
        let out = ChunkSlices {
            quaternion: &mut quaternion,
            bias: &mut bias,
            rest: &mut rest,
            mag_disturbed: &mut mag_disturbed,
            rejected: &mut rejected,
        };
        self.run_chunk(&[sample], &[step_is_valid(s.dt)], out).1
    }

    /// The batch loop, chunk by chunk: the chunk's rows converted ([`convert_rows`]),
    /// [`Wrapped::run_chunk`], the frame change, and the outputs appended to `out`. Returns the
    /// number of rejected samples.
    fn run(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut) -> usize {
        let zero = [<K::T as Real>::from_i32(0); 3];
        let mut samples = [attitude::Sample::new(zero, zero, None, zero[0]); CHUNK];
        let mut valid = [false; CHUNK];
        let mut chunk = ChunkOut {
            quaternion: [[0.0; 4]; CHUNK],
            bias: [[0.0; 3]; CHUNK],
            rest: [false; CHUNK],
            mag_disturbed: [false; CHUNK],
            rejected: [false; CHUNK],
        };
        let n = inp.len();
        out.reserve(n);
        let mut rejected = 0;
        for start in (0..n).step_by(CHUNK) {
            let len = CHUNK.min(n - start);
            let rows = inp.rows(start, len);
            convert_rows(
                self.k.estimator(),
                &rows,
                &mut samples[..len],
                &mut valid[..len],
            );
            let out_chunk = ChunkSlices {
                quaternion: &mut chunk.quaternion[..len],
                bias: &mut chunk.bias[..len],
                rest: &mut chunk.rest[..len],
                mag_disturbed: &mut chunk.mag_disturbed[..len],
                rejected: &mut chunk.rejected[..len],
            };
            rejected += self.run_chunk(&samples[..len], &valid[..len], out_chunk).0;
            let q = &mut chunk.quaternion[..len];
            if self.frame == Frame::Enu {
                for q in q.iter_mut() {
                    *q = enu(*q);
                }
            }
            out.quaternion.extend_from_slice(q.as_flattened());
            out.bias.extend_from_slice(chunk.bias[..len].as_flattened());
            out.rest.extend_from_slice(&chunk.rest[..len]);
            out.mag_disturbed
                .extend_from_slice(&chunk.mag_disturbed[..len]);
            out.rejected.extend_from_slice(&chunk.rejected[..len]);
        }
        rejected
    }

    /// The estimator's loop over one chunk of converted samples (`valid`: the step check's
    /// outcome): [`Estimator::update_sample`] of each sample that passed it, the NED
    /// quaternion, the bias and the flags after each one written to `out`. Returns the number of
    /// rejected samples and the last sample's outcome.
    #[inline(never)]
    fn run_chunk(
        &mut self,
        samples: &[attitude::Sample<K::T>],
        valid: &[bool],
        out: ChunkSlices<'_>,
    ) -> (usize, Result<(), Error>) {
        let mut rejected = 0;
        let mut last = Ok(());
        let outputs = out
            .quaternion
            .iter_mut()
            .zip(out.bias)
            .zip(out.rest)
            .zip(out.mag_disturbed)
            .zip(out.rejected);
        for ((s, ok), ((((q, b), rest), dist), rej)) in samples.iter().zip(valid).zip(outputs) {
            last = if *ok {
                self.k.estimator_mut().update_sample(s).map(|_| ())
            } else {
                Err(Error::InvalidTimeStep)
            };
            let bad = last.is_err();
            rejected += usize::from(bad);
            let e = self.k.estimator();
            *q = e.quaternion().to_array().map(|c| c.to_f64());
            *b = e.bias().map(|c| c.to_f64());
            (*rest, *dist) = self.k.flags();
            *rej = bad;
        }
        (rejected, last)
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
/// ([`Estimator::sample_from_f64`]), `valid[i]` its step check ([`step_is_valid`]). One loop
/// per input layout, chosen once per call: the rows are read through `chunks_exact` of
/// slices, which the compiler turns into an indexed loop without bounds checks.
#[inline(always)]
fn convert_rows<T: Real, E: Estimator<T>>(
    e: &E,
    rows: &BatchIn<'_>,
    samples: &mut [attitude::Sample<T>],
    valid: &mut [bool],
) {
    let slots = samples.iter_mut().zip(valid.iter_mut());
    let readings = rows.gyr.chunks_exact(3).zip(rows.acc.chunks_exact(3));
    let slots = slots.zip(readings);
    match (rows.mag, rows.dt) {
        (Some(m), Steps::Each(d)) => {
            for (((s, ok), (g, a)), (m, &dt)) in slots.zip(m.chunks_exact(3).zip(d)) {
                *s = e.sample_from_f64(array3(g), array3(a), Some(array3(m)), dt);
                *ok = step_is_valid(dt);
            }
        }
        (Some(m), Steps::Constant(dt)) => {
            for (((s, ok), (g, a)), m) in slots.zip(m.chunks_exact(3)) {
                *s = e.sample_from_f64(array3(g), array3(a), Some(array3(m)), dt);
                *ok = step_is_valid(dt);
            }
        }
        (None, Steps::Each(d)) => {
            for (((s, ok), (g, a)), &dt) in slots.zip(d) {
                *s = e.sample_from_f64(array3(g), array3(a), None, dt);
                *ok = step_is_valid(dt);
            }
        }
        (None, Steps::Constant(dt)) => {
            for ((s, ok), (g, a)) in slots {
                *s = e.sample_from_f64(array3(g), array3(a), None, dt);
                *ok = step_is_valid(dt);
            }
        }
    }
}

impl<K: Kernel> Engine for Wrapped<K> {
    fn update(&mut self, s: &Sample) -> Result<(), Error> {
        self.one(s)
    }

    fn update_batch(&mut self, inp: &BatchIn<'_>, out: &mut BatchOut) -> usize {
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
    fn mag_calibration(&self) -> Option<MagCalibrationValues> {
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
            NativeInput::FromF64 => Vec::new(),
        };
        let zero = [T::from_i32(0); 3];
        let mut buffer = [attitude::Sample::new(zero, zero, None, zero[0]); CHUNK];
        let mut valid = [false; CHUNK];
        let rows = BatchIn {
            gyr,
            acc,
            mag: Some(mag),
            dt: Steps::Each(dt),
        };
        let mut out = vec![Quaternion::identity(); n];
        let mut best = f64::INFINITY;
        let mut check = 0.0;
        for _ in 0..repeats.max(1) {
            let mut f = Ahrs::<T>::new(&AhrsConfig::default())?;
            let t0 = std::time::Instant::now();
            match input {
                NativeInput::Converted => {
                    f.update_batch(&samples, &mut out)?;
                }
                NativeInput::FromF64 => {
                    // the rows converted as the bindings convert them
                    for (c, q) in out.chunks_mut(CHUNK).enumerate() {
                        let (buffer, valid) = (&mut buffer[..q.len()], &mut valid[..q.len()]);
                        convert_rows(&f, &rows.rows(c * CHUNK, q.len()), buffer, valid);
                        f.update_batch(buffer, q)?;
                    }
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

/// The engine's side of the overhead measurement: [`Engine::update_batch`] of an [`Ahrs`] (NED)
/// over the same inputs, from Rust: the bindings' whole batch loop without the Python call.
/// The outputs' memory is reserved and written once before the clock starts (the Python call
/// gets fresh memory instead). Seconds per sample of the fastest of `repeats` passes.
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
) -> Result<f64, Error> {
    let n = dt.len();
    let inp = BatchIn {
        gyr,
        acc,
        mag: Some(mag),
        dt: Steps::Each(dt),
    };
    let mut out = BatchOut::default();
    new_ahrs(scalar, &AhrsSpec::default(), Frame::Ned)?.update_batch(&inp, &mut out);
    let mut best = f64::INFINITY;
    for _ in 0..repeats.max(1) {
        let mut e = new_ahrs(scalar, &AhrsSpec::default(), Frame::Ned)?;
        out.clear();
        let t0 = std::time::Instant::now();
        e.update_batch(&inp, &mut out);
        best = best.min(t0.elapsed().as_secs_f64() / n.max(1) as f64);
    }
    Ok(best)
}
