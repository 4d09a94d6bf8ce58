//! Accuracy of every `Real` kernel against `f64`, in LSB, over the whole input range of each
//! fixed-point format, and of the float implementations against `f64`.
//!
//! Bounds (issue #2): 2 LSB for the 32-bit formats (I8F24, I16F16, I4F28), 16 LSB for the 64-bit
//! one (I16F48). Inputs are drawn from a deterministic sweep of raw bit patterns: every format's
//! full range, dense near zero (log-spaced magnitudes) and uniform over the whole range, plus the
//! edges (0, ±1 LSB, ±1, rails). The `f64` reference is evaluated at the *exact* input value: for
//! I16F48, whose values need up to 63 significant bits, the input is split as `hi + lo` and the
//! reference uses `f(hi) + f'(hi)·lo` (the neglected term is `≤ lo²`, far below 1 LSB).

use attitude::scalar::{Fx32, Fx64, Real, I16F16, I16F48, I4F28, I8F24};
use fixed::types::extra::{LeEqU32, LeEqU64};

/// Deterministic bit patterns covering a `bits`-wide signed range.
fn patterns(bits: u32, n: usize) -> Vec<i64> {
    let mut v = Vec::with_capacity(3 * n + 16);
    let max = if bits == 64 {
        i64::MAX
    } else {
        (1i64 << (bits - 1)) - 1
    };
    let min = if bits == 64 {
        i64::MIN
    } else {
        -(1i64 << (bits - 1))
    };
    v.extend_from_slice(&[0, 1, -1, 2, -2, max, min, max - 1, min + 1]);
    // uniform over the whole range (a simple LCG, fixed seed)
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..n {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = (s >> (64 - bits)) as i64;
        let x = if bits < 64 && x > max {
            x - (1i64 << bits)
        } else {
            x
        };
        v.push(x);
        // log-spaced magnitudes: a random number of leading bits
        let k = (s >> 3) % (bits as u64 - 1);
        let m = if k == 0 {
            0
        } else {
            (s as i64 & ((1i64 << k) - 1)) | (1i64 << (k - 1))
        };
        v.push(if s & 1 == 0 { m } else { -m });
    }
    v
}

struct Worst {
    name: &'static str,
    lsb: f64,
    at: f64,
}

impl Worst {
    fn new(name: &'static str) -> Self {
        Worst {
            name,
            lsb: 0.0,
            at: 0.0,
        }
    }
    /// `got` raw bits; the reference is `want + corr` (corr a first-order correction), in value
    /// units; the difference is formed in LSB without rounding `got` to f64.
    fn see(&mut self, got: i64, want: f64, corr: f64, frac: u32, at: f64) {
        let scale = (frac as f64).exp2();
        let m = want * scale;
        let mi = m.round();
        let e = (((got as i128 - mi as i128) as f64) - (m - mi) - corr * scale).abs();
        if e > self.lsb || e.is_nan() {
            self.lsb = e;
            self.at = at;
        }
    }
}

/// Exact split of a raw fixed-point value into `hi + lo` (both exact f64s).
fn split(bits: i64, frac: u32) -> (f64, f64) {
    let scale = (frac as f64).exp2();
    let hi = bits as f64; // nearest f64 to the integer
    let lo_bits = bits as i128 - hi as i128; // exact remainder, |lo_bits| ≤ 2^10
    (hi / scale, lo_bits as f64 / scale)
}

