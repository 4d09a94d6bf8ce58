//! The online magnetometer calibration (`attitude::ahrs::mag_calibration`) on synthetic
//! rotations: convergence from random hard and soft iron, no movement at rest, under a passing
//! magnet and under small rotations, and invalid input; the same for the magnetometer-only
//! `FieldNormCalibration`, and that one on the real BNO055 tumble (only where
//! `../shared/data/bno055` exists: its data carry no license and are not copied here).

// matrices indexed together: a range loop is the clearest form
#![allow(clippy::needless_range_loop)]

use crate::support::quaternion::{multiply, normalise, rotate, rotate_inverse};
use attitude::ahrs::mag_calibration::{BlockOutcome, MagCalibration};
use attitude::scalar::I8F24;
use attitude::Real;

/// A small deterministic PRNG (xorshift64*), uniform in [−1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn gauss(&mut self) -> f64 {
        (0..12).map(|_| self.next() * 0.5).sum::<f64>() * 1.0
    }
}

/// The field (NED-like 6D frame, |B| = 1 × `unit`, dip 60°).
fn field(unit: f64) -> [f64; 3] {
    let d = 60f64.to_radians();
    [unit * d.cos(), 0.0, unit * d.sin()]
}

struct Case {
    b: [f64; 3],
    s: [[f64; 3]; 3],
}

fn random_case(rng: &mut Rng, b_max: f64, soft: f64) -> Case {
    let b = [rng.next() * b_max, rng.next() * b_max, rng.next() * b_max];
    let mut s = [[0.0; 3]; 3];
    for i in 0..3 {
        s[i][i] = 1.0 + rng.next() * soft;
        for j in 0..i {
            let x = rng.next() * soft * 0.3;
            s[i][j] = x;
            s[j][i] = x;
        }
    }
    Case { b, s }
}

fn reading(case: &Case, q: [f64; 4], unit: f64, noise: f64, rng: &mut Rng) -> [f64; 3] {
    let m = rotate_inverse(q, field(unit));
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = case.s[i][0] * m[0]
            + case.s[i][1] * m[1]
            + case.s[i][2] * m[2]
            + case.b[i] * unit
            + noise * unit * rng.gauss();
    }
    out
}

fn to_t<T: Real, const N: usize>(v: [f64; N]) -> [T; N] {
    v.map(T::from_f64)
}

/// A tumble: blocks of 0.04 s, the rate redrawn every second (up to `amplitude` rad/s per axis).
struct Tumble {
    rng: Rng,
    q: [f64; 4],
    w: [f64; 3],
    k: usize,
}

impl Tumble {
    fn new(seed: u64) -> Self {
        Tumble {
            rng: Rng(seed),
            q: [1.0, 0.0, 0.0, 0.0],
            w: [1.0, 0.5, -0.7],
            k: 0,
        }
    }
    /// The next block's mid orientation (S → 6D).
    fn next(&mut self, amplitude: f64) -> [f64; 4] {
        if self.k.is_multiple_of(25) {
            let r = &mut self.rng;
            self.w = [
                r.next() * amplitude,
                r.next() * amplitude,
                r.next() * amplitude,
            ];
        }
        self.k += 1;
        let t = 0.04;
        let h = self.w.map(|x| x * t / 2.0);
        let a = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt().max(1e-12);
        let dq = [
            a.cos(),
            h[0] / a * a.sin(),
            h[1] / a * a.sin(),
            h[2] / a * a.sin(),
        ];
        let s2 = (a / 2.0).sin();
        let half = [(a / 2.0).cos(), h[0] / a * s2, h[1] / a * s2, h[2] / a * s2];
        let q_mid = normalise(multiply(self.q, half));
        self.q = normalise(multiply(self.q, dq));
        q_mid
    }
}

/// One block into the estimator: the mean reading rotated into the 6D frame by `q_mid`, plus
/// `extra` (a disturbance, 6D frame, units of |B|).
#[allow(clippy::too_many_arguments)]
fn feed<T: Real>(
    cal: &mut MagCalibration<T>,
    case: &Case,
    q_mid: [f64; 4],
    unit: f64,
    noise: f64,
    extra: [f64; 3],
    rest: bool,
    rng: &mut Rng,
) -> BlockOutcome {
    let m_s = reading(case, q_mid, unit, noise, rng);
    let mut m6 = rotate(q_mid, m_s);
    for i in 0..3 {
        m6[i] += extra[i] * unit;
    }
    cal.learn(
        &to_t::<T, 3>(m6),
        &to_t::<T, 4>(q_mid),
        T::from_f64(0.04),
        rest,
    )
    .0
}

