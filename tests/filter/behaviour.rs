//! Behaviour of the complementary filter beyond the course log: feedback geometry, small-error
//! response of the course gains, bad input in every scalar type, the physical defaults
//! (specific-force accelerometer, TRIAD start, dip from the data) and the misalignment correction.

use crate::support::budget::{budget, Budget};
use crate::support::recording::*;
use crate::support::tolerance::vec3;
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::scalar::{I16F48, I8F24};
use attitude::so3::{normalize, rexp, rotation_angle_between, Euler, Matrix3, Vector3};
use attitude::{Error, Real};

type Filter<T> = ComplementaryFilter<T, Exponential>;

fn he_unit() -> Vector3<f64> {
    let h = Vector3::from(HE_NT);
    h / h.dot(&h).sqrt()
}

/// `|â · correction| / Kp` over the course's noisy trajectory, in units of the type's ε.
fn feedback_orthogonality<T: Real>(acc_only: bool) -> f64 {
    let data = course_trajectory("C_trajectory_noise1.csv");
    let config = if acc_only {
        Config::course()
    } else {
        Config::course().without_acc()
    };
    let mut f = Filter::<T>::new(config).unwrap();
    let mut worst = 0.0f64;
    for s in &data {
        let (acc, mag) = (vec3::<T>(s.acc), vec3::<T>(s.mag));
        let fb = f
            .update(
                vec3(s.gyro),
                acc,
                if acc_only { None } else { Some(mag) },
                T::from_f64(DT),
            )
            .unwrap();
        // the direction the filter used, normalised exactly as it does
        let u = normalize(if acc_only { &acc } else { &mag }).unwrap();
        let c = fb.correction.map(|e| e.to_f64());
        let u = u.map(|e| e.to_f64());
        let e = if acc_only {
            fb.acc_error
        } else {
            fb.mag_error.unwrap()
        };
        let e_dot = e.map(|x| x.to_f64()).dot(&u);
        worst = worst.max((c.dot(&u) / 10.0).abs()).max(e_dot.abs());
        if acc_only {
            assert!(fb.mag_error.is_none());
        }
    }
    worst / T::EPSILON_F64
}

fn orthogonality_budget<T: Real>() -> f64 {
    budget::<T>(Budget::FeedbackOrthogonality)
}

/// e = û × (R v) is orthogonal to û by construction (the bound and its reason:
/// `Budget::FeedbackOrthogonality`).
#[test]
fn accelerometer_only_feedback_is_orthogonal_to_the_accelerometer() {
    for (name, eps_units, bound) in [
        (
            "f64",
            feedback_orthogonality::<f64>(true),
            orthogonality_budget::<f64>(),
        ),
        (
            "f32",
            feedback_orthogonality::<f32>(true),
            orthogonality_budget::<f32>(),
        ),
        (
            "I8F24",
            feedback_orthogonality::<I8F24>(true),
            orthogonality_budget::<I8F24>(),
        ),
        (
            "I16F48",
            feedback_orthogonality::<I16F48>(true),
            orthogonality_budget::<I16F48>(),
        ),
    ] {
        println!("acc-only: max |â·w_a| = {eps_units:.2} ε ({name})");
        assert!(eps_units <= bound, "{name}: {eps_units} ε");
    }
}

#[test]
fn magnetometer_only_feedback_is_orthogonal_to_the_magnetometer() {
    for (name, eps_units, bound) in [
        (
            "f64",
            feedback_orthogonality::<f64>(false),
            orthogonality_budget::<f64>(),
        ),
        (
            "f32",
            feedback_orthogonality::<f32>(false),
            orthogonality_budget::<f32>(),
        ),
        (
            "I8F24",
            feedback_orthogonality::<I8F24>(false),
            orthogonality_budget::<I8F24>(),
        ),
        (
            "I16F48",
            feedback_orthogonality::<I16F48>(false),
            orthogonality_budget::<I16F48>(),
        ),
    ] {
        println!("mag-only: max |m̂·w_m| = {eps_units:.2} ε ({name})");
        assert!(eps_units <= bound, "{name}: {eps_units} ε");
    }
}

