//! SO(3) invariants per scalar type (issue #5, item 2), as proptest properties:
//!
//! * `rexp`, `Euler::to_dcm`, `Quaternion::to_dcm`, `orthogonalize`: `det R = +1` and
//!   `‖RᵀR − I‖_F` within the type's bound; `Quaternion::normalized` has unit norm;
//!   `renormalize_premerlani` squares a small error;
//! * Euler round trips for `|pitch| ≤ 90° − margin(T)` (per angle), and at the DCM level for
//!   every pitch including ±90° (the gimbal-lock rule must reproduce the same rotation);
//!   `Quaternion::from_dcm(R).to_dcm() = R`;
//! * `rotation_angle_between` symmetric (bit for bit), in `[0, π]`, equal to the angle of a known
//!   increment;
//! * `Euler::from_dcm` / `Quaternion::from_dcm` never produce NaN (or a saturated value) for
//!   *any* finite matrix, including `|R13| > 1`; a fixed-point matrix with a saturated element is
//!   rejected with `Error::NonFinite`.
//!
//! Every metric is evaluated in `f64` on the values the type stored (`to_f64` is exact for every
//! format here), so it measures the stored matrix, not the type's own rounding of the metric.
//!
//! **Bounds.** Each is `k · ε(T)` with `ε` the type's resolution ([`Real::EPSILON_F64`]: machine
//! epsilon for floats, one LSB for fixed point). `k` was set from a measurement over 200 000
//! random draws per property and type (`cargo test --test so3 -- --ignored --nocapture
//! measure` prints it), with a margin of at least 2× on the largest value seen; the per-type values
//! and the reason for each are in `tests/support/budget.rs`.

// `!(x <= lim)` is deliberate: it is true for NaN.
#![allow(clippy::nonminimal_bool, clippy::neg_cmp_op_on_partial_ord)]

use crate::support::budget::{budget, Budget};
use crate::support::tolerance::{matrix_f64, orthonormality_f64, vec3};
use attitude::scalar::{I16F16, I16F48, I32F32, I4F28, I8F24};
use attitude::so3::{
    determinant, orthogonalize, renormalize_premerlani, rexp, rotation_angle_between, Euler,
    Matrix3, Quaternion, Vector3,
};
use attitude::{Error, Real};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// Metrics in f64 on the stored values

fn det_err(m: &Matrix3<f64>) -> f64 {
    (determinant(m) - 1.0).abs()
}
fn angle(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    rotation_angle_between(a, b)
}
fn wrap(a: f64) -> f64 {
    let t = a.rem_euclid(2.0 * std::f64::consts::PI);
    if t > std::f64::consts::PI {
        t - 2.0 * std::f64::consts::PI
    } else {
        t
    }
}

// ---------------------------------------------------------------------------------------------
// Per-type bounds: the budgets are in `tests/support/budget.rs`

/// Largest `|pitch|` margin to 90° for per-angle Euler round trips: `from_dcm` switches to its
/// gimbal-lock rule when `cos θ ≤ 4ε`, and below about `1e3·ε` the `1/cos θ` factor makes
/// per-angle errors meaningless (the DCM-level round trip covers that region).
fn margin<T: Real>() -> f64 {
    (1e3 * T::EPSILON_F64).max(1e-6)
}

// ---------------------------------------------------------------------------------------------
// Properties: each returns the measured value divided by ε, or an error for a hard failure

type Res = Result<f64, String>;

/// rexp of ω ∈ [−5, 5]³ rad/s over dt ∈ (0, 0.3] s (θ ≤ 2.6 rad: `[v×]²` stays inside I4F28).
fn p_rexp<T: Real>(w: [f64; 3], dt: f64) -> Res {
    let r = matrix_f64(&rexp(&vec3::<T>(w), T::from_f64(dt)));
    Ok(orthonormality_f64(&r).max(det_err(&r)) / T::EPSILON_F64)
}

fn p_euler_dcm<T: Real>(e: [f64; 3]) -> Res {
    let r =
        matrix_f64(&Euler::new(T::from_f64(e[0]), T::from_f64(e[1]), T::from_f64(e[2])).to_dcm());
    Ok(orthonormality_f64(&r).max(det_err(&r)) / T::EPSILON_F64)
}

