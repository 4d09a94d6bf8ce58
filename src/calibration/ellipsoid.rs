//! Ellipsoid calibration by iterated least squares (Dorveaux, Vissière, Martin, Petit,
//! "Iterative calibration method for inertial and magnetic sensors", IEEE CDC 2009; the course's
//! `CalibrateEllipsoidData3D`).
//!
//! A 3-axis sensor in a constant field of unit magnitude reads `y = D⁻¹(x − o)`-distorted points
//! on an ellipsoid. The method finds `x̂ = Ã y + B̃` with `|x̂| ≈ 1`:
//!
//! 1. start with `Ã = I`, `B̃ = −mean(y)`, and the centred points `p_k = y_k + B̃`;
//! 2. repeat `K` times (course: `K = 20`): solve the linear least-squares problem
//!    `A p_k + B ≈ p_k / |p_k|` for the 12 unknowns of `A`, `B` (three equations per point); then
//!    `p_k ← A p_k + B`, `B̃ ← A B̃ + B`, `Ã ← A Ã`.
//!
//! Each iteration projects the points radially onto the unit sphere and fits the affine map that
//! moves them there; the composition converges to a map onto the sphere. The least-squares problem
//! separates into three 4-unknown problems (one per row of `[A | B]`) sharing the normal matrix
//! `M = Σ z_k z_kᵀ`, `z_k = [p_k; 1]`; it is solved by a Jacobi-scaled Cholesky factorisation.
//! The points are never stored: `p_k = Ã y_k + B̃` is recomputed from the raw readings in each
//! iteration (no allocation; `no_std`).
//!
//! **What it cannot see.** `|Q x̂| = |x̂|` for any rotation `Q`, so `Ã` is determined only up
//! to a rotation on the left: a rotation of the sensor axes against the body axes (or against the
//! other sensor) is invisible to a norm-based calibration. The fit chooses the `Ã` close to a
//! symmetric correction; on the course data the orthogonal part of `A_dist Ã` is a 1.09° rotation.
//! Measure axis misalignment separately (e.g. [`super::misalignment`]). A field that is not
//! constant during the tumble (a hand's accelerations for an accelerometer, a nearby iron
//! object for a magnetometer) biases the fit; the method is plain least squares, not robust to
//! outliers.
//!
//! Runs in any [`Real`]; f64 and f32 are the intended types. The normal equations are formed as
//! means (`1/n`-scaled block sums), so fixed point works for readings of order one (e.g. an
//! accelerometer in g in I8F24); raw readings whose squares exceed the format's range (a
//! magnetometer in µT in I8F24, ±128) give [`Error::Saturated`].

// Small dense matrices: index loops read like the formulas.
#![allow(clippy::needless_range_loop)]

use super::BlockMean;
use crate::so3::{is_valid_matrix, is_valid_vector, norm, Matrix3, Vector3};
use crate::{Error, Real};
use nalgebra::{Matrix4, Matrix4x3, Vector4};

/// The course's number of iterations.
pub const DEFAULT_ITERATIONS: usize = 20;

/// A calibration `x̂ = A x + B`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EllipsoidCalibration<T> {
    /// `Ã`: scale, cross-coupling (soft iron) correction.
    pub a: Matrix3<T>,
    /// `B̃`: offset (hard iron / bias) correction, in output units.
    pub b: Vector3<T>,
}

impl<T: Real> EllipsoidCalibration<T> {
    /// The corrected reading `A x + B`.
    pub fn apply(&self, x: &Vector3<T>) -> Vector3<T> {
        self.a * x + self.b
    }
}

/// Mean and sample standard deviation (`N − 1`) of a set of norms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormStats<T> {
    /// Mean of `|x|`.
    pub mean: T,
    /// Sample standard deviation of `|x|` (divides by `N − 1`).
    pub std: T,
}

/// Norm statistics of `points` (raw when `calibration` is `None`, else of `A x + B`).
///
/// # Errors
/// [`Error::TooFewObservations`] for fewer than 2 points, [`Error::NonFinite`] for invalid data.
pub fn norm_stats<T: Real>(
    points: &[Vector3<T>],
    calibration: Option<&EllipsoidCalibration<T>>,
) -> Result<NormStats<T>, Error> {
    if points.len() < 2 {
        return Err(Error::TooFewObservations);
    }
    let f = |x: &Vector3<T>| match calibration {
        Some(c) => norm(&c.apply(x)),
        None => norm(x),
    };
    // Block means (see `BlockMean`): no sum exceeds the data's own scale (fixed point) and each
    // term keeps its resolution.
    let n = points.len();
    let mut mean = BlockMean::<T, T>::new(T::zero(), n);
    for x in points {
        if !is_valid_vector(x) {
            return Err(Error::NonFinite);
        }
        mean.add(f(x), T::zero());
    }
    let mean = mean.finish();
    let w1 = T::from_f64(1.0 / (n as f64 - 1.0));
    let mut var = BlockMean::<T, T>::with_weight(T::zero(), w1);
    for x in points {
        let d = f(x) - mean;
        var.add(d * d, T::zero());
    }
    let std = var.finish().sqrt();
    if !mean.is_valid() || !std.is_valid() {
        return Err(Error::Saturated);
    }
    Ok(NormStats { mean, std })
}