/// Feeds `blocks` blocks of a random tumble; returns the estimator.
fn tumble<T: Real>(
    case: &Case,
    unit: f64,
    noise: f64,
    blocks: usize,
    seed: u64,
) -> MagCalibration<T> {
    let mut motion = Tumble::new(seed);
    let mut rng = Rng(seed ^ 0x9e37_79b9);
    let mut cal = MagCalibration::<T>::new();
    for _ in 0..blocks {
        let q = motion.next(3.0);
        feed(&mut cal, case, q, unit, noise, [0.0; 3], false, &mut rng);
    }
    cal
}

fn hard_iron_error<T: Real>(cal: &MagCalibration<T>, case: &Case, unit: f64) -> f64 {
    let b = cal.estimate().hard_iron.map(|x| x.to_f64() / unit);
    ((b[0] - case.b[0]).powi(2) + (b[1] - case.b[1]).powi(2) + (b[2] - case.b[2]).powi(2)).sqrt()
}

/// `A S / α − I` (Frobenius), `α = tr(A S)/3`: the soft iron recovered up to the unobservable
/// scale.
fn soft_iron_error<T: Real>(cal: &MagCalibration<T>, case: &Case) -> f64 {
    let a = cal.estimate().calibration.a.map(|r| r.map(|x| x.to_f64()));
    let mut p = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            p[i][j] = (0..3).map(|k| a[i][k] * case.s[k][j]).sum();
        }
    }
    let alpha = (p[0][0] + p[1][1] + p[2][2]) / 3.0;
    let mut e = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let d = p[i][j] / alpha - if i == j { 1.0 } else { 0.0 };
            e += d * d;
        }
    }
    e.sqrt()
}

/// Random hard iron (|b_i| ≤ 0.6 |B|) and soft iron (diagonal ±15 %, off-diagonal ±4.5 %),
/// 0.5 % noise per block, 3000 blocks (2 min) of tumbling, 8 cases per type; hard-iron error in
/// |B|, soft-iron error as [`soft_iron_error`].
fn converges<T: Real>(b_bound: f64, s_bound: f64, unit: f64) {
    let mut rng = Rng(7);
    let (mut worst_b, mut worst_s) = (0.0f64, 0.0f64);
    for seed in 1..=8u64 {
        let case = random_case(&mut rng, 0.6, 0.15);
        let cal = tumble::<T>(&case, unit, 0.005, 3000, seed);
        let (eb, es) = (
            hard_iron_error(&cal, &case, unit),
            soft_iron_error(&cal, &case),
        );
        println!(
            "{} seed {seed}: hard iron error {eb:.5}, soft iron {es:.5}",
            T::NAME
        );
        assert!(cal.determined(), "{} seed {seed}: not determined", T::NAME);
        assert!(
            eb < b_bound,
            "{} seed {seed}: hard iron error {eb}",
            T::NAME
        );
        assert!(
            es < s_bound,
            "{} seed {seed}: soft iron error {es}",
            T::NAME
        );
        worst_b = worst_b.max(eb);
        worst_s = worst_s.max(es);
    }
    println!(
        "{}: worst hard iron error {worst_b:.5} |B|, soft iron {worst_s:.5}",
        T::NAME
    );
}