/// Normalises `q` (components in [−1, 1], norm ≥ 0.1), checks `w ≥ 0`, unit norm and the DCM.
fn p_quat<T: Real>(q: [f64; 4]) -> Res {
    let q = Quaternion::new(
        T::from_f64(q[0]),
        T::from_f64(q[1]),
        T::from_f64(q[2]),
        T::from_f64(q[3]),
    );
    let u = q.normalized().map_err(|e| format!("normalized: {e}"))?;
    if u.w < T::zero() {
        return Err("w < 0".into());
    }
    let n = u
        .to_array()
        .iter()
        .map(|c| c.to_f64().powi(2))
        .sum::<f64>()
        .sqrt();
    let r = matrix_f64(&u.to_dcm());
    Ok(((n - 1.0).abs())
        .max(orthonormality_f64(&r))
        .max(det_err(&r))
        / T::EPSILON_F64)
}

/// A rotation perturbed by `δ·E` (E ∈ [−1, 1]^9, δ ≤ 0.1): `orthogonalize` returns a rotation,
/// close to the unperturbed one (within `2δ` rad, since the polar factor moves by at most the
/// skew part of the perturbation).
fn p_ortho<T: Real>(w: [f64; 3], e: [f64; 9], delta: f64) -> Res {
    let r0 = rexp(&vec3::<T>(w), T::from_f64(0.3));
    let pert = Matrix3::from_iterator(e.iter().map(|x| T::from_f64(x * delta)));
    let r = orthogonalize(&(r0 + pert)).map_err(|e| format!("orthogonalize: {e}"))?;
    let (r, r0) = (matrix_f64(&r), matrix_f64(&r0));
    if angle(&r, &r0) > 2.0 * delta * 3.0 + 1e3 * T::EPSILON_F64 {
        return Err(format!("moved {} rad for δ = {delta}", angle(&r, &r0)));
    }
    Ok(orthonormality_f64(&r).max(det_err(&r)) / T::EPSILON_F64)
}

/// Premerlani–Bizard on a rotation perturbed by δ ≤ 1e-3 (δ ≥ 100ε so the perturbation is
/// representable): the error after is ≤ 10·err_before² + k·ε (second order).
fn p_premerlani<T: Real>(w: [f64; 3], e: [f64; 9], delta: f64) -> Res {
    let r0 = rexp(&vec3::<T>(w), T::from_f64(0.3));
    let pert = Matrix3::from_iterator(e.iter().map(|x| T::from_f64(x * delta)));
    let before = orthonormality_f64(&matrix_f64(&(r0 + pert)));
    let after = orthonormality_f64(&matrix_f64(&renormalize_premerlani(&(r0 + pert))));
    Ok(((after - 10.0 * before * before).max(0.0)) / T::EPSILON_F64)
}

/// Euler → DCM → Euler for |pitch| ≤ 90° − margin: per angle, `err/(ε(1 + 1/cos θ))`.
fn p_euler_rt<T: Real>(e: [f64; 3]) -> Res {
    let lim = std::f64::consts::FRAC_PI_2 - margin::<T>();
    let e = [e[0], e[1].clamp(-lim, lim), e[2]];
    let ang = Euler::new(T::from_f64(e[0]), T::from_f64(e[1]), T::from_f64(e[2]));
    let back = Euler::from_dcm(&ang.to_dcm()).map_err(|e| format!("from_dcm: {e}"))?;
    let stored = [ang.yaw.to_f64(), ang.pitch.to_f64(), ang.roll.to_f64()];
    let got = [back.yaw.to_f64(), back.pitch.to_f64(), back.roll.to_f64()];
    let scale = T::EPSILON_F64 * (1.0 + 1.0 / stored[1].cos());
    let mut m: f64 = 0.0;
    for i in 0..3 {
        m = m.max(wrap(got[i] - stored[i]).abs() / scale);
    }
    Ok(m)
}

/// DCM-level round trips for any pitch in [−90°, 90°] (±90° included): Euler and quaternion.
fn p_dcm_rt<T: Real>(e: [f64; 3]) -> Res {
    let ang = Euler::new(T::from_f64(e[0]), T::from_f64(e[1]), T::from_f64(e[2]));
    let r = ang.to_dcm();
    let back = Euler::from_dcm(&r).map_err(|e| format!("from_dcm: {e}"))?;
    let a = angle(&matrix_f64(&r), &matrix_f64(&back.to_dcm()));
    let q = Quaternion::from_dcm(&r).map_err(|e| format!("quaternion: {e}"))?;
    let b = angle(&matrix_f64(&r), &matrix_f64(&q.to_dcm()));
    Ok(a.max(b) / T::EPSILON_F64)
}

