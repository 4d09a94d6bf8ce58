//! TRIAD against the course's file F (magnetometer anchor, noisy data), exactness on the
//! noise-free trajectory, anchor matching, and degenerate input.

use crate::support::budget::{within, Budget};
use crate::support::recording::*;
use crate::support::tolerance::{in_epsilons, mean_std, vec3, wrap_deg};
use attitude::scalar::{I16F48, I8F24};
use attitude::so3::{frobenius_norm, normalize, Euler, Matrix3, Vector3};
use attitude::wahba::{triad, Anchor, VectorPair};
use attitude::{Error, Real};

fn he_unit() -> [f64; 3] {
    let n = (HE_NT[0] * HE_NT[0] + HE_NT[1] * HE_NT[1] + HE_NT[2] * HE_NT[2]).sqrt();
    HE_NT.map(|x| x / n)
}

fn course_triad<T: Real>(s: &CourseSample, anchor: Anchor) -> Result<Matrix3<T>, Error> {
    let g = vec3::<T>([0.0, 0.0, 1.0]);
    let h = vec3::<T>(he_unit());
    triad(
        &VectorPair::new(vec3(s.acc), g),
        &VectorPair::new(vec3(s.mag), h),
        anchor,
    )
}

#[test]
fn file_f_reproduced_with_magnetometer_anchor() {
    let data = course_trajectory("C_trajectory_noise1.csv");
    let f = Table::course("F_triad_noisy_euler_err.csv");
    assert_eq!(f.rows.len(), data.len());
    let mut max = 0.0f64;
    let mut errs = [Vec::new(), Vec::new(), Vec::new()];
    for (i, s) in data.iter().enumerate() {
        let r = course_triad::<f64>(s, Anchor::Second).unwrap();
        let e = Euler::from_dcm(&r).unwrap().to_degrees_f64();
        let logged = f.v3(i, ["yaw_err_deg", "pitch_err_deg", "roll_err_deg"]);
        for k in 0..3 {
            let err = wrap_deg(e[k] - s.truth_deg[k]);
            max = max.max(wrap_deg(err - logged[k]).abs());
            errs[k].push(err);
        }
    }
    println!("TRIAD (mag anchor) vs F: max {max:.3e} deg");
    // README: an independent f64 replay matched within 1.1e-13 deg; test tolerance 1e-11 deg.
    assert!(max <= 1e-11, "{max}");
    // std [1.536, 0.497, 0.769] deg (3 decimals printed)
    for (k, want) in [1.536, 0.497, 0.769].iter().enumerate() {
        let (_, s) = mean_std(&errs[k]);
        assert!((s - want).abs() <= 5e-4, "std {k}: {s}");
    }
}

#[test]
fn accelerometer_anchor_statistics_match_the_course_log() {
    // extras.txt: accel-first std [1.516, 0.459, 0.659] deg
    let data = course_trajectory("C_trajectory_noise1.csv");
    let mut errs = [Vec::new(), Vec::new(), Vec::new()];
    for s in &data {
        let r = course_triad::<f64>(s, Anchor::First).unwrap();
        let e = Euler::from_dcm(&r).unwrap().to_degrees_f64();
        for k in 0..3 {
            errs[k].push(wrap_deg(e[k] - s.truth_deg[k]));
        }
    }
    for (k, want) in [1.516, 0.459, 0.659].iter().enumerate() {
        let (_, s) = mean_std(&errs[k]);
        assert!((s - want).abs() <= 5e-4, "std {k}: {s}");
    }
}

/// Noise-free data: TRIAD is exact (course: max ‖R_triad − R_true‖_F = 9.33e-14) with either
/// anchor, and the anchor is matched to rounding.
#[test]
fn noise_free_triad_is_exact_and_matches_its_anchor() {
    let data = course_trajectory("C_trajectory_noise0.csv");
    let g = Vector3::new(0.0, 0.0, 1.0);
    let h = Vector3::from(he_unit());
    let (mut max_err, mut max_anchor) = (0.0f64, 0.0f64);
    for s in &data {
        let truth = truth_dcm(s);
        for anchor in [Anchor::First, Anchor::Second] {
            let r = course_triad::<f64>(s, anchor).unwrap();
            max_err = max_err.max(frobenius_norm(&(r - truth)));
            // R r_anchor = b̂_anchor, to a few ulps
            let (b, rf) = match anchor {
                Anchor::First => (Vector3::from(s.acc), g),
                Anchor::Second => (Vector3::from(s.mag), h),
            };
            let d = (r * rf - normalize(&b).unwrap()).abs().max();
            max_anchor = max_anchor.max(d);
        }
    }
    println!(
        "noise-free TRIAD: max ||R - R_true||_F {max_err:.3e}, anchor mismatch {max_anchor:.3e}"
    );
    // The true DCM comes from the logged Euler angles (%.17g, within 1.1e-12 deg = 2e-14 rad of
    // the generator): the bound 1e-13 of the issue holds with that reference.
    assert!(max_err <= 1e-13, "{max_err}");
    within::<f64>(Budget::TriadCourseAnchor, in_epsilons::<f64>(max_anchor)).unwrap();
}

