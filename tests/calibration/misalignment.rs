//! Misalignment solvers against the course reference outputs (files G, copied to
//! tests/data/course from `../shared/data/course`; see tests/data/course/README.md) and against
//! closed-form properties.
//!
//! Oracles: the course's `AlignPrimarySecondary` convergence profile (`err_frob` after 1, 2, 5,
//! … iterations) and its converged estimate; invariance to the declination; the Gauss–Newton
//! solver agreeing with the iterated one.

use crate::support::budget::{budget, Budget};
use crate::support::recording::Table;
use crate::support::tolerance::matrix_f64;
use attitude::calibration::misalignment::{
    dip_residual_rms, references_from_dip, solve_gauss_newton, solve_iterated, Misalignment,
    MisalignmentConfig,
};
use attitude::scalar::{I16F48, I8F24};
use attitude::so3::{
    determinant, frobenius_norm, orthonormality_error, rexp, rotation_angle_between, Matrix3,
    Vector3,
};
use attitude::{Error, Real};

/// A 3×3 matrix from 9 column-major values (MATLAB `M(:)`).
fn col_major(v: &[f64]) -> Matrix3<f64> {
    Matrix3::from_column_slice(v)
}

struct GData {
    pb: Vec<Vector3<f64>>,
    sb: Vec<Vector3<f64>>,
    r_true: Matrix3<f64>,
    r_est: Matrix3<f64>,
    p_i: Vector3<f64>,
    s_i: Vector3<f64>,
}

fn g_data(sigma: &str) -> GData {
    let rows = Table::course(&format!("G_misalignment_data_sigma{sigma}.csv")).rows;
    let pb = rows
        .iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    let sb = rows
        .iter()
        .map(|r| Vector3::new(r[3], r[4], r[5]))
        .collect();
    let res = Table::course("G_misalignment_result.csv").rows;
    let s: f64 = sigma.parse().unwrap();
    let row = res.iter().find(|r| r[0] == s).unwrap();
    GData {
        pb,
        sb,
        r_true: col_major(&row[1..10]),
        r_est: col_major(&row[10..19]),
        p_i: Vector3::new(row[19], row[20], row[21]),
        s_i: Vector3::new(row[22], row[23], row[24]),
    }
}

fn convert<T: Real>(v: &[Vector3<f64>]) -> Vec<Vector3<T>> {
    v.iter().map(|x| x.map(T::from_f64)).collect()
}

/// The bound on `‖R − R₆₄‖_F` for a solver run in `T` (`tests/support/budget.rs`).
fn against_f64<T: Real>() -> f64 {
    budget::<T>(Budget::MisalignmentAgainstF64) * T::EPSILON_F64
}

/// The signature shared by both misalignment solvers.
type Solver<T> = fn(
    &[Vector3<T>],
    &[Vector3<T>],
    &Vector3<T>,
    &Vector3<T>,
    &MisalignmentConfig<T>,
) -> Result<Misalignment<T>, Error>;

fn run<T: Real>(g: &GData, max_iterations: usize, solver: Solver<T>) -> Misalignment<T> {
    let cfg = MisalignmentConfig {
        max_iterations,
        ..MisalignmentConfig::default()
    };
    solver(
        &convert::<T>(&g.pb),
        &convert::<T>(&g.sb),
        &g.p_i.map(T::from_f64),
        &g.s_i.map(T::from_f64),
        &cfg,
    )
    .unwrap()
}

/// f64, σ = 0: the error after each iteration limit of the reference reproduces its `err_frob`
/// to 1e-15 absolute (an independent float64 replay achieved ≤ 1e-15; the map is a contraction,
/// so rounding does not accumulate), and the converged estimate recovers `R_mis` to ≤ 1e-14.
/// The converged rows (200, 1000) are the rounding floor of each implementation (reference
/// 2.4e-15, here 4.9e-15 after 160 iterations): there only the 1e-14 bound is asserted.
#[test]
fn g_sigma0_convergence_profile_f64() {
    let g = g_data("0");
    let conv = Table::course("G_misalignment_convergence.csv").rows;
    for row in conv.iter().filter(|r| r[0] == 0.0) {
        let limit = row[1] as usize;
        let m = run::<f64>(&g, limit, solve_iterated);
        let err = frobenius_norm(&(m.r_mis - g.r_true));
        println!(
            "sigma 0, limit {limit:4}: iterations {:3} err_frob {err:.6e} ref {:.6e} diff {:.1e}",
            m.iterations,
            row[2],
            (err - row[2]).abs()
        );
        if row[2] > 1e-13 {
            assert!(
                (err - row[2]).abs() <= 1e-15,
                "limit {limit}: {err} vs {}",
                row[2]
            );
        }
        assert!(m.iterations <= limit);
        if limit >= 200 {
            assert!(m.converged);
            assert!(err <= 1e-14);
            assert!((frobenius_norm(&(m.r_mis - g.r_est))) <= 1e-14);
        }
        assert!((determinant(&m.r_mis) - 1.0).abs() < 1e-14);
    }
}

