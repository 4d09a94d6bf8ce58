//! The misalignment between a primary (accelerometer) and a secondary (magnetometer) sensor.
//!
//! **Convention.** The secondary sensor's axes are rotated against the primary's:
//! `s_meas = R_mis · s_true` (both in body coordinates), so the aligned magnetometer is
//! `R_misᵀ m` (what the filter applies). The inertial references `p_n` (primary, e.g. gravity
//! "down") and `s_n` (secondary, the magnetic field) enter only through their angle — the
//! magnetic dip: a common rotation of both cancels, so the declination does not matter and a
//! wrong dip biases the result.
//!
//! **Iterated solver** ([`solve_iterated`], course `AlignPrimarySecondary`). All vectors are
//! normalised; start with `R = I`; one iteration:
//! 1. correct the secondaries with the current estimate, `ŝ_k = Rᵀ s_meas,k`;
//! 2. per sample, solve the two-vector Wahba problem (weights ½, ½) mapping `(p_n, s_n)` onto
//!    `(p_b,k, ŝ_k)`, giving the attitude `R_k`;
//! 3. predict the true secondary, `s̃_k = R_k s_n`;
//! 4. the new `R` is the n-vector Wahba solution (weights `1/n`) mapping the `s̃_k` onto the
//!    measured `s_meas,k`.
//!
//! It stops when `‖R − R_old‖_F < tolerance` or at the iteration cap. Convergence is linear
//! (about 0.8 per iteration on the course data, which reaches `1e-15` in f64 after 160–162
//! iterations here and 163 in the course's run; the error after a given number of iterations
//! matches the course's to 1e-15).
//!
//! **Gauss–Newton solver** ([`solve_gauss_newton`], beyond the course). The dip is the only
//! information, so every sample gives one scalar constraint
//! `f_k(R) = p_b,k · (Rᵀ s_meas,k) − p_n · s_n = 0`. Writing the update as
//! `R⁺ᵀ = expm(−[δ×]) Rᵀ` and `r_k = Rᵀ s_meas,k`, `f_k ≈ f_k + (p_b,k × r_k)·δ`: a 3-parameter
//! linear least-squares step `δ = −(JᵀJ)⁻¹Jᵀf`, repeated to convergence: 4–8 iterations
//! instead of ~160, each as cheap as one of the iterated solver's without its 100 per-sample
//! SVDs (measured on the course data, release build: about 300× faster in every scalar type). On noise-free data both solvers are exact; on noisy data they are two
//! slightly different estimators of the same quantity (mean errors 0.204° and 0.203° over 20
//! seeds in the course's setting).

// Small dense matrices: index loops read like the formulas.
#![allow(clippy::needless_range_loop)]

use super::BlockMean;
use crate::so3::{frobenius_norm, is_valid_vector, normalize, rexp, Matrix3, Vector3};
use crate::wahba::problem::spans_two_directions;
use crate::wahba::rotation_from_profile_svd;
use crate::{Error, Real};

/// Stopping rule of the misalignment solvers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MisalignmentConfig<T> {
    /// Stop when the update `‖R − R_old‖_F` (iterated) or `|δ|` (Gauss–Newton) is below this.
    pub tolerance: T,
    /// Iteration cap (the solver stops there and reports `converged = false`).
    pub max_iterations: usize,
}

impl<T: Real> MisalignmentConfig<T> {
    /// The default tolerance of the type: `1e-15` for f64 (the course's value, 4.5 ε), and
    /// `16 ε` otherwise (f32 `1.9e-6`, I8F24 `9.5e-7`) — the update of a converged iteration in
    /// those types is rounding noise of a few ε, which this stays above.
    pub fn default_tolerance() -> T {
        if T::EPSILON_F64 <= f64::EPSILON {
            T::from_f64(1e-15)
        } else {
            T::EPSILON * T::from_i32(16)
        }
    }
}