fn check_format<T: Real>(
    bits_of: impl Fn(T) -> i64,
    from_bits: impl Fn(i64) -> T,
    width: u32,
    frac: u32,
    bound: f64,
    n: usize,
) -> Vec<Worst> {
    let max = T::MAX_F64;
    let _ = max;
    let mut w_sin = Worst::new("sin");
    let mut w_cos = Worst::new("cos");
    let mut w_sqrt = Worst::new("sqrt");
    let mut w_atan2 = Worst::new("atan2");
    let mut w_asin = Worst::new("asin");
    let mut w_acos = Worst::new("acos");
    let mut w_hypot = Worst::new("hypot");
    let pats = patterns(width, n);
    let clamp = |v: f64| v.clamp(-max, max);
    for (i, &b) in pats.iter().enumerate() {
        let x = from_bits(b);
        assert_eq!(bits_of(x), b);
        let (hi, lo) = split(b, frac);
        let xf = hi + lo; // rounded; used only where the function is well conditioned
                          // sin / cos
        let (sh, ch) = (hi.sin(), hi.cos());
        let (s, c) = x.sin_cos();
        w_sin.see(bits_of(s), sh, ch * lo, frac, xf);
        w_cos.see(bits_of(c), ch, -sh * lo, frac, xf);
        // sqrt (negative → 0 fallback)
        let (want, corr) = if b <= 0 {
            (0.0, 0.0)
        } else {
            let r = hi.sqrt();
            (r, (r.mul_add(-r, hi) + lo) / (2.0 * r))
        };
        w_sqrt.see(bits_of(x.sqrt()), want, corr, frac, xf);
        // asin / acos: clamped argument (|x| ≤ 1 is exact in f64 for these formats)
        let a = xf.clamp(-1.0, 1.0);
        w_asin.see(bits_of(x.asin()), clamp(a.asin()), 0.0, frac, xf);
        w_acos.see(bits_of(x.acos()), clamp(a.acos()), 0.0, frac, xf);
        // two-argument functions: pair with another pattern
        let b2 = pats[(i * 7 + 3) % pats.len()];
        let y = from_bits(b2);
        let (hi2, lo2) = split(b2, frac);
        let yf = hi2 + lo2;
        // first order in the remainders: d atan2(y, x) = (x dy − y dx)/(x² + y²)
        let (want, corr) = if hi == 0.0 && hi2 == 0.0 {
            (0.0, 0.0)
        } else {
            let r2 = hi * hi + hi2 * hi2;
            (hi2.atan2(hi), (hi * lo2 - hi2 * lo) / r2)
        };
        w_atan2.see(bits_of(y.atan2(x)), want, corr, frac, yf);
        // hypot in exact integer arithmetic: N = a² + b² (raw bits), error of the returned g in
        // LSB is (g² − N)/(2g) to first order; no rounding of the reference at all.
        let n = (b as i128).unsigned_abs().pow(2) + (b2 as i128).unsigned_abs().pow(2);
        let got = x.hypot(y);
        let g = bits_of(got);
        if (g as u128) < (i64::MAX as u128 >> (64 - width)) {
            let diff = (g as u128 * g as u128) as i128 - n as i128;
            let e = if g == 0 {
                (n as f64).sqrt()
            } else {
                diff as f64 / (2.0 * g as f64)
            };
            if e.abs() > w_hypot.lsb {
                w_hypot.lsb = e.abs();
                w_hypot.at = yf;
            }
        } else {
            // on the rail: the true value must be (about) at or beyond the range
            assert!(
                (n as f64).sqrt() >= (g as f64) - 1.0,
                "hypot saturated below the range"
            );
        }
    }
    let all = vec![w_sin, w_cos, w_sqrt, w_atan2, w_asin, w_acos, w_hypot];
    for w in &all {
        println!(
            "{:>7} {:>6}: max {:.3} LSB (at {:.6e})",
            T::NAME,
            w.name,
            w.lsb,
            w.at
        );
    }
    for w in &all {
        assert!(
            w.lsb <= bound,
            "{} {}: {} LSB > {} at {}",
            T::NAME,
            w.name,
            w.lsb,
            bound,
            w.at
        );
    }
    all
}

fn check32<F: LeEqU32 + Send + Sync + 'static>(bound: f64, n: usize) {
    check_format::<Fx32<F>>(
        |x| x.to_bits() as i64,
        |b| Fx32::<F>::from_bits(b as i32),
        32,
        F::U32,
        bound,
        n,
    );
}
fn check64<F: LeEqU64 + Send + Sync + 'static>(bound: f64, n: usize) {
    check_format::<Fx64<F>>(|x| x.to_bits(), Fx64::<F>::from_bits, 64, F::U32, bound, n);
}

