//! `Ahrs` mechanisms, each isolated on synthetic data with a known truth.
//!
//! The simulator integrates a body rate exactly (f64), and produces the sensor readings of an
//! ideal IMU: `gyr = ω + b`, `acc = Rᵀ(a_n − g_n)` with `g_n = (0, 0, 9.81)` (NED, so a resting
//! accelerometer reads `+9.81` along the up axis), `mag = Rᵀ m_n`. Errors are the BROAD split
//! (inclination / heading about NED's vertical) of `q_est ⊗ conj(q_true)`.
//! Tolerances are stated per test (and per scalar type where the type matters).

use crate::support::budget::{budget, Budget};
use crate::support::quaternion::{axis_angle, multiply, rotate, rotate_inverse};
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::broad::broad_error;
use attitude::scalar::I8F24;
use attitude::{Error, Real};
use proptest::prelude::*;

const G: f64 = 9.81;

fn euler(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    // body → NED for 3-2-1 angles: q = q_z(yaw) q_y(pitch) q_x(roll)
    multiply(
        axis_angle([0.0, 0.0, 1.0], yaw),
        multiply(
            axis_angle([0.0, 1.0, 0.0], pitch),
            axis_angle([1.0, 0.0, 0.0], roll),
        ),
    )
}
fn field(norm: f64, dip_deg: f64, decl_deg: f64) -> [f64; 3] {
    let (d, c) = (dip_deg.to_radians(), decl_deg.to_radians());
    [
        norm * d.cos() * c.cos(),
        norm * d.cos() * c.sin(),
        norm * d.sin(),
    ]
}

/// Truth and readings of one sample.
#[derive(Clone, Copy)]
struct Sample {
    q: [f64; 4],
    gyr: [f64; 3],
    acc: [f64; 3],
    mag: [f64; 3],
}

/// Simulates `n` samples at `dt`: body rate `w(t)` [rad/s, S frame], linear acceleration
/// `a(t)` [m/s², NED], field `m(t)` [NED], gyro bias `b`.
fn simulate(
    q0: [f64; 4],
    n: usize,
    dt: f64,
    w: impl Fn(f64) -> [f64; 3],
    a: impl Fn(f64) -> [f64; 3],
    m: impl Fn(f64) -> [f64; 3],
    b: [f64; 3],
) -> Vec<Sample> {
    let mut q = q0;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * dt;
        // the rate of the step ending at t (midpoint), integrated exactly as a constant
        let wm = w(t - dt / 2.0);
        if i > 0 {
            let th = (wm[0] * wm[0] + wm[1] * wm[1] + wm[2] * wm[2]).sqrt() * dt;
            q = multiply(q, axis_angle(wm, th));
        }
        let an = a(t);
        let f = [an[0], an[1], an[2] - G];
        out.push(Sample {
            q,
            gyr: [wm[0] + b[0], wm[1] + b[1], wm[2] + b[2]],
            acc: rotate_inverse(q, f),
            mag: rotate_inverse(q, m(t)),
        });
    }
    out
}

/// Bounded linear acceleration [m/s², NED], one sinusoid per axis (0.9, 1.3 and 1.7 Hz) with
/// the given amplitudes: what a hand-held or walking sensor sees, and what the inertial-frame
/// low-pass must reject.
fn swaying(amp: [f64; 3]) -> impl Fn(f64) -> [f64; 3] {
    move |t| {
        let p = 2.0 * std::f64::consts::PI;
        [
            amp[0] * (p * 0.9 * t).sin(),
            amp[1] * (p * 1.3 * t + 1.0).sin(),
            amp[2] * (p * 1.7 * t).cos(),
        ]
    }
}

fn conv<T: Real>(v: [f64; 3]) -> [T; 3] {
    v.map(T::from_f64)
}
fn q_of<T: Real>(f: &Ahrs<T>, six: bool) -> [f64; 4] {
    let q = if six {
        f.quaternion_6d()
    } else {
        f.quaternion()
    };
    [q.w.to_f64(), q.x.to_f64(), q.y.to_f64(), q.z.to_f64()]
}

/// Runs the samples; returns per-sample (inclination, heading) errors in degrees.
fn run<T: Real>(f: &mut Ahrs<T>, s: &[Sample], dt: f64, nine: bool) -> Vec<(f64, f64)> {
    let dt = T::from_f64(dt);
    s.iter()
        .map(|x| {
            if nine {
                f.update(conv(x.gyr), conv(x.acc), Some(conv(x.mag)), dt)
                    .unwrap();
            } else {
                f.update_6d(conv(x.gyr), conv(x.acc), dt).unwrap();
            }
            let e = broad_error(q_of(f, false), x.q);
            (e.inclination.to_degrees(), e.heading.to_degrees())
        })
        .collect()
}

fn new<T: Real>() -> Ahrs<T> {
    Ahrs::new(&AhrsConfig::default()).unwrap()
}

fn zero3(_: f64) -> [f64; 3] {
    [0.0; 3]
}

/// Fast initial convergence: the first sample already gives inclination and heading (running-mean
/// gains start at 1). Tolerances: `Budget::AhrsFirstSample`.
fn first_sample_exact<T: Real>() {
    let tol = budget::<T>(Budget::AhrsFirstSample);
    for (r, p, y) in [
        (30.0, -20.0, 100.0),
        (170.0, 10.0, -150.0),
        (-60.0, 80.0, 45.0),
    ] {
        let q0 = euler(f64::to_radians(r), f64::to_radians(p), f64::to_radians(y));
        let s = simulate(
            q0,
            1,
            0.01,
            zero3,
            zero3,
            |_| field(48.0, 60.0, 0.0),
            [0.0; 3],
        );
        let mut f = new::<T>();
        let e = run(&mut f, &s, 0.01, true)[0];
        assert!(
            e.0 < tol && e.1 < tol,
            "{} ({r},{p},{y}): incl {} heading {}",
            T::NAME,
            e.0,
            e.1
        );
    }
}
#[test]
fn first_sample_gives_inclination_and_heading() {
    first_sample_exact::<f64>();
    first_sample_exact::<f32>();
    first_sample_exact::<I8F24>();
}