impl<T: Real> Default for MisalignmentConfig<T> {
    /// [`MisalignmentConfig::default_tolerance`] and a cap of 1000 iterations (the course's).
    fn default() -> Self {
        MisalignmentConfig {
            tolerance: Self::default_tolerance(),
            max_iterations: 1000,
        }
    }
}

/// The estimated misalignment and how the solver got there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Misalignment<T> {
    /// `R_mis`: measured secondary `= R_mis ·` true secondary; align with `R_misᵀ m`.
    pub r_mis: Matrix3<T>,
    /// Iterations performed (updates of the estimate).
    pub iterations: usize,
    /// Whether the last update was below the tolerance (false: stopped at the cap).
    pub converged: bool,
    /// Size of the last update (`‖R − R_old‖_F`, or `|δ|` for Gauss–Newton).
    pub last_step: T,
    /// RMS of the dip residuals `p̂_b,k · (R_misᵀ ŝ_meas,k) − p̂_n · ŝ_n` (see [`dip_residual_rms`]).
    pub residual: T,
}

impl<T: Real> Misalignment<T> {
    /// The aligned secondary reading `R_misᵀ m` (what a filter should use).
    pub fn align(&self, m: &Vector3<T>) -> Vector3<T> {
        self.r_mis.transpose() * m
    }
}

/// The inertial references for a magnetic dip (inclination) `dip` in radians, in the course's
/// convention: primary `p_n = [0, 0, 1]` (gravity direction, "down" in NED) and secondary
/// `s_n = [cos dip, 0, sin dip]` (the declination is irrelevant and set to zero).
///
/// An accelerometer measuring specific force reads "up" at rest; pair such data with
/// `p_n = [0, 0, −1]` instead (the angle between the references is what matters).
pub fn references_from_dip<T: Real>(dip: T) -> (Vector3<T>, Vector3<T>) {
    let (s, c) = dip.sin_cos();
    (
        Vector3::new(T::zero(), T::zero(), T::one()),
        Vector3::new(c, T::zero(), s),
    )
}

/// Normalised, validated inputs.
struct Unit<T> {
    p_n: Vector3<T>,
    s_n: Vector3<T>,
    cos_ref: T,
}

fn check_inputs<T: Real>(
    primary: &[Vector3<T>],
    secondary: &[Vector3<T>],
    p_ref: &Vector3<T>,
    s_ref: &Vector3<T>,
) -> Result<Unit<T>, Error> {
    if primary.len() != secondary.len() {
        return Err(Error::LengthMismatch);
    }
    if primary.len() < 2 {
        return Err(Error::TooFewObservations);
    }
    let p_n = normalize(p_ref)?;
    let s_n = normalize(s_ref)?;
    if !spans_two_directions([p_n, s_n].into_iter()) {
        return Err(Error::ParallelVectors);
    }
    for (p, s) in primary.iter().zip(secondary) {
        if !is_valid_vector(p) || !is_valid_vector(s) {
            return Err(Error::NonFinite);
        }
        let (p, s) = (normalize(p)?, normalize(s)?);
        if !spans_two_directions([p, s].into_iter()) {
            return Err(Error::ParallelVectors);
        }
    }
    // The per-sample solutions fix R up to a rotation about the primary, so the primaries must
    // span two directions (and the secondaries, for the n-vector problem).
    let units = |v: &[Vector3<T>]| {
        spans_two_directions(
            v.iter()
                .map(|x| normalize(x).unwrap_or_else(|_| Vector3::zeros())),
        )
    };
    if !units(primary) || !units(secondary) {
        return Err(Error::ParallelVectors);
    }
    Ok(Unit {
        p_n,
        s_n,
        cos_ref: p_n.dot(&s_n),
    })
}

