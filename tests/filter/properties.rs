//! Property tests for TRIAD and the complementary filter, per scalar type (issue #5, item 2).
//!
//! TRIAD (`wahba::triad`), noise-free pairs `b = R r` from a random rotation and two random
//! reference directions at least 0.2 rad from parallel:
//! * the result is a rotation: `‖RᵀR − I‖_F`, `|det R − 1|` ≤ `k_orth·ε/s` with `s` the smaller
//!   sine of the angle between the two directions (the second triad vector is a cross product
//!   divided by `s`, so its rounding is amplified by `1/s`);
//! * the anchor is matched: `|R r̂_a − b̂_a| ≤ k_anchor·ε/s`;
//! * the rotation is recovered: angle to the true `R` ≤ `k_angle·ε/s`;
//! * any inputs (finite or not, zero, parallel, huge): `Ok` only with a valid rotation within
//!   the same `1/s` bound (computed from the inputs in `f64`), otherwise a typed error; no NaN.
//!
//! Filter (`filter::ComplementaryFilter`, course and default configurations, exponential and
//! forward integrators), fed arbitrary streams of gyro (±35 rad/s, beyond any 2000 °/s sensor),
//! accelerometer and magnetometer vectors (any direction and length, zeros included), `Δt`
//! (including ≤ 0, > `max_dt`, NaN) and, for the gains, any value in [0, 50]:
//! * an update either succeeds with a valid state (finite / unsaturated `R` and bias, valid Euler
//!   angles and quaternion), or fails with a typed error and leaves the state bit for bit
//!   unchanged;
//! * with the exponential integrator and renormalisation every 8 updates (the default config),
//!   `‖RᵀR − I‖_F` stays ≤ `64ε + k·n·ε·max(1, θ²)` (tests/integrate/drift.rs's per-step growth, the
//!   `θ²` factor for large increments as found by the `integrators` fuzz target).
//!
//! Bounds (`k`, in units of ε = the type's resolution) were measured with `--ignored measure`.

// `!(x <= y)` is deliberate: true for NaN.
#![allow(clippy::nonminimal_bool, clippy::neg_cmp_op_on_partial_ord)]

use crate::support::budget::{budget, within, Budget};
use crate::support::tolerance::{matrix_f64, orthonormality_f64, vec3, vector_f64};
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::{Exponential, ForwardEuler, Integrator, RenormMethod, RenormPolicy};
use attitude::scalar::{I16F16, I16F48, I32F32, I4F28, I8F24};
use attitude::so3::{determinant, rotation_angle_between, Euler, Matrix3, Vector3};
use attitude::wahba::{triad, Anchor, VectorPair};
use attitude::{Error, Real};
use proptest::prelude::*;

fn unit(v: Vector3<f64>) -> Vector3<f64> {
    v / v.dot(&v).sqrt()
}
/// Sine of the angle between two vectors, in f64 (0 for a zero or non-finite vector).
fn sine(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let (na, nb) = (a.dot(a).sqrt(), b.dot(b).sqrt());
    let s = a.cross(b).dot(&a.cross(b)).sqrt() / (na * nb);
    if s.is_finite() {
        s
    } else {
        0.0
    }
}

// ---------------------------------------------------------------------------------------------
// TRIAD

/// Noise-free TRIAD; returns the three errors in units of ε/s.
fn p_triad<T: Real>(
    e: [f64; 3],
    r1: [f64; 3],
    r2: [f64; 3],
    first: bool,
) -> Result<[f64; 3], String> {
    let r_true = Euler::new(T::from_f64(e[0]), T::from_f64(e[1]), T::from_f64(e[2])).to_dcm();
    let (g, h) = (vec3::<T>(r1), vec3::<T>(r2));
    let (bg, bh) = (r_true * g, r_true * h);
    let anchor = if first { Anchor::First } else { Anchor::Second };
    let r = triad(&VectorPair::new(bg, g), &VectorPair::new(bh, h), anchor)
        .map_err(|e| format!("triad: {e}"))?;
    let s = sine(&vector_f64(&g), &vector_f64(&h)).min(sine(&vector_f64(&bg), &vector_f64(&bh)));
    let rf = matrix_f64(&r);
    let scale = T::EPSILON_F64 / s;
    let o = orthonormality_f64(&rf).max((determinant(&rf) - 1.0).abs()) / scale;
    let (ra, ba) = if first { (g, bg) } else { (h, bh) };
    let anchor_err = (rf * unit(vector_f64(&ra)) - unit(vector_f64(&ba)))
        .abs()
        .max()
        / scale;
    let ang = rotation_angle_between(&rf, &matrix_f64(&r_true)) / scale;
    Ok([o, anchor_err, ang])
}

