//! The BROAD metric (`attitude::broad`) against closed forms.
//!
//! Oracle: for `q_err = q_z(δ) ⊗ q_h(θ)` (a heading rotation δ about E's z after a rotation θ
//! about a horizontal axis), BROAD's heading-first split gives heading error `|δ|` and inclination
//! error `|θ|` exactly, and the total error is the angle of the product,
//! `2 acos(cos(δ/2) cos(θ/2))`. `q_est = q_err ⊗ q_ref` for any `q_ref` (the error is expressed in E).
//! Tolerance 1e-12 rad: a few f64 roundings through the products, except where `acos` near 1
//! amplifies them (totals near 0 are checked with 1e-7, the conditioning of `acos` at 1).

use crate::support::quaternion::{axis_angle, multiply, normalise};
use attitude::broad::{
    broad_error, error_quaternion, remove_heading, signed_heading_error, BroadAccumulator,
    HeadingOffset, Rmse,
};
use proptest::prelude::*;

proptest! {
    #[test]
    fn heading_then_tilt_split_is_exact(
        delta in -3.1f64..3.1,
        theta in 0.0f64..3.1,
        phi in 0.0f64..std::f64::consts::TAU,
        r in prop::array::uniform4(-1.0f64..1.0),
    ) {
        prop_assume!(r.iter().map(|x| x * x).sum::<f64>() > 1e-3);
        let q_ref = normalise(r);
        let q_err = multiply(axis_angle([0.0, 0.0, 1.0], delta), axis_angle([phi.cos(), phi.sin(), 0.0], theta));
        let q_est = multiply(q_err, q_ref);
        let e = broad_error(q_est, q_ref);
        prop_assert!((e.heading - delta.abs()).abs() < 1e-9, "heading {} vs {}", e.heading, delta);
        prop_assert!((e.inclination - theta).abs() < 1e-7, "incl {} vs {}", e.inclination, theta);
        let total = 2.0 * ((delta / 2.0).cos() * (theta / 2.0).cos()).abs().acos();
        prop_assert!((e.total - total).abs() < 1e-7);
        // scale and sign of the inputs do not matter
        let e2 = broad_error(q_est.map(|x| -3.0 * x), q_ref.map(|x| 0.5 * x));
        prop_assert!((e2.total - e.total).abs() < 1e-9);
        prop_assert!((e2.heading - e.heading).abs() < 1e-9);
        // the signed heading error is δ
        prop_assert!((signed_heading_error(q_est, q_ref) - delta).abs() < 1e-9);
        // removing that heading leaves the tilt only
        let e3 = broad_error(remove_heading(q_est, delta), q_ref);
        prop_assert!(e3.heading < 1e-7 && (e3.total - theta).abs() < 1e-7);
    }
}

#[test]
fn pure_cases() {
    let id = [1.0, 0.0, 0.0, 0.0];
    let d = 10f64.to_radians();
    let e = broad_error(axis_angle([0.0, 0.0, 1.0], d), id);
    assert!((e.total - d).abs() < 1e-12 && (e.heading - d).abs() < 1e-12);
    assert!(e.inclination.abs() < 1e-7);
    let e = broad_error(axis_angle([1.0, -1.0, 0.0], d), id);
    assert!((e.total - d).abs() < 1e-12 && (e.inclination - d).abs() < 1e-12);
    assert!(e.heading.abs() < 1e-12);
    // the error is q_est ⊗ conj(q_ref), expressed in E
    let q_ref = axis_angle([0.3, -0.2, 0.9], 1.1);
    let qe = error_quaternion(multiply(axis_angle([0.0, 0.0, 1.0], d), q_ref), q_ref);
    assert!((qe[3].abs() - (d / 2.0).sin()).abs() < 1e-12);
    // a half turn about z: heading π (z/w = ±∞ → atan = π/2)
    let e = broad_error([0.0, 0.0, 0.0, 1.0], id);
    assert!((e.heading - std::f64::consts::PI).abs() < 1e-12);
    // NaN propagates (the accumulator then skips it)
    let e = broad_error([f64::NAN; 4], id);
    assert!(e.total.is_nan() && e.heading.is_nan() && e.inclination.is_nan());
}

#[test]
fn rmse_closed_form_and_nan_skipping() {
    let mut r = Rmse::default();
    for x in [3.0, 4.0, f64::NAN] {
        r.push(x);
    }
    assert_eq!(r.count(), 2);
    assert!((r.rmse() - (12.5f64).sqrt()).abs() < 1e-15);
    assert!(Rmse::default().rmse().is_nan());

    // alternating heading errors ±a and one NaN reference: RMSE a for total and heading, 0 incl.
    let a = 2f64.to_radians();
    let mut acc = BroadAccumulator::default();
    let id = [1.0, 0.0, 0.0, 0.0];
    for i in 0..100 {
        let s = if i % 2 == 0 { a } else { -a };
        acc.push(axis_angle([0.0, 0.0, 1.0], s), id);
    }
    acc.push(id, [f64::NAN; 4]);
    let r = acc.rmse_deg();
    assert!((r.total - 2.0).abs() < 1e-9 && (r.heading - 2.0).abs() < 1e-9);
    assert!(r.inclination < 1e-5);
    assert_eq!(acc.total.count(), 100);
}

#[test]
fn circular_mean_heading_offset() {
    let mut h = HeadingOffset::default();
    // 179°, 181° (= −179°), 183° (= −177°): symmetric about 181° = −179°, across the wrap
    for a in [179.0f64, -179.0, -177.0] {
        h.push(a.to_radians());
    }
    h.push(f64::NAN);
    let m = h.mean().to_degrees();
    assert!((m + 179.0).abs() < 1e-9, "{m}");
}
