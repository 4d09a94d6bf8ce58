//! Every fixed-point kernel and operator on arbitrary raw bit patterns, in every format, against
//! the exact / LSB oracles of `tests/scalar/oracles.rs` (the same checks as `tests/scalar/properties.rs`):
//! exact rounding and saturation for `+ − * / neg abs sqrt hypot hypot3 from_f64 dot3_add`,
//! 2 LSB (32-bit) / 16 LSB (64-bit) against f64 for `sin cos atan2 asin acos`; no panic with
//! overflow checks on.
#![no_main]

#[path = "../../tests/scalar/oracles.rs"]
mod oracles;

use attitude::scalar::{I16F16, I16F48, I32F32, I4F28, I8F24};
use libfuzzer_sys::fuzz_target;
use oracles::check_all;

fuzz_target!(|input: (u8, i64, i64, i64, u64)| {
    let (sel, a, b, c, f) = input;
    // a small shift spreads magnitudes towards zero, as in the proptest strategy
    let k = (sel >> 3) as u32 % 64;
    let (a, b, c) = (a >> k, b >> (k / 2), c);
    let f = f64::from_bits(f);
    let r = match sel % 5 {
        0 => check_all::<I8F24>(a, b, c, f),
        1 => check_all::<I16F16>(a, b, c, f),
        2 => check_all::<I4F28>(a, b, c, f),
        3 => check_all::<I16F48>(a, b, c, f),
        _ => check_all::<I32F32>(a, b, c, f),
    };
    if let Err(e) = r {
        panic!("{e}");
    }
});
