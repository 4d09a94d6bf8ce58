//! Optimal Wahba solvers (SVD, Davenport q-method) against closed forms and each other.
//!
//! Oracles: exactness on noise-free problems (the true rotation is the unique optimum); the two
//! independent solvers agree on noisy problems; the SVD reconstructs its matrix; TRIAD (written
//! out below as a reference) is the limit of the weighted optimum as one weight dominates;
//! degenerate inputs give the named errors.

use crate::support::tolerance::matrix_f64;
use attitude::scalar::{I16F48, I8F24};
use attitude::so3::{
    determinant, frobenius_norm, normalize, orthonormality_error, rexp, Matrix3, Vector3,
};
use attitude::wahba::{
    attitude_profile, rotation_from_profile_svd, solve_q_method, solve_q_method_dcm, solve_svd,
    svd3, WeightedPair,
};
use attitude::{Error, Real};
use proptest::prelude::*;

fn pairs_of<T: Real>(src: &[Vector3<f64>], r: &Matrix3<f64>, w: &[f64]) -> Vec<WeightedPair<T>> {
    src.iter()
        .zip(w)
        .map(|(s, w)| {
            WeightedPair::new(
                (r * s).map(T::from_f64),
                s.map(T::from_f64),
                T::from_f64(*w),
            )
        })
        .collect()
}

/// Reference TRIAD (private to this test; the library's TRIAD lives in another module): the
/// rotation mapping the anchor `b1` exactly onto `e1` and the plane of `(b1, b2)` onto that of
/// `(e1, e2)`: `R = [e1 e2' e3'] [b1 b2' b3']ᵀ` with `x2' = (x1 × x2)/|x1 × x2|`, `x3' = x1 × x2'`.
fn triad_reference(
    b1: &Vector3<f64>,
    b2: &Vector3<f64>,
    e1: &Vector3<f64>,
    e2: &Vector3<f64>,
) -> Matrix3<f64> {
    let frame = |a: &Vector3<f64>, b: &Vector3<f64>| {
        let t1 = normalize(a).unwrap();
        let t2 = normalize(&a.cross(b)).unwrap();
        let t3 = t1.cross(&t2);
        Matrix3::from_columns(&[t1, t2, t3])
    };
    frame(e1, e2) * frame(b1, b2).transpose()
}

fn sample_vectors() -> Vec<Vector3<f64>> {
    vec![
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.4779, 0.1118, 0.8713),
        Vector3::new(1.0, -2.0, 0.5),
        Vector3::new(-0.3, 0.2, -0.9),
    ]
}

/// Noise-free problems: both solvers return the true rotation. Tolerances (Frobenius): f64
/// 1e-14 (a few tens of ε through two factorizations), f32 2e-6 (≈ 16 ε), I16F48 1e-12 (the
/// 64-bit fixed format, LSB 3.6e-15), I8F24 8e-6 (≈ 130 LSB: the CORDIC square roots, input
/// normalisation and Jacobi rotations each cost 1–2 LSB, and the rotation about the less
/// determined axis is amplified by 1/σ₂ of the scaled profile, ≈ 5 for two pairs; measured
/// 3.4e-6 for two pairs, ≤ 9e-7 for three or four). det R = +1 to the same order.
#[test]
fn exact_on_noise_free() {
    let r = rexp(&Vector3::new(0.7, -1.9, 2.4), 1.0);
    let src = sample_vectors();
    for n in 2..=4 {
        let w = [1.0, 0.5, 2.0, 0.25];
        check_exact::<f64>(&src[..n], &r, &w[..n], 1e-14);
        check_exact::<f32>(&src[..n], &r, &w[..n], 2e-6);
        check_exact::<I16F48>(&src[..n], &r, &w[..n], 1e-12);
        check_exact::<I8F24>(&src[..n], &r, &w[..n], 8e-6);
    }
}