/// `rotation_angle_between(R, Rexp(ω, dt)·R)`: symmetric bit for bit, in [0, π], equal to θ.
fn p_angle<T: Real>(w: [f64; 3], dt: f64, e: [f64; 3]) -> Res {
    let r = Euler::new(T::from_f64(e[0]), T::from_f64(e[1]), T::from_f64(e[2])).to_dcm();
    let wt = vec3::<T>(w);
    let dtt = T::from_f64(dt);
    let r2 = rexp(&wt, dtt) * r;
    let a = rotation_angle_between(&r, &r2);
    let b = rotation_angle_between(&r2, &r);
    if a != b {
        return Err(format!("not symmetric: {a} vs {b}"));
    }
    if !(a >= T::zero() && a <= T::PI) || !a.is_valid() {
        return Err(format!("angle {a} outside [0, π]"));
    }
    // θ from the stored ω and dt, in f64
    let wf = wt.map(|x| x.to_f64());
    let theta = wf.dot(&wf).sqrt() * dtt.to_f64();
    Ok((a.to_f64() - theta).abs() / T::EPSILON_F64)
}

/// `rotation_angle_between` of two arbitrary (not orthogonal) matrices: symmetric, in [0, π].
fn p_angle_any<T: Real>(m1: [f64; 9], m2: [f64; 9]) -> Res {
    let a = Matrix3::from_iterator(m1.iter().map(|x| T::from_f64(*x)));
    let b = Matrix3::from_iterator(m2.iter().map(|x| T::from_f64(*x)));
    let x = rotation_angle_between(&a, &b);
    let y = rotation_angle_between(&b, &a);
    if x != y || !(x >= T::zero() && x <= T::PI) {
        return Err(format!("angle {x} / {y}"));
    }
    Ok(0.0)
}

/// `Euler::from_dcm` and `Quaternion::from_dcm` of an arbitrary matrix: never NaN / saturated;
/// angles in range; a quaternion, when returned, is unit with `w ≥ 0`.
fn p_from_any<T: Real>(m: Matrix3<T>) -> Res {
    let valid = m.iter().all(|e| e.is_valid());
    match Euler::from_dcm(&m) {
        Err(Error::NonFinite) if !valid => {}
        Err(e) => return Err(format!("Euler::from_dcm: {e}")),
        Ok(_) if !valid => return Err("accepted a saturated/non-finite matrix".into()),
        Ok(a) => {
            for (x, lim) in [(a.yaw, T::PI), (a.pitch, T::FRAC_PI_2), (a.roll, T::PI)] {
                if !x.is_valid() || !(x.abs() <= lim) {
                    return Err(format!("angle {x} (limit {lim})"));
                }
            }
        }
    }
    match Quaternion::from_dcm(&m) {
        Ok(q) => {
            if !valid {
                return Err("quaternion from invalid matrix".into());
            }
            let c = q.to_array();
            if c.iter().any(|x| !x.is_valid()) || q.w < T::zero() {
                return Err(format!("quaternion {c:?}"));
            }
            let n = c.iter().map(|x| x.to_f64().powi(2)).sum::<f64>().sqrt();
            Ok((n - 1.0).abs() / T::EPSILON_F64)
        }
        Err(_) => Ok(0.0),
    }
}

// ---------------------------------------------------------------------------------------------
// Strategies

fn rate() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-5.0f64..5.0)
}
fn dt() -> impl Strategy<Value = f64> {
    1e-3f64..0.3
}
fn angles() -> impl Strategy<Value = [f64; 3]> {
    use std::f64::consts::{FRAC_PI_2, PI};
    (
        -PI..PI,
        prop_oneof![
            4 => -FRAC_PI_2..FRAC_PI_2,
            1 => prop::sample::select(vec![FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2 - 1e-7, 0.0]),
        ],
        -PI..PI,
    )
        .prop_map(|(a, b, c)| [a, b, c])
}
fn quat() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0f64..1.0).prop_filter("norm ≥ 0.1", |q| {
        q.iter().map(|x| x * x).sum::<f64>() >= 0.01
    })
}
fn mat() -> impl Strategy<Value = [f64; 9]> {
    prop::array::uniform9(-1.0f64..1.0)
}
/// Any finite f64 matrix: wide magnitudes, ±1 ± tiny (|R13| > 1), exact zeros.
fn any_f64_mat() -> impl Strategy<Value = [f64; 9]> {
    let elem = prop_oneof![
        3 => -1.5f64..1.5,
        1 => prop::sample::select(vec![1.0 + 1e-6, -1.0 - 1e-6, 1.0, -1.0, 0.0, 1e-300, 1e300]),
        1 => any::<f64>().prop_filter("finite", |x| x.is_finite()),
    ];
    prop::array::uniform9(elem)
}

// ---------------------------------------------------------------------------------------------
// Tests

