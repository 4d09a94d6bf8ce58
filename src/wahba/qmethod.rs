//! Davenport's q-method: the optimal quaternion is the eigenvector of the largest eigenvalue of
//! a symmetric 4×4 matrix, found here by cyclic Jacobi rotations written for [`Real`].
//!
//! With the attitude profile `B = Σ ŵ_k b_k e_kᵀ` (references `b`, body vectors `e`; see
//! [`attitude_profile`]), `σ = tr B`, `S = B + Bᵀ` and `z = Σ ŵ_k e_k × b_k =
//! [B₃₂ − B₂₃, B₁₃ − B₃₁, B₂₁ − B₁₂]`, the gain `tr(R B)` of the rotation of a unit quaternion
//! `q = [q₀, q_v]` is the quadratic form `qᵀ K q` of
//!
//! `K = [[σ, zᵀ], [z, S − σ I]]` (scalar first),
//!
//! so the optimum is the unit eigenvector of `K`'s largest eigenvalue `λ_max = σ₁ + σ₂ + d σ₃`
//! (the signed singular values of `B`). The rotation it represents is
//! `R = (q₀² − |q_v|²) I + 2 q_v q_vᵀ − 2 q₀ [q_v×]`, which maps references onto body vectors; in the crate's
//! quaternion convention (Hamilton, scalar first, [`Quaternion::to_dcm`] gives `R`) it is
//! `[q₀, q_v]` itself.
//!
//! The Jacobi eigen-solver: for the pair `(p, q)`, `t = sgn(d)·2a_pq/(|d| + hypot(d, 2a_pq))`,
//! `d = a_qq − a_pp` (bounded by 1, no division by a small number), `c = 1/√(1 + t²)`, `s = c t`;
//! cyclic sweeps over the six pairs until a sweep rotates nothing, at most [`MAX_SWEEPS`].

// Small dense matrices: index loops read like the formulas.
#![allow(clippy::needless_range_loop)]

use super::problem::{attitude_profile, degeneracy_threshold, scaled_profile, WeightedPair};
use crate::so3::{Matrix3, Quaternion};
use crate::{Error, Real};

/// Cap on the cyclic Jacobi sweeps of the 4×4 eigen-solver.
pub const MAX_SWEEPS: usize = 20;

