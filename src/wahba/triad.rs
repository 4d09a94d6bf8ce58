//! TRIAD: the attitude from two vector observations.

use crate::so3::{norm, normalize, Matrix3, Vector3};
use crate::{Error, Real};

/// One vector observation: its direction in the body frame and in the reference (NED) frame.
/// Lengths do not matter (both are normalised); units only have to agree within a pair's use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VectorPair<T> {
    /// The observed direction in the body frame, `b ≈ R r`.
    pub body: Vector3<T>,
    /// The same direction in the reference frame (NED).
    pub reference: Vector3<T>,
}

impl<T> VectorPair<T> {
    /// A pair from its body and reference vectors.
    pub const fn new(body: Vector3<T>, reference: Vector3<T>) -> Self {
        VectorPair { body, reference }
    }
}

/// Which observation TRIAD fits exactly (the *anchor*); the other only fixes the rotation about
/// the anchor. Anchor the more accurate sensor (the course anchors the magnetometer).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Anchor {
    /// The first pair is matched exactly: `R r₁ = b₁`.
    #[default]
    First,
    /// The second pair is matched exactly: `R r₂ = b₂`.
    Second,
}

/// The orthonormal triad `[t1 t2 t3]` of an anchor `u` and a second direction `v`:
/// `t1 = û`, `t2 = (t1 × v)/|t1 × v|`, `t3 = t1 × t2`.
fn frame<T: Real>(u: &Vector3<T>, v: &Vector3<T>, min_sin: T) -> Result<Matrix3<T>, Error> {
    let t1 = normalize(u)?;
    let v = normalize(v)?;
    let c = t1.cross(&v);
    let n = norm(&c);
    if !(n > min_sin) {
        return Err(Error::ParallelVectors);
    }
    let t2 = Vector3::new(c.x / n, c.y / n, c.z / n);
    let t3 = t1.cross(&t2);
    Ok(Matrix3::from_columns(&[t1, t2, t3]))
}

/// TRIAD: the rotation `R` (NED → body, `b = R r`) from two vector observations.
///
/// With `a` the anchor pair and `o` the other: body triad `t1 = b̂_a`, `t2 = (t1 × b̂_o)/|…|`,
/// `t3 = t1 × t2`; reference triad `s1, s2, s3` the same from `r_a`, `r_o`; then
/// `R = [t1 t2 t3][s1 s2 s3]ᵀ`. `R r_a = b̂_a` holds to rounding, and the other pair is matched
/// in the plane it spans with the anchor. On noise-free data the result is exact.
///
/// The course's TRIAD (magnetometer anchor, body `t2 = (m × a)/|m × a|`) is
/// `triad(&acc_pair, &mag_pair, Anchor::Second)`.
///
/// Cost: 6 square roots (4 normalisations, 2 cross-product normalisations), no trigonometry.
///
/// # Errors
/// [`Error::NonFinite`] for a NaN, infinite or saturated component; [`Error::ZeroVector`] for a
/// zero (or unnormalisable) vector; [`Error::ParallelVectors`] when, in either frame, the sine of
/// the angle between the two directions is at most `√ε` of the type (ε its resolution): below that
/// the rotation about the anchor is not determined to better than about `√ε` radians.
///
/// ```
/// use attitude::so3::{Euler, Vector3};
/// use attitude::wahba::{triad, Anchor, VectorPair};
/// let r_true = Euler::new(0.3, -0.2, 1.1f64).to_dcm();
/// let g = Vector3::new(0.0, 0.0, 1.0);
/// let h = Vector3::new(0.5, 0.1, 0.85);
/// let acc = VectorPair::new(r_true * g, g);
/// let mag = VectorPair::new(r_true * h, h);
/// let r = triad(&acc, &mag, Anchor::Second).unwrap();
/// assert!((r - r_true).abs().max() < 1e-15);
/// assert_eq!(
///     triad(&acc, &VectorPair::new(acc.body * 2.0, g), Anchor::First),
///     Err(attitude::Error::ParallelVectors)
/// );
/// ```
pub fn triad<T: Real>(
    first: &VectorPair<T>,
    second: &VectorPair<T>,
    anchor: Anchor,
) -> Result<Matrix3<T>, Error> {
    let (a, o) = match anchor {
        Anchor::First => (first, second),
        Anchor::Second => (second, first),
    };
    let min_sin = T::from_f64(libm::sqrt(T::EPSILON_F64));
    let t = frame(&a.body, &o.body, min_sin)?;
    let s = frame(&a.reference, &o.reference, min_sin)?;
    let r = t * s.transpose();
    if r.iter().all(|e| e.is_valid()) {
        Ok(r)
    } else {
        Err(Error::Saturated)
    }
}
