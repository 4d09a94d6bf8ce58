//! `attitude::ahrs::regression::RecursiveRegression` in fixed point: an innovation whose
//! normalised value `ν/s` exceeds the type's range while its chi-square distance `ν²/s` does not
//! is used like in floats, and one whose distance exceeds the range is an outlier (not an
//! invalid input), the estimator unchanged.

use attitude::ahrs::regression::{RecursiveRegression, Rejection};
use attitude::scalar::I8F24;
use attitude::Real;

/// Two parameters, nearly known (variance 1e-6), one equation with noise 4e-4 (σ 0.02):
/// `s ≈ 4.02e-4`, so an innovation of `ν` has `ν/s ≈ 2500 ν` (beyond I8F24's ±128 for
/// `ν > 0.052`) and distance `ν²/s`.
fn group<T: Real>(nu: f64) -> (RecursiveRegression<T, 2>, Result<T, Rejection<T>>) {
    let t = T::from_f64;
    let mut r = RecursiveRegression::new([t(0.5), t(-0.25)], [t(1e-6), t(1e-6)]);
    let rows = [[t(1.0), t(1.0)]];
    let y = [t(0.25 + nu)];
    let out = r.update(&rows, &y, t(4e-4), t(16.27));
    (r, out)
}

#[test]
fn large_normalised_innovation_within_the_distance_range_is_used() {
    // ν = 0.08: ν/s ≈ 199 (overflows I8F24), ν²/s ≈ 15.9 (below the gate)
    let (r64, d64) = group::<f64>(0.08);
    let (r8, d8) = group::<I8F24>(0.08);
    let (d64, d8) = (d64.unwrap(), d8.unwrap().to_f64());
    println!("distance f64 {d64:.6}, I8F24 {d8:.6}");
    assert!((d8 - d64).abs() < 1e-3 * d64, "{d8} vs {d64}");
    // the update moved each parameter by about 2e-4; I8F24 holds the variances 1e-6 to 17 LSB
    for i in 0..2 {
        let (a, b) = (r64.estimate()[i], r8.estimate()[i].to_f64());
        let step = (a - [0.5, -0.25][i]).abs();
        assert!(step > 1e-4 && (a - b).abs() < 0.05 * step, "{a} vs {b}");
    }
}

#[test]
fn distance_beyond_the_range_is_an_outlier() {
    // ν = 0.5: ν²/s ≈ 620, beyond I8F24's range: an outlier carrying the saturated value
    let (r8, d8) = group::<I8F24>(0.5);
    match d8 {
        Err(Rejection::Outlier(d)) => assert!(!d.is_valid(), "{d:?}"),
        other => panic!("{other:?}"),
    }
    // unchanged: the same estimator as before the update
    let fresh = {
        let t = I8F24::from_f64;
        RecursiveRegression::new([t(0.5), t(-0.25)], [t(1e-6), t(1e-6)])
    };
    assert_eq!(r8, fresh);
    // in floats the same group is an outlier with its finite distance
    let (_, d64) = group::<f64>(0.5);
    match d64 {
        Err(Rejection::Outlier(d)) => assert!(d > 600.0 && d < 640.0, "{d}"),
        other => panic!("{other:?}"),
    }
}

/// `restart_parameter` forgets one parameter: its row and column of the covariance are zero
/// but for the new variance, the estimate is the new value, and the others' marginal (their
/// block of the covariance, their estimates) is untouched; an index beyond `N` changes nothing.
#[test]
fn restart_parameter_forgets_one_parameter() {
    let mut r = RecursiveRegression::<f64, 3>::new([1.0, 2.0, 3.0], [1.0; 3]);
    // correlate them: one equation on all three
    r.update(&[[1.0, 1.0, 1.0]], &[5.0], 0.1, 100.0).unwrap();
    let before = r;
    r.restart_parameter(1, 0.5, 4.0);
    let (p, q) = (r.covariance(), before.covariance());
    for (j, row) in p.iter().enumerate() {
        let expected = if j == 1 { 4.0 } else { 0.0 };
        assert_eq!((p[1][j], row[1]), (expected, expected));
    }
    for (i, j) in [(0, 0), (0, 2), (2, 0), (2, 2)] {
        assert_eq!(p[i][j], q[i][j]);
    }
    assert_eq!(
        r.estimate(),
        &[before.estimate()[0], 0.5, before.estimate()[2]]
    );
    let kept = r;
    r.restart_parameter(3, 9.0, 9.0);
    assert_eq!(r, kept);
}

/// `shift_parameter` moves one estimate by a known amount, the covariance and the others
/// untouched; an index beyond `N`, or a result beyond the type's range, changes nothing.
#[test]
fn shift_parameter_moves_one_estimate() {
    let mut r = RecursiveRegression::<f64, 3>::new([1.0, 2.0, 3.0], [1.0; 3]);
    r.update(&[[1.0, 1.0, 1.0]], &[5.0], 0.1, 100.0).unwrap();
    let before = r;
    r.shift_parameter(1, 0.25);
    assert_eq!(r.covariance(), before.covariance());
    let (x, x0) = (r.estimate(), before.estimate());
    assert_eq!(x, &[x0[0], x0[1] + 0.25, x0[2]]);
    let kept = r;
    r.shift_parameter(3, 1.0);
    assert_eq!(r, kept);
    let t = I8F24::from_f64;
    let mut r8 = RecursiveRegression::<I8F24, 2>::new([t(100.0), t(0.0)], [t(1.0); 2]);
    let kept8 = r8;
    r8.shift_parameter(0, t(100.0));
    assert_eq!(r8, kept8);
}