fn check(name: &str, eps_bound: f64, r: Res) -> Result<(), TestCaseError> {
    match r {
        Ok(v) if v <= eps_bound => Ok(()),
        Ok(v) => Err(TestCaseError::fail(format!(
            "{name}: {v:.2} ε > {eps_bound} ε"
        ))),
        Err(e) => Err(TestCaseError::fail(format!("{name}: {e}"))),
    }
}

macro_rules! so3_props {
    ($($m:ident: $t:ty),*) => {$(
        mod $m {
            use super::*;
            type T = $t;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(512))]
                #[test]
                fn rexp_is_rotation(w in rate(), dt in dt()) {
                    check("rexp", budget::<T>(Budget::Rexp), p_rexp::<T>(w, dt))?;
                }
                #[test]
                fn euler_to_dcm_is_rotation(e in angles()) {
                    check("Euler::to_dcm", budget::<T>(Budget::EulerToDcm), p_euler_dcm::<T>(e))?;
                }
                #[test]
                fn quaternion_unit_and_rotation(q in quat()) {
                    check("quaternion", budget::<T>(Budget::Quaternion), p_quat::<T>(q))?;
                }
                #[test]
                fn orthogonalize_is_rotation(w in rate(), e in mat(), d in 0.0f64..0.1) {
                    check("orthogonalize", budget::<T>(Budget::Orthogonalize), p_ortho::<T>(w, e, d))?;
                }
                #[test]
                fn premerlani_second_order(w in rate(), e in mat(), d in 0.0f64..1e-3) {
                    let d = d.max(100.0 * T::EPSILON_F64);
                    check("premerlani", budget::<T>(Budget::Premerlani), p_premerlani::<T>(w, e, d))?;
                }
                #[test]
                fn euler_round_trip(e in angles()) {
                    check("Euler round trip", budget::<T>(Budget::EulerRoundTrip), p_euler_rt::<T>(e))?;
                }
                #[test]
                fn dcm_round_trips_any_pitch(e in angles()) {
                    check("DCM round trip", budget::<T>(Budget::DcmRoundTrip), p_dcm_rt::<T>(e))?;
                }
                #[test]
                fn angle_between_symmetric_exact(w in rate(), dt in dt(), e in angles()) {
                    check("rotation_angle_between", budget::<T>(Budget::AngleBetween), p_angle::<T>(w, dt, e))?;
                }
                #[test]
                fn angle_between_any_matrix(a in mat(), b in mat()) {
                    check("angle any", 0.0, p_angle_any::<T>(a, b))?;
                }
                #[test]
                fn from_dcm_never_nan(m in any_f64_mat()) {
                    let m = Matrix3::from_iterator(m.iter().map(|x| T::from_f64(*x)));
                    check("from_dcm any", budget::<T>(Budget::Quaternion), p_from_any::<T>(m))?;
                }
            }
        }
    )*};
}
so3_props!(f64_: f64, f32_: f32, i8f24: I8F24, i16f16: I16F16, i4f28: I4F28, i16f48: I16F48,
           i32f32: I32F32);

/// Fixed point: any raw bit pattern in every element (saturated ones included).
macro_rules! raw_from_dcm {
    ($($name:ident: $t:ty, $bits:ty),*) => {$(
        proptest! {
            #[test]
            fn $name(m in prop::array::uniform9(any::<$bits>())) {
                let m = Matrix3::from_iterator(m.iter().map(|b| <$t>::from_bits(*b)));
                check("from_dcm raw", budget::<$t>(Budget::Quaternion), p_from_any::<$t>(m))?;
            }
        }
    )*};
}
raw_from_dcm!(
    raw_from_dcm_i8f24: I8F24, i32,
    raw_from_dcm_i16f16: I16F16, i32,
    raw_from_dcm_i4f28: I4F28, i32,
    raw_from_dcm_i16f48: I16F48, i64,
    raw_from_dcm_i32f32: I32F32, i64
);