/// f64, σ = 0.01: the profile to 1e-15 and the estimate after the reference's 163 iterations
/// matches the reference estimate to 1e-12 (README: replay within 1.1e-15).
#[test]
fn g_sigma001_result_f64() {
    let g = g_data("0.01");
    let conv = Table::course("G_misalignment_convergence.csv").rows;
    for row in conv.iter().filter(|r| r[0] == 0.01) {
        let limit = row[1] as usize;
        let m = run::<f64>(&g, limit, solve_iterated);
        let err = frobenius_norm(&(m.r_mis - g.r_true));
        println!(
            "sigma 0.01, limit {limit:4}: iterations {:3} err_frob {err:.10e} ref {:.10e}",
            m.iterations, row[2]
        );
        assert!(
            (err - row[2]).abs() <= 1e-15,
            "limit {limit}: {err} vs {}",
            row[2]
        );
    }
    let m = run::<f64>(&g, 163, solve_iterated);
    let d = frobenius_norm(&(m.r_mis - g.r_est));
    println!(
        "sigma 0.01: 163 iterations, |R - R_ref|_F = {d:.2e}, converged {}, last step {:.2e}",
        m.converged, m.last_step
    );
    assert!(d <= 1e-12);
    let m = run::<f64>(&g, 1000, solve_iterated);
    println!(
        "sigma 0.01 default stop: iterations {}, |R - R_ref|_F = {:.2e}, residual {:.4e}",
        m.iterations,
        frobenius_norm(&(m.r_mis - g.r_est)),
        m.residual
    );
    assert!(m.converged);
    assert!(frobenius_norm(&(m.r_mis - g.r_est)) <= 1e-12);
    // The angle error of the reference (0.3627 deg).
    let ang = rotation_angle_between(&m.r_mis, &g.r_true).to_degrees();
    assert!((ang - 0.3627).abs() < 5e-4, "{ang}");
}

/// Reduced precision on the course data (default tolerance 16 ε). Bound: stopping when the
/// update falls below the tolerance leaves up to `tol·ρ/(1 − ρ) = 64 ε` unconverged (contraction
/// ρ ≈ 0.8), and the rounding of one iteration (≈ 10 ε: two SVDs and a 100-term sum) is
/// amplified by `1/(1 − ρ) = 5` in the fixed point: ≈ 115 ε. Asserted: 300 ε (f32 3.6e-5,
/// I8F24 1.8e-5, I16F48 1.1e-12). Measured: f32 ≈ 75 ε, I8F24 ≈ 45–95 LSB (about 50
/// iterations each), I16F48 ≈ 70 LSB (140 iterations).
#[test]
fn g_reduced_precision() {
    for sigma in ["0", "0.01"] {
        let g = g_data(sigma);
        let r64 = run::<f64>(&g, 1000, solve_iterated).r_mis;
        let m32 = run::<f32>(&g, 1000, solve_iterated);
        let mfx = run::<I8F24>(&g, 1000, solve_iterated);
        let m48 = run::<I16F48>(&g, 1000, solve_iterated);
        for (name, r, it, conv, bound) in [
            (
                "I16F48",
                matrix_f64(&m48.r_mis),
                m48.iterations,
                m48.converged,
                against_f64::<I16F48>(),
            ),
            (
                "f32",
                matrix_f64(&m32.r_mis),
                m32.iterations,
                m32.converged,
                against_f64::<f32>(),
            ),
            (
                "I8F24",
                matrix_f64(&mfx.r_mis),
                mfx.iterations,
                mfx.converged,
                against_f64::<I8F24>(),
            ),
        ] {
            let d64 = frobenius_norm(&(r - r64));
            let dtrue = frobenius_norm(&(r - g.r_true));
            println!(
                "sigma {sigma} {name}: iterations {it} converged {conv} |R - R_f64|_F {d64:.3e} |R - R_true|_F {dtrue:.3e} orth {:.2e} det-1 {:.2e}",
                orthonormality_error(&r),
                determinant(&r) - 1.0
            );
            assert!(d64 <= bound, "{name}: {d64} > {bound}");
            assert!(determinant(&r) > 0.0);
        }
        // Gauss–Newton in reduced precision: converges in a few steps to its f64 answer; same
        // bound (its tolerance 16 ε on |δ| and quadratic-like convergence leave less than that).
        let gn64 = run::<f64>(&g, 100, solve_gauss_newton).r_mis;
        let g32 = run::<f32>(&g, 100, solve_gauss_newton);
        let gfx = run::<I8F24>(&g, 100, solve_gauss_newton);
        assert!(g32.converged && gfx.converged && g32.iterations < 10 && gfx.iterations < 10);
        for (name, m, bound) in [
            ("f32", matrix_f64(&g32.r_mis), against_f64::<f32>()),
            ("I8F24", matrix_f64(&gfx.r_mis), against_f64::<I8F24>()),
        ] {
            let d = frobenius_norm(&(m - gn64));
            println!(
                "sigma {sigma} GN {name}: iterations {}/{} |R - R_f64|_F {d:.3e} orth {:.2e}",
                g32.iterations,
                gfx.iterations,
                orthonormality_error(&m)
            );
            assert!(d <= bound, "GN {name}: {d} > {bound}");
        }
    }
}

