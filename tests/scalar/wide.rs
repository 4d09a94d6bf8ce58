//! The 32-bit fixed-point kernels of `attitude::scalar::wide` that replace the `i64` product,
//! division and square root on ARMv6-M (and the product on the other ARM targets) return **the same bits** as the `i64`
//! formulas, for every `F` in `0..=32`, on raw bit patterns. Oracles: `a as i64 * b as i64`
//! (products) and the plain `i64`/`u64` formulas `wide::mul_round_shift_i64`,
//! `wide::div_round_i64` (which are what `Fx32` computes on every other target). The comparison
//! is exact (no tolerance): the kernels are integer arithmetic, so any difference is a bug.
//!
//! Inputs:
//! * a structured sweep, all pairs of ~200 edge patterns (0, ±1, ±2^k, ±(2^k ± 1), the 16-bit
//!   half boundaries 0xFFFF/0x10000, alternating bits, rails and rails ± 1) for every `F`;
//! * random patterns `x >> k` (magnitudes log-spread over the whole range), for every `F`;
//! * division cases built at the decision points: quotients next to the saturation threshold
//!   2^31 and remainders next to the rounding tie `r = d − r`.
//!
//! `PROPTEST_CASES` overrides the number of random cases (default 65 536 per property).

use attitude::scalar::wide;
use proptest::prelude::*;

/// Edge bit patterns: powers of two and their neighbours, both signs, half-word boundaries.
fn edges() -> Vec<i32> {
    let mut v = vec![0, 1, -1, i32::MAX, i32::MIN, i32::MAX - 1, i32::MIN + 1];
    for k in 0..31 {
        let p = 1i32 << k;
        for x in [p, p - 1, p + 1] {
            v.push(x);
            v.push(x.wrapping_neg());
        }
    }
    for x in [
        0xFFFF,
        0x1_0000,
        0x1_FFFF,
        0x7FFF_0000,
        0x5555_5555,
        0x2AAA_AAAA,
        0x0F0F_0F0F,
    ] {
        v.push(x);
        v.push(x.wrapping_neg());
        v.push(!x);
    }
    v.sort_unstable();
    v.dedup();
    v
}

/// A raw pattern with a log-spread magnitude, or an edge value.
fn raw() -> impl Strategy<Value = i32> {
    prop_oneof![
        8 => (any::<i32>(), 0u32..32).prop_map(|(x, k)| x >> k),
        1 => prop::sample::select(edges()),
    ]
}

fn check_mul(a: i32, b: i32) {
    assert_eq!(
        wide::smul32_by_halves(a, b),
        a as i64 * b as i64,
        "{a} * {b}"
    );
    let (ua, ub) = (a as u32, b as u32);
    let (lo, hi) = wide::umul32_by_halves(ua, ub);
    assert_eq!(
        ((hi as u64) << 32) | lo as u64,
        ua as u64 * ub as u64,
        "{ua} * {ub} (unsigned)"
    );
    assert_eq!(wide::smul32(a, b), a as i64 * b as i64);
    assert_eq!(wide::umul32(ua, ub), ua as u64 * ub as u64);
    for f in 0..=32 {
        let want = wide::mul_round_shift_i64(a, b, f);
        assert_eq!(
            wide::mul_round_shift_by_halves(a, b, f),
            want,
            "{a} * {b}, F = {f}"
        );
        assert_eq!(
            wide::mul_round_shift_clamp(a, b, f),
            want,
            "{a} * {b}, F = {f} (clamp)"
        );
        assert_eq!(
            wide::mul_round_shift(a, b, f),
            want,
            "{a} * {b}, F = {f} (dispatch)"
        );
    }
}

fn check_div(a: i32, b: i32) {
    for f in 0..=32 {
        let want = wide::div_round_i64(a, b, f);
        assert_eq!(
            wide::div_round_by_reciprocal(a, b, f),
            want,
            "{a} / {b}, F = {f}"
        );
        assert_eq!(
            wide::div_round(a, b, f),
            want,
            "{a} / {b}, F = {f} (dispatch)"
        );
    }
}

#[test]
fn edge_sweep_mul() {
    let e = edges();
    assert!(e.len() > 150, "{}", e.len());
    for &a in &e {
        for &b in &e {
            check_mul(a, b);
        }
    }
}

#[test]
fn edge_sweep_div() {
    let e = edges();
    for &a in &e {
        for &b in &e {
            check_div(a, b);
        }
    }
}

