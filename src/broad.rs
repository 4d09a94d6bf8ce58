//! The BROAD orientation error metric (Laidig et al., *Data* 6(7):72, 2021), exactly as the BROAD
//! example code (`broad_utils.py`, `calculateRMSE`) computes it, in `f64` and `no_std`.
//!
//! Per sample, with both quaternions normalised: `q_err = q_est ⊗ conj(q_ref)` (the error in the
//! reference frame E), normalised, `q_err = [w, x, y, z]`; then
//! * total error `2 acos(clip(|w|, 0, 1))`,
//! * heading error `2 atan(|z / w|)`,
//! * inclination error `2 acos(clip(√(w² + z²), 0, 1))`
//!
//! (the heading-first split `q_err = q_z(δ) ⊗ q_incl`). Per trial the RMSE is taken over the
//! evaluated samples, skipping NaN errors per metric ([`Rmse`], [`BroadAccumulator`]).
//! The "6D total*" figure of the shared data README is not a BROAD metric: the total error after
//! removing one constant heading offset `d0`, the circular mean of the signed heading error
//! ([`signed_heading_error`], [`HeadingOffset`], [`remove_heading`]).
//!
//! ```
//! use attitude::broad::broad_error;
//! // 10° about the vertical: heading 10°, inclination 0, total 10°
//! let h = 5f64.to_radians();
//! let e = broad_error([h.cos(), 0.0, 0.0, h.sin()], [1.0, 0.0, 0.0, 0.0]);
//! assert!((e.heading.to_degrees() - 10.0).abs() < 1e-12);
//! assert!(e.inclination.abs() < 1e-12);
//! ```

/// Per-sample errors in radians (NaN if either quaternion is NaN or zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BroadError {
    /// Total rotation angle of the error, `2 acos|w|`.
    pub total: f64,
    /// Heading part, `2 atan|z/w|`.
    pub heading: f64,
    /// Inclination part, `2 acos √(w² + z²)`.
    pub inclination: f64,
}

fn normalized(q: [f64; 4]) -> [f64; 4] {
    let n = libm::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// `normalise(normalise(a) ⊗ conj(normalise(b)))`, scalar first.
pub fn error_quaternion(q_est: [f64; 4], q_ref: [f64; 4]) -> [f64; 4] {
    let a = normalized(q_est);
    let b = normalized(q_ref);
    let b = [b[0], -b[1], -b[2], -b[3]];
    normalized([
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ])
}

fn clip01(x: f64) -> f64 {
    // like numpy's clip, NaN stays NaN
    x.clamp(0.0, 1.0)
}

/// The three BROAD errors of one sample (rad).
pub fn broad_error(q_est: [f64; 4], q_ref: [f64; 4]) -> BroadError {
    let [w, _, _, z] = error_quaternion(q_est, q_ref);
    BroadError {
        total: 2.0 * libm::acos(clip01(libm::fabs(w))),
        heading: 2.0 * libm::atan(libm::fabs(z / w)),
        inclination: 2.0 * libm::acos(clip01(libm::sqrt(w * w + z * z))),
    }
}

/// Signed heading error `2 atan2(z, w)` of `q_err` (rad) (the input of the circular mean that
/// the "6D total*" figure removes).
pub fn signed_heading_error(q_est: [f64; 4], q_ref: [f64; 4]) -> f64 {
    let [w, _, _, z] = error_quaternion(q_est, q_ref);
    2.0 * libm::atan2(z, w)
}

/// `q_z(−d0) ⊗ q` (rotation by `−d0` about E's z axis applied to `q`).
pub fn remove_heading(q: [f64; 4], d0: f64) -> [f64; 4] {
    let (s, c) = (libm::sin(-d0 / 2.0), libm::cos(-d0 / 2.0));
    [
        c * q[0] - s * q[3],
        c * q[1] - s * q[2],
        c * q[2] + s * q[1],
        c * q[3] + s * q[0],
    ]
}

/// Circular mean of angles (sum of unit vectors), skipping NaN.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadingOffset {
    s: f64,
    c: f64,
}

impl HeadingOffset {
    /// Adds an angle (rad); NaN is skipped.
    pub fn push(&mut self, a: f64) {
        if !a.is_nan() {
            self.s += libm::sin(a);
            self.c += libm::cos(a);
        }
    }
    /// `atan2(Σ sin, Σ cos)` (rad) (0 if nothing was added).
    pub fn mean(&self) -> f64 {
        libm::atan2(self.s, self.c)
    }
}

/// Root mean square of the non-NaN values pushed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rmse {
    sum_sq: f64,
    n: u64,
}

impl Rmse {
    /// Adds a value; NaN is skipped (numpy `nanmean`).
    pub fn push(&mut self, x: f64) {
        if !x.is_nan() {
            self.sum_sq += x * x;
            self.n += 1;
        }
    }
    /// `√(Σx²/n)`; NaN when no value was added.
    pub fn rmse(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            libm::sqrt(self.sum_sq / self.n as f64)
        }
    }
    /// Number of values counted.
    pub fn count(&self) -> u64 {
        self.n
    }
}

/// Per-trial RMSE of the three BROAD errors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BroadAccumulator {
    /// Total error RMSE accumulator (rad).
    pub total: Rmse,
    /// Heading error RMSE accumulator (rad).
    pub heading: Rmse,
    /// Inclination error RMSE accumulator (rad).
    pub inclination: Rmse,
}

/// RMSEs in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BroadRmse {
    /// Total RMSE (deg).
    pub total: f64,
    /// Heading RMSE (deg).
    pub heading: f64,
    /// Inclination RMSE (deg).
    pub inclination: f64,
}

impl BroadAccumulator {
    /// Adds one evaluated sample (call only for samples with `movement == 1`).
    pub fn push(&mut self, q_est: [f64; 4], q_ref: [f64; 4]) {
        let e = broad_error(q_est, q_ref);
        self.total.push(e.total);
        self.heading.push(e.heading);
        self.inclination.push(e.inclination);
    }
    /// The three RMSEs in degrees.
    pub fn rmse_deg(&self) -> BroadRmse {
        let d = 180.0 / core::f64::consts::PI;
        BroadRmse {
            total: self.total.rmse() * d,
            heading: self.heading.rmse() * d,
            inclination: self.inclination.rmse() * d,
        }
    }
}