/// Many samples in 32-bit fixed point (n = 1000 > the I8F24 range of 128): the course data
/// repeated ten times give the same estimate as the 100 samples (same bound as above).
#[test]
fn many_samples_fixed_point() {
    let g = g_data("0.01");
    let rep = |v: &[Vector3<f64>]| -> Vec<Vector3<I8F24>> {
        convert::<I8F24>(
            &v.iter()
                .cycle()
                .take(10 * v.len())
                .copied()
                .collect::<Vec<_>>(),
        )
    };
    let (pb, sb) = (rep(&g.pb), rep(&g.sb));
    let (p, s) = (g.p_i.map(I8F24::from_f64), g.s_i.map(I8F24::from_f64));
    let cfg = MisalignmentConfig::default();
    let r64 = run::<f64>(&g, 1000, solve_iterated).r_mis;
    let m = solve_iterated(&pb, &sb, &p, &s, &cfg).unwrap();
    let gn = solve_gauss_newton(&pb, &sb, &p, &s, &cfg).unwrap();
    let (d, dgn) = (
        frobenius_norm(&(matrix_f64(&m.r_mis) - r64)),
        frobenius_norm(&(matrix_f64(&gn.r_mis) - run::<f64>(&g, 100, solve_gauss_newton).r_mis)),
    );
    println!(
        "I8F24, 1000 samples: iterated {d:.2e} ({} it), GN {dgn:.2e}; residual {:.4e} (f64 7.4147e-3)",
        m.iterations,
        m.residual.to_f64()
    );
    let bound = against_f64::<I8F24>();
    assert!(d <= bound && dgn <= bound, "{d} {dgn} > {bound}");
    assert!((m.residual.to_f64() - 7.4147e-3).abs() < 1e-5);
}