/// Eigen-decomposition of a symmetric 4×4 matrix by cyclic Jacobi rotations: returns the
/// eigenvalues (unsorted, the diagonal at the end) and the eigenvectors as the columns of `v`.
///
/// Only the upper triangle and diagonal of `a` are read.
pub fn symmetric_eigen4<T: Real>(a: &[[T; 4]; 4]) -> ([T; 4], [[T; 4]; 4]) {
    let mut m = *a;
    for i in 0..4 {
        for j in 0..i {
            m[i][j] = m[j][i];
        }
    }
    let z = T::zero();
    let o = T::one();
    let mut v = [[o, z, z, z], [z, o, z, z], [z, z, o, z], [z, z, z, o]];
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..3 {
            for q in p + 1..4 {
                let apq = m[p][q];
                if apq == z || apq.abs() <= T::EPSILON * (m[p][p].abs() * m[q][q].abs()).sqrt() {
                    continue;
                }
                let d = m[q][q] - m[p][p];
                let g = apq + apq;
                let t = g / (d.abs() + d.hypot(g));
                let t = if d < z { -t } else { t };
                let c = o / (o + t * t).sqrt();
                let s = c * t;
                if s == z {
                    continue;
                }
                rotated = true;
                // m ← Jᵀ m J with J the rotation in the (p, q) plane.
                for row in m.iter_mut() {
                    let (x, y) = (row[p], row[q]);
                    row[p] = c * x - s * y;
                    row[q] = s * x + c * y;
                }
                for k in 0..4 {
                    let (x, y) = (m[p][k], m[q][k]);
                    m[p][k] = c * x - s * y;
                    m[q][k] = s * x + c * y;
                }
                m[p][q] = z;
                m[q][p] = z;
                for row in v.iter_mut() {
                    let (x, y) = (row[p], row[q]);
                    row[p] = c * x - s * y;
                    row[q] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    ([m[0][0], m[1][1], m[2][2], m[3][3]], v)
}

/// Davenport's `K` (scalar first) of an attitude profile matrix `B`.
pub fn davenport_k<T: Real>(b: &Matrix3<T>) -> [[T; 4]; 4] {
    let sigma = b[(0, 0)] + b[(1, 1)] + b[(2, 2)];
    let z = [
        b[(2, 1)] - b[(1, 2)],
        b[(0, 2)] - b[(2, 0)],
        b[(1, 0)] - b[(0, 1)],
    ];
    let mut k = [[T::zero(); 4]; 4];
    k[0][0] = sigma;
    for i in 0..3 {
        k[0][i + 1] = z[i];
        k[i + 1][0] = z[i];
        for j in 0..3 {
            k[i + 1][j + 1] = b[(i, j)] + b[(j, i)];
        }
        k[i + 1][i + 1] -= sigma;
    }
    k
}

/// The optimal quaternion for an attitude profile matrix `B` (any positive scale): the unit
/// eigenvector of Davenport's `K` for its largest eigenvalue, with `w ≥ 0`;
/// `q.to_dcm()` is the rotation mapping references onto body vectors.
///
/// # Errors
/// [`Error::NonFinite`] for invalid elements, [`Error::ParallelVectors`] for `B = 0`,
/// [`Error::Degenerate`] when the two largest eigenvalues are closer than `2·64 ε λ_max`
/// (the optimum is not unique: rank < 2, or a mirror-image configuration).
pub fn quaternion_from_profile<T: Real>(b: &Matrix3<T>) -> Result<Quaternion<T>, Error> {
    let bs = scaled_profile(b)?;
    let (lam, v) = symmetric_eigen4(&davenport_k(&bs));
    let mut best = 0;
    for i in 1..4 {
        if lam[i] > lam[best] {
            best = i;
        }
    }
    let mut second: Option<T> = None;
    for (i, l) in lam.iter().enumerate() {
        if i != best {
            second = Some(match second {
                Some(s) => s.max(*l),
                None => *l,
            });
        }
    }
    let gap = lam[best] - second.unwrap_or(lam[best]);
    let scale = lam[best].abs().max(T::one());
    if !(gap > degeneracy_threshold::<T>() * T::TWO * scale) {
        return Err(Error::Degenerate);
    }
    Quaternion::new(v[0][best], v[1][best], v[2][best], v[3][best]).normalized()
}

/// Davenport's q-method solution of Wahba's problem: the unit quaternion (crate convention,
/// `w ≥ 0`) whose [`Quaternion::to_dcm`] is the rotation minimising `Σ w_k |e_k − R b_k|²`.
///
/// # Errors
/// As [`attitude_profile`] and [`quaternion_from_profile`].
///
/// ```
/// use attitude::so3::{c1, Vector3};
/// use attitude::wahba::{solve_q_method, WeightedPair};
/// let r_true = c1(-0.7f64);
/// let (a, b) = (Vector3::new(1.0, 2.0, 0.0), Vector3::new(0.0, 0.0, 1.0));
/// let pairs = [WeightedPair::new(r_true * a, a, 1.0), WeightedPair::new(r_true * b, b, 1.0)];
/// let q = solve_q_method(&pairs).unwrap();
/// assert!((q.to_dcm() - r_true).abs().max() < 1e-15);
/// ```
pub fn solve_q_method<T: Real>(pairs: &[WeightedPair<T>]) -> Result<Quaternion<T>, Error> {
    quaternion_from_profile(&attitude_profile(pairs)?)
}

/// [`solve_q_method`] as a rotation matrix (`q.to_dcm()`).
///
/// # Errors
/// As [`solve_q_method`].
pub fn solve_q_method_dcm<T: Real>(pairs: &[WeightedPair<T>]) -> Result<Matrix3<T>, Error> {
    Ok(solve_q_method(pairs)?.to_dcm())
}
