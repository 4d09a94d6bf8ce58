//! Small quaternion and vector kernels on plain arrays (Hamilton, scalar first), written out so
//! the per-sample path has no trigonometry and no more square roots than it needs.

use crate::Real;

pub(crate) type Q<T> = [T; 4];
pub(crate) type V<T> = [T; 3];

/// Hamilton product `a ⊗ b`.
#[inline(always)]
pub(crate) fn qmul<T: Real>(a: &Q<T>, b: &Q<T>) -> Q<T> {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// `q_δ ⊗ q` with `q_δ = [c, 0, 0, s]`, `head = [c, s] = [cos(δ/2), sin(δ/2)]`: `q`, then the
/// rotation by `δ` about NED z.
#[inline(always)]
pub(crate) fn head_mul<T: Real>(head: &[T; 2], q: &Q<T>) -> Q<T> {
    let [ch, sh] = *head;
    [
        ch * q[0] - sh * q[3],
        ch * q[1] - sh * q[2],
        ch * q[2] + sh * q[1],
        ch * q[3] + sh * q[0],
    ]
}

/// `[cos(−δ/2), sin(−δ/2)]` from `head = [cos(δ/2), sin(δ/2)]`: the inverse heading rotation.
#[inline(always)]
pub(crate) fn conj_head<T: Real>(head: &[T; 2]) -> [T; 2] {
    [head[0], -head[1]]
}

/// `(cos δ, sin δ)` from `head = [cos(δ/2), sin(δ/2)]` (double-angle formulas).
#[inline(always)]
pub(crate) fn head_cos_sin<T: Real>(head: &[T; 2]) -> (T, T) {
    let [ch, sh] = *head;
    (ch * ch - sh * sh, T::TWO * ch * sh)
}

/// Conjugate (the inverse rotation of a unit quaternion).
#[inline(always)]
pub(crate) fn conj<T: Real>(q: &Q<T>) -> Q<T> {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `q ⊗ [0, v] ⊗ q*` for a unit `q`, as `v + w t + q_v × t` with `t = 2 q_v × v`.
#[inline(always)]
pub(crate) fn qrot<T: Real>(q: &Q<T>, v: &V<T>) -> V<T> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let tx = T::TWO * (y * v[2] - z * v[1]);
    let ty = T::TWO * (z * v[0] - x * v[2]);
    let tz = T::TWO * (x * v[1] - y * v[0]);
    [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]
}

/// Squared norm of a 4-vector.
#[inline(always)]
pub(crate) fn norm2_4<T: Real>(q: &Q<T>) -> T {
    q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]
}

/// One Newton step towards unit norm without a square root: `q ← q (3 − |q|²)/2`.
///
/// For `|q|² = 1 + ε` the result has `|q|² = 1 − 3ε²/4 + O(ε³)`; called every sample on a
/// quaternion that a sample moves by `O(ε)`, it keeps the norm at 1 to the type's resolution.
#[inline(always)]
pub(crate) fn renorm_newton<T: Real>(q: &mut Q<T>) {
    *q = scale4(q, newton_factor(q));
}

/// The factor of [`renorm_newton`], `(3 − |q|²)/2`.
#[inline(always)]
pub(crate) fn newton_factor<T: Real>(q: &Q<T>) -> T {
    T::one() + T::HALF - T::HALF * norm2_4(q)
}

/// `q k`.
#[inline(always)]
pub(crate) fn scale4<T: Real>(q: &Q<T>, k: T) -> Q<T> {
    [q[0] * k, q[1] * k, q[2] * k, q[3] * k]
}

/// Is every element valid (finite / not saturated)?
#[inline(always)]
pub(crate) fn valid<T: Real, const N: usize>(v: &[T; N]) -> bool {
    T::all_valid(v)
}

/// `a − b`.
#[inline(always)]
pub(crate) fn sub3<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// `a + b`.
#[inline(always)]
pub(crate) fn add3<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// `a · b`.
#[inline(always)]
pub(crate) fn dot3<T: Real>(a: &V<T>, b: &V<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// The first-order low-pass step `y ← y + k (x − y)`.
#[inline(always)]
pub(crate) fn lp3<T: Real>(y: &mut V<T>, x: &V<T>, k: T) {
    for i in 0..3 {
        y[i] += k * (x[i] - y[i]);
    }
}
/// `k a`.
#[inline(always)]
pub(crate) fn scale3<T: Real>(a: &V<T>, k: T) -> V<T> {
    [a[0] * k, a[1] * k, a[2] * k]
}
/// `M v` for a row-major 3 × 3 matrix.
#[inline(always)]
pub(crate) fn mat_vec<T: Real>(m: &[[T; 3]; 3], v: &V<T>) -> V<T> {
    [dot3(&m[0], v), dot3(&m[1], v), dot3(&m[2], v)]
}