/// The reference formulas themselves against an `i128` evaluation of the definitions (so the
/// kernels are not only equal to each other but to the documented rounding and saturation).
#[test]
fn references_match_i128_definitions() {
    let e = edges();
    let sat = |v: i128| v.clamp(i32::MIN as i128, i32::MAX as i128) as i32;
    for &a in &e {
        for &b in &e {
            for f in 0..=32u32 {
                let p = a as i128 * b as i128;
                let m = if f == 0 {
                    p
                } else {
                    (p + (1i128 << (f - 1))) >> f
                };
                assert_eq!(wide::mul_round_shift_i64(a, b, f), sat(m));
                let d = if b == 0 {
                    a.signum() as i128 * i64::MAX as i128
                } else {
                    // round half away from zero of a·2^f / b
                    let n = (a as i128) << f;
                    let (q, r) = (n / b as i128, n % b as i128);
                    let up = 2 * r.abs() >= (b as i128).abs();
                    q + if up {
                        n.signum() * (b as i128).signum()
                    } else {
                        0
                    }
                };
                assert_eq!(wide::div_round_i64(a, b, f), sat(d), "{a} / {b}, F = {f}");
            }
        }
    }
}

/// `⌊(2⁶⁴ − 1)/d⌋ − 2³²`, the definition of the reciprocal, in `u64`.
fn recip_ref(d: u32) -> u32 {
    (u64::MAX / d as u64 - (1u64 << 32)) as u32
}

/// The reciprocal on a dense sweep of normalised divisors: every 97th value of `[2³¹, 2³²)` (22
/// million, crossing every seed interval at many offsets), each seed interval's first and last
/// divisors, and the ends of the range.
#[test]
fn reciprocal_sweep() {
    let mut d = 1u64 << 31;
    while d < 1 << 32 {
        assert_eq!(
            wide::reciprocal_u32(d as u32),
            recip_ref(d as u32),
            "d = {d:#x}"
        );
        d += 97;
    }
    for i in 0..256u32 {
        let lo = (1u32 << 31) | (i << 23);
        for d in [lo, lo + 1, lo | 0x7F_FFFF, (lo | 0x7F_FFFF) - 1] {
            assert_eq!(wide::reciprocal_u32(d), recip_ref(d), "d = {d:#x}");
        }
    }
}

/// Every normalised divisor (2³¹ values; about a minute in release mode):
/// `cargo test --release --test scalar -- --ignored wide::`.
#[test]
#[ignore]
fn reciprocal_exhaustive() {
    for d in (1u32 << 31)..=u32::MAX {
        assert_eq!(wide::reciprocal_u32(d), recip_ref(d), "d = {d:#x}");
    }
}

/// The integer square root against `u64::isqrt` on edge values: 0, powers of two and their
/// neighbours, perfect squares `q²` and `q² ± 1` for `q` around every power of two, `u64::MAX`.
#[test]
fn isqrt_edges() {
    let mut ns = vec![0u64, 1, 2, 3, u64::MAX, u64::MAX - 1];
    for k in 0..64 {
        let p = 1u64 << k;
        ns.extend([p, p - 1, p + 1]);
    }
    for k in 0..32 {
        for q in [(1u64 << k) - 1, 1 << k, (1 << k) + 1, (3u64 << k) / 2] {
            let sq = q * q;
            ns.extend([sq, sq.wrapping_sub(1), sq + 1, sq + 2 * q, sq + 2 * q + 1]);
        }
    }
    for q in [u32::MAX as u64, u32::MAX as u64 - 1] {
        ns.extend([q * q, q * q - 1, q * q + 1]);
    }
    for n in ns {
        assert_eq!(wide::isqrt_u64_newton(n), n.isqrt(), "n = {n}");
        assert_eq!(wide::isqrt_u64(n), n.isqrt(), "n = {n} (dispatch)");
    }
}

/// The integer square root on a dense sweep of the normalised range `[2⁶², 2⁶⁴)` (4 million
/// points crossing every seed interval at many offsets, each also shifted right by 1 to 40 bits,
/// so both parities of the normalising shift and small inputs are covered).
#[test]
fn isqrt_sweep() {
    let step = (3u64 << 62) / (1 << 22) + 1;
    let mut m = 1u64 << 62;
    let mut j = 0u32;
    while let Some(next) = m.checked_add(step) {
        let n = m >> (j % 41);
        assert_eq!(wide::isqrt_u64_newton(n), n.isqrt(), "n = {n}");
        assert_eq!(wide::isqrt_u64_newton(m), m.isqrt(), "m = {m}");
        m = next;
        j += 1;
    }
}