#[test]
fn converges_noise_free_hard_iron_f64() {
    let case = Case {
        b: [0.2, -0.1, 0.15],
        s: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let cal = tumble::<f64>(&case, 44.0, 0.0, 2000, 1);
    let e = hard_iron_error(&cal, &case, 44.0);
    assert!(e < 1e-3, "{e}");
}

#[test]
fn converges_random_hard_and_soft_iron_f64() {
    converges::<f64>(B_BOUND, S_BOUND, 44.0);
}

#[test]
fn converges_random_hard_and_soft_iron_f32() {
    converges::<f32>(B_BOUND, S_BOUND, 44.0);
}

#[test]
fn converges_random_hard_and_soft_iron_i8f24() {
    // readings in a unit the fixed-point range holds (|B| = 1)
    converges::<I8F24>(B_BOUND, S_BOUND, 1.0);
}

/// Bounds of the convergence tests (|B| units; see the measured figures they print).
/// A hard iron against the field at the start (`b = −0.5 B`, so the first reading's norm `N₀`
/// is half the field's) and block errors of 3 % of |B| per axis (the size of real model errors:
/// orientation errors, an inhomogeneous field): the block noises scale with the larger of `N₀`
/// and the estimated field, so the chi-square gate keeps the blocks and the calibration is
/// determined, hard iron within 0.01 |B|. (With the noises relative to `N₀` alone, 1 % of |B|
/// here, most blocks failed the gate, learning restarted again and again and nothing was
/// determined.)
fn hard_iron_against_the_field<T: Real>(unit: f64) {
    let f = field(1.0);
    let case = Case {
        b: f.map(|x| -0.5 * x),
        s: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let cal = tumble::<T>(&case, unit, 0.03, 3000, 11);
    let error = hard_iron_error(&cal, &case, unit);
    println!("{}: hard iron error {error:.5} |B|", T::NAME);
    assert!(cal.determined(), "{}: not determined", T::NAME);
    assert!(error < 0.01, "{}: hard iron error {error}", T::NAME);
}

#[test]
fn hard_iron_against_the_field_is_learnt() {
    hard_iron_against_the_field::<f64>(50.0);
    hard_iron_against_the_field::<f32>(50.0);
    hard_iron_against_the_field::<I8F24>(1.0);
}

const B_BOUND: f64 = 0.002;
const S_BOUND: f64 = 0.005;

fn issue_case() -> Case {
    Case {
        b: [0.2, -0.1, 0.15],
        s: [[1.10, 0.05, 0.0], [0.05, 0.92, 0.03], [0.0, 0.03, 1.0]],
    }
}

/// A converged estimator, its case and its motion.
fn converged<T: Real>(unit: f64) -> (MagCalibration<T>, Case, Tumble, Rng) {
    let case = issue_case();
    let mut motion = Tumble::new(3);
    let mut rng = Rng(4);
    let mut cal = MagCalibration::<T>::new();
    for _ in 0..3000 {
        let q = motion.next(3.0);
        feed(&mut cal, &case, q, unit, 0.005, [0.0; 3], false, &mut rng);
    }
    assert!(cal.determined());
    (cal, case, motion, rng)
}

fn rest_does_not_move<T: Real>(unit: f64) {
    let (mut cal, case, mut motion, mut rng) = converged::<T>(unit);
    let q = motion.next(3.0);
    feed(&mut cal, &case, q, unit, 0.005, [0.0; 3], false, &mut rng);
    let after_one = cal.state().parameters;
    // one orientation for 40 s: nothing turns, nothing is learnt
    for _ in 0..1000 {
        let o = feed(&mut cal, &case, q, unit, 0.005, [0.0; 3], false, &mut rng);
        assert_eq!(o, BlockOutcome::NotExcited);
    }
    // the block's rest flag, even while the orientation changes
    for _ in 0..200 {
        let q = motion.next(3.0);
        let o = feed(&mut cal, &case, q, unit, 0.005, [0.0; 3], true, &mut rng);
        assert_eq!(o, BlockOutcome::NotExcited);
    }
    assert_eq!(cal.state().parameters, after_one);
}

#[test]
fn rest_does_not_move_the_estimate() {
    rest_does_not_move::<f64>(44.0);
    rest_does_not_move::<f32>(44.0);
    rest_does_not_move::<I8F24>(1.0);
}

fn magnet_does_not_move<T: Real>(unit: f64) {
    let (mut cal, case, mut motion, mut rng) = converged::<T>(unit);
    let before = cal.estimate().hard_iron.map(|x| x.to_f64() / unit);
    // a magnet passing: a field of up to 0.37 |B| growing and fading over 2 s, while turning
    let mut rejected = 0;
    for k in 0..50 {
        let s = (core::f64::consts::PI * k as f64 / 50.0).sin();
        let extra = [0.3 * s, -0.2 * s, 0.1 * s];
        let q = motion.next(3.0);
        let o = feed(&mut cal, &case, q, unit, 0.005, extra, false, &mut rng);
        rejected += usize::from(o == BlockOutcome::Rejected);
    }
    let after = cal.estimate().hard_iron.map(|x| x.to_f64() / unit);
    let moved = (0..3)
        .map(|i| (after[i] - before[i]).abs())
        .fold(0.0, f64::max);
    println!(
        "{}: magnet: {rejected} of 50 blocks rejected, hard iron moved {moved:.5} |B|",
        T::NAME
    );
    // the blocks at the magnet's weak ends (a few % of |B|) are within the model's error
    assert!(moved < 2e-3, "{} moved {moved}", T::NAME);
    assert!(rejected >= 30, "{rejected}");
    assert!(cal.determined());
}

#[test]
fn passing_magnet_does_not_move_the_estimate() {
    magnet_does_not_move::<f64>(44.0);
    magnet_does_not_move::<f32>(44.0);
    magnet_does_not_move::<I8F24>(1.0);
}

fn small_rotation_check<T: Real>(unit: f64) {
    let case = issue_case();
    let mut rng = Rng(5);
    let mut cal = MagCalibration::<T>::new();
    // ±4° about x around a fixed orientation, for 40 s
    let base = normalise([0.9, 0.2, -0.3, 0.1]);
    let mut first = None;
    for k in 0..1000 {
        let a = 4f64.to_radians() * (k as f64 * 0.3).sin() / 2.0;
        let q = normalise(multiply(base, [a.cos(), a.sin(), 0.0, 0.0]));
        feed(&mut cal, &case, q, unit, 0.005, [0.0; 3], false, &mut rng);
        if k == 0 {
            first = Some(cal.state().parameters);
        }
    }
    assert!(!cal.determined());
    assert!(!cal.is_applied());
    assert_eq!(cal.state().parameters, first.unwrap());
    assert_eq!(cal.estimate().hard_iron, to_t::<T, 3>([0.0; 3]));
}

#[test]
fn small_rotation_learns_nothing() {
    small_rotation_check::<f64>(44.0);
    small_rotation_check::<f32>(44.0);
    small_rotation_check::<I8F24>(1.0);
}

fn invalid_input_leaves_state<T: Real>(unit: f64, bad: T) {
    let (mut cal, _, mut motion, _) = converged::<T>(unit);
    let before = cal;
    let q = to_t::<T, 4>(motion.next(3.0));
    let dt = T::from_f64(0.04);
    let o = cal.learn(&[bad, T::zero(), T::zero()], &q, dt, false).0;
    assert_eq!(o, BlockOutcome::Invalid);
    let o = cal
        .learn(
            &[T::one(); 3],
            &[bad, T::zero(), T::zero(), T::zero()],
            dt,
            false,
        )
        .0;
    assert_eq!(o, BlockOutcome::Invalid);
    assert_eq!(cal, before);
    // a fresh estimator and a zero first reading: nothing starts
    let mut fresh = MagCalibration::<T>::new();
    let o = fresh.learn(&[T::zero(); 3], &q, dt, false).0;
    assert_eq!(o, BlockOutcome::Invalid);
    assert_eq!(fresh, MagCalibration::<T>::new());
    // an invalid saved state is refused
    let mut s = cal.state();
    s.parameters[4] = bad;
    assert!(cal.set_state(&s).is_err());
    assert_eq!(cal, before);
}

#[test]
fn invalid_input_leaves_the_state_unchanged() {
    invalid_input_leaves_state::<f64>(44.0, f64::NAN);
    invalid_input_leaves_state::<f32>(44.0, f32::INFINITY);
    invalid_input_leaves_state::<I8F24>(1.0, I8F24::MAX);
}

/// Saved and restored, the calibration is applied from the first block of the next run.
#[test]
fn restored_state_is_applied_at_once() {
    let (cal, case, mut motion, mut rng) = converged::<f32>(44.0);
    let saved = cal.state();
    let mut next = MagCalibration::<f32>::new();
    next.set_state(&saved).unwrap();
    let q = motion.next(3.0);
    feed(&mut next, &case, q, 44.0, 0.005, [0.0; 3], false, &mut rng);
    assert!(next.determined() && next.is_applied());
    let (a, b) = (cal.estimate().hard_iron, next.estimate().hard_iron);
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() < 1e-4 * 44.0, "{a:?} {b:?}");
    }
}