/// Only the dip matters: rotating both references about the vertical (a declination change) or
/// by any common rotation leaves the estimate unchanged (to rounding, 1e-13 in f64).
#[test]
fn declination_does_not_matter() {
    let g = g_data("0.01");
    let base = run::<f64>(&g, 1000, solve_iterated).r_mis;
    let base_gn = run::<f64>(&g, 1000, solve_gauss_newton).r_mis;
    for (decl, common) in [
        (25f64, Vector3::zeros()),
        (-80.0, Vector3::zeros()),
        (0.0, Vector3::new(0.3, -1.0, 0.7)),
    ] {
        let rot = rexp(&Vector3::new(0.0, 0.0, decl.to_radians()), 1.0) * rexp(&common, 1.0);
        let cfg = MisalignmentConfig::default();
        let (p, s) = (rot * g.p_i, rot * g.s_i);
        let m = solve_iterated(&g.pb, &g.sb, &p, &s, &cfg).unwrap();
        let d = frobenius_norm(&(m.r_mis - base));
        let gn = solve_gauss_newton(&g.pb, &g.sb, &p, &s, &cfg).unwrap();
        let dgn = frobenius_norm(&(gn.r_mis - base_gn));
        println!("declination {decl} common {common:?}: diff {d:.2e} (GN {dgn:.2e})");
        assert!(d <= 1e-13 && dgn <= 1e-13);
    }
    // The course's references correspond to a dip of 60.605 deg; references_from_dip with that
    // dip (zero declination) gives the same estimate.
    let dip = g.p_i.dot(&g.s_i).acos();
    let (p, s) = references_from_dip(std::f64::consts::FRAC_PI_2 - dip);
    let m = solve_iterated(&g.pb, &g.sb, &p, &s, &MisalignmentConfig::default()).unwrap();
    assert!(frobenius_norm(&(m.r_mis - base)) <= 1e-13);
    // A wrong dip changes (biases) the result.
    let (p, s) = references_from_dip(std::f64::consts::FRAC_PI_2 - dip + 0.02);
    let m = solve_iterated(&g.pb, &g.sb, &p, &s, &MisalignmentConfig::default()).unwrap();
    assert!(frobenius_norm(&(m.r_mis - base)) > 1e-3);
}

/// Gauss–Newton: exact on the noise-free data (≤ 1e-14), and on the noisy data it lands within
/// a small fraction of the iterated solver's own error from the truth.
#[test]
fn gauss_newton_matches_iterated_on_course_data() {
    let g = g_data("0");
    let gn = run::<f64>(&g, 100, solve_gauss_newton);
    let e = frobenius_norm(&(gn.r_mis - g.r_true));
    println!("GN sigma 0: iterations {} err {e:.2e}", gn.iterations);
    assert!(gn.converged && e <= 1e-14);
    let g = g_data("0.01");
    let gn = run::<f64>(&g, 100, solve_gauss_newton);
    let it = run::<f64>(&g, 1000, solve_iterated);
    let diff = rotation_angle_between(&gn.r_mis, &it.r_mis).to_degrees();
    let e_gn = rotation_angle_between(&gn.r_mis, &g.r_true).to_degrees();
    let e_it = rotation_angle_between(&it.r_mis, &g.r_true).to_degrees();
    println!(
        "GN sigma 0.01: iterations {} err {e_gn:.4} deg, iterated err {e_it:.4} deg, GN - iterated {diff:.4} deg; residual GN {:.4e} iterated {:.4e}",
        gn.iterations, gn.residual, it.residual
    );
    assert!(gn.converged);
    assert!(diff < 0.25 * e_it, "{diff} vs {e_it}");
    // GN minimises the RMS dip residual, so its residual is not larger.
    assert!(gn.residual <= it.residual * (1.0 + 1e-12));
}

/// A small deterministic generator (xorshift64*) for the seeded studies below.
struct Rng(u64);
impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.next_f64().max(1e-300), self.next_f64());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
    fn vec(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.normal() * s, self.normal() * s, self.normal() * s)
    }
}