/// RMS over the samples of the dip residual `p̂_b,k · (Rᵀ ŝ_meas,k) − p̂_n · ŝ_n` (the cosine of
/// the measured angle between primary and aligned secondary minus that of the references) for a
/// candidate misalignment `r_mis`; `r_mis = I` gives the residual before calibration.
///
/// # Errors
/// As [`solve_iterated`] (input validation).
pub fn dip_residual_rms<T: Real>(
    primary: &[Vector3<T>],
    secondary: &[Vector3<T>],
    p_ref: &Vector3<T>,
    s_ref: &Vector3<T>,
    r_mis: &Matrix3<T>,
) -> Result<T, Error> {
    let u = check_inputs(primary, secondary, p_ref, s_ref)?;
    Ok(residual_rms(primary, secondary, &u, r_mis))
}

fn residual_rms<T: Real>(
    primary: &[Vector3<T>],
    secondary: &[Vector3<T>],
    u: &Unit<T>,
    r: &Matrix3<T>,
) -> T {
    let rt = r.transpose();
    let residual = |p: &Vector3<T>, s: &Vector3<T>| {
        // Validated by check_inputs: normalisation cannot fail.
        let p = normalize(p).unwrap_or_else(|_| Vector3::zeros());
        let s = normalize(s).unwrap_or_else(|_| Vector3::zeros());
        p.dot(&(rt * s)) - u.cos_ref
    };
    // Scale by the largest residual so that squares do not underflow in fixed point.
    let mut big = T::zero();
    for (p, s) in primary.iter().zip(secondary) {
        big = big.max(residual(p, s).abs());
    }
    if big == T::zero() {
        return big;
    }
    // Mean of the squares (block mean: no sum that could exceed a fixed-point range).
    let mut acc = BlockMean::<T, T>::new(T::zero(), primary.len());
    for (p, s) in primary.iter().zip(secondary) {
        let q = residual(p, s) / big;
        acc.add(q * q, T::zero());
    }
    let acc = acc.finish();
    big * acc.sqrt()
}

/// The course's iterated Wahba solver for `R_mis` (see the [module docs](self)).
///
/// `primary[k]` and `secondary[k]` are simultaneous body readings (any length; normalised),
/// `p_ref` and `s_ref` the inertial reference directions (any scale; only their angle matters).
///
/// # Errors
/// [`Error::LengthMismatch`], [`Error::TooFewObservations`] (fewer than 2 samples),
/// [`Error::NonFinite`], [`Error::ZeroVector`], [`Error::ParallelVectors`] (references parallel,
/// a sample's primary parallel to its secondary, or all primaries / all secondaries parallel),
/// [`Error::Degenerate`] when the attitudes do not vary enough to see all three axes of `R_mis`
/// (the Gauss–Newton normal matrix at the result is singular to working precision), and the
/// errors of [`rotation_from_profile_svd`] should an intermediate problem degenerate.
///
/// ```
/// use attitude::calibration::misalignment::{references_from_dip, solve_iterated, MisalignmentConfig};
/// use attitude::so3::{rexp, Vector3};
/// let r_mis = rexp(&Vector3::new(0.02, -0.01, 0.03), 1.0f64);
/// let (p_n, s_n) = references_from_dip(60f64.to_radians());
/// let (mut pb, mut sb) = (Vec::new(), Vec::new());
/// for k in 0..30 {
///     let r = rexp(&Vector3::new(0.3 * k as f64, 1.0 - 0.1 * k as f64, 0.5), 1.0);
///     pb.push(r * p_n);
///     sb.push(r_mis * (r * s_n));
/// }
/// let m = solve_iterated(&pb, &sb, &p_n, &s_n, &MisalignmentConfig::default()).unwrap();
/// assert!((m.r_mis - r_mis).abs().max() < 1e-13);
/// ```
pub fn solve_iterated<T: Real>(
    primary: &[Vector3<T>],
    secondary: &[Vector3<T>],
    p_ref: &Vector3<T>,
    s_ref: &Vector3<T>,
    config: &MisalignmentConfig<T>,
) -> Result<Misalignment<T>, Error> {
    let u = check_inputs(primary, secondary, p_ref, s_ref)?;
    let n = primary.len();
    let half = T::HALF;
    let mut r = Matrix3::identity();
    let mut iterations = 0;
    let mut converged = false;
    let mut last_step = T::zero();
    while iterations < config.max_iterations {
        let rt = r.transpose();
        let zero = Matrix3::zeros();
        let mut b = BlockMean::<T, _>::new(zero, n);
        for (p, s) in primary.iter().zip(secondary) {
            let p = normalize(p)?;
            let s = normalize(s)?;
            let s_hat = rt * s;
            // Two-vector problem: (p_n, s_n) → (p_b, ŝ), weights ½.
            let b2 = (u.p_n * half) * p.transpose() + (u.s_n * half) * s_hat.transpose();
            let rk = rotation_from_profile_svd(&b2)?;
            let s_tilde = rk * u.s_n;
            // n-vector problem: s̃_k → s_meas,k, weights 1/n.
            b.add(s_tilde * s.transpose(), zero);
        }
        let next = rotation_from_profile_svd(&b.finish())?;
        last_step = frobenius_norm(&(next - r));
        r = next;
        iterations += 1;
        if last_step < config.tolerance {
            converged = true;
            break;
        }
    }
    // The iteration settles on some rotation even when the data cannot determine one (e.g. two
    // attitudes: two equations for three unknowns); the criterion of the Gauss–Newton solver
    // tells: the normal matrix at the result must be positive definite.
    let (h, _) = normal_equations(primary, secondary, &u, &r)?;
    if solve_spd3(&h, &Vector3::zeros()).is_none() {
        return Err(Error::Degenerate);
    }
    Ok(Misalignment {
        r_mis: r,
        iterations,
        converged,
        last_step,
        residual: residual_rms(primary, secondary, &u, &r),
    })
}

