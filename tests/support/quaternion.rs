//! Reference quaternion arithmetic in `f64`, independent of the library: the oracle side of the
//! tests that simulate motion. Hamilton convention, `[w, x, y, z]`; `q` maps the frame it rotates
//! from into the frame it rotates to, `v' = q ⊗ [0, v] ⊗ q*`.

/// The Hamilton product `a ⊗ b`.
pub fn multiply(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The conjugate `q*` (the inverse of a unit quaternion).
pub fn conjugate(q: [f64; 4]) -> [f64; 4] {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `q ⊗ [0, v] ⊗ q*`: `v` rotated by `q`.
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let p = multiply(multiply(q, [0.0, v[0], v[1], v[2]]), conjugate(q));
    [p[1], p[2], p[3]]
}

/// `q* ⊗ [0, v] ⊗ q`: `v` rotated by the inverse of `q`.
pub fn rotate_inverse(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let p = multiply(multiply(conjugate(q), [0.0, v[0], v[1], v[2]]), q);
    [p[1], p[2], p[3]]
}

/// The rotation by `angle` (rad) about `axis` (any length; the identity for a zero axis).
pub fn axis_angle(axis: [f64; 3], angle: f64) -> [f64; 4] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if n == 0.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let (s, c) = (angle / 2.0).sin_cos();
    [c, s * axis[0] / n, s * axis[1] / n, s * axis[2] / n]
}

/// The rotation of a constant rate `w` (rad/s) over `dt` (s): `exp(w dt / 2)`.
pub fn exponential(w: [f64; 3], dt: f64) -> [f64; 4] {
    let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let a = n * dt / 2.0;
    if n == 0.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let s = a.sin() / n;
    [a.cos(), w[0] * s, w[1] * s, w[2] * s]
}

/// `q / |q|`.
pub fn normalise(q: [f64; 4]) -> [f64; 4] {
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    q.map(|x| x / n)
}