/// The course's setting with our own seeds (README: Octave's draws cannot be regenerated):
/// 100 random attitudes, `R_mis = expm([2, −3, 5]° ×)`, σ = 0.01 on both sensors. Over 20 seeds
/// both solvers reach the same mean angle error (course: 0.204° and 0.203°); the two estimates
/// differ by much less than either's error.
#[test]
fn gauss_newton_matches_iterated_over_seeds() {
    let r_mis = rexp(
        &Vector3::new(-2f64.to_radians(), 3f64.to_radians(), -5f64.to_radians()),
        1.0,
    );
    let p_n = Vector3::new(0.0, 0.0, 1.0);
    let s_n = attitude::so3::normalize(&Vector3::new(22770.0f64, 5329.0, 41510.2)).unwrap();
    let (mut sum_it, mut sum_gn, mut max_diff_rel) = (0.0, 0.0, 0.0f64);
    for seed in 1..=20u64 {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ seed.wrapping_mul(0x1234_5678_9abc_def1));
        let (mut pb, mut sb) = (Vec::new(), Vec::new());
        for _ in 0..100 {
            let r = rexp(&rng.vec(2.0 * std::f64::consts::PI), 1.0);
            pb.push(r * p_n + rng.vec(0.01));
            sb.push(r_mis * (r * s_n) + rng.vec(0.01));
        }
        let cfg = MisalignmentConfig::default();
        let it = solve_iterated(&pb, &sb, &p_n, &s_n, &cfg).unwrap();
        let gn = solve_gauss_newton(&pb, &sb, &p_n, &s_n, &cfg).unwrap();
        assert!(it.converged && gn.converged);
        let e_it = rotation_angle_between(&it.r_mis, &r_mis).to_degrees();
        let e_gn = rotation_angle_between(&gn.r_mis, &r_mis).to_degrees();
        let d = rotation_angle_between(&it.r_mis, &gn.r_mis).to_degrees();
        sum_it += e_it;
        sum_gn += e_gn;
        max_diff_rel = max_diff_rel.max(d / e_it.max(e_gn));
    }
    let (m_it, m_gn) = (sum_it / 20.0, sum_gn / 20.0);
    println!(
        "20 seeds: mean angle error iterated {m_it:.4} deg, GN {m_gn:.4} deg; max diff/err {max_diff_rel:.3}"
    );
    // Same statistical setting as the course's 0.204 deg: the mean must be of that size.
    assert!(m_it > 0.1 && m_it < 0.4 && m_gn > 0.1 && m_gn < 0.4);
    assert!((m_it - m_gn).abs() < 0.1 * m_it);
    assert!(max_diff_rel < 0.5);
}

/// Residual: zero (to rounding) on noise-free data at the solution, positive before.
#[test]
fn residual_before_and_after() {
    let g = g_data("0");
    let before = dip_residual_rms(&g.pb, &g.sb, &g.p_i, &g.s_i, &Matrix3::identity()).unwrap();
    let m = run::<f64>(&g, 1000, solve_iterated);
    println!(
        "sigma 0: residual before {before:.3e} after {:.3e}",
        m.residual
    );
    assert!(before > 1e-2);
    assert!(m.residual < 1e-14);
    // The aligned secondaries make the same angle with the primaries as the references
    // (README check: ‖R_estᵀ s_meas − s_true‖ is 1.6e-15; here through the dip).
    let c_ref = g.p_i.dot(&g.s_i);
    for (p, s) in g.pb.iter().zip(&g.sb) {
        let a = m.align(s);
        assert!(
            (p.dot(&a) / (attitude::so3::norm(p) * attitude::so3::norm(&a)) - c_ref).abs() < 1e-14
        );
    }
}

/// Bad inputs give typed errors, never a panic.
#[test]
fn bad_inputs() {
    let g = g_data("0");
    let cfg = MisalignmentConfig::default();
    let (p, s) = (g.p_i, g.s_i);
    assert_eq!(
        solve_iterated(&g.pb[..3], &g.sb[..4], &p, &s, &cfg).err(),
        Some(Error::LengthMismatch)
    );
    assert_eq!(
        solve_iterated(&g.pb[..1], &g.sb[..1], &p, &s, &cfg).err(),
        Some(Error::TooFewObservations)
    );
    assert_eq!(
        solve_iterated(&g.pb, &g.sb, &p, &p, &cfg).err(),
        Some(Error::ParallelVectors)
    );
    assert_eq!(
        solve_iterated(&g.pb, &g.sb, &Vector3::zeros(), &s, &cfg).err(),
        Some(Error::ZeroVector)
    );
    let mut pb = g.pb.clone();
    pb[5].y = f64::NAN;
    assert_eq!(
        solve_iterated(&pb, &g.sb, &p, &s, &cfg).err(),
        Some(Error::NonFinite)
    );
    assert_eq!(
        solve_gauss_newton(&pb, &g.sb, &p, &s, &cfg).err(),
        Some(Error::NonFinite)
    );
    let mut sb = g.sb.clone();
    sb[7] = Vector3::zeros();
    assert_eq!(
        solve_iterated(&g.pb, &sb, &p, &s, &cfg).err(),
        Some(Error::ZeroVector)
    );
    // A static sensor: all primaries parallel, the rotation about them is unobservable.
    let pb: Vec<_> = (0..10).map(|_| g.pb[0]).collect();
    let sb: Vec<_> = (0..10).map(|_| g.sb[0]).collect();
    assert_eq!(
        solve_iterated(&pb, &sb, &p, &s, &cfg).err(),
        Some(Error::ParallelVectors)
    );
    // A sample whose primary is parallel to its secondary.
    let mut sb = g.sb.clone();
    sb[3] = g.pb[3] * 2.0;
    assert_eq!(
        solve_gauss_newton(&g.pb, &sb, &p, &s, &cfg).err(),
        Some(Error::ParallelVectors)
    );
}