/// Solves a symmetric positive definite 3×3 system by Cholesky (Jacobi-scaled first, so the
/// scale of `h` does not matter); `None` when it is not positive definite to working precision.
pub(crate) fn solve_spd3<T: Real>(h: &Matrix3<T>, g: &Vector3<T>) -> Option<Vector3<T>> {
    let mut d = [T::zero(); 3];
    for i in 0..3 {
        if !(h[(i, i)] > T::zero()) {
            return None;
        }
        d[i] = T::one() / h[(i, i)].sqrt();
    }
    let mut a = Matrix3::from_fn(|i, j| h[(i, j)] * d[i] * d[j]);
    let tol = T::EPSILON * T::from_i32(64);
    // In-place Cholesky, lower triangle.
    for j in 0..3 {
        let mut s = a[(j, j)];
        for k in 0..j {
            s -= a[(j, k)] * a[(j, k)];
        }
        if !(s > tol) {
            return None;
        }
        let l = s.sqrt();
        a[(j, j)] = l;
        for i in j + 1..3 {
            let mut t = a[(i, j)];
            for k in 0..j {
                t -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = t / l;
        }
    }
    let mut y = Vector3::new(g.x * d[0], g.y * d[1], g.z * d[2]);
    for i in 0..3 {
        let mut t = y[i];
        for k in 0..i {
            t -= a[(i, k)] * y[k];
        }
        y[i] = t / a[(i, i)];
    }
    for i in (0..3).rev() {
        let mut t = y[i];
        for k in i + 1..3 {
            t -= a[(k, i)] * y[k];
        }
        y[i] = t / a[(i, i)];
    }
    let x = Vector3::new(y.x * d[0], y.y * d[1], y.z * d[2]);
    if is_valid_vector(&x) {
        Some(x)
    } else {
        None
    }
}

/// The Gauss–Newton normal equations of the dip constraints at `r` (block means over the
/// samples): `JᵀJ = mean(j jᵀ)` and `Jᵀf = mean(j f)` with `f = p_b · (Rᵀ s) − cos_ref` and
/// `j = p_b × (Rᵀ s)`. `JᵀJ` is singular exactly when the attitudes leave a direction of
/// `R_mis` unobserved.
fn normal_equations<T: Real>(
    primary: &[Vector3<T>],
    secondary: &[Vector3<T>],
    u: &Unit<T>,
    r: &Matrix3<T>,
) -> Result<(Matrix3<T>, Vector3<T>), Error> {
    let rt = r.transpose();
    let (zm, zv) = (Matrix3::zeros(), Vector3::zeros());
    let mut h = BlockMean::<T, _>::new(zm, primary.len());
    let mut g = BlockMean::<T, _>::new(zv, primary.len());
    for (p, s) in primary.iter().zip(secondary) {
        let p = normalize(p)?;
        let rs = rt * normalize(s)?;
        let f = p.dot(&rs) - u.cos_ref;
        let j = p.cross(&rs);
        h.add(j * j.transpose(), zm);
        g.add(j * f, zv);
    }
    Ok((h.finish(), g.finish()))
}

/// Gauss–Newton on the per-sample dip constraints `p_b,k · (R_misᵀ s_meas,k) = p_n · s_n`
/// (see the [module docs](self)), from `R = I`. Same inputs, errors and result as
/// [`solve_iterated`]; `last_step` is `|δ|` of the last step and `tolerance` applies to it. It
/// also stops, as converged, at the rounding floor of the type: when a step is not smaller than
/// the one before (Gauss–Newton steps shrink until rounding dominates) or leaves `R` unchanged
/// (in I8F24 on the course data this happens at 17 LSB, after 4 steps).
///
/// # Errors
/// As [`solve_iterated`], and [`Error::Degenerate`] when the normal matrix `JᵀJ` is singular
/// (the attitudes do not vary enough to see all three axes of `R_mis`) or a step exceeds half a
/// turn (the linearisation fails: the data do not determine `R_mis`); [`Error::NotARotation`] if
/// the result drifted from a rotation by more than `1e-3` (plus 1024 ε).
pub fn solve_gauss_newton<T: Real>(
    primary: &[Vector3<T>],
    secondary: &[Vector3<T>],
    p_ref: &Vector3<T>,
    s_ref: &Vector3<T>,
    config: &MisalignmentConfig<T>,
) -> Result<Misalignment<T>, Error> {
    let u = check_inputs(primary, secondary, p_ref, s_ref)?;
    let mut r: Matrix3<T> = Matrix3::identity();
    let mut iterations = 0;
    let mut converged = false;
    let mut last_step = T::zero();
    while iterations < config.max_iterations {
        let (h, g) = normal_equations(primary, secondary, &u, &r)?;
        let delta = -solve_spd3(&h, &g).ok_or(Error::Degenerate)?;
        let step = T::hypot3(delta.x, delta.y, delta.z);
        // A step of more than half a turn (or an unrepresentable one) means the linearisation
        // does not hold: the data do not determine R_mis (seen by fuzzing on two attitudes in
        // I8F24, where it produced a non-rotation).
        if !step.is_valid() || step > T::FRAC_PI_2 * T::TWO {
            return Err(Error::Degenerate);
        }
        // R⁺ᵀ = expm(−[δ×]) Rᵀ, i.e. R⁺ = R expm(−[δ×])ᵀ.
        let next = r * rexp(&delta, T::one()).transpose();
        iterations += 1;
        // Rounding floor: the step no longer shrinks, or no longer changes R.
        let floor = (iterations > 1 && step >= last_step) || next == r;
        last_step = step;
        r = next;
        if !(step >= config.tolerance) || floor {
            converged = step.is_valid();
            break;
        }
    }
    if !r.iter().all(|x| x.is_valid()) {
        return Err(Error::Saturated);
    }
    // The product of increments must still be a rotation (to the type's rounding).
    let drift = crate::so3::orthonormality_error(&r);
    if !(drift <= T::from_f64(1e-3 + 1024.0 * T::EPSILON_F64)) {
        return Err(Error::NotARotation);
    }
    Ok(Misalignment {
        r_mis: r,
        iterations,
        converged,
        last_step,
        residual: residual_rms(primary, secondary, &u, &r),
    })
}