/// Any inputs: `Ok` only with a valid rotation (within `k_orth·ε/s`), else a typed error.
fn p_triad_any<T: Real>(v: [Vector3<T>; 4], first: bool) -> Result<(), String> {
    let anchor = if first { Anchor::First } else { Anchor::Second };
    match triad(
        &VectorPair::new(v[0], v[1]),
        &VectorPair::new(v[2], v[3]),
        anchor,
    ) {
        Ok(r) => {
            if !r.iter().all(|x| x.is_valid()) {
                return Err(format!("invalid element in {r}"));
            }
            let s = sine(&vector_f64(&v[0]), &vector_f64(&v[2]))
                .min(sine(&vector_f64(&v[1]), &vector_f64(&v[3])));
            let rf = matrix_f64(&r);
            let e = orthonormality_f64(&rf).max((determinant(&rf) - 1.0).abs());
            // the √ε floor on s is TRIAD's documented parallel threshold
            let lim = budget::<T>(Budget::TriadOrthonormality) * T::EPSILON_F64
                / s.max(T::EPSILON_F64.sqrt())
                + 16.0 * T::EPSILON_F64;
            if !(e <= lim) {
                return Err(format!("not a rotation: {e:e} > {lim:e} (s = {s:e})"));
            }
            Ok(())
        }
        Err(Error::NonFinite | Error::ZeroVector | Error::ParallelVectors | Error::Saturated) => {
            Ok(())
        }
        Err(e) => Err(format!("unexpected error {e}")),
    }
}

fn dir() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1.0f64..1.0)
        .prop_filter("not tiny", |v| v.iter().map(|x| x * x).sum::<f64>() > 0.01)
}
fn angles() -> impl Strategy<Value = [f64; 3]> {
    use std::f64::consts::{FRAC_PI_2, PI};
    (-PI..PI, -FRAC_PI_2..FRAC_PI_2, -PI..PI).prop_map(|(a, b, c)| [a, b, c])
}
/// Two directions at least 0.2 rad from parallel.
fn two_dirs() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    (dir(), dir()).prop_filter("≥ 0.2 rad apart", |(a, b)| {
        let (a, b) = (Vector3::from(*a), Vector3::from(*b));
        sine(&a, &b) > 0.2f64.sin()
    })
}
/// Any vector: physical, zero, parallel-prone (axis-aligned), huge, non-finite.
fn any_vec() -> impl Strategy<Value = [f64; 3]> {
    let c = prop_oneof![
        4 => -2.0f64..2.0,
        1 => prop::sample::select(vec![0.0, 1.0, -1.0, 1e-9, 1e9, f64::NAN, f64::INFINITY, 1e300]),
    ];
    prop::array::uniform3(c)
}

// ---------------------------------------------------------------------------------------------
// Filter

/// One sample of a stream; every field may be out of range.
#[derive(Clone, Debug)]
struct Sample {
    gyro: [f64; 3],
    acc: [f64; 3],
    mag: Option<[f64; 3]>,
    dt: f64,
}

fn sample() -> impl Strategy<Value = Sample> {
    let gyro = prop_oneof![
        6 => prop::array::uniform3(-2.0f64..2.0),
        2 => prop::array::uniform3(-35.0f64..35.0),
        1 => any_vec(),
    ];
    let dt = prop_oneof![
        6 => 1e-4f64..0.05,
        1 => prop::sample::select(vec![0.0, -0.01, 2.0, f64::NAN, 1e-9, 0.999]),
    ];
    (gyro, any_vec(), prop::option::weighted(0.8, any_vec()), dt)
        .prop_map(|(gyro, acc, mag, dt)| Sample { gyro, acc, mag, dt })
}

fn same<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_f64().to_bits() == y.to_f64().to_bits())
}

/// Feeds `stream` to a filter; checks validity, unchanged-on-error and (exponential + renorm)
/// bounded orthonormality. Returns the largest `orth/(ε·(64 + n·max(1, θ²)))`.
fn p_filter<T: Real, I: Integrator>(
    course: bool,
    gains: [f64; 4],
    stream: &[Sample],
) -> Result<f64, String> {
    let mut c: Config<T> = if course {
        Config::course()
    } else {
        Config::default()
    };
    if !course {
        // gains inside the type's range (I4F28 holds at most 8)
        let g = |x: f64| T::from_f64(x.min(0.5 * T::MAX_F64));
        c.kp_acc = g(gains[0]);
        c.ki_acc = g(gains[1]);
        c.kp_mag = g(gains[2]);
        c.ki_mag = g(gains[3]);
        c.renorm = RenormPolicy::every(8, RenormMethod::PremerlaniBizard);
    }
    let mut f = match ComplementaryFilter::<T, I>::new(c) {
        Ok(f) => f,
        Err(e) => return Err(format!("config refused: {e}")),
    };
    let eps = T::EPSILON_F64;
    let mut worst: f64 = 0.0;
    let mut growth = 64.0;
    for s in stream {
        let (r0, b0, n0) = (*f.dcm(), *f.bias(), f.steps());
        let res = f.update(
            vec3(s.gyro),
            vec3(s.acc),
            s.mag.map(vec3),
            T::from_f64(s.dt),
        );
        match res {
            Err(_) => {
                if !same(&r0, f.dcm())
                    || !(0..3).all(|i| b0[i].to_f64().to_bits() == f.bias()[i].to_f64().to_bits())
                    || f.steps() != n0
                {
                    return Err("state changed on error".into());
                }
            }
            Ok(fb) => {
                if !f.dcm().iter().all(|x| x.is_valid()) || !f.bias().iter().all(|x| x.is_valid()) {
                    return Err(format!("invalid state {:?} {:?}", f.dcm(), f.bias()));
                }
                let e = f.euler();
                let q = f.quaternion();
                if ![e.yaw, e.pitch, e.roll]
                    .iter()
                    .chain(q.to_array().iter())
                    .all(|x| x.is_valid())
                {
                    return Err(format!("invalid outputs {e:?} {q:?}"));
                }
                let th2: f64 = fb
                    .rate
                    .iter()
                    .map(|x| (x.to_f64() * T::from_f64(s.dt).to_f64()).powi(2))
                    .sum();
                growth += th2.max(1.0) * 8.0;
                if fb.initialised {
                    // TRIAD replaced R: its own error (≤ 48ε/s, checked by the TRIAD properties;
                    // large for nearly parallel acc and mag) is the new baseline
                    growth = (2.0 * orthonormality_f64(&matrix_f64(f.dcm())) / eps).max(64.0) + 8.0;
                }
                if I::NAME == "exponential" {
                    let o = orthonormality_f64(&matrix_f64(f.dcm()));
                    worst = worst.max(o / (eps * growth));
                }
            }
        }
    }
    Ok(worst)
}