/// A synthetic 100 Hz tumble through `Ahrs`: the gyroscope exact, the accelerometer gravity
/// only (specific force, up), the magnetometer `S m + b` of a 44-unit field with 60° dip.
fn ahrs_tumble<T: Real>(
    case: &Case,
    seconds: f64,
    config: &attitude::ahrs::AhrsConfig,
) -> (attitude::ahrs::Ahrs<T>, Vec<f64>) {
    let mut f = attitude::ahrs::Ahrs::<T>::new(config).unwrap();
    let mut q = [1.0, 0.0, 0.0, 0.0];
    let mut rng = Rng(11);
    let mut w = [0.0; 3];
    let dt = 0.01;
    let mut heading_errors = vec![];
    for k in 0..(seconds / dt) as usize {
        if k % 100 == 0 {
            w = [rng.next() * 2.0, rng.next() * 2.0, rng.next() * 2.0];
        }
        let h = w.map(|x| x * dt / 2.0);
        let a = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt().max(1e-15);
        q = normalise(multiply(
            q,
            [
                a.cos(),
                h[0] / a * a.sin(),
                h[1] / a * a.sin(),
                h[2] / a * a.sin(),
            ],
        ));
        let acc = rotate_inverse(q, [0.0, 0.0, -9.81]);
        let m = reading(case, q, 44.0, 0.0, &mut rng);
        f.update(to_t(w), to_t(acc), Some(to_t(m)), T::from_f64(dt))
            .unwrap();
        // heading error: the estimate's x axis against the truth's, about the vertical
        let e = f.quaternion();
        let qe = [e.w.to_f64(), e.x.to_f64(), e.y.to_f64(), e.z.to_f64()];
        let (xe, xt) = (rotate(qe, [1.0, 0.0, 0.0]), rotate(q, [1.0, 0.0, 0.0]));
        let d = (xe[1].atan2(xe[0]) - xt[1].atan2(xt[0])).to_degrees();
        heading_errors.push((d + 540.0) % 360.0 - 180.0);
    }
    (f, heading_errors)
}

