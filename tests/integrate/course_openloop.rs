//! Issue #2 oracles in `f64`: the exponential increment against closed forms and `expm`, forward
//! Euler's exact orthonormality growth, the course's reference outputs (files A, B, C, D, I in
//! `tests/data/course`, see its README), Euler-angle round trips and gimbal lock.

use crate::support::recording::Table;
use crate::support::tolerance::wrap_deg;
use attitude::integrate::{
    Exponential, ForwardEuler, Integrator, Propagator, RenormMethod, RenormPolicy,
};
use attitude::sim::CourseTrajectory;
use attitude::so3::*;
use std::f64::consts::PI;

/// Column-major 9 values (MATLAB `M(:)`) to a matrix.
fn colmajor(v: &[f64]) -> Matrix3<f64> {
    Matrix3::from_column_slice(v)
}

/// `expm(−[ω×]Δt)` by an independent path: for θ = |ω|Δt ≤ 0.5 the Taylor series of the matrix
/// exponential ([`expm_taylor`], at most two squarings); above, the full-angle Rodrigues formula
/// `I − (sin θ/θ)K + ((1 − cos θ)/θ²)K²` with `K = [ω×]Δt` (no cancellation for θ > 0.5; not the
/// half-angle form the library uses). Both are accurate to ~1e-15.
fn expm_rot(omega: &Vector3<f64>, dt: f64) -> Matrix3<f64> {
    let k = skew(omega) * dt;
    let th = omega.dot(omega).sqrt() * dt;
    if th <= 0.5 {
        expm_taylor(&(-k))
    } else {
        Matrix3::identity() - k * (th.sin() / th) + k * k * ((1.0 - th.cos()) / (th * th))
    }
}