fn check_exact<T: Real>(src: &[Vector3<f64>], r: &Matrix3<f64>, w: &[f64], tol: f64) {
    let pairs = pairs_of::<T>(src, r, w);
    let rs = matrix_f64(&solve_svd(&pairs).unwrap());
    let rq = matrix_f64(&solve_q_method_dcm(&pairs).unwrap());
    let (es, eq) = (frobenius_norm(&(rs - r)), frobenius_norm(&(rq - r)));
    println!(
        "{} n={}: svd {es:.2e} q-method {eq:.2e} det-1 {:.1e} {:.1e}",
        T::NAME,
        src.len(),
        determinant(&rs) - 1.0,
        determinant(&rq) - 1.0
    );
    assert!(es <= tol && eq <= tol, "{}: {es} {eq}", T::NAME);
    assert!((determinant(&rs) - 1.0).abs() <= tol && (determinant(&rq) - 1.0).abs() <= tol);
}

/// The SVD reconstructs `A = U Σ Vᵀ` with orthonormal factors, sorted non-negative σ, also for
/// rank-deficient and reflection matrices (f64, 1e-14 relative).
#[test]
fn svd_reconstructs() {
    let cases = [
        Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0),
        Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, -1.0, 0.5, 0.0), // rank 2
        Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 3.0, 6.0, 9.0),  // rank 1
        Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), // reflection
        Matrix3::new(1e-3, 2e3, 0.0, -5.0, 0.0, 1e-8, 0.0, 3.0, 7.0),
        Matrix3::zeros(),
    ];
    for a in cases {
        let d = svd3(&a).unwrap();
        let back = d.u * Matrix3::from_diagonal(&d.sigma) * d.v.transpose();
        let scale = frobenius_norm(&a).max(1e-300);
        let err = frobenius_norm(&(back - a)) / scale;
        assert!(err <= 1e-14, "{a}: {err}");
        assert!(orthonormality_error(&d.u) <= 1e-14 && orthonormality_error(&d.v) <= 1e-14);
        assert!(d.sigma.x >= d.sigma.y && d.sigma.y >= d.sigma.z && d.sigma.z >= 0.0);
    }
}

/// The limit of the weighted optimum as one weight dominates is TRIAD anchored on that pair.
/// Perturbation: with weights `1` and `ε`, the optimum tilts the anchor away from exact by
/// O(ε · misfit), so `‖R(ε) − R_TRIAD‖_F ≤ C ε` with C of order the angle misfit (measured 0.041
/// here; asserted C = 1). For tiny ε the problem itself becomes ill-conditioned (the rotation about
/// the anchor rests on a singular value ∝ ε), so rounding adds up to about `ε_mach/ε`: the bound
/// asserted is `ε + 1e-15/ε` (f64).
#[test]
fn triad_is_the_limit_of_dominant_weight() {
    let r = rexp(&Vector3::new(-0.4, 0.9, 0.2), 1.0);
    let (b1, b2) = (Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.48, 0.11, 0.87));
    // Noisy body vectors: the pairs do not agree on one rotation.
    let e1 = r * b1 + Vector3::new(0.01, -0.02, 0.005);
    let e2 = r * b2 + Vector3::new(-0.03, 0.01, 0.02);
    let triad1 = triad_reference(&b1, &b2, &e1, &e2);
    let triad2 = triad_reference(&b2, &b1, &e2, &e1);
    // The two TRIADs differ (the test is not vacuous).
    assert!(frobenius_norm(&(triad1 - triad2)) > 1e-2);
    for (anchor, triad) in [(1, triad1), (2, triad2)] {
        let mut last = f64::INFINITY;
        for k in 1..=9 {
            let eps = 10f64.powi(-k);
            let (w1, w2) = if anchor == 1 { (1.0, eps) } else { (eps, 1.0) };
            let pairs = [WeightedPair::new(e1, b1, w1), WeightedPair::new(e2, b2, w2)];
            let ds = frobenius_norm(&(solve_svd(&pairs).unwrap() - triad));
            let dq = frobenius_norm(&(solve_q_method_dcm(&pairs).unwrap() - triad));
            println!(
                "anchor {anchor} eps {eps:.0e}: |R_svd - TRIAD| {ds:.2e} |R_q - TRIAD| {dq:.2e}"
            );
            let bound = eps + 1e-15 / eps;
            assert!(ds <= bound && dq <= bound, "{eps}: {ds} {dq}");
            if k <= 6 {
                // Truncation dominates: the distance falls with ε.
                assert!(ds < last);
                last = ds;
            }
        }
    }
}