/// Course README, 'Behaviour worth testing' (from extras.txt): perfect sensors, zero rate, 1°
/// initial error about each eigen-axis of M = (I − g gᵀ) + (I − h hᵀ) (eigenvalues 0.129, 1.871,
/// 2.000): the error falls to 1/e after 0.740 s, 0.060 s, 0.040 s; errors at 5 s / 20 s. The
/// README's bias peak (1.34e-2 deg/s) is not reproduced: see the comment in the loop.
#[test]
fn small_error_response_time_constants() {
    let g = Vector3::new(0.0, 0.0, 1.0);
    let h = he_unit();
    let i3 = Matrix3::<f64>::identity();
    let m = (i3 - g * g.transpose()) + (i3 - h * h.transpose());
    // closed form with c = g·h: M(g + h) = (1 − c)(g + h), M(g − h) = (1 + c)(g − h),
    // M(g × h) = 2 (g × h)
    let c = g.dot(&h);
    let unit = |v: Vector3<f64>| v / v.dot(&v).sqrt();
    let axes = [unit(g + h), unit(g - h), unit(g.cross(&h))];
    let lambdas = [1.0 - c, 1.0 + c, 2.0];
    for (k, (l, want)) in lambdas.iter().zip([0.1287, 1.8713, 2.0000]).enumerate() {
        assert!((l - want).abs() < 5e-5, "eigenvalue {l}");
        assert!((m * axes[k] - axes[k] * *l).amax() < 1e-15);
    }
    for (a, want) in (-axes[0]).iter().zip([-0.2470, -0.0578, -0.9673]) {
        assert!((a - want).abs() < 5e-5, "slow axis {:?}", axes[0]);
    }

    let expected_tau = [0.740, 0.060, 0.040];
    let expected_5s = [5.63e-2, 3.28e-3, 3.07e-3];
    let expected_20s = [1.15e-2, 7.26e-4, 6.79e-4];
    for (n, axis) in axes.iter().enumerate() {
        let r0 = rexp(&(axis * 1f64.to_radians()), 1.0);
        let mut config = Config::<f64>::course();
        config.initial_dcm = r0;
        let mut f = Filter::<f64>::new(config).unwrap();
        let (mut tau, mut at5, mut at20, mut max_bias) = (None, 0.0, 0.0, 0.0f64);
        for step in 1..=1000 {
            f.update(Vector3::zeros(), g, Some(h), DT).unwrap();
            let err = rotation_angle_between(f.dcm(), &i3).to_degrees();
            if tau.is_none() && err <= 1.0 / std::f64::consts::E {
                tau = Some(step as f64 * DT);
            }
            if step == 250 {
                at5 = err;
            }
            if step == 1000 {
                at20 = err;
            }
            let b = f.bias().map(f64::to_degrees);
            max_bias = max_bias.max(b.amax());
        }
        let tau = tau.unwrap();
        println!(
            "axis {n} (λ = {:.4}): 1/e after {tau:.3} s, error at 5 s {at5:.3e} deg, at 20 s {at20:.3e} deg, max bias {max_bias:.3e} deg/s",
            lambdas[n]
        );
        assert!((tau - expected_tau[n]).abs() < 1e-9, "axis {n}: {tau}");
        assert!((at5 / expected_5s[n] - 1.0).abs() < 5e-3, "axis {n}: {at5}");
        assert!(
            (at20 / expected_20s[n] - 1.0).abs() < 5e-3,
            "axis {n}: {at20}"
        );
        // The bias peak: the README quotes 1.34e-2 deg/s for all three axes, which we do not
        // reproduce; the linearised loop (scalar recursion per eigen-direction, the course's
        // update order) predicts 8.59e-2, 9.83e-2, 9.84e-2 deg/s and reproduces the README's
        // 1/e times and 5 s / 20 s errors exactly, so we check the peak against it (within
        // 10 %: the full filter is not exactly linear, and its bias is a 3-vector).
        let (mut th, mut b, mut peak) = (1.0f64, 0.0f64, 0.0f64);
        for _ in 0..1000 {
            (th, b) = (
                th - DT * (10.0 * lambdas[n] * th + b),
                b + DT * lambdas[n] * th,
            );
            peak = peak.max(b.abs());
        }
        assert!(
            (max_bias / peak - 1.0).abs() < 0.1,
            "axis {n}: {max_bias} vs linear {peak}"
        );
    }
}

