//! Wahba's problem: weighted vector pairs, their attitude profile matrix and the degeneracy checks.
//!
//! Given pairs `(b_k, e_k)` with weights `w_k > 0`, find the rotation `R` (`det R = +1`) that
//! minimises `L(R) = Σ_k w_k |e_k − R b_k|²` (the course's `whabaSVD` convention: `R` maps the
//! vectors `b_k` onto the vectors `e_k`). Here `b_k` is a pair's `reference` and `e_k` its `body`
//! vector: for attitude determination with this crate's DCM (`v_b = R v_n`), the NED reference
//! directions and the body readings. With unit vectors `L(R) = 2 Σ w_k − 2 tr(R B)`, where
//!
//! `B = Σ_k ŵ_k b̂_k ê_kᵀ` (the attitude profile matrix, weights normalised to `Σ ŵ_k = 1`),
//!
//! so every optimal solver maximises `tr(R B)`. Both solvers of this module start from `B`.
//!
//! Degenerate inputs are refused with a typed [`Error`]:
//! [`Error::TooFewObservations`] (fewer than two pairs), [`Error::InvalidWeight`] (a weight that is
//! zero, negative or not finite), [`Error::NonFinite`] (a non-finite or saturated component),
//! [`Error::ZeroVector`] (a vector that cannot be normalised), [`Error::ParallelVectors`] (the
//! references, or the body vectors, span fewer than two independent directions, or `B` has
//! rank < 2), [`Error::Degenerate`] (the optimum is not unique, e.g. the body vectors are a
//! mirror image of the references).

use crate::so3::{is_valid_vector, normalize, Matrix3, Vector3};
use crate::{Error, Real};

/// One weighted observation of Wahba's problem: the rotation sought maps `reference` onto
/// `body`, and the pair counts with `weight` in the loss `Σ w |body − R reference|²` (the same
/// roles and order as TRIAD's `VectorPair`: `body ≈ R reference`, `R` NED → body). In the
/// course's `whabaSVD` naming, `reference` is `b` (the vector to rotate), `body` is `e`.
///
/// The vectors are directions: any length is accepted and normalised (a zero vector is an error).
/// Nothing requires them to be NED and body vectors: any two frames work (the misalignment solver
/// maps body vectors onto body vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightedPair<T> {
    /// The observation, `e_k ≈ R b_k` (for attitude: the body reading).
    pub body: Vector3<T>,
    /// The vector to rotate, `b_k` (for attitude: the NED reference direction).
    pub reference: Vector3<T>,
    /// Relative weight `w_k > 0` (e.g. `1/σ_k²`); only ratios matter.
    pub weight: T,
}

impl<T: Real> WeightedPair<T> {
    /// A pair with `body ≈ R reference`, weighted by `weight`.
    pub fn new(body: Vector3<T>, reference: Vector3<T>, weight: T) -> Self {
        WeightedPair {
            body,
            reference,
            weight,
        }
    }
}

/// Relative threshold below which a singular value, a cross product of unit vectors or an
/// eigenvalue gap counts as zero: 64 units of the type's resolution (`1.4e-14` in f64, `7.6e-6`
/// in f32, `3.8e-6` in I8F24). Rounding of unit vectors and of `B` stays a few units below it.
pub(crate) fn degeneracy_threshold<T: Real>() -> T {
    T::EPSILON * T::from_i32(64)
}

/// Checks that unit vectors span at least two directions: with `a` the first of them, some
/// other must have `|a × v| > threshold` (if all were parallel to `a`, all are parallel).
pub(crate) fn spans_two_directions<T: Real, I: Iterator<Item = Vector3<T>>>(mut units: I) -> bool {
    let Some(a) = units.next() else {
        return false;
    };
    let tol = degeneracy_threshold::<T>();
    units.any(|v| {
        let c = a.cross(&v);
        c.x.abs() > tol || c.y.abs() > tol || c.z.abs() > tol
    })
}