/// Degenerate inputs give the error that names the degeneracy, in every type.
#[test]
fn degenerate_inputs() {
    degenerate::<f64>();
    degenerate::<f32>();
    degenerate::<I8F24>();
}

fn degenerate<T: Real>() {
    let v = |x: f64, y: f64, z: f64| Vector3::new(T::from_f64(x), T::from_f64(y), T::from_f64(z));
    let one = T::one();
    let a = v(1.0, 0.0, 0.0);
    let b = v(0.0, 1.0, 0.0);
    let ok = [WeightedPair::new(b, a, one), WeightedPair::new(a, b, one)];
    let svd_q = |p: &[WeightedPair<T>]| (solve_svd(p).err(), solve_q_method(p).err());
    assert_eq!(svd_q(&ok), (None, None));
    let e = |x| (Some(x), Some(x));
    assert_eq!(svd_q(&ok[..1]), e(Error::TooFewObservations));
    assert_eq!(svd_q(&[]), e(Error::TooFewObservations));
    // Parallel (and anti-parallel) references, or parallel body vectors.
    let par = [
        WeightedPair::new(b, a, one),
        WeightedPair::new(a, a * T::from_f64(-2.0), one),
    ];
    assert_eq!(svd_q(&par), e(Error::ParallelVectors));
    let par = [WeightedPair::new(b, a, one), WeightedPair::new(b, b, one)];
    assert_eq!(svd_q(&par), e(Error::ParallelVectors));
    // Weights: zero, negative, non-finite / saturated.
    for w in [
        T::zero(),
        -one,
        T::from_f64(f64::INFINITY),
        T::from_f64(f64::NEG_INFINITY),
    ] {
        let p = [WeightedPair::new(b, a, one), WeightedPair::new(a, b, w)];
        assert_eq!(svd_q(&p), e(Error::InvalidWeight), "{}", T::NAME);
    }
    // Zero and non-finite vectors.
    let p = [
        WeightedPair::new(b, a, one),
        WeightedPair::new(a, v(0.0, 0.0, 0.0), one),
    ];
    assert_eq!(svd_q(&p), e(Error::ZeroVector));
    let p = [
        WeightedPair::new(b, a, one),
        WeightedPair::new(v(f64::NAN, 0.0, 0.0), b, one),
    ];
    let nan = if T::NAME == "f64" || T::NAME == "f32" {
        Error::NonFinite
    } else {
        // from_f64(NaN) is zero in fixed point.
        Error::ZeroVector
    };
    assert_eq!(svd_q(&p), e(nan));
    // A mirror image: body vectors = the references reflected through the xy plane, equal
    // weights. B = diag(1, 1, −1)/3: σ₂ + dσ₃ = 0, tr(R B) ≤ 1/3 is reached by I, by π about x,
    // by π about y, … (K's top eigenvalue is triple): no unique optimum.
    let c = v(0.0, 0.0, 1.0);
    let mirror = [
        WeightedPair::new(a, a, one),
        WeightedPair::new(b, b, one),
        WeightedPair::new(-c, c, one),
    ];
    assert_eq!(svd_q(&mirror), e(Error::Degenerate));
    // The profile itself: B = 0 is refused.
    assert_eq!(
        rotation_from_profile_svd(&Matrix3::<T>::zeros()).err(),
        Some(Error::ParallelVectors)
    );
}

/// The q-method quaternion follows the crate convention: `q.to_dcm()` is the rotation, `w ≥ 0`.
#[test]
fn q_method_quaternion_convention() {
    let r = rexp(&Vector3::new(2.0, 0.5, -1.0), 1.0);
    let pairs = pairs_of::<f64>(&sample_vectors(), &r, &[1.0, 1.0, 1.0, 1.0]);
    let q = solve_q_method(&pairs).unwrap();
    assert!(q.w >= 0.0);
    assert!(frobenius_norm(&(q.to_dcm() - r)) <= 1e-14);
    let q_ref = attitude::so3::Quaternion::from_dcm(&r).unwrap();
    let d = (q.w - q_ref.w).abs()
        + (q.x - q_ref.x).abs()
        + (q.y - q_ref.y).abs()
        + (q.z - q_ref.z).abs();
    assert!(d <= 1e-14);
}

