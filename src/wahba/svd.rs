//! A 3×3 singular value decomposition written for [`Real`] (one-sided Jacobi), and the SVD
//! solution of Wahba's problem.
//!
//! **SVD.** One-sided (Hestenes) Jacobi: plane rotations `J` applied on the right, `W ← W J`,
//! `V ← V J`, make the columns of `W = A V` mutually orthogonal; then `W = U Σ` with `σ_i = |w_i|`.
//! For the column pair `(i, j)` with `α = |w_i|²`, `β = |w_j|²`, `γ = w_i·w_j`, the rotation
//! `w_i' = c w_i − s w_j`, `w_j' = s w_i + c w_j` with `t = s/c` the smaller root of
//! `t² + 2ζt − 1 = 0`, `ζ = (β − α)/(2γ)`, makes them orthogonal. It is evaluated as
//! `t = sgn(β − α)·2γ / (|β − α| + hypot(β − α, 2γ))`, which is bounded by 1 and never divides by
//! a small number (safe in fixed point). Cyclic sweeps stop when a sweep rotates nothing, at most
//! [`MAX_SWEEPS`]. `A` is first scaled so that its largest element is 1.
//!
//! **Wahba.** With the attitude profile `B = Σ ŵ_k b_k e_kᵀ = U Σ Vᵀ`, the rotation maximising
//! `tr(R B)` is (course `whabaSVD`) `R = (U diag(1, 1, det U det V) Vᵀ)ᵀ = V diag(1, 1, d) Uᵀ`,
//! `d = det U det V`. It is a proper rotation (`det R = +1`) by construction, also for a rank-2
//! `B` (two pairs).

// Small dense matrices: index loops read like the formulas.
#![allow(clippy::needless_range_loop)]

use super::problem::{attitude_profile, degeneracy_threshold, scaled_profile, WeightedPair};
use crate::so3::{determinant, normalize, Matrix3, Vector3};
use crate::{Error, Real};

/// Cap on the cyclic Jacobi sweeps (a 3×3 converges quadratically; f64 needs 4–6).
pub const MAX_SWEEPS: usize = 16;

/// A singular value decomposition `A = U diag(σ) Vᵀ` of a 3×3 matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Svd3<T> {
    /// Left singular vectors (orthonormal columns).
    pub u: Matrix3<T>,
    /// Singular values, non-negative, in decreasing order.
    pub sigma: Vector3<T>,
    /// Right singular vectors (orthonormal columns).
    pub v: Matrix3<T>,
}

/// Rotates columns `i`, `j` of `w` and `v` so that `w_i ⟂ w_j`; returns whether it rotated.
fn jacobi_pair<T: Real>(w: &mut Matrix3<T>, v: &mut Matrix3<T>, i: usize, j: usize) -> bool {
    let wi = w.column(i).into_owned();
    let wj = w.column(j).into_owned();
    let alpha = wi.dot(&wi);
    let beta = wj.dot(&wj);
    let gamma = wi.dot(&wj);
    if gamma == T::zero() || gamma.abs() <= T::EPSILON * alpha.sqrt() * beta.sqrt() {
        return false;
    }
    let d = beta - alpha;
    let g = gamma + gamma;
    let t = g / (d.abs() + d.hypot(g));
    let t = if d < T::zero() { -t } else { t };
    let c = T::one() / (T::one() + t * t).sqrt();
    let s = c * t;
    if s == T::zero() {
        return false;
    }
    for m in [w, v] {
        let ci = m.column(i).into_owned();
        let cj = m.column(j).into_owned();
        m.set_column(i, &(ci * c - cj * s));
        m.set_column(j, &(ci * s + cj * c));
    }
    true
}