/// `Ahrs` with the online calibration on, issue 13's distortion: the calibration is determined
/// and applied, the hard iron within 0.2 % of |B|, and the heading error of the last 20 s below
/// 0.1° (noise-free; measured 0.011° and 0.0003 |B| in f64 and f32). With the calibration off
/// the heading error is above 5°.
fn ahrs_learns<T: Real>() {
    let case = issue_case();
    let on = {
        let mut c = attitude::ahrs::AhrsConfig::default();
        c.mag_online_calibration = true;
        c
    };
    let (f, err) = ahrs_tumble::<T>(&case, 90.0, &on);
    let last = err[err.len() - 2000..]
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let est = f.mag_calibration();
    let b = est.hard_iron.map(|x| x.to_f64() / 44.0);
    let e = (0..3).map(|i| (b[i] - case.b[i]).abs()).fold(0.0, f64::max);
    println!(
        "{}: last 20 s max heading error {last:.3} deg, hard iron error {e:.5} |B|",
        T::NAME
    );
    assert!(est.determined && est.applied);
    assert!(e < 0.002, "hard iron error {e}");
    assert!(last < 0.1, "{last}");
    let off = {
        let mut c = attitude::ahrs::AhrsConfig::default();
        c.mag_online_calibration = false;
        c
    };
    let (_, err_off) = ahrs_tumble::<T>(&case, 90.0, &off);
    let off = err_off[err_off.len() - 2000..]
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(off > 5.0, "off: {off}");
}

#[test]
fn ahrs_learns_and_applies_the_calibration() {
    ahrs_learns::<f64>();
    ahrs_learns::<f32>();
    ahrs_learns::<I8F24>();
}

/// The online calibration is on by default; on a calibrated magnetometer (no hard or soft
/// iron) it is learnt, never applied, and the estimates are bit for bit those with it off
/// (every sample's heading error and the final orientation).
fn default_keeps_a_calibrated_magnetometer<T: Real>() {
    let default = attitude::ahrs::AhrsConfig::default();
    assert!(default.mag_online_calibration);
    let mut off = default;
    off.mag_online_calibration = false;
    let clean = Case {
        b: [0.0; 3],
        s: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let (f, err) = ahrs_tumble::<T>(&clean, 90.0, &default);
    let (g, err_off) = ahrs_tumble::<T>(&clean, 90.0, &off);
    let est = f.mag_calibration();
    assert!(est.determined && !est.applied, "{}", T::NAME);
    assert_eq!(err, err_off, "{}", T::NAME);
    assert_eq!(f.quaternion(), g.quaternion(), "{}", T::NAME);
}

#[test]
fn default_keeps_a_calibrated_magnetometer_unchanged() {
    default_keeps_a_calibrated_magnetometer::<f64>();
    default_keeps_a_calibrated_magnetometer::<f32>();
    default_keeps_a_calibrated_magnetometer::<I8F24>();
}

// The magnetometer-only path: `FieldNormCalibration` (a recursive ellipsoid fit).

use attitude::ahrs::mag_calibration::FieldNormCalibration;

/// Feeds `blocks` readings of a random tumble (sensor frame, no rotation information) to a
/// fresh field-norm estimator.
fn norm_tumble<T: Real>(
    case: &Case,
    unit: f64,
    noise: f64,
    blocks: usize,
    seed: u64,
) -> (FieldNormCalibration<T>, Tumble, Rng) {
    let mut motion = Tumble::new(seed);
    let mut rng = Rng(seed ^ 0x9e37_79b9);
    let mut cal = FieldNormCalibration::<T>::new();
    for _ in 0..blocks {
        let q = motion.next(3.0);
        let m = reading(case, q, unit, noise, &mut rng);
        cal.learn(&to_t::<T, 3>(m));
    }
    (cal, motion, rng)
}

fn norm_errors<T: Real>(cal: &FieldNormCalibration<T>, case: &Case, unit: f64) -> (f64, f64) {
    let est = cal.estimate();
    let b = est.hard_iron.map(|x| x.to_f64() / unit);
    let eb = ((b[0] - case.b[0]).powi(2) + (b[1] - case.b[1]).powi(2) + (b[2] - case.b[2]).powi(2))
        .sqrt();
    let a = est.calibration.a.map(|r| r.map(|x| x.to_f64()));
    let mut p = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            p[i][j] = (0..3).map(|k| a[i][k] * case.s[k][j]).sum();
        }
    }
    let alpha = (p[0][0] + p[1][1] + p[2][2]) / 3.0;
    let mut es = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let d = p[i][j] / alpha - if i == j { 1.0 } else { 0.0 };
            es += d * d;
        }
    }
    (eb, es.sqrt())
}