/// Many pairs in 32-bit fixed point (n = 1000, more than I8F24's range of 128): the weights are
/// normalised without forming n, so the solution stays exact to the same bound as above.
#[test]
fn many_pairs_fixed_point() {
    let r = rexp(&Vector3::new(0.3, 0.2, -0.5), 1.0);
    let src: Vec<_> = (0..1000)
        .map(|i| {
            let t = i as f64 * 2.399_963;
            let f = (1.0 - 2.0 * (i as f64 + 0.5) / 1000.0).acos();
            Vector3::new(f.sin() * t.cos(), f.sin() * t.sin(), f.cos())
        })
        .collect();
    let w: Vec<f64> = (0..1000).map(|i| 1.0 + (i % 7) as f64).collect();
    let pairs = pairs_of::<I8F24>(&src, &r, &w);
    let rs = matrix_f64(&solve_svd(&pairs).unwrap());
    let rq = matrix_f64(&solve_q_method_dcm(&pairs).unwrap());
    let (es, eq) = (frobenius_norm(&(rs - r)), frobenius_norm(&(rq - r)));
    println!("I8F24, 1000 pairs: svd {es:.2e} q-method {eq:.2e}");
    assert!(es <= 8e-6 && eq <= 8e-6);
}

fn unit(v: [f64; 3]) -> Option<Vector3<f64>> {
    normalize(&Vector3::new(v[0], v[1], v[2])).ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random noisy problems (3–8 pairs, weights 0.1–10, noise up to 0.3 per component): the SVD
    /// and q-method solutions agree to 1e-10 (f64) whenever the problem is well posed (the two
    /// largest K eigenvalues apart by > 1e-3, so the optimum is well conditioned); both are
    /// rotations; and the optimum's loss is not larger than that of the true rotation.
    #[test]
    fn solvers_agree_on_noisy(
        rv in prop::array::uniform3(-3.0f64..3.0),
        vecs in prop::collection::vec((prop::array::uniform3(-1.0f64..1.0),
                                        prop::array::uniform3(-0.3f64..0.3),
                                        0.1f64..10.0), 3..8),
    ) {
        let r = rexp(&Vector3::new(rv[0], rv[1], rv[2]), 1.0);
        let mut pairs = Vec::new();
        for (b, n, w) in &vecs {
            let Some(b) = unit(*b) else { continue };
            let e = r * b + Vector3::new(n[0], n[1], n[2]);
            if normalize(&e).is_err() { continue; }
            pairs.push(WeightedPair::new(e, b, *w));
        }
        let bmat = match attitude_profile(&pairs) {
            Ok(b) => b,
            Err(_) => return Ok(()),
        };
        let d = svd3(&bmat).unwrap();
        let sign = (determinant(&d.u) * determinant(&d.v)).signum();
        // Eigen-gap of K: 2(σ₂ + d σ₃); skip ill-posed draws.
        prop_assume!(2.0 * (d.sigma.y + sign * d.sigma.z) > 1e-3);
        let rs = solve_svd(&pairs).unwrap();
        let rq = solve_q_method_dcm(&pairs).unwrap();
        prop_assert!(frobenius_norm(&(rs - rq)) <= 1e-10, "{}", frobenius_norm(&(rs - rq)));
        prop_assert!(orthonormality_error(&rs) <= 1e-14);
        prop_assert!((determinant(&rs) - 1.0).abs() <= 1e-14);
        prop_assert!((determinant(&rq) - 1.0).abs() <= 1e-14);
        let loss = |m: &Matrix3<f64>| pairs.iter().map(|p| {
            let (b, e) = (normalize(&p.reference).unwrap(), normalize(&p.body).unwrap());
            { let d = e - m * b; p.weight * d.dot(&d) }
        }).sum::<f64>();
        prop_assert!(loss(&rs) <= loss(&r) + 1e-12);
    }

    /// Arbitrary inputs (huge, tiny, zero, negative weights) in f32 and I8F24: never a panic; an
    /// `Ok` is a proper rotation (orthonormal to 1e-5, i.e. ≤ 170 LSB / 84 ε: U and V are
    /// orthonormal by construction, the quaternion is normalised).
    #[test]
    fn never_panics(
        vecs in prop::collection::vec((prop::array::uniform3(-300.0f64..300.0),
                                        prop::array::uniform3(-1.0f64..1.0),
                                        prop::array::uniform3(-1e-6f64..1e-6),
                                        -1.0f64..200.0, 0u8..4), 0..6),
    ) {
        let pick = |(a, b, c, _, k): &([f64; 3], [f64; 3], [f64; 3], f64, u8), which: u8| {
            let v = match (k + which) % 3 { 0 => a, 1 => b, _ => c };
            Vector3::new(v[0], v[1], v[2])
        };
        fn check<T: Real>(pairs: &[WeightedPair<T>]) -> Result<(), TestCaseError> {
            for r in [solve_svd(pairs), solve_q_method_dcm(pairs)].into_iter().flatten() {
                let r = matrix_f64(&r);
                prop_assert!(orthonormality_error(&r) <= 1e-5, "{}", T::NAME);
                prop_assert!(determinant(&r) > 0.0);
            }
            Ok(())
        }
        let p64: Vec<_> = vecs.iter().map(|v| (pick(v, 0), pick(v, 1), v.3)).collect();
        check::<f32>(&p64.iter().map(|(a, b, w)| WeightedPair::new(b.map(|x| x as f32), a.map(|x| x as f32), *w as f32)).collect::<Vec<_>>())?;
        check::<I8F24>(&p64.iter().map(|(a, b, w)| WeightedPair::new(b.map(I8F24::from_f64), a.map(I8F24::from_f64), I8F24::from_f64(*w))).collect::<Vec<_>>())?;
    }

    /// Noise-free random problems: both solvers return the truth (f64) to `1e-14 + c σ₁/σ₂`:
    /// rounding (a few ε) amplified by the condition σ₁/σ₂ of the rotation about the least
    /// determined axis (draws with σ₂ < 1e-3 σ₁ are skipped). `c`: SVD 1e-15 (4.5 ε; measured
    /// at most 1.07 ε over 6 million draws), q-method 3e-15 (13.5 ε; measured at most 5.55 ε:
    /// its eigenvector carries the eigen-solver's stopping tolerance too, divided by the
    /// eigen-gap 2σ₂ for two pairs; 1e-15 failed a draw at 5.1 ε, kept in the regressions).
    #[test]
    fn solvers_exact_on_noise_free(
        rv in prop::array::uniform3(-3.0f64..3.0),
        vecs in prop::collection::vec((prop::array::uniform3(-1.0f64..1.0), 0.1f64..10.0), 2..8),
    ) {
        let r = rexp(&Vector3::new(rv[0], rv[1], rv[2]), 1.0);
        let pairs: Vec<_> = vecs.iter()
            .filter_map(|(b, w)| unit(*b).map(|b| WeightedPair::new(r * b, b, *w)))
            .collect();
        // Skip nearly parallel draws: the rotation about the common axis is ill-conditioned.
        let bmat = match attitude_profile(&pairs) { Ok(b) => b, Err(_) => return Ok(()) };
        let d = svd3(&bmat).unwrap();
        prop_assume!(d.sigma.y > 1e-3 * d.sigma.x);
        let rs = solve_svd(&pairs).unwrap();
        let rq = solve_q_method_dcm(&pairs).unwrap();
        let cond = d.sigma.x / d.sigma.y;
        let (tol_s, tol_q) = (1e-14 + 1e-15 * cond, 1e-14 + 3e-15 * cond);
        prop_assert!(frobenius_norm(&(rs - r)) <= tol_s, "{} {tol_s}", frobenius_norm(&(rs - r)));
        prop_assert!(frobenius_norm(&(rq - r)) <= tol_q, "{} {tol_q}", frobenius_norm(&(rq - r)));
    }
}