/// A unit vector orthogonal to the unit vector `u` (cross product with the axis least aligned).
fn orthogonal_unit<T: Real>(u: &Vector3<T>) -> Vector3<T> {
    let (ax, ay, az) = (u.x.abs(), u.y.abs(), u.z.abs());
    let axis = if ax <= ay && ax <= az {
        Vector3::x()
    } else if ay <= az {
        Vector3::y()
    } else {
        Vector3::z()
    };
    normalize(&u.cross(&axis)).unwrap_or_else(|_| Vector3::y())
}

/// The SVD of a 3×3 matrix by one-sided Jacobi sweeps (see the [module docs](self)).
///
/// The singular values are non-negative and sorted; `U` is completed to an orthonormal basis
/// when `A` is rank deficient (`u₃ = ±u₁ × u₂`, and an arbitrary `u₂ ⟂ u₁` for rank ≤ 1).
///
/// # Errors
/// [`Error::NonFinite`] for a non-finite or saturated element.
///
/// ```
/// use attitude::so3::Matrix3;
/// use attitude::wahba::svd3;
/// let a = Matrix3::new(2.0, 0.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.0, 1.0);
/// let d = svd3(&a).unwrap();
/// assert_eq!(d.sigma.as_slice(), &[3.0, 2.0, 1.0]);
/// let back = d.u * Matrix3::from_diagonal(&d.sigma) * d.v.transpose();
/// assert!((back - a).abs().max() < 1e-15);
/// ```
pub fn svd3<T: Real>(a: &Matrix3<T>) -> Result<Svd3<T>, Error> {
    if !a.iter().all(|x| x.is_valid()) {
        return Err(Error::NonFinite);
    }
    let mut big = T::zero();
    for x in a.iter() {
        big = big.max(x.abs());
    }
    if big == T::zero() {
        return Ok(Svd3 {
            u: Matrix3::identity(),
            sigma: Vector3::zeros(),
            v: Matrix3::identity(),
        });
    }
    // The largest element becomes 1, or ½ for a type that cannot hold 9: a column's squared
    // norm |w|² (the Jacobi's α, β) reaches ‖A‖²_F ≤ 9 times the square of that element, and a
    // saturated α in I4F28 (range ±8) left two columns unrotated (found by the wahba fuzz
    // target: U 4.3e-6 off orthonormal).
    let half = T::MAX_F64 < 16.0;
    let w0 = a.map(|x| x / big);
    let mut w = if half { w0.map(|x| x * T::HALF) } else { w0 };
    // back to A's singular values (doubled first: 2σ/(2 big) ≤ 3 fits, 2 big may not)
    let unscale = |x: T| if half { (x + x) * big } else { x * big };
    let mut v = Matrix3::identity();
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        rotated |= jacobi_pair(&mut w, &mut v, 0, 1);
        rotated |= jacobi_pair(&mut w, &mut v, 0, 2);
        rotated |= jacobi_pair(&mut w, &mut v, 1, 2);
        if !rotated {
            break;
        }
    }
    // Sort the columns by decreasing norm.
    let mut norms = [0usize, 1, 2].map(|i| {
        let c = w.column(i);
        T::hypot3(c[0], c[1], c[2])
    });
    let mut order = [0usize, 1, 2];
    for i in 0..3 {
        for j in i + 1..3 {
            if norms[j] > norms[i] {
                norms.swap(i, j);
                order.swap(i, j);
            }
        }
    }
    let ws = Matrix3::from_columns(&[w.column(order[0]), w.column(order[1]), w.column(order[2])]);
    let vs = Matrix3::from_columns(&[v.column(order[0]), v.column(order[1]), v.column(order[2])]);
    let w1 = ws.column(0).into_owned();
    let w2 = ws.column(1).into_owned();
    let w3 = ws.column(2).into_owned();
    let u1 = normalize(&w1).unwrap_or_else(|_| Vector3::x());
    // Re-orthogonalise w2 against u1 (it is orthogonal up to rounding) before normalising. In
    // fixed point on its unit vector: the projection's rounding is an absolute LSB or so, which
    // relative to |w2| = σ₂/σ₁ can be large (measured in I8F24: σ₂/σ₁ = 3e-4 left U 1.0e-5 off
    // orthonormal, 170 LSB). Floats round relative to the values, so w2 itself is as good;
    // they keep it (applied to floats, the change moved f64 results that tests pin: the course
    // misalignment replay by 1.3e-15, and a two-attitude degeneracy decision).
    let w2u = if T::INVALID_PROPAGATES {
        Ok(w2)
    } else {
        normalize(&w2)
    };
    let u2 = w2u
        .and_then(|n2| normalize(&(n2 - u1 * u1.dot(&n2))))
        .unwrap_or_else(|_| orthogonal_unit(&u1));
    let mut u3 = u1.cross(&u2);
    let mut s3 = w3.dot(&u3);
    if s3 < T::zero() {
        s3 = -s3;
        u3 = -u3;
    }
    let s1 = w1.dot(&u1);
    let s2 = w2.dot(&u2).max(T::zero());
    Ok(Svd3 {
        u: Matrix3::from_columns(&[u1, u2, u3]),
        sigma: Vector3::new(unscale(s1), unscale(s2), unscale(s3)),
        v: vs,
    })
}