// ---------------------------------------------------------------------------------------------

macro_rules! props {
    ($($m:ident: $t:ty),*) => {$(
        mod $m {
            use super::*;
            type T = $t;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(256))]
                #[test]
                fn triad_noise_free(e in angles(), (a, b) in two_dirs(), first in any::<bool>()) {
                    let got = p_triad::<T>(e, a, b, first).map_err(TestCaseError::fail)?;
                    within::<T>(Budget::TriadOrthonormality, got[0]).map_err(TestCaseError::fail)?;
                    within::<T>(Budget::TriadAnchor, got[1]).map_err(TestCaseError::fail)?;
                    within::<T>(Budget::TriadRecovery, got[2]).map_err(TestCaseError::fail)?;
                }
                #[test]
                fn triad_any_input(a in any_vec(), b in any_vec(), c in any_vec(), d in any_vec(), first in any::<bool>()) {
                    p_triad_any::<T>([vec3(a), vec3(b), vec3(c), vec3(d)], first).map_err(TestCaseError::fail)?;
                }
                #[test]
                fn triad_parallel_is_an_error(a in dir(), k in 0.1f64..4.0, r in dir()) {
                    let (va, vb) = (vec3::<T>(a), vec3::<T>([a[0] * k, a[1] * k, a[2] * k]));
                    let res = triad(&VectorPair::new(va, vec3(r)), &VectorPair::new(vb, vec3([r[1], r[2], r[0]])), Anchor::First);
                    prop_assert!(matches!(res, Err(Error::ParallelVectors)), "{res:?}");
                }
                #[test]
                fn filter_course_exponential(stream in prop::collection::vec(sample(), 1..40)) {
                    // course config: no renormalisation, so no orthonormality bound beyond
                    // validity; its gains (10) do not fit I4F28 (±8), which refuses it
                    if T::MAX_F64 < 10.0 {
                        prop_assert_eq!(ComplementaryFilter::<T, Exponential>::course().err(), Some(Error::NonFinite));
                        return Ok(());
                    }
                    p_filter::<T, Exponential>(true, [0.0; 4], &stream).map_err(TestCaseError::fail)?;
                }
                #[test]
                fn filter_default_any_gains(
                    gains in prop::array::uniform4(0.0f64..50.0),
                    stream in prop::collection::vec(sample(), 1..40),
                ) {
                    let w = p_filter::<T, Exponential>(false, gains, &stream).map_err(TestCaseError::fail)?;
                    prop_assert!(w <= 1.0, "orthonormality beyond its bound: {w}");
                    p_filter::<T, ForwardEuler>(false, gains, &stream).map_err(TestCaseError::fail)?;
                }
            }
        }
    )*};
}
props!(f64_: f64, f32_: f32, i8f24: I8F24, i16f16: I16F16, i4f28: I4F28, i16f48: I16F48, i32f32: I32F32);

fn measure_type<T: Real>() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let mut w = [0.0f64; 3];
    for _ in 0..50_000 {
        let e = angles().new_tree(&mut runner).unwrap().current();
        let (a, b) = two_dirs().new_tree(&mut runner).unwrap().current();
        let first = any::<bool>().new_tree(&mut runner).unwrap().current();
        let g = p_triad::<T>(e, a, b, first).unwrap();
        for i in 0..3 {
            w[i] = w[i].max(g[i]);
        }
    }
    println!(
        "{:>7} TRIAD: orth {:.2}  anchor {:.2}  angle {:.2}  (ε/s)",
        T::NAME,
        w[0],
        w[1],
        w[2]
    );
}

/// Prints the measured maxima behind the TRIAD budgets: `cargo test --test filter -- --ignored
/// --nocapture measure`.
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