/// Random hard iron (|b_i| ≤ 0.6 |B|, and 8 cases up to 1.0 |B|) and symmetric soft iron
/// (diagonal ±15 %, off-diagonal ±4.5 %), 0.5 % noise per reading, 3000 readings of tumbling,
/// no rotation information: determined and applied, hard iron within `b_bound` |B|, soft iron
/// (as [`soft_iron_error`]) within `s_bound`.
fn norm_converges<T: Real>(b_bound: f64, s_bound: f64, unit: f64) {
    let mut rng = Rng(17);
    let (mut worst_b, mut worst_s) = (0.0f64, 0.0f64);
    for seed in 1..=16u64 {
        let b_max = if seed <= 8 { 0.6 } else { 1.0 };
        let case = random_case(&mut rng, b_max, 0.15);
        let (cal, _, _) = norm_tumble::<T>(&case, unit, 0.005, 3000, seed);
        let (eb, es) = norm_errors(&cal, &case, unit);
        println!(
            "{} field norm, seed {seed}: hard iron error {eb:.5}, soft iron {es:.5}",
            T::NAME
        );
        assert!(
            cal.determined() && cal.is_applied(),
            "{} seed {seed}",
            T::NAME
        );
        assert!(eb < b_bound, "{} seed {seed}: hard iron {eb}", T::NAME);
        assert!(es < s_bound, "{} seed {seed}: soft iron {es}", T::NAME);
        worst_b = worst_b.max(eb);
        worst_s = worst_s.max(es);
    }
    println!(
        "{} field norm: worst hard iron error {worst_b:.5} |B|, soft iron {worst_s:.5}",
        T::NAME
    );
}

/// Bounds of the field-norm convergence tests (|B| units; see the measured figures they print).
const NORM_B_BOUND: f64 = 0.003;
const NORM_S_BOUND: f64 = 0.006;

#[test]
fn field_norm_converges_f64() {
    norm_converges::<f64>(NORM_B_BOUND, NORM_S_BOUND, 44.0);
}

#[test]
fn field_norm_converges_f32() {
    norm_converges::<f32>(NORM_B_BOUND, NORM_S_BOUND, 44.0);
}

#[test]
fn field_norm_converges_i8f24() {
    // readings in a unit the fixed-point range holds (|B| = 4)
    norm_converges::<I8F24>(NORM_B_BOUND, NORM_S_BOUND, 4.0);
}