/// Independent `expm` for a 3×3 matrix: scaling and squaring with a 30-term Taylor series
/// (each squaring doubles the rounding error: use for small norms, or with a wider tolerance).
fn expm_taylor(m: &Matrix3<f64>) -> Matrix3<f64> {
    let norm = m.abs().max();
    let mut s = 0;
    while norm / f64::powi(2.0, s) > 0.125 {
        s += 1;
    }
    let a = m / f64::powi(2.0, s);
    let mut term = Matrix3::identity();
    let mut sum = Matrix3::identity();
    for k in 1..30 {
        term = term * a / k as f64;
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

fn frob(m: &Matrix3<f64>) -> f64 {
    m.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn rexp_about_each_axis_is_the_elementary_rotation() {
    // Rexp(ω e_k, Δt) = C_k(ω Δt): to 1e-15 (the course measured 1.6e-16)
    for &angle in &[1e-9, 1e-4, 0.05, 0.3, 1.0, 2.5, -3.0] {
        let dt = 0.02;
        let w = angle / dt;
        let cases = [
            (Vector3::new(w, 0.0, 0.0), c1(angle)),
            (Vector3::new(0.0, w, 0.0), c2(angle)),
            (Vector3::new(0.0, 0.0, w), c3(angle)),
        ];
        for (omega, want) in cases {
            let got = rexp(&omega, dt);
            assert!(
                frob(&(got - want)) <= 1e-15,
                "angle {angle}: {}",
                frob(&(got - want))
            );
        }
    }
}

#[test]
fn constant_yaw_rate_gives_exact_euler_angles() {
    // 10 °/s about down for 10 s at 50 Hz from I: yaw 100° to 1e-12
    let mut p = Propagator::new(Matrix3::identity(), Exponential, RenormPolicy::never());
    let w = Vector3::new(0.0, 0.0, 10f64.to_radians());
    for _ in 0..500 {
        p.step(&w, 0.02).unwrap();
    }
    let e = Euler::from_dcm(p.dcm()).unwrap();
    assert!(
        (e.yaw.to_degrees() - 100.0).abs() < 1e-12,
        "{}",
        e.yaw.to_degrees()
    );
    assert!(e.pitch.abs() < 1e-15 && e.roll.abs() < 1e-15);
}

#[test]
fn rexp_group_identities_and_expm_over_both_branches() {
    let axis = Vector3::new(1.0, -2.0, 3.0) / 14f64.sqrt();
    let mut theta = 0.0;
    while theta <= 10.0 {
        for &dt in &[1.0, 0.02] {
            let omega = axis * (theta / dt);
            let r = rexp(&omega, dt);
            // rexp = expm(−[ω×]Δt): both branches within 4e-15 (expm itself rounds ~1e-15)
            // both sides round each of 9 entries of size ≤ 2 (≈ 2 ulp each): ≤ 4e-15 Frobenius
            let e = frob(&(r - expm_rot(&omega, dt)));
            assert!(e <= 4e-15, "theta {theta} dt {dt}: {e}");
            // and the generic matrix exponential (its squarings cost up to 2^7 roundings at θ = 10)
            let e = frob(&(r - expm_taylor(&(-skew(&omega) * dt))));
            assert!(e <= 2e-14, "theta {theta} dt {dt}: {e}");
            // rexp(ω, Δt)ᵀ = rexp(−ω, Δt)
            assert!(frob(&(r.transpose() - rexp(&(-omega), dt))) <= 2e-16 * 8.0);
            // rexp(ω, t1) rexp(ω, t2) = rexp(ω, t1 + t2)
            let (t1, t2) = (0.3 * dt, 0.7 * dt);
            let e = frob(&(rexp(&omega, t1) * rexp(&omega, t2) - r));
            assert!(e <= 4e-15, "semigroup theta {theta}: {e}");
            let o = orthonormality_error(&r);
            assert!(o <= 4e-15, "orthonormality at theta {theta}: {o}");
        }
        theta += if theta < 0.5 { 0.01 } else { 0.1 };
    }
}

/// The course's own Rexp (3-term series when |ω| < 0.2, exact branch otherwise), restated from
/// the data README, to check our expm oracle against file A's Octave `expm` figures.
fn course_rexp(w: &Vector3<f64>, dt: f64) -> Matrix3<f64> {
    let n = w.dot(w).sqrt();
    let (s, c) = if n < 0.2 {
        let n2 = n * n;
        (
            dt - dt.powi(3) * n2 / 6.0 + dt.powi(5) * n2 * n2 / 120.0,
            dt * dt / 2.0 - dt.powi(4) * n2 / 24.0 + dt.powi(6) * n2 * n2 / 720.0,
        )
    } else {
        ((n * dt).sin() / n, (1.0 - (n * dt).cos()) / (n * n))
    };
    let k = skew(w);
    Matrix3::identity() - k * s + k * k * c
}

#[test]
fn file_a_rexp_accuracy() {
    let axis = Vector3::new(1.0, 2.0, 3.0) / 14f64.sqrt();
    let rows = Table::course("A_rexp_accuracy.csv").rows;
    assert_eq!(rows.len(), 36);
    for row in rows {
        let (dt, wn, err_ref, series) = (row[0], row[1], row[3], row[5]);
        let omega = axis * wn;
        let exact = expm_rot(&omega, dt);
        // our expm reproduces Octave's figure for the course formula (relative 1e-4 above 1e-12)
        let course_err = frob(&(course_rexp(&omega, dt) - exact));
        if series == 1.0 && dt == 1.0 && err_ref > 1e-12 {
            assert!(
                (course_err - err_ref).abs() <= 1e-4 * err_ref,
                "course formula |w|={wn}: {course_err} vs {err_ref}"
            );
        } else {
            assert!(course_err <= 1e-14 || (course_err - err_ref).abs() <= 1e-4 * err_ref);
        }
        // ours is at rounding level everywhere, including just below the course's switch
        let ours = frob(&(rexp(&omega, dt) - exact));
        assert!(
            ours <= 1.5e-15,
            "|w|={wn} dt={dt}: ours {ours} (course {err_ref})"
        );
        assert!(orthonormality_error(&rexp(&omega, dt)) <= 1.5e-15);
    }
}

#[test]
fn file_b_forward_euler_closed_form_and_exponential() {
    let w = Vector3::new(10.0, -20.0, 30.0) * (PI / 180.0);
    let dt = 1.0 / 50.0;
    let theta = w.dot(&w).sqrt() * dt;
    let closed = |k: f64| 2f64.sqrt() * ((1.0 + theta * theta).powf(k) - 1.0);
    assert!((closed(30000.0) - 234.55699497).abs() <= 1e-6 * 234.55699497 * 1e-2);
    let rows = Table::course("B_openloop_constant_rate.csv").rows;
    let (mut rf, mut re) = (Matrix3::identity(), Matrix3::identity());
    let inc = rexp(&w, dt);
    let mut k = 0usize;
    for row in rows {
        let step = row[0] as usize;
        while k < step {
            rf = ForwardEuler.step(&rf, &w, dt);
            re = inc * re;
            k += 1;
        }
        let of = orthonormality_error(&rf);
        // forward: our product matches the closed form to 1e-9 relative (file: 3.3e-12)
        assert!(
            (of - closed(k as f64)).abs() <= 1e-9 * closed(k as f64),
            "k={k}: {of} vs {}",
            closed(k as f64)
        );
        assert!((of - row[1]).abs() <= 1e-9 * row[1]);
        assert!((frob(&(rf - expm_rot(&w, k as f64 * dt))) - row[3]).abs() <= 1e-7 * row[3]);
        // exponential: accumulated rounding only, same order as the course (≤ 1e-10)
        assert!(orthonormality_error(&re) <= 1e-10);
    }
    assert_eq!(k, 30000);
    let of = orthonormality_error(&rf);
    assert!((of - 234.55699497).abs() <= 1e-6 * 234.55699497, "{of}");
    println!(
        "forward after 30000 steps: {of:.8}; exponential: {:.3e}",
        orthonormality_error(&re)
    );
}

fn meta_r0() -> Matrix3<f64> {
    let m = &Table::course("C_trajectory_noise0_meta.csv").rows[0];
    colmajor(&m[5..14])
}

#[test]
fn file_c_simulator_reproduces_the_noise_free_course_trajectory() {
    let rows = Table::course("C_trajectory_noise0.csv").rows;
    let traj = CourseTrajectory::new(0, false).with_r0(meta_r0());
    assert_eq!(traj.len(), rows.len());
    let (mut e_vec, mut e_ang) = (0f64, 0f64);
    for (s, row) in traj.iter().zip(&rows) {
        assert!((s.t - row[0]).abs() < 1e-12);
        for k in 0..3 {
            e_vec = e_vec
                .max((s.acc[k] - row[1 + k]).abs())
                .max((s.mag[k] - row[4 + k]).abs());
            assert_eq!(
                s.gyro_counts[k] as f64,
                row[7 + k],
                "counts at t={} axis {k}",
                s.t
            );
        }
        let d = s.euler_true.to_degrees_f64();
        for k in 0..3 {
            e_ang = e_ang.max(wrap_deg(d[k] - row[10 + k]).abs());
        }
    }
    println!("simulator vs course C noise0: vectors {e_vec:.2e}, angles {e_ang:.2e} deg");
    // README: an independent float64 replay reproduces acc/mag to 3.8e-15, angles to 1.1e-12°
    assert!(e_vec <= 1e-14, "{e_vec}");
    assert!(e_ang <= 1e-11, "{e_ang}");
}

#[test]
fn file_d_open_loop_exponential_on_noise_free_counts() {
    let c = Table::course("C_trajectory_noise0.csv").rows;
    let d = Table::course("D_openloop_noisefree_exp.csv").rows;
    let k = PI / 180.0 / 131.068;
    let mut p = Propagator::new(meta_r0(), Exponential, RenormPolicy::never());
    let mut fwd = Propagator::new(meta_r0(), ForwardEuler, RenormPolicy::never());
    let mut worst = 0f64;
    for (crow, drow) in c.iter().zip(&d) {
        let e = Euler::from_dcm(p.dcm()).unwrap().to_degrees_f64();
        for j in 0..3 {
            worst = worst.max(wrap_deg(e[j] - drow[1 + j]).abs());
        }
        let w = Vector3::new(crow[7], crow[8], crow[9]) * k;
        p.step(&w, 0.02).unwrap();
        fwd.step(&w, 0.02).unwrap();
    }
    println!("open loop vs D: {worst:.2e} deg");
    assert!(worst <= 1e-11, "{worst}");
    let last = d.last().unwrap();
    let want = [0.0095, 0.0158, 0.0146];
    for j in 0..3 {
        assert!((last[4 + j].abs() - want[j]).abs() < 5e-5);
    }
    // forward Euler on the same data (summary.txt): orthonormality error 1.720 at the end
    // (after the last row's update, 3330 steps)
    let of = orthonormality_error(fwd.dcm());
    assert!((of - 1.720).abs() < 5e-3, "{of}");
}

#[test]
fn file_i_one_million_exponential_steps() {
    let w = Vector3::new(10.0, -20.0, 30.0) * (PI / 180.0);
    let inc = rexp(&w, 0.02);
    let rows = Table::course("I_longrun_rexp_1e6.csv").rows;
    let mut r = Matrix3::identity();
    let mut rn = Matrix3::identity();
    let renorm = RenormPolicy::every(1, RenormMethod::Orthogonal);
    let mut k = 0usize;
    let mut worst_renorm = 0f64;
    for row in &rows {
        while k < row[0] as usize {
            r = inc * r;
            rn = renorm.apply(&(inc * rn));
            k += 1;
        }
        worst_renorm = worst_renorm.max(orthonormality_error(&rn));
    }
    let o = orthonormality_error(&r);
    let exact = expm_rot(&w, 1e6 * 0.02);
    println!("1e6 steps: orthonormality {o:.3e} (course 1.152e-10), vs exact {:.3e}; renormalised {worst_renorm:.3e}", frob(&(r - exact)));
    assert!(o < 1.152e-10, "{o}");
    assert!(worst_renorm <= 1e-14, "{worst_renorm}");
}

#[test]
fn euler_round_trips_and_gimbal_lock() {
    let deg = PI / 180.0;
    let mut worst = 0f64;
    for i in 0..=60 {
        for j in 0..=36 {
            let pitch = (-90.0 + 3.0 * i as f64) * deg;
            let pitch = pitch.clamp(-PI / 2.0 + 1e-6, PI / 2.0 - 1e-6);
            let yaw = (-175.0 + 10.0 * j as f64) * deg;
            let roll = (170.0 - 9.5 * j as f64) * deg;
            let e = Euler::new(yaw, pitch, roll);
            let b = Euler::from_dcm(&e.to_dcm()).unwrap();
            // near the pole yaw and roll are ill-conditioned: error ≈ ε/cos θ ≤ 2.2e-16/1e-6
            let tol = 4e-16 / pitch.cos();
            worst = worst
                .max((wrap_angle(b.yaw - yaw)).abs() / tol)
                .max((b.pitch - pitch).abs() / 4e-16)
                .max((wrap_angle(b.roll - roll)).abs() / tol);
        }
    }
    assert!(worst <= 8.0, "round trip {worst} × tolerance");
    // pitch at 1e-6 rad from 90°: the atan2 form is exact where asin loses 4.4e-11 rad
    let p = PI / 2.0 - 1e-6;
    let b = Euler::from_dcm(&Euler::new(0.2, p, -0.4).to_dcm()).unwrap();
    assert!((b.pitch - p).abs() < 1e-15, "{}", b.pitch - p);
    // no NaN for a DCM scaled by 1 + 1e-6 with |R13| > 1
    for &s in &[1.0 + 1e-6, 1.5] {
        for &pitch in &[PI / 2.0, -PI / 2.0] {
            let r = Euler::new(0.4, pitch, 1.0).to_dcm() * s;
            assert!(r[(0, 2)].abs() > 1.0);
            let e = Euler::from_dcm(&r).unwrap();
            assert!(e.yaw.is_finite() && e.pitch.is_finite() && e.roll.is_finite());
            assert!((e.pitch.abs() - PI / 2.0).abs() < 2e-3);
        }
    }
    // gimbal identities: at +90° roll − yaw = atan2(R21, R22), at −90° roll + yaw = atan2(−R21, R22)
    let (psi, phi) = (0.4, 1.0);
    let up = Euler::new(psi, PI / 2.0, phi).to_dcm();
    let e = Euler::from_dcm(&up).unwrap();
    assert!((e.pitch - PI / 2.0).abs() < 1e-15);
    assert!((wrap_angle(e.roll - e.yaw) - (phi - psi)).abs() < 1e-15);
    assert!((wrap_angle(e.roll - e.yaw) - up[(1, 0)].atan2(up[(1, 1)])).abs() < 1e-15);
    let down = Euler::new(psi, -PI / 2.0, phi).to_dcm();
    let e = Euler::from_dcm(&down).unwrap();
    assert!((e.pitch + PI / 2.0).abs() < 1e-15);
    assert!((wrap_angle(e.roll + e.yaw) - (phi + psi)).abs() < 1e-15);
    // the documented rule: yaw 0 at the pole; the reconstructed DCM equals the input
    assert_eq!(e.yaw, 0.0);
    assert!(frob(&(e.to_dcm() - down)) < 1e-15);
    // invalid input is an error, not NaN
    let mut bad = Matrix3::identity();
    bad[(1, 2)] = f64::NAN;
    assert_eq!(Euler::from_dcm(&bad), Err(attitude::Error::NonFinite));
}

#[test]
fn quaternion_conventions() {
    let e = Euler::new(0.7f64, -0.3, 2.9);
    let r = e.to_dcm();
    let q = Quaternion::from_dcm(&r).unwrap();
    assert!(q.w >= 0.0);
    assert!((q.norm() - 1.0).abs() < 1e-15);
    // q rotates body vectors into NED: v_n = q v_b q* = Rᵀ v_b
    let vb = Vector3::new(0.3, -1.2, 0.5);
    let qv = Quaternion::new(0.0, vb.x, vb.y, vb.z);
    let rotated = q.mul(&qv).mul(&q.conjugate());
    let vn = r.transpose() * vb;
    assert!(
        (Vector3::new(rotated.x, rotated.y, rotated.z) - vn)
            .abs()
            .max()
            < 1e-15
    );
    assert!(frob(&(q.to_dcm() - r)) < 1e-15);
    // Shepperd's branches: near-π rotations about each axis and the identity
    for m in [
        Matrix3::identity(),
        c1(3.1),
        c2(-3.1),
        c3(PI - 1e-3),
        Euler::new(3.0, 0.1, -3.0).to_dcm(),
    ] {
        let q = Quaternion::from_dcm(&m).unwrap();
        assert!(frob(&(q.to_dcm() - m)) < 4e-16 * 8.0, "{m}");
        assert!(q.w >= 0.0);
    }
    assert!(rotation_angle_between(&c3(0.1), &c3(0.4)) - 0.3 < 1e-15);
    assert!((rotation_angle_between(&Matrix3::identity(), &c1(PI)) - PI).abs() < 1e-15);
}