/// Inclination never depends on the magnetometer: a 9D run fed a wildly varying "magnetometer"
/// has the 6D part (`quaternion_6d`) of a 6D run, and its output's inclination equals the 6D
/// inclination, to rounding (f64: quaternion components within 1e-13, inclination within 1e-9°;
/// the 9D state holds the full orientation, from which the 6D part is recovered by undoing the
/// heading rotation, so the two runs differ by a few roundings, not by a dependence).
#[test]
fn magnetometer_cannot_tilt() {
    let dt = 0.005;
    let s = simulate(
        euler(0.2, -0.1, 0.5),
        6000,
        dt,
        |t| [0.8 * (1.3 * t).sin(), 0.6 * (0.7 * t).cos(), 0.5],
        |t| [2.0 * (3.0 * t).sin(), 0.0, 1.0 * (2.0 * t).cos()],
        |t| {
            [
                40.0 * (5.0 * t).sin(),
                80.0 * (0.3 * t).cos(),
                10.0 + 30.0 * (t * 7.0).sin(),
            ]
        },
        [0.01, -0.02, 0.005],
    );
    let mut f9 = new::<f64>();
    let mut f6 = new::<f64>();
    let (mut worst6, mut worst_i) = (0.0f64, 0.0f64);
    for x in &s {
        f9.update(x.gyr, x.acc, Some(x.mag), dt).unwrap();
        f6.update_6d(x.gyr, x.acc, dt).unwrap();
        let (a, b) = (q_of(&f9, true), q_of(&f6, true));
        worst6 = (0..4).fold(worst6, |w, k| w.max((a[k] - b[k]).abs()));
        let i9 = broad_error(q_of(&f9, false), x.q).inclination;
        let i6 = broad_error(q_of(&f6, false), x.q).inclination;
        worst_i = worst_i.max((i9 - i6).abs());
    }
    assert!(worst6 < 1e-13, "6D part differs by {worst6:e}");
    assert!(
        worst_i.to_degrees() < 1e-9,
        "inclination differs by {worst_i:e} rad"
    );
}

/// Strong, bounded linear acceleration (about 1.4 g peak, 0.9-1.7 Hz, three axes) while the
/// sensor turns: the low-pass in the quasi-inertial frame keeps the inclination error small,
/// while the accelerometer alone would be off by up to ~50°. Bound: RMS < 0.5° and max < 1.2° after
/// the first 15 s (measured about 0.2° / 0.5°; Butterworth attenuation (0.075/f)² at 0.9 Hz is
/// 0.7 % of 14 m/s²).
fn linear_acceleration<T: Real>() {
    let dt = 0.005;
    let a = swaying([10.0, 8.0, 6.0]);
    let s = simulate(
        euler(0.3, 0.2, 0.0),
        12000,
        dt,
        |t| [0.1 * t.cos(), -0.2, 0.5],
        a,
        |_| field(50.0, 60.0, 0.0),
        [0.0; 3],
    );
    let raw_max = s
        .iter()
        .map(|x| {
            let up = rotate(x.q, x.acc);
            (up[0].hypot(up[1])).atan2(-up[2]).to_degrees()
        })
        .fold(0.0, f64::max);
    assert!(raw_max > 40.0, "scenario too weak: {raw_max}");
    let mut f = new::<T>();
    let e = run(&mut f, &s, dt, false);
    let tail = &e[3000..];
    let rms = (tail.iter().map(|x| x.0 * x.0).sum::<f64>() / tail.len() as f64).sqrt();
    let max = tail.iter().map(|x| x.0).fold(0.0, f64::max);
    assert!(rms < 0.5 && max < 1.2, "{}: rms {rms} max {max}", T::NAME);
}
#[test]
fn survives_strong_linear_acceleration() {
    linear_acceleration::<f64>();
    linear_acceleration::<f32>();
    linear_acceleration::<I8F24>();
}

/// Rest detection and bias at rest: a resting IMU with a 0.5..0.8 °/s bias and gyro noise: rest
/// is detected after `rest_min_time`, and the bias converges (time constant 3 s) to within
/// 0.01 °/s after 20 s, for every scalar type (I8F24 resolves 6e-8 rad/s).
fn bias_at_rest<T: Real>() {
    let dt = 0.01;
    let b = [
        0.5f64.to_radians(),
        -0.8f64.to_radians(),
        0.3f64.to_radians(),
    ];
    let mut s = simulate(
        euler(0.4, -0.3, 1.0),
        2000,
        dt,
        zero3,
        zero3,
        |_| field(45.0, 65.0, 0.0),
        b,
    );
    // deterministic noise, 0.05 °/s and 0.02 m/s² amplitude
    for (i, x) in s.iter_mut().enumerate() {
        let n = |k: usize| ((i * 7919 + k * 104729) % 1000) as f64 / 500.0 - 1.0;
        for k in 0..3 {
            x.gyr[k] += 0.05f64.to_radians() * n(k);
            x.acc[k] += 0.02 * n(k + 3);
        }
    }
    let mut f = new::<T>();
    let dtt = T::from_f64(dt);
    let mut first_rest = None;
    for (i, x) in s.iter().enumerate() {
        let st = f
            .update(conv(x.gyr), conv(x.acc), Some(conv(x.mag)), dtt)
            .unwrap();
        if st.rest && first_rest.is_none() {
            first_rest = Some(i);
        }
    }
    let fr = first_rest.expect("rest never detected");
    assert!((148..=152).contains(&fr), "rest after {fr} samples");
    let be = f.bias();
    for k in 0..3 {
        let err = (be[k].to_f64() - b[k]).abs().to_degrees();
        assert!(err < 0.01, "{}: bias error {err} °/s", T::NAME);
    }
}
#[test]
fn bias_converges_at_rest() {
    bias_at_rest::<f64>();
    bias_at_rest::<f32>();
    bias_at_rest::<I8F24>();
}

