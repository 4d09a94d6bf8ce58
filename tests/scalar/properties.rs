//! Property tests over **raw bit patterns** for every fixed-point kernel and arithmetic operator
//! (issues #2 and #5): `+ − * / neg abs sqrt sin_cos atan2 asin acos hypot hypot3 from_f64
//! dot3_add` for
//! I8F24, I16F16, I4F28 (`Fx32`) and I16F48, I32F32 (`Fx64`).
//!
//! The test profile has overflow checks on (`[profile.test]` in Cargo.toml), so "no panic" is
//! checked by every case. The oracles live in `tests/scalar/oracles.rs` (shared with the fuzz
//! target `fixed_kernels`):
//! * arithmetic, `sqrt`, `hypot`, `hypot3`, `from_f64`, `dot3_add` (to ½ LSB + 9·2^-2F, its
//!   documented single rounding): the exact result in `i128`, rounded to
//!   nearest and saturated, must be returned bit for bit (½ LSB), and `is_valid()` is false
//!   exactly on the rails;
//! * `sin cos atan2 asin acos`: within 2 LSB (32-bit formats) / 16 LSB (64-bit formats) of `f64`
//!   evaluated at the exact input.
//!
//! Patterns: `any::<i64>() >> k` for a random `k` (so magnitudes are spread log-uniformly over the
//! whole range, dense near zero) mixed with the edge values 0, ±1, rails and rails ± 1; the `f64`
//! for `from_f64` is any bit pattern (NaN, ±∞, subnormals) or a value near the format's range.
//! `PROPTEST_CASES` overrides the number of cases (default 16 384 per format here).

use crate::oracles::{check_all, Raw};
use attitude::scalar::{I16F16, I16F48, I32F32, I4F28, I8F24};
use proptest::prelude::*;

/// A raw pattern: log-spread magnitudes or an edge value (wrapped to the format by `Raw::wrap`).
fn raw() -> impl Strategy<Value = i64> {
    prop_oneof![
        6 => (any::<i64>(), 0u32..64).prop_map(|(b, k)| b >> k),
        1 => prop::sample::select(vec![
            0i64,
            1,
            -1,
            2,
            -2,
            i32::MAX as i64,
            i32::MIN as i64,
            i32::MAX as i64 - 1,
            i32::MIN as i64 + 1,
            i64::MAX,
            i64::MIN,
            i64::MAX - 1,
            i64::MIN + 1,
            1 << 24,
            -(1 << 24),
            1 << 16,
            1 << 28,
            1 << 48,
            1 << 32,
        ]),
    ]
}

/// Any `f64` bit pattern, or a value within a few times a format's range (where rounding and
/// saturation decide).
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        (-70_000.0f64..70_000.0),
        (-3e9f64..3e9),
        (-2.0f64..2.0),
        prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            0.5,
            -0.5,
            0.49999999999999994,
            f64::MIN_POSITIVE,
            128.0,
            -128.0,
            32768.0,
            -32768.0,
            8.0,
            -8.0,
            2147483648.0,
            // exactly representable in I16F48 and f64, needs the ulp-exact rounding path
            16.0 + 2f64.powi(-48),
            // (½ − 2^-54)·2^-F: `scaled + 0.5` rounds up to 1 LSB in f64
            0.49999999999999994 * 2f64.powi(-24),
            0.49999999999999994 * 2f64.powi(-48),
        ]),
    ]
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(16_384)
}

fn run<T: Raw>(a: i64, b: i64, c: i64, f: f64) -> Result<(), TestCaseError> {
    check_all::<T>(a, b, c, f).map_err(TestCaseError::fail)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn i8f24_raw_bits(a in raw(), b in raw(), c in raw(), f in any_f64()) {
        run::<I8F24>(a, b, c, f)?;
    }
    #[test]
    fn i16f16_raw_bits(a in raw(), b in raw(), c in raw(), f in any_f64()) {
        run::<I16F16>(a, b, c, f)?;
    }
    #[test]
    fn i4f28_raw_bits(a in raw(), b in raw(), c in raw(), f in any_f64()) {
        run::<I4F28>(a, b, c, f)?;
    }
    #[test]
    fn i16f48_raw_bits(a in raw(), b in raw(), c in raw(), f in any_f64()) {
        run::<I16F48>(a, b, c, f)?;
    }
    #[test]
    fn i32f32_raw_bits(a in raw(), b in raw(), c in raw(), f in any_f64()) {
        run::<I32F32>(a, b, c, f)?;
    }
}

/// The edge patterns against each other, exhaustively (the random draw may miss a pair).
#[test]
fn edge_pairs_all_formats() {
    let edges: Vec<i64> = vec![
        0,
        1,
        -1,
        i32::MAX as i64,
        i32::MIN as i64,
        i64::MAX,
        i64::MIN,
        1 << 24,
        -(1 << 24),
        1 << 16,
        1 << 28,
        1 << 32,
        1 << 48,
        3,
        -7,
    ];
    let fs = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.49999999999999994,
        16.0 + 2f64.powi(-48),
        0.49999999999999994 * 2f64.powi(-24),
        -0.49999999999999994 * 2f64.powi(-16),
        0.49999999999999994 * 2f64.powi(-48),
        -1e300,
        1e-300,
    ];
    for &a in &edges {
        for &b in &edges {
            for (i, &f) in fs.iter().enumerate() {
                let c = edges[(i * 5) % edges.len()];
                let all = [
                    check_all::<I8F24>(a, b, c, f),
                    check_all::<I16F16>(a, b, c, f),
                    check_all::<I4F28>(a, b, c, f),
                    check_all::<I16F48>(a, b, c, f),
                    check_all::<I32F32>(a, b, c, f),
                ];
                for r in all {
                    if let Err(e) = r {
                        panic!("{e}");
                    }
                }
            }
        }
    }
}