/// The leading-zero counts on every power of two, its neighbours and random patterns below it.
#[test]
fn leading_zeros_all_magnitudes() {
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    for k in 0..64 {
        for _ in 0..64 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            for v in [
                (1u64 << k) | (x >> (64 - k.max(1))),
                (1u64 << k) - 1,
                1u64 << k,
            ] {
                assert_eq!(wide::leading_zeros_u64(v), v.leading_zeros(), "{v:#x}");
                assert_eq!(
                    wide::leading_zeros_u32_search(v as u32),
                    (v as u32).leading_zeros()
                );
                let w = v as u32;
                assert_eq!(wide::leading_zeros_u32(w), w.leading_zeros(), "{w:#x}");
            }
        }
    }
    assert_eq!(wide::leading_zeros_u32(0), 32);
    assert_eq!(wide::leading_zeros_u64(0), 64);
}

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(65_536);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_mul(a in raw(), b in raw()) {
        check_mul(a, b);
    }

    #[test]
    fn random_reciprocal(d in (1u32 << 31)..=u32::MAX) {
        prop_assert_eq!(wide::reciprocal_u32(d), recip_ref(d));
    }

    #[test]
    fn random_isqrt(x in any::<u64>(), k in 0u32..64, e in -2i64..=2) {
        let n = x >> k;
        prop_assert_eq!(wide::isqrt_u64_newton(n), n.isqrt(), "n = {}", n);
        // next to a perfect square
        let q = (x >> 32) >> (k / 2);
        let n = (q * q).wrapping_add(e as u64);
        prop_assert_eq!(wide::isqrt_u64_newton(n), n.isqrt(), "n = {}", n);
    }

    #[test]
    fn random_div(a in raw(), b in raw()) {
        check_div(a, b);
    }

    /// `a` chosen so that `|a|·2^f / |b|` lands within a few units of the saturation threshold
    /// 2^31 (where a quotient of `2^31 − 1` rounds up to the rail or not).
    #[test]
    fn div_near_saturation(
        d in 1u32..=1 << 31,
        f in 0u32..=32,
        q_off in -3i128..=3,
        e in -2i128..=2,
        sa in any::<bool>(),
        sb in any::<bool>(),
    ) {
        let n = ((1i128 << 31) + q_off) * d as i128;
        let a_mag = ((n >> f) + e).clamp(0, 1i128 << 31);
        let a = if sa { -a_mag } else { a_mag }.clamp(i32::MIN as i128, i32::MAX as i128) as i32;
        let b = if sb { -(d as i64) } else { d as i64 }.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
        let want = wide::div_round_i64(a, b, f);
        prop_assert_eq!(wide::div_round_by_reciprocal(a, b, f), want, "{} / {}, F = {}", a, b, f);
    }

    /// Exact rounding ties and their neighbours: `a = c·(2q + 1) + e`, `b = c·2^(f+1)`, so that
    /// `a·2^f / b = q + 1/2` for `e = 0`.
    #[test]
    fn div_rounding_ties(
        c_bits in any::<u32>(),
        q_bits in any::<u32>(),
        f in 0u32..=30,
        e in -1i64..=1,
        sa in any::<bool>(),
        sb in any::<bool>(),
    ) {
        // c ≤ 2^(30−f) so that b ≤ 2^31; q ≤ (2^31 − 1 − c) / (2c) so that a ≤ 2^31.
        let c = ((c_bits >> (c_bits % 32)) as i64 % (1i64 << (30 - f))).max(1);
        let b_mag = c << (f + 1);
        let q_max = ((1i64 << 31) - 1 - c) / (2 * c);
        let q = (q_bits >> (q_bits % 32)) as i64 % (q_max + 1);
        let a_mag = c * (2 * q + 1) + e;
        let a = if sa { -a_mag } else { a_mag }.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
        let b = if sb { -b_mag } else { b_mag }.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
        let want = wide::div_round_i64(a, b, f);
        prop_assert_eq!(wide::div_round_by_reciprocal(a, b, f), want, "{} / {}, F = {}", a, b, f);
    }
}