/// Rest detection refuses motion: a slow 3 °/s rotation is not rest (the low-passed rate exceeds
/// the 2 °/s limit), so the rotation is not learnt as bias.
#[test]
fn slow_rotation_is_not_rest() {
    let dt = 0.01;
    let s = simulate(
        euler(0.0, 0.0, 0.0),
        2000,
        dt,
        |_| [0.0, 0.0, 3f64.to_radians()],
        zero3,
        |_| field(45.0, 65.0, 0.0),
        [0.0; 3],
    );
    let mut f = new::<f64>();
    for x in &s {
        assert!(!f.update(x.gyr, x.acc, Some(x.mag), dt).unwrap().rest);
    }
    assert!(f.bias()[2].abs() < 1e-4);
}

/// Bias in motion, without any rest: a coning motion (all sensor axes sweep through the
/// horizontal) with an unknown 0.4 °/s bias, 6D mode; the gravity-observed bias is learnt
/// through the low-passed rotation matrix: after 400 s the error is below 25 % of the initial
/// (time constant 60 s, but only two of three axes are observed at a time).
#[test]
fn bias_tracked_in_motion() {
    let dt = 0.01;
    let b = [
        0.3f64.to_radians(),
        -0.2f64.to_radians(),
        0.15f64.to_radians(),
    ];
    let w = |t: f64| [0.6 * (0.5 * t).cos(), 0.6 * (0.5 * t).sin(), 0.4];
    let s = simulate(
        euler(0.0, 0.0, 0.0),
        40000,
        dt,
        w,
        zero3,
        |_| field(45.0, 65.0, 0.0),
        b,
    );
    let mut f = new::<f32>();
    run(&mut f, &s, dt, false);
    let be = f.bias();
    let err: f64 = (0..3)
        .map(|k| (be[k] as f64 - b[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    let b0: f64 = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(
        err < 0.25 * b0,
        "bias error {} of {} °/s",
        err.to_degrees(),
        b0.to_degrees()
    );
    // and switched off it learns nothing
    let cfg = {
        let mut c = AhrsConfig::default();
        c.tau_bias_motion = f64::INFINITY;
        c
    };
    let mut g = Ahrs::<f32>::new(&cfg).unwrap();
    run(&mut g, &s, dt, false);
    assert!(g.bias().iter().all(|x| *x == 0.0));
}

/// Magnetic disturbance: after 30 s in the undisturbed field (reference established), a local
/// field (norm +45 %, or the same norm with the dip changed by 25°) is added for 20 s while the
/// sensor turns about the vertical at 20 °/s. The disturbance is detected and flagged from the
/// first correction after its onset on (the magnetometer is read once per correction interval,
/// 0.04 s = 4 samples by default, so at most 4 of the 2000 samples are not yet flagged), the
/// heading is held by the gyroscope (error < 0.1°); with detection disabled the heading error
/// exceeds 3°.
#[test]
fn magnetic_disturbance_rejected() {
    let dt = 0.01;
    let earth = field(48.0, 60.0, 0.0);
    let norm_dist = move |t: f64| {
        if (30.0..50.0).contains(&t) {
            [earth[0] + 12.0, earth[1] + 15.0, earth[2] + 10.0]
        } else {
            earth
        }
    };
    let dip_dist = move |t: f64| {
        if (30.0..50.0).contains(&t) {
            field(48.0, 35.0, 20.0)
        } else {
            earth
        }
    };
    for m in [&norm_dist as &dyn Fn(f64) -> [f64; 3], &dip_dist] {
        let w = |t: f64| {
            if t > 25.0 {
                [0.0, 0.0, 20f64.to_radians()]
            } else {
                [0.0; 3]
            }
        };
        let s = simulate(euler(0.1, -0.2, 0.0), 5000, dt, w, zero3, m, [0.0; 3]);
        let mut f = new::<f32>();
        let dtt = dt as f32;
        let mut flagged = 0;
        let mut worst: f64 = 0.0;
        for (i, x) in s.iter().enumerate() {
            let st = f
                .update(conv(x.gyr), conv(x.acc), Some(conv(x.mag)), dtt)
                .unwrap();
            let t = i as f64 * dt;
            if (30.0..50.0).contains(&t) {
                flagged += st.mag_disturbed as usize;
                worst = worst.max(broad_error(q_of(&f, false), x.q).heading.to_degrees());
            }
        }
        let late = (AhrsConfig::default().correction_interval / dt).ceil() as usize;
        assert!(flagged >= 2000 - late, "flagged {flagged}");
        assert!(worst < 0.1, "heading error during disturbance {worst}");
        let cfg = {
            let mut c = AhrsConfig::default();
            c.mag_norm_th = 10.0;
            c.mag_dip_th = 1.5;
            c
        };
        let mut g = Ahrs::<f32>::new(&cfg).unwrap();
        let e = run(&mut g, &s, dt, true);
        let worst_off = e[3000..5000].iter().map(|x| x.1).fold(0.0, f64::max);
        assert!(worst_off > 3.0, "without rejection {worst_off}");
    }
}

/// The magnetic reference is estimated from the data (no place's field is built in): for fields
/// from the equator to the southern hemisphere, after 10 s at rest the reference norm is within
/// 0.1 % and the dip within 0.05°, and heading zero is magnetic north (error < 0.01°).
#[test]
fn magnetic_reference_estimated_anywhere() {
    let dt = 0.01;
    for (norm, dip) in [
        (25.0, 0.0),
        (48.0, 60.0),
        (44.0, 69.0),
        (60.0, -45.0),
        (0.5, 75.0),
    ] {
        let q0 = euler(0.2, 0.3, 2.0);
        let s = simulate(
            q0,
            1000,
            dt,
            zero3,
            zero3,
            move |_| field(norm, dip, 0.0),
            [0.0; 3],
        );
        let mut f = new::<f64>();
        let e = run(&mut f, &s, dt, true);
        let (n, d) = f.mag_reference().expect("no reference");
        assert!((n / norm - 1.0).abs() < 1e-3, "norm {n} vs {norm}");
        assert!(
            (d.to_degrees() - dip).abs() < 0.05,
            "dip {} vs {dip}",
            d.to_degrees()
        );
        assert!(e[999].1 < 0.01, "heading {}", e[999].1);
    }
}

/// A known field with declination: heading zero becomes the field's reference direction (true
/// north when the field is given with its declination); the default is magnetic north, 12° off.
#[test]
fn known_field_sets_heading_reference() {
    let dt = 0.01;
    let f_ned = field(50.0, 62.0, 12.0);
    let q0 = euler(0.0, 0.0, 0.7);
    let s = simulate(q0, 500, dt, zero3, zero3, move |_| f_ned, [0.0; 3]);
    let cfg = {
        let mut c = AhrsConfig::default();
        c.mag_field = Some(f_ned);
        c
    };
    let mut f = Ahrs::<f64>::new(&cfg).unwrap();
    assert!(f.mag_reference().is_some());
    let e = run(&mut f, &s, dt, true);
    assert!(e[499].1 < 1e-6, "known field heading error {}", e[499].1);
    let mut g = new::<f64>();
    let e = run(&mut g, &s, dt, true);
    assert!(
        (e[499].1 - 12.0).abs() < 1e-6,
        "default (magnetic north) {}",
        e[499].1
    );
}

/// `Δt` on every call: with random steps (1-20 ms) and a constant yaw rate, the 6D heading is
/// `ω Σ Δt` (exact integration; the series/closed-form switch at |ω Δt/2| = 0.1 included: one
/// step of 1 s at 1 rad/s).
#[test]
fn variable_dt_integrates_exactly() {
    let w = 0.7;
    let mut f = new::<f64>();
    let acc = [0.0, 0.0, -G];
    let mut t = 0.0;
    for i in 0..2000u64 {
        let dt = 0.001 + 0.019 * (((i * 2654435761) % 1000) as f64 / 1000.0);
        f.update_6d([0.0, 0.0, w], acc, dt).unwrap();
        t += dt;
    }
    f.update_6d([0.0, 0.0, 1.0], acc, 1.0).unwrap();
    let expect = axis_angle([0.0, 0.0, 1.0], w * t + 1.0);
    let e = broad_error(q_of(&f, false), expect);
    assert!(e.total < 1e-9, "{}", e.total);
}

/// Invalid input gives a typed error and leaves the state untouched (the next valid update
/// gives the same bits as a filter that never saw the bad input).
fn invalid_input<T: Real>(huge: T) {
    let mut f = new::<T>();
    let mut twin = new::<T>();
    let g = conv::<T>([0.01, -0.02, 0.03]);
    let a = conv::<T>([0.1, 0.2, -9.8]);
    let m = conv::<T>([20.0, 1.0, 40.0]);
    let dt = T::from_f64(0.01);
    for _ in 0..50 {
        f.update(g, a, Some(m), dt).unwrap();
        twin.update(g, a, Some(m), dt).unwrap();
    }
    let nan = T::from_f64(f64::NAN); // NaN for floats; 0 for fixed point (from_f64's fallback)
    let cases: Vec<(Result<_, Error>, Error)> = vec![
        (f.update(g, a, Some(m), T::zero()), Error::InvalidTimeStep),
        (f.update(g, a, Some(m), -dt), Error::InvalidTimeStep),
        (
            f.update([huge, g[1], g[2]], a, Some(m), dt),
            Error::NonFinite,
        ),
        (f.update(g, a, Some(m), huge), Error::InvalidTimeStep),
    ];
    for (i, (r, e)) in cases.into_iter().enumerate() {
        assert_eq!(r, Err(e), "{} case {i}", T::NAME);
    }
    if nan.is_valid() {
        // fixed point has no NaN
    } else {
        assert_eq!(
            f.update([nan, g[1], g[2]], a, Some(m), dt),
            Err(Error::NonFinite)
        );
    }
    f.update(g, a, Some(m), dt).unwrap();
    twin.update(g, a, Some(m), dt).unwrap();
    assert_eq!(format!("{f:?}"), format!("{twin:?}"));
    // Per-sensor validity: an invalid accelerometer is an absent one (the same bits as a zero
    // reading), an invalid magnetometer a 6D sample; the gyroscope is integrated either way.
    let zero = [T::zero(); 3];
    let r = f.update(g, [a[0], huge, a[2]], Some(m), dt).unwrap();
    let r_twin = twin.update(g, zero, Some(m), dt).unwrap();
    assert!(
        r.acc_rejected && !r.mag_rejected && !r_twin.acc_rejected,
        "{}",
        T::NAME
    );
    let r = f.update(g, a, Some([m[0], m[1], huge]), dt).unwrap();
    twin.update(g, a, None, dt).unwrap();
    assert!(r.mag_rejected && !r.acc_rejected, "{}", T::NAME);
    assert_eq!(f.status(), r, "{}: status() is the last update's", T::NAME);
    let r = f.update(g, [huge; 3], Some([huge; 3]), dt).unwrap();
    twin.update(g, zero, None, dt).unwrap();
    assert!(r.acc_rejected && r.mag_rejected, "{}", T::NAME);
    for _ in 0..10 {
        let r = f.update(g, a, Some(m), dt).unwrap();
        twin.update(g, a, Some(m), dt).unwrap();
        assert!(!r.acc_rejected && !r.mag_rejected, "{}", T::NAME);
    }
    assert_eq!(format!("{f:?}"), format!("{twin:?}"), "{}", T::NAME);
}
#[test]
fn invalid_input_rejected_state_untouched() {
    invalid_input::<f64>(f64::INFINITY);
    invalid_input::<f32>(f32::INFINITY);
    invalid_input::<I8F24>(I8F24::from_f64(1e9)); // saturated
}

/// Floats validate the rotated readings of a sample by one test of their sum (`sum_valid`):
/// finite readings whose sum is beyond the type's range (here on the first update, which
/// corrects at once) count as absent, like readings that are infinite themselves (above): the
/// same bits as a zero accelerometer / no magnetometer.
#[test]
fn float_sums_beyond_range_are_absent() {
    let (g, a, m, dt) = ([0.01, 0.0, 0.0], [0.0, 0.0, -9.81], [20.0, 0.0, 40.0], 0.01);
    let big = [3e38_f32, 3e38, 0.0]; // each component finite, their sum is not
    let (mut f, mut twin) = (new::<f32>(), new::<f32>());
    assert!(f.update(g, big, Some(m), dt).unwrap().acc_rejected);
    twin.update(g, [0.0; 3], Some(m), dt).unwrap();
    // (one more sample each: the per-sample flags differ, the rest of the state must not)
    f.update(g, a, Some(m), dt).unwrap();
    twin.update(g, a, Some(m), dt).unwrap();
    assert_eq!(format!("{f:?}"), format!("{twin:?}"));
    let (mut f, mut twin) = (new::<f32>(), new::<f32>());
    assert!(f.update(g, a, Some(big), dt).unwrap().mag_rejected);
    twin.update(g, a, None, dt).unwrap();
    f.update(g, a, Some(m), dt).unwrap();
    twin.update(g, a, Some(m), dt).unwrap();
    assert_eq!(format!("{f:?}"), format!("{twin:?}"));
}

/// A zero accelerometer and magnetometer reading is a reading without a direction, not an error
/// (see `Ahrs::update`). 10 s level at rest (reference field established), then 0.5 s of free
/// fall (both readings zero, 9D updates) spinning at 2 rad/s about the sensor z axis: every
/// update is accepted and the orientation is the previous one turned by exactly the integrated
/// 1 rad (the corrections in the fall see zero means: the inclination low-pass keeps its
/// direction, no heading correction is made), to the rounding of 50 steps: 1e-12 rad in f64,
/// 1.2e-5 in f32 (2ε per step, worst case), 6e-5 in I8F24 (about 20 products of resolution
/// 6e-8 per step); measured 0, 1.8e-7 and 2.4e-6. Then normal readings again: a block whose
/// magnetometer readings are half zero has half the field's norm and is flagged as a
/// disturbance.
fn zero_readings<T: Real>(tol: f64) {
    let mut f = new::<T>();
    let dt = 0.01;
    let (t, td) = (T::from_f64(dt), conv::<T>);
    let m_n = field(44.0, 65.0, 0.0);
    let acc = [0.0, 0.0, -G];
    for _ in 0..1000 {
        f.update(td([0.0; 3]), td(acc), Some(td(m_n)), t).unwrap();
    }
    assert!(
        f.mag_reference().is_some(),
        "{}: reference at rest",
        T::NAME
    );
    let before = q_of(&f, false);
    let zero = [T::zero(); 3];
    for _ in 0..50 {
        let st = f.update(td([0.0, 0.0, 2.0]), zero, Some(zero), t).unwrap();
        assert!(
            !st.mag_used,
            "{}: no heading correction from zeros",
            T::NAME
        );
    }
    let expect = multiply(before, axis_angle([0.0, 0.0, 1.0], 1.0));
    let e = broad_error(q_of(&f, false), expect).total;
    assert!(
        e < tol,
        "{}: after the fall {e} rad from the integrated spin",
        T::NAME
    );
    // back on the ground, turned by 1 rad: the readings of the new attitude, every second
    // magnetometer reading zero
    let q = q_of(&f, false);
    let (a_s, m_s) = (rotate_inverse(q, acc), rotate_inverse(q, m_n));
    let mut flagged = false;
    for i in 0..20 {
        let m = if i % 2 == 0 { m_s } else { [0.0; 3] };
        let st = f.update(td([0.0; 3]), td(a_s), Some(td(m)), t).unwrap();
        flagged |= st.corrected && st.mag_disturbed;
    }
    assert!(flagged, "{}: half-zero field blocks flagged", T::NAME);
    let n2: f64 = q_of(&f, false).iter().map(|x| x * x).sum();
    assert!((n2 - 1.0).abs() < 1e-5, "{}: |q|² = {n2}", T::NAME);
}
#[test]
fn zero_readings_are_readings_without_direction() {
    zero_readings::<f64>(1e-12);
    zero_readings::<f32>(1.2e-5);
    zero_readings::<I8F24>(6e-5);
}

#[test]
fn invalid_config_rejected() {
    for cfg in [
        {
            let mut c = AhrsConfig::default();
            c.tau_acc = 0.0;
            c
        },
        {
            let mut c = AhrsConfig::default();
            c.gravity = -1.0;
            c
        },
        {
            let mut c = AhrsConfig::default();
            c.tau_mag = f64::NAN;
            c
        },
        {
            let mut c = AhrsConfig::default();
            c.mag_field = Some([0.0, 0.0, 40.0]);
            c
        },
        {
            let mut c = AhrsConfig::default();
            c.mag_min_rate = 0.0;
            c
        },
    ] {
        assert_eq!(Ahrs::<f32>::new(&cfg).err(), Some(Error::InvalidConfig));
    }
    // 1/τ for a 1 ms time constant is 1000: not representable in I8F24; nor is the heading
    // filter's longest time constant τ_mag ω₁/ω₀ (twice) = 2 × 9 s × 360/4.5 = 1440 s
    for cfg in [
        {
            let mut c = AhrsConfig::default();
            c.tau_mag = 1e-3;
            c
        },
        {
            let mut c = AhrsConfig::default();
            c.mag_min_rate = 4.5f64.to_radians();
            c
        },
    ] {
        assert_eq!(Ahrs::<I8F24>::new(&cfg).err(), Some(Error::InvalidConfig));
        assert!(Ahrs::<f32>::new(&cfg).is_ok());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Arbitrary streams (rates to ±30 rad/s, accelerations and fields to ±100 in their units,
    /// steps 0.1 ms-0.1 s): every accepted update leaves a unit quaternion (within
    /// `Budget::AhrsUnitNorm`) and a valid state; every rejected one leaves it unchanged.
    #[test]
    fn state_never_invalid(
        stream in prop::collection::vec((prop::array::uniform3(-30.0f64..30.0),
            prop::array::uniform3(-100.0f64..100.0), prop::array::uniform3(-100.0f64..100.0),
            1e-4f64..0.1, any::<bool>()), 1..200)
    ) {
        type Stream = [([f64; 3], [f64; 3], [f64; 3], f64, bool)];
        fn go<T: Real>(stream: &Stream) -> Result<(), TestCaseError> {
            let tol = budget::<T>(Budget::AhrsUnitNorm);
            let mut f = new::<T>();
            for (g, a, m, dt, nine) in stream {
                let before = format!("{f:?}");
                let r = if *nine {
                    f.update(conv(*g), conv(*a), Some(conv(*m)), T::from_f64(*dt))
                } else {
                    f.update_6d(conv(*g), conv(*a), T::from_f64(*dt))
                };
                match r {
                    Ok(_) => {
                        let q = f.quaternion();
                        let n2 = [q.w, q.x, q.y, q.z].iter().map(|c| c.to_f64().powi(2)).sum::<f64>();
                        prop_assert!((n2 - 1.0).abs() < tol, "{} |q|² = {n2}", T::NAME);
                        prop_assert!(f.bias().iter().all(|b| b.is_valid()));
                    }
                    Err(_) => prop_assert_eq!(before, format!("{f:?}")),
                }
            }
            Ok(())
        }
        go::<f64>(&stream)?;
        go::<f32>(&stream)?;
        go::<I8F24>(&stream)?;
    }
}

/// The reference is tracked: a different homogeneous field (the sensor carried to another
/// place: 30 µT, dip 40°, instead of 48 µT, 60°) is first rejected as a disturbance, and becomes
/// the new reference once it has stayed consistent for `mag_new_time` (20 s) while the sensor
/// rotates (here 30 °/s about the vertical). Without rotation it is not accepted in that time.
#[test]
fn new_field_replaces_reference_under_rotation() {
    let dt = 0.01;
    let m = |t: f64| {
        if t < 10.0 {
            field(48.0, 60.0, 0.0)
        } else {
            field(30.0, 40.0, 0.0)
        }
    };
    for rotating in [true, false] {
        let w = move |t: f64| {
            if rotating && t > 10.0 {
                [0.0, 0.0, 30f64.to_radians()]
            } else {
                [0.0; 3]
            }
        };
        let s = simulate(euler(0.1, 0.1, 0.0), 4000, dt, w, zero3, m, [0.0; 3]);
        let mut f = new::<f64>();
        let mut accepted_at = None;
        for (i, x) in s.iter().enumerate() {
            let st = f.update(x.gyr, x.acc, Some(x.mag), dt).unwrap();
            let t = i as f64 * dt;
            if t > 10.5 && accepted_at.is_none() {
                if st.mag_disturbed {
                    continue;
                }
                accepted_at = Some(t);
            }
        }
        let (n, d) = f.mag_reference().unwrap();
        if rotating {
            let ta = accepted_at.expect("never accepted");
            assert!((29.0..32.0).contains(&ta), "accepted at {ta}");
            assert!(
                (n - 30.0).abs() < 0.1 && (d.to_degrees() - 40.0).abs() < 0.1,
                "{n} {d}"
            );
        } else {
            assert!(
                accepted_at.is_none(),
                "accepted without rotation at {accepted_at:?}"
            );
            assert!((n - 48.0).abs() < 0.1, "{n}");
        }
    }
}

/// Regressions found by `fuzz/fuzz_targets/ahrs.rs`: degenerate but valid inputs whose update is
/// accepted must still leave a unit quaternion (| |q|² − 1 | ≤ 1e-9 + 256ε, the fuzz bound):
/// a specific force a few LSB long in fixed point (its norm is quantised), a 1e-304 one in
/// f64 (its squares underflow), a rotation of 12 rad in one step in I8F24 (|h|² saturates) and a
/// step of 26 days in I32F32 (sin(a)/a loses its relative precision); and one that must be
/// rejected: a step whose rotation angle is beyond I32F32's range.
#[test]
fn degenerate_inputs_keep_a_unit_quaternion() {
    use attitude::scalar::{I16F16, I32F32};
    fn check<T: Real>(cfg: &AhrsConfig, gyr: [f64; 3], acc: [f64; 3], dt: f64) {
        let mut cfg = *cfg;
        cfg.max_dt = dt; // long steps on purpose
        let mut f = Ahrs::<T>::new(&cfg).unwrap();
        let c = |v: [f64; 3]| v.map(T::from_f64);
        f.update_6d(c(gyr), c(acc), T::from_f64(dt))
            .expect("accepted");
        for q in [f.quaternion(), f.quaternion_6d()] {
            let n2: f64 = q.to_array().iter().map(|x| x.to_f64().powi(2)).sum();
            let tol = 1e-9 + 256.0 * T::EPSILON_F64;
            assert!((n2 - 1.0).abs() <= tol, "{}: |q|² = {n2}", T::NAME);
        }
    }
    let g1 = {
        let mut c = AhrsConfig::default();
        c.gravity = 1.0;
        c
    };
    check::<I16F16>(
        &g1,
        [24.831, -23.552, -27243.0 / 32768.0],
        [-1.0 / 32768.0, 0.0, 0.0],
        0.41985,
    );
    check::<f64>(&g1, [-0.001, 1.28, -0.208], [2.848e-304, 0.0, 0.0], 0.39165);
    check::<I8F24>(
        &g1,
        [7709.0 / 32768.0, 32.522, 15.934],
        [15.934; 3],
        0.65535,
    );
    check::<I32F32>(&g1, [16.705; 3], [-1.8325506e-6; 3], 2261634.51);
    // a step of 12.6 years at 8.5 rad/s in I32F32: each component of the rotation vector is in
    // range (≤ 1.7e9), its norm (2.4e9) is not: rejected as `Saturated`, state untouched (the
    // saturated norm used to give a non-unit step quaternion)
    let mut long = g1;
    long.max_dt = 4e8;
    let mut f = Ahrs::<I32F32>::new(&long).unwrap();
    let c = |v: [f64; 3]| v.map(I32F32::from_f64);
    f.update_6d(
        c([0.1, 0.2, 0.3]),
        c([0.0, 0.0, -1.0]),
        I32F32::from_f64(0.01),
    )
    .unwrap();
    let before = format!("{f:?}");
    let r = f.update_6d(
        c([0.886, 8.481, 8.481]),
        c([1.0, 0.5, -1.0]),
        I32F32::from_f64(3.98e8),
    );
    assert_eq!(r, Err(Error::Saturated));
    assert_eq!(before, format!("{f:?}"));
}

/// Corrections once per `correction_interval`, from block means: on 60 s of rotation (up to
/// 0.7 rad/s) with strong linear acceleration at 200 Hz, exactly the first update and then one
/// in 8 (0.04 s, whatever the rounding of Σ Δt) correct, and the orientation stays within
/// 0.05° (inclination and heading) of the same filter correcting on every sample
/// (`correction_interval = 0`) after the first 30 s (the start-up transients differ). Reason:
/// every loop's time constant is ≥ 12 intervals, so the block means change its input by
/// O((interval/τ)²) and its phase by about half an interval (measured: 0.031° inclination,
/// 0.010° heading, under 6 m/s² linear acceleration). With only
/// every second update 9D (a magnetometer at half the rate), the heading loop still runs once
/// per interval on the mean of the readings it had, with the same time constant: same bound
/// against the per-sample filter given every magnetometer reading.
#[test]
fn corrections_per_interval_match_per_sample() {
    let dt = 0.005;
    let a = swaying([6.0, 5.0, 4.0]);
    let s = simulate(
        euler(0.3, 0.2, 0.5),
        12000,
        dt,
        |t| [0.3 * (0.5 * t).cos(), -0.2, 0.7 * (0.2 * t).sin()],
        a,
        |_| field(50.0, 60.0, 0.0),
        [0.0; 3],
    );
    let every = {
        let mut c = AhrsConfig::default();
        c.correction_interval = 0.0;
        c
    };
    for mixed in [false, true] {
        let mut f = new::<f32>();
        let mut g = Ahrs::<f32>::new(&every).unwrap();
        let mut corrections = Vec::new();
        let mut worst = [0.0f64; 2];
        let mut sq = [0.0f64; 2];
        for (i, x) in s.iter().enumerate() {
            let nine = !mixed || i % 2 == 0;
            let st = if nine {
                f.update(conv(x.gyr), conv(x.acc), Some(conv(x.mag)), dt as f32)
            } else {
                f.update_6d(conv(x.gyr), conv(x.acc), dt as f32)
            };
            let st = st.unwrap();
            let sg = g
                .update(conv(x.gyr), conv(x.acc), Some(conv(x.mag)), dt as f32)
                .unwrap();
            assert!(sg.corrected);
            if st.corrected {
                corrections.push(i);
            }
            if i >= 6000 {
                let e = broad_error(q_of(&f, false), q_of(&g, false));
                worst[0] = worst[0].max(e.inclination.to_degrees());
                worst[1] = worst[1].max(e.heading.to_degrees());
                let (ef, eg) = (
                    broad_error(q_of(&f, false), x.q),
                    broad_error(q_of(&g, false), x.q),
                );
                sq[0] += ef.total.powi(2);
                sq[1] += eg.total.powi(2);
            }
        }
        // the block ends at the sample nearest to 0.04 s: every 8th
        assert_eq!(corrections[0], 0);
        assert!(
            corrections.windows(2).all(|w| w[1] - w[0] == 8),
            "gaps {:?}",
            &corrections[..10]
        );
        // and no less accurate against the truth (RMS total error, measured 0.253° vs 0.254°)
        let rms = sq.map(|x| (x / 6000.0).sqrt().to_degrees());
        assert!(rms[0] < 1.05 * rms[1], "mixed {mixed}: rms {rms:?}");
        assert!(
            worst[0] < 0.05 && worst[1] < 0.05,
            "mixed {mixed}: {worst:?}"
        );
        let e = broad_error(q_of(&f, false), s[s.len() - 1].q);
        assert!(e.heading.to_degrees() < 0.5, "mixed {mixed}: heading {e:?}");
        assert!(f.status().mag_used || !f.status().corrected);
    }
}

/// Fixed point near its range: a magnetometer of norm 100 (I8F24 holds ±128; the vertical
/// component is 87) and, with `gravity = 1` (readings in g), accelerations to 3 g, while the
/// sensor turns through every heading. Rotating such vectors needs about 4× their norm of
/// headroom, so the estimator rotates them scaled by 1/8; after the first 15 s f64 is within 2°
/// of the truth and I8F24 within 0.05° of f64 (the type-precision bound of the BROAD tests;
/// measured 0.002°). Without the scaling I8F24 is off by degrees.
#[test]
fn fixed_point_large_readings() {
    let dt = 0.005;
    let a = swaying([12.0, 10.0, 8.0]);
    let s = simulate(
        euler(0.3, -0.2, 3.0),
        8000,
        dt,
        |t| [0.2 * (0.3 * t).sin(), -0.1, 0.6],
        a,
        |_| field(100.0, 60.0, 0.0),
        [0.0; 3],
    );
    let cfg = {
        let mut c = AhrsConfig::default();
        c.gravity = 1.0;
        c
    };
    let mut f = Ahrs::<f64>::new(&cfg).unwrap();
    let mut g = Ahrs::<I8F24>::new(&cfg).unwrap();
    let (mut worst, mut worst_truth) = (0.0f64, 0.0f64);
    for (i, x) in s.iter().enumerate() {
        let acc = x.acc.map(|v| v / G);
        f.update(x.gyr, acc, Some(x.mag), dt).unwrap();
        g.update(
            conv(x.gyr),
            conv(acc),
            Some(conv(x.mag)),
            I8F24::from_f64(dt),
        )
        .unwrap();
        if i >= 3000 {
            let e = broad_error(q_of(&f, false), q_of(&g, false));
            worst = worst.max(e.total);
            worst_truth = worst_truth.max(broad_error(q_of(&f, false), x.q).total);
        }
    }
    assert!(
        worst_truth.to_degrees() < 2.0,
        "f64: {}°",
        worst_truth.to_degrees()
    );
    assert!(
        worst.to_degrees() < 0.05,
        "I8F24 vs f64: {}°",
        worst.to_degrees()
    );
    // the estimated field keeps its scale (the rotations' 1/8 is undone): norm 100 (to 0.1 %),
    // dip as f64's (its own error, 0.6° here, is the tilt error under this acceleration)
    let ((n, dip), (_, dip64)) = (g.mag_reference().unwrap(), f.mag_reference().unwrap());
    assert!((n.to_f64() - 100.0).abs() < 0.1, "norm {n}");
    assert!(
        (dip.to_f64() - dip64).abs().to_degrees() < 0.05,
        "dip {dip} vs {dip64}"
    );
}

/// The heading gain is a scalar Kalman filter's (see `Ahrs` docs): its information time `t`
/// follows `dt/ds = 1 − q t²` with `q = (ω₀² + |ω|²)/(τ_mag ω₁)²` (ω₁ one turn per second) while the magnetometer
/// corrects, and `d(1/t)/ds = q` while it is rejected. Oracle, the closed form of that Riccati
/// equation: a heading step φ in the field (north turns, norm and dip unchanged) decays as
/// `sinh c / sinh(√q s + c)`, `c = atanh(t₀ √q)`; in the steady state (`t₀ = 1/√q`) that is
/// `exp(−√q s)`: the time constant `τ_mag ω₁ / √(ω₀² + |ω|²)` (36 s at rest, 8.7 s at one
/// turn per second). After a rejection of `D` seconds, `1/t₀ = √q + q D`: the heading
/// converges faster (here 8 % less remains after 9.5 s than without the rejection). Level
/// sensor turning about the vertical at ω for 200 s, then the step (φ = 3°, remainder measured
/// 10 s later) or, at 90 °/s, first 10 s of a disturbed field (norm +30 %); the rejection lasts
/// `mag_min_undisturbed_time` beyond the disturbance. Tolerance on the remainder, relative:
/// floats 0.5 % (measured ≤ 0.23 %: the filter is discrete, blocks of 0.04 s against time
/// constants ≥ 4 s), I8F24 1.5 % (measured ≤ 0.8 %: a gain of 0.005 and a heading step of
/// 2e-4 rad per block carry its 6e-8 resolution).
fn heading_gain<T: Real>(tol: f64) {
    let dt = 0.01;
    let cfg = AhrsConfig::default();
    let phi = 3.0;
    for (rate, disturbed) in [
        (0.0, false),
        (90.0, false),
        (360.0, false),
        (720.0, false),
        (90.0, true),
    ] {
        let w = move |_: f64| [0.0, 0.0, f64::to_radians(rate)];
        // rejected: the disturbance, then the undisturbed time it takes to trust the field
        let (d, rejected) = if disturbed {
            (10.0, 10.0 + cfg.mag_min_undisturbed_time)
        } else {
            (0.0, 0.0)
        };
        let t_step = 200.0 + d;
        let m = move |t: f64| {
            if t >= t_step {
                field(48.0, 60.0, phi)
            } else if t >= 200.0 {
                field(48.0 * 1.3, 60.0, 0.0)
            } else {
                field(48.0, 60.0, 0.0)
            }
        };
        let n = ((t_step + 10.0) / dt) as usize + 1;
        let s = simulate(euler(0.0, 0.0, 0.0), n, dt, w, zero3, m, [0.0; 3]);
        let mut f = Ahrs::<T>::new(&cfg).unwrap();
        run(&mut f, &s, dt, true);
        // the heading error relative to the new north is the remainder of the step
        let q_new = multiply(axis_angle([0.0, 0.0, 1.0], -phi.to_radians()), s[n - 1].q);
        let left = broad_error(q_of(&f, false), q_new).heading.to_degrees() / phi;
        let sq = (cfg.mag_min_rate.powi(2) + rate.to_radians().powi(2)).sqrt()
            / (cfg.tau_mag * 2.0 * std::f64::consts::PI);
        let s_corr = t_step + 10.0 - 200.0 - rejected;
        let want = if rejected > 0.0 {
            let c = (1.0 / (1.0 + sq * rejected)).atanh();
            c.sinh() / (sq * s_corr + c).sinh()
        } else {
            (-sq * s_corr).exp()
        };
        assert!(
            (left / want - 1.0).abs() < tol,
            "{} {rate} °/s, disturbed first: {disturbed}: remainder {left} vs {want}",
            T::NAME
        );
    }
}

#[test]
fn heading_gain_follows_rotation_and_rejection() {
    heading_gain::<f64>(5e-3);
    heading_gain::<f32>(5e-3);
    heading_gain::<I8F24>(1.5e-2);
}