/// Validates the pairs and returns the attitude profile matrix `B = Σ ŵ_k b̂_k ê_kᵀ`
/// (`ŵ_k = w_k / Σ w`, unit vectors). Its scale is at most 1 per element, so it is safe in fixed
/// point for any number of pairs.
///
/// # Errors
/// See the [module documentation](self): `TooFewObservations`, `InvalidWeight`, `NonFinite`,
/// `ZeroVector`, `ParallelVectors` (references or body vectors all parallel).
///
/// ```
/// use attitude::so3::Vector3;
/// use attitude::wahba::{attitude_profile, WeightedPair};
/// let pairs = [
///     WeightedPair::new(Vector3::y(), Vector3::x(), 1.0),
///     WeightedPair::new(Vector3::z(), Vector3::z(), 3.0),
/// ];
/// let b = attitude_profile(&pairs).unwrap();
/// assert_eq!(b[(0, 1)], 0.25); // ŵ_1 b_1x e_1y
/// assert_eq!(b[(2, 2)], 0.75);
/// ```
pub fn attitude_profile<T: Real>(pairs: &[WeightedPair<T>]) -> Result<Matrix3<T>, Error> {
    if pairs.len() < 2 {
        return Err(Error::TooFewObservations);
    }
    // Pass 1: validate, and find the total weight.
    let mut max_w = T::zero();
    for p in pairs {
        if !is_valid_vector(&p.reference) || !is_valid_vector(&p.body) {
            return Err(Error::NonFinite);
        }
        if !p.weight.is_valid() || !(p.weight > T::zero()) {
            return Err(Error::InvalidWeight);
        }
        max_w = max_w.max(p.weight);
    }
    // Mean of the weights relative to the largest one, in (0, 1]: no sum can leave a
    // fixed-point range, whatever the number of pairs.
    let inv_n = T::from_f64(1.0 / pairs.len() as f64);
    let rel = |w: T| w / max_w * inv_n;
    let mut total = T::zero();
    for p in pairs {
        total += rel(p.weight);
    }
    if !total.is_valid() || !(total > T::zero()) {
        return Err(Error::InvalidWeight);
    }
    // A zero reference is reported by pass 2; here it only reads as the zero vector.
    let src_span = spans_two_directions(
        pairs
            .iter()
            .map(|p| normalize(&p.reference).unwrap_or_else(|_| Vector3::zeros())),
    );
    // Pass 2: accumulate B (and find zero / parallel body vectors on the way).
    let mut b = Matrix3::zeros();
    let mut first_body: Option<Vector3<T>> = None;
    let mut tgt_span = false;
    let tol = degeneracy_threshold::<T>();
    for p in pairs {
        let s = normalize(&p.reference)?;
        let e = normalize(&p.body)?;
        match first_body {
            None => first_body = Some(e),
            Some(a) => {
                let c = a.cross(&e);
                if c.x.abs() > tol || c.y.abs() > tol || c.z.abs() > tol {
                    tgt_span = true;
                }
            }
        }
        let w = rel(p.weight) / total;
        b += (s * w) * e.transpose();
    }
    if !src_span || !tgt_span {
        return Err(Error::ParallelVectors);
    }
    if !b.iter().all(|x| x.is_valid()) {
        return Err(Error::Saturated);
    }
    Ok(b)
}

/// `B / max|B_ij|`: the optimal rotation does not depend on the scale of `B`, and a largest
/// element of one keeps fixed-point products away from underflow and overflow.
///
/// # Errors
/// [`Error::NonFinite`] for invalid elements, [`Error::ParallelVectors`] for `B = 0`.
pub(crate) fn scaled_profile<T: Real>(b: &Matrix3<T>) -> Result<Matrix3<T>, Error> {
    if !b.iter().all(|x| x.is_valid()) {
        return Err(Error::NonFinite);
    }
    let mut big = T::zero();
    for x in b.iter() {
        big = big.max(x.abs());
    }
    if !(big > T::zero()) {
        return Err(Error::ParallelVectors);
    }
    Ok(b.map(|x| x / big))
}