#[test]
fn i8f24_kernels_within_2_lsb() {
    check32::<fixed::types::extra::U24>(2.0, 60_000);
    let _ = I8F24::PI;
}
#[test]
fn i16f16_kernels_within_2_lsb() {
    check32::<fixed::types::extra::U16>(2.0, 60_000);
    let _ = I16F16::PI;
}
#[test]
fn i4f28_kernels_within_2_lsb() {
    check32::<fixed::types::extra::U28>(2.0, 60_000);
    let _ = I4F28::PI;
}
#[test]
fn i16f48_kernels_within_16_lsb() {
    check64::<fixed::types::extra::U48>(16.0, 60_000);
    let _ = I16F48::PI;
}

/// ulp of an f32 at `x` (spacing of the binade), in f64.
fn ulp32(x: f64) -> f64 {
    let a = (x.abs() as f32).max(f32::MIN_POSITIVE);
    (f32::from_bits(a.to_bits() + 1) - a) as f64
}

#[test]
fn f32_kernels_within_2_ulp_of_f64() {
    // libm's f32 functions against libm/std's f64 ones at the same (exact) f32 input, in f32 ulp
    // of the result. libm documents < 1 ulp for these; 2 ulp is the bound asserted.
    let mut worst = [0f64; 7];
    let mut s: u32 = 12345;
    for i in 0..200_000u32 {
        s = s.wrapping_mul(1664525).wrapping_add(1013904223);
        // random bit patterns restricted to finite values of moderate exponent (|x| < 2^16)
        let x = f32::from_bits((s & 0x807F_FFFF) | (((s >> 23) % 143) << 23));
        let y = f32::from_bits(s.rotate_left(13) & 0xC7FF_FFFF);
        if !x.is_finite() || !y.is_finite() || i == 0 {
            continue;
        }
        let (xd, yd) = (x as f64, y as f64);
        let (sn, cs) = Real::sin_cos(x);
        let checks = [
            (sn as f64, xd.sin()),
            (cs as f64, xd.cos()),
            (Real::sqrt(x.abs()) as f64, xd.abs().sqrt()),
            (Real::atan2(y, x) as f64, yd.atan2(xd)),
            (Real::asin(x) as f64, xd.clamp(-1.0, 1.0).asin()),
            (Real::acos(x) as f64, xd.clamp(-1.0, 1.0).acos()),
            (Real::hypot(x, y) as f64, xd.hypot(yd)),
        ];
        for (k, (got, want)) in checks.iter().enumerate() {
            if want.abs() < 1e-30 {
                continue;
            }
            worst[k] = worst[k].max((got - want).abs() / ulp32(*want));
        }
    }
    let names = ["sin", "cos", "sqrt", "atan2", "asin", "acos", "hypot"];
    for (n, w) in names.iter().zip(worst) {
        println!("    f32 {n:>6}: max {w:.3} ulp");
        assert!(w <= 2.0, "f32 {n}: {w} ulp");
    }
}

#[test]
fn f64_kernels_identities() {
    // f64 has no wider reference here: check identities to a few ε instead.
    let mut x = -1000.0f64;
    while x < 1000.0 {
        let (s, c) = Real::sin_cos(x);
        assert!((s * s + c * c - 1.0).abs() <= 4.0 * f64::EPSILON);
        assert!(
            (Real::atan2(s, c) - attitude::so3::wrap_angle(x)).abs()
                <= 4.0 * f64::EPSILON * x.abs().max(1.0)
        );
        let a = x / 1000.0;
        assert!((Real::sin(Real::asin(a)) - a).abs() <= 2.0 * f64::EPSILON);
        assert!((Real::cos(Real::acos(a)) - a).abs() <= 2.0 * f64::EPSILON);
        let r = Real::sqrt(x.abs());
        assert!((r * r - x.abs()).abs() <= 2.0 * f64::EPSILON * x.abs());
        x += 0.0137;
    }
}
