//! Renormalisation of a DCM that drifted from orthonormality.

use super::{determinant, frobenius_norm, is_valid_matrix, orthonormality_error, Matrix3, Vector3};
use crate::{Error, Real};

/// Premerlani–Bizard renormalisation (first order, cheap): with rows `x`, `y` and
/// `e = x·y`, `x' = x − (e/2) y`, `y' = y − (e/2) x`, `z' = x' × y'`, and each row scaled by the
/// Taylor approximation `(3 − r·r)/2` of `1/|r|`. An error δ becomes O(δ²); apply it often.
pub fn renormalize_premerlani<T: Real>(r: &Matrix3<T>) -> Matrix3<T> {
    let x = Vector3::new(r[(0, 0)], r[(0, 1)], r[(0, 2)]);
    let y = Vector3::new(r[(1, 0)], r[(1, 1)], r[(1, 2)]);
    let e = x.dot(&y) * T::HALF;
    let xo = x - y * e;
    let yo = y - x * e;
    let zo = xo.cross(&yo);
    let three = T::from_i32(3);
    let scale = |v: Vector3<T>| v * ((three - v.dot(&v)) * T::HALF);
    let (x, y, z) = (scale(xo), scale(yo), scale(zo));
    Matrix3::new(x.x, x.y, x.z, y.x, y.y, y.z, z.x, z.y, z.z)
}

/// The nearest rotation matrix in the Frobenius norm (the orthogonal polar factor), by Newton's
/// iteration `X⁺ = (X + X⁻ᵀ)/2`, which converges quadratically for any `det X > 0`; it stops
/// when an iteration changes `X` by at most a few units of the type's resolution (at most 32
/// iterations). While `X` is far from orthogonal the iteration is scaled (Higham 1986):
/// `X⁺ = (γX + X⁻ᵀ/γ)/2` with `γ = (‖X⁻¹‖_F/‖X‖_F)^{1/2}`, so an ill-conditioned `X` (singular
/// values 1 and 1e-12, say) converges in a handful of steps instead of halving its largest
/// singular value for ~40; once `γ` is within 1 % of 1 it is dropped.
///
/// # Errors
/// [`Error::NonFinite`] for invalid elements, [`Error::NotARotation`] when `det R ≤ 0` (no
/// rotation is near `R`'s orientation class) or `R` is too singular to invert,
/// [`Error::NotConverged`] when the iteration cap is reached with a result that is not
/// orthonormal to 64 units of the type's resolution (`‖XᵀX − I‖_F`).
pub fn orthogonalize<T: Real>(r: &Matrix3<T>) -> Result<Matrix3<T>, Error> {
    if !is_valid_matrix(r) {
        return Err(Error::NonFinite);
    }
    let tol = T::EPSILON * T::from_i32(16);
    let mut x = *r;
    let mut scaled = true;
    for _ in 0..32 {
        let d = determinant(&x);
        if !(d > T::zero()) || !d.is_valid() {
            return Err(Error::NotARotation);
        }
        // X⁻ᵀ = cof(X)/det X, the rows of cof(X) being r2×r3, r3×r1, r1×r2.
        let r1 = Vector3::new(x[(0, 0)], x[(0, 1)], x[(0, 2)]);
        let r2 = Vector3::new(x[(1, 0)], x[(1, 1)], x[(1, 2)]);
        let r3 = Vector3::new(x[(2, 0)], x[(2, 1)], x[(2, 2)]);
        let (a, b, c) = (r2.cross(&r3) / d, r3.cross(&r1) / d, r1.cross(&r2) / d);
        let inv_t = Matrix3::new(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z);
        if scaled {
            let g = (frobenius_norm(&inv_t) / frobenius_norm(&x)).sqrt();
            scaled = g.is_valid() && (g - T::one()).abs() >= T::from_f64(0.01);
            if scaled {
                let next = (x * g + inv_t / g) * T::HALF;
                if !is_valid_matrix(&next) {
                    return Err(Error::NotARotation);
                }
                x = next;
                continue;
            }
        }
        let next = (x + inv_t) * T::HALF;
        if !is_valid_matrix(&next) {
            return Err(Error::NotARotation);
        }
        let step = frobenius_norm(&(next - x));
        x = next;
        if step <= tol {
            return Ok(x);
        }
    }
    // at the cap: fixed-point rounding can keep a converged step just above `tol`, so the result
    // is accepted when it is orthonormal to the type's resolution, and refused otherwise
    if orthonormality_error(&x) <= T::EPSILON * T::from_i32(64) {
        Ok(x)
    } else {
        Err(Error::NotConverged)
    }
}