/// Runs a few good updates, then checks that `bad` is rejected with `want` and changes nothing.
fn assert_rejected<T: Real>(
    f: &mut Filter<T>,
    bad: (Vector3<T>, Vector3<T>, Option<Vector3<T>>, T),
    want: Error,
    what: &str,
) {
    let before = *f;
    let got = f.update(bad.0, bad.1, bad.2, bad.3);
    assert_eq!(got.err(), Some(want), "{} {what}", T::NAME);
    assert_eq!(f.dcm(), before.dcm(), "{} {what}: R changed", T::NAME);
    assert_eq!(f.bias(), before.bias(), "{} {what}: b changed", T::NAME);
    assert_eq!(
        f.steps(),
        before.steps(),
        "{} {what}: steps changed",
        T::NAME
    );
    assert_eq!(
        f.mag_reference(),
        before.mag_reference(),
        "{} {what}",
        T::NAME
    );
    assert_eq!(
        f.is_initialised(),
        before.is_initialised(),
        "{} {what}",
        T::NAME
    );
}

fn bad_inputs<T: Real>(invalid: &[T]) {
    let v = |x: f64, y: f64, z: f64| vec3::<T>([x, y, z]);
    let (gyro, acc, mag, dt) = (
        v(0.1, -0.2, 0.05),
        v(0.0, 0.1, 1.0),
        v(0.4, 0.1, 0.9),
        T::from_f64(0.02),
    );
    for config in [Config::course(), Config::default()] {
        let mut f = Filter::<T>::new(config).unwrap();
        // a pending TRIAD initialisation must survive rejected samples too
        assert_rejected(
            &mut f,
            (gyro, Vector3::zeros(), Some(mag), dt),
            Error::ZeroVector,
            "zero acc before init",
        );
        for _ in 0..5 {
            f.update(gyro, acc, Some(mag), dt).unwrap();
        }
        let z = Vector3::zeros();
        assert_rejected(
            &mut f,
            (gyro, z, Some(mag), dt),
            Error::ZeroVector,
            "zero acc",
        );
        assert_rejected(
            &mut f,
            (gyro, acc, Some(z), dt),
            Error::ZeroVector,
            "zero mag",
        );
        assert_rejected(
            &mut f,
            (gyro, acc, Some(mag), T::zero()),
            Error::InvalidTimeStep,
            "dt = 0",
        );
        assert_rejected(
            &mut f,
            (gyro, acc, Some(mag), -dt),
            Error::InvalidTimeStep,
            "dt < 0",
        );
        assert_rejected(
            &mut f,
            (gyro, acc, None, T::from_f64(1.5)),
            Error::InvalidTimeStep,
            "dt > max_dt",
        );
        for &x in invalid {
            let w = Vector3::new(x, T::zero(), T::zero());
            assert_rejected(&mut f, (w, acc, Some(mag), dt), Error::NonFinite, "gyro");
            assert_rejected(&mut f, (gyro, w, Some(mag), dt), Error::NonFinite, "acc");
            assert_rejected(&mut f, (gyro, acc, Some(w), dt), Error::NonFinite, "mag");
            assert_rejected(&mut f, (gyro, acc, None, x), Error::InvalidTimeStep, "dt");
        }
        // and the filter still works afterwards
        f.update(gyro, acc, Some(mag), dt).unwrap();
        f.update(gyro, acc, None, dt).unwrap();
    }
}