/// The sign (±1) of a determinant that is ±1 up to rounding.
fn det_sign<T: Real>(m: &Matrix3<T>) -> T {
    if determinant(m) < T::zero() {
        -T::one()
    } else {
        T::one()
    }
}

/// The rotation maximising `tr(R B)` for an attitude profile matrix `B` (any positive scale):
/// `R = V diag(1, 1, det U det V) Uᵀ` from `B = U Σ Vᵀ`.
///
/// # Errors
/// [`Error::NonFinite`] for invalid elements; [`Error::ParallelVectors`] when `σ₂ ≤ 64 ε σ₁`
/// (rank < 2: fewer than two independent directions); [`Error::Degenerate`] when
/// `σ₂ + d σ₃ ≤ 64 ε σ₁` (rank 2 or 3 but the optimum is not unique).
pub fn rotation_from_profile_svd<T: Real>(b: &Matrix3<T>) -> Result<Matrix3<T>, Error> {
    let bs = scaled_profile(b)?;
    let d = svd3(&bs)?;
    let tol = degeneracy_threshold::<T>() * d.sigma.x;
    if !(d.sigma.y > tol) {
        return Err(Error::ParallelVectors);
    }
    let sign = det_sign(&d.u) * det_sign(&d.v);
    if !(d.sigma.y + sign * d.sigma.z > tol) {
        return Err(Error::Degenerate);
    }
    let mut v = d.v;
    if sign < T::zero() {
        let c = -v.column(2).into_owned();
        v.set_column(2, &c);
    }
    let r = v * d.u.transpose();
    if !r.iter().all(|x| x.is_valid()) {
        return Err(Error::Saturated);
    }
    Ok(r)
}

/// The SVD solution of Wahba's problem: the rotation `R` (`det R = +1`) minimising
/// `Σ w_k |e_k − R b_k|²` over the pairs (`b_k` = `reference`, `e_k` = `body`, both normalised).
///
/// # Errors
/// As [`attitude_profile`] and [`rotation_from_profile_svd`].
///
/// ```
/// use attitude::so3::{c3, Vector3};
/// use attitude::wahba::{solve_svd, WeightedPair};
/// let r_true = c3(0.3f64);
/// let (a, b) = (Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.6, 0.8));
/// let pairs = [
///     WeightedPair::new(r_true * a, a, 1.0),
///     WeightedPair::new(r_true * b, b, 2.0),
/// ];
/// let r = solve_svd(&pairs).unwrap();
/// assert!((r - r_true).abs().max() < 1e-15);
/// ```
pub fn solve_svd<T: Real>(pairs: &[WeightedPair<T>]) -> Result<Matrix3<T>, Error> {
    rotation_from_profile_svd(&attitude_profile(pairs)?)
}