/// Gauss–Newton on under-determined data (two random attitudes, random misalignment and noise) in
/// I8F24 and f32: the result is a rotation (orthonormality ≤ 1e-3 + 1024 ε, det > 0) or a typed
/// error — never a non-rotation. Fuzzing once found a 1.12 orthonormality error here in I8F24.
#[test]
fn gauss_newton_on_two_attitudes_is_a_rotation_or_an_error() {
    fn check<T: Real>(seed: u64) -> (usize, usize) {
        let mut rng = attitude::sim::Rng::new(seed);
        let (mut ok, mut err) = (0, 0);
        let (p_ref, s_ref) = references_from_dip::<f64>(60.0f64.to_radians());
        for _ in 0..300 {
            let mut u = || Vector3::new(rng.normal(), rng.normal(), rng.normal());
            let mis = rexp(&(u() * 0.2), 1.0);
            let (a1, a2) = (rexp(&(u() * 3.0), 1.0), rexp(&(u() * 3.0), 1.0));
            let noise = 0.05;
            let pb: Vec<Vector3<f64>> = [a1, a2].iter().map(|r| r * p_ref + u() * noise).collect();
            let sb: Vec<Vector3<f64>> = [a1, a2]
                .iter()
                .map(|r| mis * (r * s_ref) + u() * noise)
                .collect();
            let (pb, sb) = (convert::<T>(&pb), convert::<T>(&sb));
            let (p, s) = (p_ref.map(T::from_f64), s_ref.map(T::from_f64));
            match solve_gauss_newton(&pb, &sb, &p, &s, &MisalignmentConfig::default()) {
                Ok(m) => {
                    let r = matrix_f64(&m.r_mis);
                    let o = orthonormality_error(&r);
                    assert!(
                        o <= 1e-3 + 1024.0 * T::EPSILON_F64 && determinant(&r) > 0.0,
                        "{} seed {seed}: orthonormality {o}",
                        T::NAME
                    );
                    ok += 1;
                }
                Err(_) => err += 1,
            }
        }
        (ok, err)
    }
    let (ok, err) = check::<I8F24>(11);
    println!("I8F24: {ok} rotations, {err} typed errors");
    let (ok, err) = check::<f32>(12);
    println!("f32: {ok} rotations, {err} typed errors");
}

/// The iterated solver on under-determined data (two attitudes: two dip equations for three
/// unknowns, noise-free and noisy): a typed `Degenerate` error, not a "converged" rotation that
/// the data do not determine (it used to report convergence). With ten attitudes the same
/// misalignment is determined and recovered (noise-free: to 1e-9).
#[test]
fn iterated_on_two_attitudes_is_degenerate() {
    let mut rng = attitude::sim::Rng::new(5);
    let (p_ref, s_ref) = references_from_dip::<f64>(60.0f64.to_radians());
    for noise in [0.0, 0.01] {
        for _ in 0..50 {
            let mut u = || Vector3::new(rng.normal(), rng.normal(), rng.normal());
            let mis = rexp(&(u() * 0.05), 1.0);
            let att: Vec<_> = (0..10).map(|_| rexp(&(u() * 3.0), 1.0)).collect();
            let mut u2 = || Vector3::new(rng.normal(), rng.normal(), rng.normal()) * noise;
            let pb: Vec<Vector3<f64>> = att.iter().map(|r| r * p_ref + u2()).collect();
            let sb: Vec<Vector3<f64>> = att.iter().map(|r| mis * (r * s_ref) + u2()).collect();
            let cfg = MisalignmentConfig::default();
            let two = solve_iterated(&pb[..2], &sb[..2], &p_ref, &s_ref, &cfg);
            assert_eq!(two.err(), Some(Error::Degenerate), "noise {noise}");
            if noise == 0.0 {
                let m = solve_iterated(&pb, &sb, &p_ref, &s_ref, &cfg).expect("ten attitudes");
                // (the iteration converges linearly: a few of these stop at the 1000-iteration
                // cap, short of the 1e-15 tolerance but well within this bound)
                assert!((m.r_mis - mis).abs().max() < 1e-9);
            }
        }
    }
}