/// A calibrated magnetometer (no hard or soft iron): the estimate is determined but never
/// applied, and `calibrate` returns the readings unchanged.
fn norm_calibrated_not_applied<T: Real>(unit: f64) {
    let case = Case {
        b: [0.0; 3],
        s: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let (cal, mut motion, mut rng) = norm_tumble::<T>(&case, unit, 0.005, 3000, 9);
    assert!(cal.determined(), "{}", T::NAME);
    assert!(!cal.is_applied(), "{}", T::NAME);
    let m = to_t::<T, 3>(reading(&case, motion.next(3.0), unit, 0.005, &mut rng));
    assert_eq!(cal.calibrate(&m), m);
}

#[test]
fn field_norm_leaves_a_calibrated_magnetometer_alone() {
    norm_calibrated_not_applied::<f64>(44.0);
    norm_calibrated_not_applied::<f32>(44.0);
    norm_calibrated_not_applied::<I8F24>(4.0);
}

/// Issue 13's distortion, converged after 3000 readings; then at rest, under a passing magnet
/// and under small rotations the estimate does not move.
fn norm_disturbances<T: Real>(unit: f64) {
    let case = issue_case();
    let (mut cal, mut motion, mut rng) = norm_tumble::<T>(&case, unit, 0.005, 3000, 3);
    assert!(cal.determined() && cal.is_applied());
    // rest: one orientation for 1000 readings
    let q = motion.next(3.0);
    cal.learn(&to_t::<T, 3>(reading(&case, q, unit, 0.005, &mut rng)));
    let after_one = cal.state();
    for _ in 0..1000 {
        let m = reading(&case, q, unit, 0.005, &mut rng);
        assert_eq!(cal.learn(&to_t::<T, 3>(m)), BlockOutcome::NotExcited);
    }
    assert_eq!(cal.state(), after_one);
    // ±4° about x around the last orientation
    for k in 0..1000 {
        let a = 4f64.to_radians() * (k as f64 * 0.3).sin() / 2.0;
        let q = normalise(multiply(q, [a.cos(), a.sin(), 0.0, 0.0]));
        let m = reading(&case, q, unit, 0.005, &mut rng);
        assert_eq!(cal.learn(&to_t::<T, 3>(m)), BlockOutcome::NotExcited);
    }
    assert_eq!(cal.state(), after_one);
    // a magnet passing: a field of up to 0.37 |B| growing and fading over 50 readings, while
    // turning (in the sensor frame: it moves with the board)
    let before = cal.estimate().hard_iron.map(|x| x.to_f64() / unit);
    let mut rejected = 0;
    for k in 0..50 {
        let s = (core::f64::consts::PI * k as f64 / 50.0).sin();
        let q = motion.next(3.0);
        let mut m = reading(&case, q, unit, 0.005, &mut rng);
        let extra = rotate_inverse(q, [0.3 * s, -0.2 * s, 0.1 * s]);
        for i in 0..3 {
            m[i] += extra[i] * unit;
        }
        rejected += usize::from(cal.learn(&to_t::<T, 3>(m)) == BlockOutcome::Rejected);
    }
    let after = cal.estimate().hard_iron.map(|x| x.to_f64() / unit);
    let moved = (0..3)
        .map(|i| (after[i] - before[i]).abs())
        .fold(0.0, f64::max);
    println!(
        "{} field norm: magnet: {rejected} of 50 readings rejected, hard iron moved {moved:.5} |B|",
        T::NAME
    );
    assert!(moved < 2e-3, "{} moved {moved}", T::NAME);
    assert!(rejected >= 25, "{rejected}");
    assert!(cal.determined());
}

#[test]
fn field_norm_does_not_move_on_disturbances() {
    norm_disturbances::<f64>(44.0);
    norm_disturbances::<f32>(44.0);
    norm_disturbances::<I8F24>(4.0);
}

fn norm_invalid_input<T: Real>(unit: f64, bad: T) {
    let case = issue_case();
    let (mut cal, _, _) = norm_tumble::<T>(&case, unit, 0.005, 3000, 3);
    let before = cal;
    assert_eq!(cal.learn(&[bad, T::one(), T::one()]), BlockOutcome::Invalid);
    assert_eq!(cal, before);
    // valid components whose norm is beyond the type's range: out of range too
    let big = T::from_f64(T::MAX_F64 * 0.9);
    assert_eq!(cal.learn(&[big, big, big]), BlockOutcome::Invalid);
    assert_eq!(cal, before);
    let mut fresh = FieldNormCalibration::<T>::new();
    assert_eq!(fresh.learn(&[T::zero(); 3]), BlockOutcome::Invalid);
    assert_eq!(fresh, FieldNormCalibration::<T>::new());
    let mut s = cal.state();
    s.parameters[2] = bad;
    assert!(cal.set_state(&s).is_err());
    assert_eq!(cal, before);
    // a saved determined state is applied at once, with the same calibration
    let mut next = FieldNormCalibration::<T>::new();
    next.set_state(&before.state()).unwrap();
    assert!(next.is_applied());
    let (a, b) = (before.estimate().hard_iron, next.estimate().hard_iron);
    for i in 0..3 {
        assert!(
            (a[i].to_f64() - b[i].to_f64()).abs() < 1e-5 * unit,
            "{a:?} {b:?}"
        );
    }
}

#[test]
fn field_norm_invalid_input_and_restore() {
    norm_invalid_input::<f64>(44.0, f64::NAN);
    norm_invalid_input::<f32>(44.0, f32::INFINITY);
    norm_invalid_input::<I8F24>(4.0, I8F24::MAX);
}

/// The real BNO055 tumble (`../shared/data/bno055/tumble_MAG.csv`, a magnetometer without a
/// gyroscope; README there; the data carry no license and are not copied here, so the test
/// prints a note and returns where the folder is absent). The readings (1 count = 1/16 µT),
/// in their order, through the field-norm estimator: the relative norm spread (std / mean) of
/// all readings calibrated with its final estimate is within 1.5× that of the offline
/// ellipsoid fit on all of them (4.0 %). Also printed: the spread of the readings as they come
/// out of `calibrate` after it is first applied (causal).
fn bno055_field_norm<T: Real>(unit_ut: f64) -> Option<(f64, f64)> {
    use crate::support::recording::{shared_data, Table};
    use attitude::calibration::ellipsoid::{calibrate_ellipsoid, norm_stats};
    use attitude::so3::Vector3;
    let path = shared_data("bno055/tumble_MAG.csv")?;
    let counts: Vec<[f64; 3]> = Table::read(&path)
        .rows
        .iter()
        .map(|v| [v[0], v[1], v[2]])
        .collect();
    assert_eq!(counts.len(), 1228);
    let ut: Vec<Vector3<f64>> = counts
        .iter()
        .map(|c| Vector3::new(c[0], c[1], c[2]) / 16.0)
        .collect();
    let offline = calibrate_ellipsoid(&ut, 20).unwrap();
    let off = norm_stats(&ut, Some(&offline)).unwrap();
    let off_rel = off.std / off.mean;
    let mut cal = FieldNormCalibration::<T>::new();
    let mut causal = vec![];
    let mut applied_at = None;
    let mut accepted = 0;
    for (k, p) in ut.iter().enumerate() {
        let m = to_t::<T, 3>([p.x / unit_ut, p.y / unit_ut, p.z / unit_ut]);
        accepted += usize::from(cal.learn(&m) == BlockOutcome::Updated);
        if cal.is_applied() {
            applied_at.get_or_insert(k);
            let c = cal.calibrate(&m).map(|x| x.to_f64());
            causal.push(Vector3::new(c[0], c[1], c[2]));
        }
    }
    let est = cal.estimate();
    assert!(est.determined && est.applied, "{}", T::NAME);
    let a = est.calibration.a.map(|r| r.map(|x| x.to_f64()));
    let b = est.calibration.b.map(|x| x.to_f64() * unit_ut);
    let online = attitude::calibration::ellipsoid::EllipsoidCalibration {
        a: attitude::so3::Matrix3::from_fn(|i, j| a[i][j]),
        b: Vector3::new(b[0], b[1], b[2]),
    };
    let on = norm_stats(&ut, Some(&online)).unwrap();
    let on_rel = on.std / on.mean;
    let causal = norm_stats(&causal, None).unwrap();
    let hard_iron = est.hard_iron.map(|x| x.to_f64() * unit_ut);
    println!(
        "BNO055 {} field norm: {accepted} of {} readings accepted, applied from reading {}; \
         hard iron [{:.2}, {:.2}, {:.2}] uT, field {:.2} uT; relative norm spread: final \
         estimate {:.4} ({:.2}x the offline fit's {:.4}), causal {:.4}",
        T::NAME,
        ut.len(),
        applied_at.unwrap(),
        hard_iron[0],
        hard_iron[1],
        hard_iron[2],
        cal.field_norm().unwrap().to_f64() * unit_ut,
        on_rel,
        on_rel / off_rel,
        off_rel,
        causal.std / causal.mean,
    );
    assert!(on_rel < 1.5 * off_rel, "{} {on_rel} vs {off_rel}", T::NAME);
    Some((on_rel, off_rel))
}

#[test]
fn bno055_field_norm_reaches_the_offline_spread() {
    let Some((f32_rel, _)) = bno055_field_norm::<f32>(1.0) else {
        return;
    };
    bno055_field_norm::<f64>(1.0);
    // fixed point: readings in units of 10 uT (|m| up to 9.7)
    let (i8_rel, _) = bno055_field_norm::<I8F24>(10.0).unwrap();
    assert!((i8_rel - f32_rel).abs() < 5e-4, "{i8_rel} vs {f32_rel}");
}

/// The excitation gate's literal is the sine it stands for, bit for bit (floats compute the
/// same gate as with `libm::sin`).
#[test]
fn excitation_threshold_is_the_sine_of_half_the_minimum_turn() {
    use attitude::ahrs::mag_calibration::{MIN_TURN, SIN_HALF_MIN_TURN};
    assert_eq!(
        SIN_HALF_MIN_TURN.to_bits(),
        libm::sin(MIN_TURN * 0.5).to_bits()
    );
}