#[test]
fn bad_input_leaves_the_state_untouched_f64() {
    bad_inputs::<f64>(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
}

#[test]
fn bad_input_leaves_the_state_untouched_f32() {
    bad_inputs::<f32>(&[f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
}

#[test]
fn bad_input_leaves_the_state_untouched_fixed_point() {
    bad_inputs::<I8F24>(&[I8F24::MAX, I8F24::MIN]);
    bad_inputs::<I16F48>(&[I16F48::MAX, I16F48::MIN]);
}

/// Saturation *inside* the update (valid inputs, unrepresentable intermediate) is rejected.
#[test]
fn saturation_inside_the_update_is_rejected() {
    let v = |x: f64, y: f64, z: f64| vec3::<I8F24>([x, y, z]);
    let (acc, mag, dt) = (v(0.0, 0.1, 1.0), v(0.4, 0.1, 0.9), I8F24::from_f64(0.02));
    let mut f = Filter::<I8F24>::course().unwrap();
    f.update(v(0.1, 0.0, 0.0), acc, Some(mag), dt).unwrap();
    // gyro − b + Kp e: 127.9 rad/s plus a feedback of up to 20 rad/s overflows ±128
    let mut bias = *f.bias();
    bias.x = I8F24::from_f64(-0.5);
    f.set_state(*f.dcm(), bias).unwrap();
    assert_rejected(
        &mut f,
        (v(127.9, 0.0, 0.0), acc, Some(mag), dt),
        Error::Saturated,
        "rate overflow",
    );
    // |ωΔt|² overflows: 100 rad/s on three axes for 0.9 s (θ² = 24300 > 128)
    assert_rejected(
        &mut f,
        (v(100.0, 100.0, 100.0), acc, Some(mag), I8F24::from_f64(0.9)),
        Error::Saturated,
        "θ² overflow",
    );
    // f32: a finite but huge rate overflows θ²
    let mut g = Filter::<f32>::course().unwrap();
    let w = Vector3::new(1e30f32, 0.0, 0.0);
    let before = *g.dcm();
    assert_eq!(
        g.update(w, Vector3::new(0.0, 0.0, 1.0), None, 0.02).err(),
        Some(Error::Saturated)
    );
    assert_eq!(*g.dcm(), before);
    // the bias update overflows: b_y = 127.9 (the gyro reads the same, so the rate is small),
    // Ki_a = 100 and e_a = [0, −1, 0] push it by +2 past the rail
    let mut c = Config::<I8F24>::course();
    c.ki_acc = I8F24::from_f64(100.0);
    c.initial_bias = v(0.0, 127.9, 0.0);
    let mut h = Filter::<I8F24>::new(c).unwrap();
    let before = *h.bias();
    let r = h.update(v(0.0, 127.9, 0.0), v(1.0, 0.0, 0.0), None, dt);
    assert_eq!(r.err(), Some(Error::Saturated));
    assert_eq!(*h.bias(), before);
}

#[test]
fn invalid_configurations_are_refused() {
    let ok = Config::<f64>::default();
    let mut c = ok;
    c.kp_acc = -1.0;
    assert_eq!(Filter::new(c).err(), Some(Error::InvalidConfig));
    let mut c = ok;
    c.ki_mag = f64::NAN;
    assert_eq!(Filter::new(c).err(), Some(Error::NonFinite));
    let mut c = ok;
    c.max_dt = 0.0;
    assert_eq!(Filter::new(c).err(), Some(Error::InvalidConfig));
    let mut c = ok;
    c.mag_reference = Vector3::new(0.0, 0.0, -3.0);
    assert_eq!(Filter::new(c).err(), Some(Error::ParallelVectors));
    let mut c = ok;
    c.acc_reference = Vector3::zeros();
    assert_eq!(Filter::new(c).err(), Some(Error::ZeroVector));
    let mut c = ok;
    c.initial_dcm = Matrix3::identity() * 1.01;
    assert_eq!(Filter::new(c).err(), Some(Error::NotARotation));
    let mut c = ok;
    c.misalignment = -Matrix3::identity();
    assert_eq!(Filter::new(c).err(), Some(Error::NotARotation));
    let mut f = Filter::new(ok).unwrap();
    assert_eq!(
        f.set_state(Matrix3::zeros(), Vector3::zeros()).err(),
        Some(Error::NotARotation)
    );
    assert_eq!(*f.dcm(), Matrix3::identity());
}

/// A real IMU at rest (specific force, m/s², µT, any dip): the default configuration starts at
/// the true attitude by TRIAD, with heading relative to magnetic north, and stays there.
#[test]
fn default_config_handles_a_real_accelerometer_and_magnetometer() {
    let truth = Euler::new(0.7, -0.3, 2.5f64).to_dcm();
    let dip = 69f64.to_radians();
    let field_ned = Vector3::new(dip.cos(), 0.0, dip.sin()) * 44.0;
    let sf_ned = Vector3::new(0.0, 0.0, -9.81); // specific force at rest: up
    let (acc, mag) = (truth * sf_ned, truth * field_ned);
    let mut f = Filter::<f64>::new(Config::default()).unwrap();
    let fb = f.update(Vector3::zeros(), acc, Some(mag), 0.0035).unwrap();
    assert!(fb.initialised);
    assert!(rotation_angle_between(f.dcm(), &truth) < 1e-14);
    let h = f.mag_reference();
    assert!(
        (h - field_ned / 44.0).amax() < 1e-15,
        "dip estimated: {h:?}"
    );
    for _ in 0..1000 {
        f.update(Vector3::zeros(), acc, Some(mag), 0.0035).unwrap();
    }
    assert!(rotation_angle_between(f.dcm(), &truth) < 1e-13);

    // 6D: the tilt comes from the accelerometer, the heading from R0 (here yaw 0)
    let mut f = Filter::<f64>::new(Config::default()).unwrap();
    f.update(Vector3::zeros(), acc, None, 0.0035).unwrap();
    let e = f.euler();
    let t = Euler::from_dcm(&truth).unwrap();
    assert!((e.pitch - t.pitch).abs() < 1e-14 && (e.roll - t.roll).abs() < 1e-14);
    assert!(e.yaw.abs() < 1e-14);

    // the same in I8F24 (values in m/s² and µT fit its ±128 range)
    let mut f = Filter::<I8F24>::new(Config::default()).unwrap();
    let c = |v: Vector3<f64>| v.map(I8F24::from_f64);
    for _ in 0..100 {
        f.update(
            Vector3::zeros(),
            c(acc),
            Some(c(mag)),
            I8F24::from_f64(0.0035),
        )
        .unwrap();
    }
    let r = f.dcm().map(|e| e.to_f64());
    assert!(
        rotation_angle_between(&r, &truth) < 1e-5,
        "{}",
        rotation_angle_between(&r, &truth)
    );
}

/// A misaligned magnetometer (`m_meas = R_mis m`) with the misalignment configured gives zero
/// magnetometer error at the true attitude; without it the error is the misalignment's.
#[test]
fn misalignment_is_corrected_by_its_transpose() {
    let truth = Euler::new(-1.2, 0.4, 0.3f64).to_dcm();
    let r_mis = rexp(&Vector3::new(2.0, -3.0, 5.0).map(f64::to_radians), 1.0);
    let h = he_unit();
    let g = Vector3::new(0.0, 0.0, 1.0);
    let mag = r_mis * (truth * h);
    let mut c = Config::<f64>::course();
    c.initial_dcm = truth;
    c.misalignment = r_mis;
    let mut f = Filter::<f64>::new(c).unwrap();
    let fb = f
        .update(Vector3::zeros(), truth * g, Some(mag), DT)
        .unwrap();
    assert!(fb.mag_error.unwrap().amax() < 1e-15 && fb.acc_error.amax() < 1e-15);
    c.misalignment = Matrix3::identity();
    let mut f = Filter::<f64>::new(c).unwrap();
    let fb = f
        .update(Vector3::zeros(), truth * g, Some(mag), DT)
        .unwrap();
    assert!(fb.mag_error.unwrap().amax() > 1e-2);
}

/// Exact-zero gyro samples (the noise-free data are full of them) still get corrected.
#[test]
fn zero_gyro_samples_are_corrected() {
    let mut f = Filter::<f64>::course().unwrap();
    let g = Vector3::new(0.0, 0.0, 1.0);
    let acc = Euler::new(0.0, 0.1, 0.0f64).to_dcm() * g;
    let fb = f.update(Vector3::zeros(), acc, None, DT).unwrap();
    assert!(fb.correction.amax() > 0.1);
    assert!(*f.dcm() != Matrix3::identity());
}