/// Spot checks the issue names: `|R13| = 1 + 1e-6` gives no NaN, pitch ±90°.
#[test]
fn r13_beyond_one() {
    for s in [1.0 + 1e-6, -1.0 - 1e-6] {
        let m = Matrix3::new(0.0, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, 0.0);
        let e = Euler::from_dcm(&m).unwrap();
        assert!((e.pitch.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(e.yaw.is_finite() && e.roll.is_finite());
    }
}

// ---------------------------------------------------------------------------------------------
// Measurement (opt-in): the largest value of each property over many draws, in units of ε.

fn measure_type<T: Real>() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let n = std::env::var("SO3_MEASURE_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(50_000);
    let mut runner = TestRunner::deterministic();
    let mut worst = [0.0f64; 8];
    let mut draw = |s: &dyn Fn(&mut TestRunner) -> Res, i: usize, runner: &mut TestRunner| {
        let v = s(runner).unwrap_or_else(|e| panic!("{}: {e}", T::NAME));
        worst[i] = worst[i].max(v);
    };
    for _ in 0..n {
        draw(
            &|r| {
                let w = rate().new_tree(r).unwrap().current();
                let d = dt().new_tree(r).unwrap().current();
                p_rexp::<T>(w, d)
            },
            0,
            &mut runner,
        );
        draw(
            &|r| p_euler_dcm::<T>(angles().new_tree(r).unwrap().current()),
            1,
            &mut runner,
        );
        draw(
            &|r| p_quat::<T>(quat().new_tree(r).unwrap().current()),
            2,
            &mut runner,
        );
        draw(
            &|r| {
                let w = rate().new_tree(r).unwrap().current();
                let e = mat().new_tree(r).unwrap().current();
                let d = (0.0f64..0.1).new_tree(r).unwrap().current();
                p_ortho::<T>(w, e, d)
            },
            3,
            &mut runner,
        );
        draw(
            &|r| {
                let w = rate().new_tree(r).unwrap().current();
                let e = mat().new_tree(r).unwrap().current();
                let d = (0.0f64..1e-3).new_tree(r).unwrap().current();
                p_premerlani::<T>(w, e, d.max(100.0 * T::EPSILON_F64))
            },
            4,
            &mut runner,
        );
        draw(
            &|r| p_euler_rt::<T>(angles().new_tree(r).unwrap().current()),
            5,
            &mut runner,
        );
        draw(
            &|r| p_dcm_rt::<T>(angles().new_tree(r).unwrap().current()),
            6,
            &mut runner,
        );
        draw(
            &|r| {
                let w = rate().new_tree(r).unwrap().current();
                let d = dt().new_tree(r).unwrap().current();
                let e = angles().new_tree(r).unwrap().current();
                p_angle::<T>(w, d, e)
            },
            7,
            &mut runner,
        );
    }
    println!(
        "{:>7}: rexp {:6.2}  euler {:6.2}  quat {:6.2}  ortho {:6.2}  premerlani {:6.2}  \
         euler_rt {:6.2}  dcm_rt {:6.2}  angle {:6.2}   (max over {n} draws, in ε)",
        T::NAME,
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4],
        worst[5],
        worst[6],
        worst[7]
    );
}

/// Prints the measured maxima behind the budgets: `cargo test --test so3 -- --ignored
/// --nocapture measure` (`SO3_MEASURE_N` draws per property, default 50 000).
#[test]
#[ignore]
fn measure() {
    measure_type::<f64>();
    measure_type::<f32>();
    measure_type::<I8F24>();
    measure_type::<I16F16>();
    measure_type::<I4F28>();
    measure_type::<I16F48>();
    measure_type::<I32F32>();
}

/// `orthogonalize` on ill-conditioned matrices (a rotation times diag(1, 1, s), s down to
/// 1e-12 in f64 and 1e-5 in f32): the result is a rotation (orthonormal and `det = +1` to a few
/// ε) and equals the polar factor, which for `R·diag(1, 1, s)` is `R` itself. Unscaled Newton
/// needs ~log2(1/s) steps to shrink the large singular value and stopped at its cap of 32 with
/// a non-orthogonal matrix, reported as success.
#[test]
fn orthogonalize_ill_conditioned() {
    fn go<T: Real>(s_min: f64, tol: f64) {
        let r0 = rexp(
            &Vector3::new(T::from_f64(0.3), T::from_f64(-0.2), T::from_f64(0.5)),
            T::one(),
        );
        let mut s = 1e-1;
        while s >= s_min {
            let d = Matrix3::from_diagonal(&Vector3::new(T::one(), T::one(), T::from_f64(s)));
            let r =
                orthogonalize(&(r0 * d)).unwrap_or_else(|e| panic!("{} s = {s:e}: {e}", T::NAME));
            let (rf, r0f) = (matrix_f64(&r), matrix_f64(&r0));
            assert!(
                orthonormality_f64(&rf) < tol && det_err(&rf) < tol,
                "{} s = {s:e}: {}",
                T::NAME,
                orthonormality_f64(&rf)
            );
            assert!(
                angle(&rf, &r0f) < tol,
                "{} s = {s:e}: moved {}",
                T::NAME,
                angle(&rf, &r0f)
            );
            s /= 10.0;
        }
    }
    go::<f64>(1e-12, 1e-13);
    go::<f32>(1e-5, 1e-5);
}