/// Solves `M X = R` (symmetric positive definite 4×4 `M`, 4×3 right-hand side) by Cholesky on
/// the Jacobi-scaled `D M D` (`D = diag(M)^{-1/2}`), so the unit of the points does not affect
/// the conditioning. `None` if `M` is not positive definite to working precision.
fn solve_spd4<T: Real>(m: &[[T; 4]; 4], rhs: &[[T; 3]; 4]) -> Option<[[T; 3]; 4]> {
    let mut d = [T::zero(); 4];
    for i in 0..4 {
        if !(m[i][i] > T::zero()) {
            return None;
        }
        d[i] = T::one() / m[i][i].sqrt();
    }
    let mut l = [[T::zero(); 4]; 4];
    let tol = T::EPSILON * T::from_i32(64);
    for j in 0..4 {
        let mut s = m[j][j] * d[j] * d[j];
        for k in 0..j {
            s -= l[j][k] * l[j][k];
        }
        if !(s > tol) {
            return None;
        }
        let ljj = s.sqrt();
        l[j][j] = ljj;
        for i in j + 1..4 {
            let mut t = m[i][j] * d[i] * d[j];
            for k in 0..j {
                t -= l[i][k] * l[j][k];
            }
            l[i][j] = t / ljj;
        }
    }
    let mut x = [[T::zero(); 3]; 4];
    for c in 0..3 {
        let mut y = [T::zero(); 4];
        for i in 0..4 {
            let mut t = rhs[i][c] * d[i];
            for k in 0..i {
                t -= l[i][k] * y[k];
            }
            y[i] = t / l[i][i];
        }
        for i in (0..4).rev() {
            let mut t = y[i];
            for k in i + 1..4 {
                t -= l[k][i] * y[k];
            }
            y[i] = t / l[i][i];
        }
        for i in 0..4 {
            x[i][c] = y[i] * d[i];
        }
    }
    if x.iter().flatten().all(|v| v.is_valid()) {
        Some(x)
    } else {
        None
    }
}

/// Ellipsoid calibration of `points` (raw readings, any unit) with `iterations` iterations of
/// the Dorveaux least-squares step (see the [module docs](self); the course uses
/// [`DEFAULT_ITERATIONS`]). The result maps the readings to unit norm. `iterations = 0` returns
/// the centring alone (`A = I`, `B = −mean`).
///
/// # Errors
/// [`Error::TooFewObservations`] for fewer than 4 points, [`Error::NonFinite`] for invalid
/// readings, [`Error::ZeroVector`] when a centred point is exactly at the centre,
/// [`Error::Degenerate`] when the points lie (to working precision) in a plane, so the fit is
/// singular, [`Error::Saturated`] when the sums overflow the type (fixed point).
///
/// ```
/// use attitude::calibration::ellipsoid::calibrate_ellipsoid;
/// use attitude::so3::{Matrix3, Vector3};
/// // Points of the unit sphere distorted by a known scale and offset.
/// let dist = Matrix3::new(2.0, 0.1, 0.0, 0.0, 1.5, 0.2, 0.0, 0.0, 0.8);
/// let off = Vector3::new(0.3, -0.2, 0.5);
/// let mut pts = Vec::new();
/// for i in 0..200 {
///     let (t, f) = (i as f64 * 2.39996, (1.0 - 2.0 * (i as f64 + 0.5) / 200.0).acos());
///     let u = Vector3::new(f.sin() * t.cos(), f.sin() * t.sin(), f.cos());
///     pts.push(dist * u + off);
/// }
/// let cal = calibrate_ellipsoid(&pts, 40).unwrap();
/// for p in &pts {
///     assert!((attitude::so3::norm(&cal.apply(p)) - 1.0).abs() < 1e-9);
/// }
/// ```
pub fn calibrate_ellipsoid<T: Real>(
    points: &[Vector3<T>],
    iterations: usize,
) -> Result<EllipsoidCalibration<T>, Error> {
    if points.len() < 4 {
        return Err(Error::TooFewObservations);
    }
    let w = T::from_f64(1.0 / points.len() as f64);
    let mut mean = Vector3::zeros();
    for p in points {
        if !is_valid_vector(p) {
            return Err(Error::NonFinite);
        }
        mean += p * w;
    }
    let mut at: Matrix3<T> = Matrix3::identity();
    let mut bt = -mean;
    for _ in 0..iterations {
        // Normal equations scaled by 1/n (block means: fixed point keeps every term's bits).
        let (zm, zr) = (Matrix4::<T>::zeros(), Matrix4x3::<T>::zeros());
        let mut m = BlockMean::<T, _>::new(zm, points.len());
        let mut rhs = BlockMean::<T, _>::new(zr, points.len());
        for y in points {
            let p = at * y + bt;
            let r = norm(&p);
            if !is_valid_vector(&p) || !r.is_valid() {
                return Err(Error::Saturated);
            }
            if !(r > T::zero()) {
                return Err(Error::ZeroVector);
            }
            let z = Vector4::new(p.x, p.y, p.z, T::one());
            let t = Vector3::new(p.x / r, p.y / r, p.z / r);
            m.add(z * z.transpose(), zm);
            rhs.add(z * t.transpose(), zr);
        }
        let (m, rhs) = (m.finish(), rhs.finish());
        if !m.iter().all(|v| v.is_valid()) || !rhs.iter().all(|v| v.is_valid()) {
            return Err(Error::Saturated);
        }
        let m = [0, 1, 2, 3].map(|i| [0, 1, 2, 3].map(|j| m[(i, j)]));
        let rhs = [0, 1, 2, 3].map(|i| [0, 1, 2].map(|j| rhs[(i, j)]));
        let x = solve_spd4(&m, &rhs).ok_or(Error::Degenerate)?;
        // Row c of [A | B] is column c of X.
        let a = Matrix3::from_fn(|c, j| x[j][c]);
        let b = Vector3::new(x[3][0], x[3][1], x[3][2]);
        bt = a * bt + b;
        at = a * at;
        if !is_valid_matrix(&at) || !is_valid_vector(&bt) {
            return Err(Error::Saturated);
        }
    }
    Ok(EllipsoidCalibration { a: at, b: bt })
}