/// The anchor is matched to rounding in other scalar types too, and the result is a rotation.
fn anchor_exact<T: Real>() {
    let data = course_trajectory("C_trajectory_noise1.csv");
    let h = vec3::<T>(he_unit());
    let mut worst = 0.0f64;
    for s in data.iter().step_by(7) {
        let r = course_triad::<T>(s, Anchor::Second).unwrap();
        let m = normalize(&vec3::<T>(s.mag)).unwrap();
        let d = (r * h - m).map(|e| e.to_f64().abs()).max();
        worst = worst.max(d);
    }
    println!(
        "{}: anchor mismatch {worst:.3e} ({:.1} LSB)",
        T::NAME,
        worst / T::EPSILON_F64
    );
    within::<T>(Budget::TriadCourseAnchor, in_epsilons::<T>(worst)).unwrap();
}

#[test]
fn anchor_matched_in_f32_and_fixed_point() {
    anchor_exact::<f32>();
    anchor_exact::<I8F24>();
    anchor_exact::<I16F48>();
}

#[test]
fn degenerate_inputs_give_errors_not_nan() {
    let g = Vector3::new(0.0, 0.0, 1.0f64);
    let h = Vector3::new(0.5, 0.1, 0.85);
    let ok = VectorPair::new(g, g);
    let p = |b: Vector3<f64>, r: Vector3<f64>| VectorPair::new(b, r);
    let z = Vector3::zeros();
    for anchor in [Anchor::First, Anchor::Second] {
        assert_eq!(triad(&p(z, g), &p(h, h), anchor), Err(Error::ZeroVector));
        assert_eq!(triad(&p(g, g), &p(h, z), anchor), Err(Error::ZeroVector));
        // parallel and anti-parallel, in the body or in the reference frame
        assert_eq!(
            triad(&ok, &p(g * 3.0, h), anchor),
            Err(Error::ParallelVectors)
        );
        assert_eq!(triad(&ok, &p(-g, h), anchor), Err(Error::ParallelVectors));
        assert_eq!(
            triad(&ok, &p(h, -g * 2.0), anchor),
            Err(Error::ParallelVectors)
        );
        // nearly parallel: below √ε in sine
        let tiny = Vector3::new(1e-9, 0.0, 1.0);
        assert_eq!(triad(&ok, &p(tiny, h), anchor), Err(Error::ParallelVectors));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let v = Vector3::new(bad, 0.0, 1.0);
            assert_eq!(triad(&p(v, g), &p(h, h), anchor), Err(Error::NonFinite));
            assert_eq!(triad(&ok, &p(h, v), anchor), Err(Error::NonFinite));
        }
    }
    // just above the threshold it still works and gives a rotation
    let near = Vector3::new(1e-6, 0.0, 1.0);
    let r = triad(&ok, &p(near, near), Anchor::First).unwrap();
    assert!(r.iter().all(|e| e.is_finite()));
    assert!(frobenius_norm(&(r.transpose() * r - Matrix3::identity())) < 1e-12);

    // fixed point: a saturated component is invalid input
    let s = |x: f64, y: f64, z: f64| {
        Vector3::new(I8F24::from_f64(x), I8F24::from_f64(y), I8F24::from_f64(z))
    };
    let sat = Vector3::new(I8F24::MAX, I8F24::from_f64(0.0), I8F24::from_f64(1.0));
    let gf = s(0.0, 0.0, 1.0);
    assert_eq!(
        triad(
            &VectorPair::new(sat, gf),
            &VectorPair::new(s(0.5, 0.1, 0.85), s(0.5, 0.1, 0.85)),
            Anchor::First
        ),
        Err(Error::NonFinite)
    );
    assert_eq!(
        triad(
            &VectorPair::new(gf, gf),
            &VectorPair::new(s(0.0, 0.0, 0.0), gf),
            Anchor::Second
        ),
        Err(Error::ZeroVector)
    );
}
