//! Integer kernels of the 32-bit fixed-point arithmetic ([`Fx32`](super::Fx32)).
//!
//! [`Fx32`](super::Fx32)'s product is `sat((a·b + 2^(F−1)) >> F)`, its quotient
//! `sat(round(a·2^F / b))`, both on a 64-bit intermediate, and its square roots need `⌊√n⌋` of
//! a `u64`. On x86-64 and the like (a 32×32→64 multiply and a fast 64-bit division) the best code
//! is the plain formulas: [`mul_round_shift_i64`], [`div_round_i64`], `u64::isqrt`.
//! On ARM microcontrollers they are not:
//!
//! * ARMv6-M (Cortex-M0/M0+/M1, `thumbv6m-none-eabi`) has no long multiply (`MULS` keeps the low
//!   32 bits), no divide and no `CLZ`: an `i64` product calls `__aeabi_lmul` (64×64), a quotient
//!   `__aeabi_uldivmod` (64/64), `isqrt` divides. There the product is
//!   [`mul_round_shift_by_halves`] (four 16×16→32 `MULS`, rounding and saturation on words).
//! * ARMv7-M (M3, M4) has `SMULL` but no 64-bit divide; the `i64` saturation compiles to two
//!   64-bit compares. There the product is [`mul_round_shift_clamp`] (`SMLAL` and `SSAT`).
//! * On both, the quotient is [`div_round_by_reciprocal`] (a 64/32 division by a Newton
//!   reciprocal, for only the 31 quotient bits that can survive saturation) and the square root
//!   [`isqrt_u64_newton`] (Newton reciprocal square root, exact correction): multiplies only.
//!
//! Every variant returns the same bits as the plain formula for every input and every `F` in
//! `0..=32` (integer arithmetic, no approximation); `tests/scalar/wide.rs` checks that on random and
//! structured raw bit patterns (and the reciprocal on all 2³¹ normalised divisors, an ignored
//! test). The choice is `cfg`-based: `target_arch = "arm"` for ARM, and "no long multiply" is
//! `all(target_arch = "arm", not(target_has_atomic = "32"))`: on stable Rust the ARM
//! architecture-version features cannot be tested, and the ARM targets without 32-bit atomics
//! are the Thumb-1 ones (ARMv6-M, ARMv4T/v5TE), plus ARMv4T/v5TE in ARM mode, which have `SMULL`
//! and merely run the portable code (same results). ARMv8-M Baseline (`thumbv8m.base`, no
//! `SMULL` either) has atomics and gets the ARMv7-M choice (same results, not measured).
//!
//! # Example
//! ```
//! use attitude::scalar::wide;
//! // 1.5 · (−2.25) in Q8.24, by four 16-bit multiplies:
//! let (a, b) = (3 << 23, -9 << 22);
//! assert_eq!(wide::mul_round_shift_by_halves(a, b, 24), -27 << 21);
//! assert_eq!(wide::mul_round_shift_by_halves(a, b, 24), wide::mul_round_shift_i64(a, b, 24));
//! assert_eq!(wide::smul32_by_halves(-7, i32::MIN), -7 * (i32::MIN as i64));
//! ```

/// Does this target lack a 32×32→64 multiply (see the module docs)?
const NO_LONG_MUL: bool = cfg!(all(target_arch = "arm", not(target_has_atomic = "32")));

/// Unsigned 32×32→64 product as `(low word, high word)`, from four 16×16→32 multiplies.
///
/// With `a = a₁·2¹⁶ + a₀`, `b = b₁·2¹⁶ + b₀`:
/// `a·b = a₁b₁·2³² + (a₁b₀ + a₀b₁)·2¹⁶ + a₀b₀`; the middle terms are added one at a time with the
/// carries of the lower half, so no partial sum exceeds `2³² − 1`.
#[inline(always)]
pub const fn umul32_by_halves(a: u32, b: u32) -> (u32, u32) {
    let (a0, a1) = (a & 0xFFFF, a >> 16);
    let (b0, b1) = (b & 0xFFFF, b >> 16);
    let p00 = a0 * b0;
    // ≤ (2¹⁶−1)² + 2¹⁶−1 < 2³²
    let t = a1 * b0 + (p00 >> 16);
    let u = a0 * b1 + (t & 0xFFFF);
    let hi = a1 * b1 + (t >> 16) + (u >> 16);
    let lo = (u << 16) | (p00 & 0xFFFF);
    (lo, hi)
}

/// The three parts `(a₁b₁ + ⌊t/2¹⁶⌋, u, a₀b₀ mod 2¹⁶)` of a signed product, see
/// [`smul32_words_by_halves`]; `u` is not yet split, so that a caller can add a rounding constant
/// to it before its carry into the high word.
#[inline(always)]
const fn smul32_parts(a: i32, b: i32) -> (i32, i32, u32) {
    let (a0, a1) = ((a & 0xFFFF) as u32, a >> 16);
    let (b0, b1) = ((b & 0xFFFF) as u32, b >> 16);
    let p00 = a0 * b0;
    let t = a1 * b0 as i32 + (p00 >> 16) as i32;
    let u = a0 as i32 * b1 + (t & 0xFFFF);
    (a1 * b1 + (t >> 16), u, p00 & 0xFFFF)
}

/// Signed 32×32→64 product as `(low word, high word)`, from four 16×16→32 multiplies.
///
/// With `a = a₁·2¹⁶ + a₀`, `b = b₁·2¹⁶ + b₀` (`a₁ = a >> 16` and `b₁` signed, `a₀ = a & 0xFFFF` and
/// `b₀` unsigned): `t = a₁b₀ + ⌊a₀b₀/2¹⁶⌋` and `u = a₀b₁ + (t mod 2¹⁶)` are both in
/// `[−2³¹ + 2¹⁶, 2³¹ − 2¹⁵]` (no `i32` overflow, no sign correction), and
/// `a·b = (a₁b₁ + ⌊t/2¹⁶⌋)·2³² + u·2¹⁶ + (a₀b₀ mod 2¹⁶)`, so
/// `hi = a₁b₁ + ⌊t/2¹⁶⌋ + ⌊u/2¹⁶⌋` and `lo = (u mod 2¹⁶)·2¹⁶ + (a₀b₀ mod 2¹⁶)`.
#[inline(always)]
pub const fn smul32_words_by_halves(a: i32, b: i32) -> (u32, u32) {
    let (h, u, l) = smul32_parts(a, b);
    let hi = h + (u >> 16);
    let lo = ((u as u32) << 16) | l;
    (lo, hi as u32)
}

/// Signed 32×32→64 product `a·b` from four 16×16→32 multiplies (see
/// [`smul32_words_by_halves`]).
#[inline(always)]
pub const fn smul32_by_halves(a: i32, b: i32) -> i64 {
    let (lo, hi) = smul32_words_by_halves(a, b);
    (((hi as u64) << 32) | lo as u64) as i64
}

/// Signed 32×32→64 product `a·b`: `a as i64 * b as i64`, or [`smul32_by_halves`] on targets
/// without a long multiply. Same value on every target.
#[inline(always)]
pub const fn smul32(a: i32, b: i32) -> i64 {
    if NO_LONG_MUL {
        smul32_by_halves(a, b)
    } else {
        a as i64 * b as i64
    }
}

/// Unsigned 32×32→64 product `a·b`: `a as u64 * b as u64`, or [`umul32_by_halves`] on targets
/// without a long multiply. Same value on every target.
#[inline(always)]
pub const fn umul32(a: u32, b: u32) -> u64 {
    if NO_LONG_MUL {
        let (lo, hi) = umul32_by_halves(a, b);
        ((hi as u64) << 32) | lo as u64
    } else {
        a as u64 * b as u64
    }
}

/// Saturates an `i64` to `i32`.
#[inline(always)]
const fn sat_i64(v: i64) -> i32 {
    if v > i32::MAX as i64 {
        i32::MAX
    } else if v < i32::MIN as i64 {
        i32::MIN
    } else {
        v as i32
    }
}

/// The reference fixed-point product with `f ≤ 32` fractional bits:
/// `sat((a·b + 2^(f−1)) >> f)` on `i64` (round to nearest, ties towards +∞; `f = 0`: `sat(a·b)`).
/// `|a·b| ≤ 2⁶²`, so adding the half cannot overflow.
#[inline(always)]
pub const fn mul_round_shift_i64(a: i32, b: i32, f: u32) -> i32 {
    let p = a as i64 * b as i64;
    if f == 0 {
        return sat_i64(p);
    }
    sat_i64((p + (1 << (f - 1))) >> f)
}

/// [`mul_round_shift_i64`] computed with 32-bit operations only.
///
/// For `17 ≤ f ≤ 31` (I8F24, I4F28): the rounding half `2^(f−1)` is a multiple of 2¹⁶, so it is
/// added to the middle word `u` of the decomposition in [`smul32_words_by_halves`] as `2^(f−17)` (still inside `i32`: `u` is at
/// most `2³¹ − 2¹⁵`), the low 16 bits of the product cannot change `⌊(p + half)/2^f⌋`, and with
/// `h = a₁b₁ + ⌊t/2¹⁶⌋ + ⌊u/2¹⁶⌋` the result is `h·2^(32−f) + ⌊(u mod 2¹⁶)/2^(f−16)⌋`.
/// Otherwise: the full words of [`smul32_words_by_halves`] and the half added with a carry.
/// In both cases the result is in range exactly when `h >> (f − 1)` (arithmetic) is `0` or `−1`,
/// i.e. when bits `f+31 … 63` of `p + half` agree; else it saturates by the sign of `h`.
#[inline(always)]
pub const fn mul_round_shift_by_halves(a: i32, b: i32, f: u32) -> i32 {
    let (hi, lo_bits) = if f >= 17 && f <= 31 {
        let (h, u, _) = smul32_parts(a, b);
        let u = u + (1 << (f - 17));
        let hi = h + (u >> 16);
        (hi, (((u as u32) << 16) >> f))
    } else {
        let (lo, hi) = smul32_words_by_halves(a, b);
        if f == 0 {
            return if hi as i32 == (lo as i32) >> 31 {
                lo as i32
            } else if (hi as i32) < 0 {
                i32::MIN
            } else {
                i32::MAX
            };
        }
        let (lo, carry) = lo.overflowing_add(1 << (f - 1));
        let hi = hi.wrapping_add(carry as u32) as i32;
        if f >= 32 {
            // |a·b + 2³¹| ≤ 2⁶² + 2³¹: the high word is the result and always in range.
            return hi;
        }
        (hi, lo >> f)
    };
    let top = hi >> (f - 1);
    if (top.wrapping_add(1) as u32) <= 1 {
        (((hi as u32) << (32 - f)) | lo_bits) as i32
    } else if top < 0 {
        i32::MIN
    } else {
        i32::MAX
    }
}

/// [`mul_round_shift_i64`] for targets with a 32×32→64 multiply, shaped for ARM: `p + half` in
/// one multiply-accumulate (`SMLAL`), then for `1 ≤ f ≤ 31` the high word `h` clamped to the `f`
/// signed bits it may use (`SSAT`): if the clamp changes nothing the result is
/// `(h << (32 − f)) | (lo >> f)`, else the clamped `h` is the rail's top bits
/// (`−2^(f−1) << (32−f) = MIN`, `(2^(f−1) − 1) << (32−f) | (2^(32−f) − 1) = MAX`).
/// `f = 0` and `f = 32` use the plain formula.
#[inline(always)]
pub const fn mul_round_shift_clamp(a: i32, b: i32, f: u32) -> i32 {
    if f == 0 || f >= 32 {
        return mul_round_shift_i64(a, b, f);
    }
    // |a·b| ≤ 2^62: adding the half cannot overflow.
    let p = a as i64 * b as i64 + (1 << (f - 1));
    let (hi, lo) = ((p >> 32) as i32, p as u32);
    let lim = 1i32 << (f - 1);
    let c = if hi < -lim {
        -lim
    } else if hi > lim - 1 {
        lim - 1
    } else {
        hi
    };
    if c == hi {
        (((hi as u32) << (32 - f)) | (lo >> f)) as i32
    } else {
        let fill = if hi < 0 { 0 } else { (1u32 << (32 - f)) - 1 };
        (((c as u32) << (32 - f)) | fill) as i32
    }
}

/// The fixed-point product of [`Fx32`](super::Fx32): [`mul_round_shift_by_halves`] on targets
/// without a long multiply, [`mul_round_shift_clamp`] on the other ARM targets (M3, M4),
/// [`mul_round_shift_i64`] elsewhere. Same bits everywhere.
#[inline(always)]
pub const fn mul_round_shift(a: i32, b: i32, f: u32) -> i32 {
    if NO_LONG_MUL {
        mul_round_shift_by_halves(a, b, f)
    } else if cfg!(target_arch = "arm") {
        mul_round_shift_clamp(a, b, f)
    } else {
        mul_round_shift_i64(a, b, f)
    }
}

/// The reference fixed-point quotient with `f ≤ 32` fractional bits: `round(a·2^f / b)` (ties away
/// from zero) on the magnitudes in `u64` (`|a|·2^f < 2⁶³`), saturated; `a/0` is the rail of the
/// sign of `a`, `0/0 = 0`.
#[inline(always)]
pub const fn div_round_i64(a: i32, b: i32, f: u32) -> i32 {
    if b == 0 {
        return if a > 0 {
            i32::MAX
        } else if a < 0 {
            i32::MIN
        } else {
            0
        };
    }
    let num = (a.unsigned_abs() as u64) << f;
    let den = b.unsigned_abs() as u64;
    let mut q = num / den;
    let r = num % den;
    if r >= den - r {
        q += 1;
    }
    let neg = (a < 0) != (b < 0);
    if q > i32::MAX as u64 + 1 {
        return if neg { i32::MIN } else { i32::MAX };
    }
    let q = q as i64;
    sat_i64(if neg { -q } else { q })
}

/// `x.leading_zeros()`: the native count, or [`leading_zeros_u32_search`] on targets without a
/// long multiply (ARMv6-M has no `CLZ` either). Same value on every target.
#[inline(always)]
pub const fn leading_zeros_u32(x: u32) -> u32 {
    if NO_LONG_MUL {
        leading_zeros_u32_search(x)
    } else {
        x.leading_zeros()
    }
}

/// `x.leading_zeros()` by a five-step binary search: about 20 instructions on ARMv6-M, where
/// `leading_zeros` calls `__clzsi2` (about twice that).
#[inline(always)]
pub const fn leading_zeros_u32_search(x: u32) -> u32 {
    if x == 0 {
        return 32;
    }
    let (mut x, mut n) = (x, 0);
    if x >> 16 == 0 {
        n += 16;
        x <<= 16;
    }
    if x >> 24 == 0 {
        n += 8;
        x <<= 8;
    }
    if x >> 28 == 0 {
        n += 4;
        x <<= 4;
    }
    if x >> 30 == 0 {
        n += 2;
        x <<= 2;
    }
    if x >> 31 == 0 {
        n += 1;
    }
    n
}

/// `x.leading_zeros()` for `u64` from [`leading_zeros_u32`] of its words. Same value.
#[inline(always)]
pub const fn leading_zeros_u64(x: u64) -> u32 {
    let hi = (x >> 32) as u32;
    if hi != 0 {
        leading_zeros_u32(hi)
    } else {
        32 + leading_zeros_u32(x as u32)
    }
}

/// `RECIP_SEED[i] ≈ 2¹⁶·(1/z − 1)` at the midpoint `z = (256 + i + ½)/512` of the `i`-th of 256
/// intervals of `[½, 1)`: the start of the Newton iteration of [`reciprocal_u32`], within
/// `2⁻⁸` of `1/z − 1` on the whole interval.
const RECIP_SEED: [u16; 256] = {
    let mut t = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        // round(2^26 / (513 + 2i)) − 2^16 = round(2^16 · (512 / (256 + i + ½) − 1))
        let den = 513 + 2 * i as u32;
        t[i] = ((((1u32 << 26) + den / 2) / den) - (1 << 16)) as u16;
        i += 1;
    }
    t
};

/// One Newton step `y ← y·(2 − z·y)` for `y = 1 + w/2³²` and `z = d/2³²`, on integers: with
/// `E = 2⁶⁴ − d·(2³² + w)` (exact modulo 2⁶⁴ and small, so exact as `i64`),
/// `w ← w + ⌊E/2³²⌋ + w·⌊E/2³²⌋/2³²`, clamped to `[0, 2³² − 1]`. `|E| < 2⁶³` needs the error
/// of `w` below 2³¹ units, which the seed guarantees.
///
/// `COARSE` (the first step, `|⌊E/2³²⌋| ≤ 2²⁴·(1 + 2⁻⁷)` after the seed) forms the last product
/// from `⌊w/2¹⁸⌋·⌊E/2⁴⁰⌋` (below 2³¹ in magnitude: one 32-bit multiply), off by at most ~2¹⁰
/// units: far below the ~2¹⁶ units the step leaves anyway. The second step uses the exact
/// product.
#[inline(always)]
const fn newton_recip_step<const COARSE: bool>(d: u32, w: u32) -> u32 {
    let dw = umul32(d, w);
    let e = (((1u64 << 32) - d as u64) << 32).wrapping_sub(dw) as i64;
    let eh = (e >> 32) as i32;
    let corr = if COARSE {
        (((w >> 18) as i32).wrapping_mul(eh >> 8) >> 6) as i64
    } else {
        // w·eh/2^32 with w < 2^32 unsigned: (w/2)·eh/2^31.
        smul32((w >> 1) as i32, eh) >> 31
    };
    let w = w as i64 + eh as i64 + corr;
    if w < 0 {
        0
    } else if w > u32::MAX as i64 {
        u32::MAX
    } else {
        w as u32
    }
}

/// The Möller–Granlund reciprocal `v = ⌊(2⁶⁴ − 1)/d⌋ − 2³²` of a normalised divisor
/// `d ∈ [2³¹, 2³²)`, exactly.
///
/// A 256-entry seed (error ≤ 2⁻⁸), two Newton steps (error ≤ 2⁻¹⁶, then a few units of 2⁻³²),
/// then an exact correction: with `E = 2⁶⁴ − 1 − d·(2³² + v)`, `v` is right exactly when
/// `0 ≤ E < d`, and each unit of `v` moves `E` by `d`. Only 32×32→64 products (four 16-bit
/// multiplies each on ARMv6-M) and additions; no division.
///
/// ```
/// use attitude::scalar::wide::reciprocal_u32;
/// for d in [1u32 << 31, 0x8000_0001, 0xC000_0000, u32::MAX] {
///     let v = ((u64::MAX / d as u64) - (1 << 32)) as u32;
///     assert_eq!(reciprocal_u32(d), v);
/// }
/// ```
///
/// `d < 2³¹` is outside the contract (returns `u32::MAX`).
pub const fn reciprocal_u32(d: u32) -> u32 {
    if d < 1 << 31 {
        return u32::MAX;
    }
    let seed = RECIP_SEED[((d >> 23) & 0xFF) as usize] as u32;
    let w = newton_recip_step::<true>(d, seed << 16);
    let mut v = newton_recip_step::<false>(d, w);
    // E = 2^64 − 1 − d·2^32 − d·v, exact as i64 for |v − v_true| < 2^31.
    let mut e = (((1u64 << 32) - d as u64) << 32)
        .wrapping_sub(1)
        .wrapping_sub(umul32(d, v)) as i64;
    while e < 0 {
        v -= 1;
        e += d as i64;
    }
    while e >= d as i64 {
        v += 1;
        e -= d as i64;
    }
    v
}

/// `(⌊(u₁·2³² + u₀)/d⌋, remainder)` for a normalised `d ∈ [2³¹, 2³²)` with `u₁ < d`, given
/// `v = reciprocal_u32(d)`: Möller & Granlund, "Improved division by invariant integers" (IEEE
/// Trans. Computers 60(2), 2011), Algorithm 4 (one 32×32→64 product, one low product, two
/// adjustments).
#[inline(always)]
const fn div_2by1_preinv(u1: u32, u0: u32, d: u32, v: u32) -> (u32, u32) {
    let q = umul32(v, u1).wrapping_add(((u1 as u64) << 32) | u0 as u64);
    let (mut q1, q0) = (((q >> 32) as u32).wrapping_add(1), q as u32);
    let mut r = u0.wrapping_sub(q1.wrapping_mul(d));
    if r > q0 {
        q1 = q1.wrapping_sub(1);
        r = r.wrapping_add(d);
    }
    if r >= d {
        q1 += 1;
        r -= d;
    }
    (q1, r)
}

/// `(⌊n/d⌋, n mod d)` for `0 < d ≤ 2³¹` and `n < d·2³¹`: normalise `d` (and `n`) by its leading
/// zeros, then [`reciprocal_u32`] and a 2/1 division (remainder scaled back).
#[inline(never)]
const fn udiv_q31(n: u64, d: u32) -> (u32, u32) {
    let s = leading_zeros_u32(d);
    let (dn, nn) = (d << s, n << s); // nn < dn·2^31 < 2^63
    let (q, r) = div_2by1_preinv((nn >> 32) as u32, nn as u32, dn, reciprocal_u32(dn));
    (q, r >> s)
}

/// [`div_round_i64`] by a 64/32 division without a divide instruction: a rounded quotient `≥ 2³¹` saturates to the
/// rail of the sign (`2³¹` is `MAX + 1`, and `−2³¹` is the rail `MIN`), so after the test
/// `|a|·2^f ≥ |b|·2³¹` only 31 quotient bits are ever needed, and the 64/32 division is
/// [`reciprocal_u32`] and a Möller–Granlund 2/1 division.
#[inline(always)]
pub const fn div_round_by_reciprocal(a: i32, b: i32, f: u32) -> i32 {
    if b == 0 {
        return if a > 0 {
            i32::MAX
        } else if a < 0 {
            i32::MIN
        } else {
            0
        };
    }
    let neg = (a < 0) != (b < 0);
    let rail = if neg { i32::MIN } else { i32::MAX };
    let num = (a.unsigned_abs() as u64) << f;
    let den = b.unsigned_abs(); // ≤ 2³¹
    if num >= (den as u64) << 31 {
        return rail;
    }
    let (q, r) = udiv_q31(num, den);
    // round half away from zero; q + 1 ≤ 2³¹
    let q = q + (r >= den - r) as u32;
    if q > i32::MAX as u32 {
        return rail;
    }
    if neg {
        -(q as i32)
    } else {
        q as i32
    }
}

/// The fixed-point quotient of [`Fx32`](super::Fx32): [`div_round_i64`], or
/// [`div_round_by_reciprocal`] on targets without a long multiply (which have no divide
/// instruction either). Same bits everywhere.
#[inline(always)]
pub const fn div_round(a: i32, b: i32, f: u32) -> i32 {
    if NO_LONG_MUL || cfg!(target_arch = "arm") {
        div_round_by_reciprocal(a, b, f)
    } else {
        div_round_i64(a, b, f)
    }
}

/// `RSQRT_SEED[i] ≈ 2¹⁵/√z` at the midpoint `z = (64 + i + ½)/256` of the `i`-th of 192 intervals
/// of `[¼, 1)`: the start of [`isqrt_u64_newton`], within `2⁻⁷` of `1/√z` on the interval.
const RSQRT_SEED: [u16; 192] = {
    let mut t = [0u16; 192];
    let mut i = 0;
    while i < 192 {
        // 2·2^15/√z_mid = √(2^41 / (129 + 2i)), then halved with rounding
        let x = (1u64 << 41) / (129 + 2 * i as u64);
        t[i] = x.isqrt().div_ceil(2) as u16;
        i += 1;
    }
    t
};

/// `⌊√n⌋` for any `u64` with 32-bit multiplies only (no division): an exact integer square root.
///
/// `n` is normalised by an even shift to `m = n·4^k ∈ [2⁶², 2⁶⁴)` (`z = m/2⁶⁴ ∈ [¼, 1)`); a
/// 192-entry seed for `1/√z` (error ≤ 2⁻⁷), one Newton step `y ← y(3 − z y²)/2` in 16-bit
/// precision (error ≈ 2⁻¹³), `s = z·y`, two Heron steps `s ← s + (m − s²)·y/2` (errors ≈ 2⁻²⁵,
/// then below a few units), `r = ⌊s/2^k⌋`, and an exact correction until `r² ≤ n < (r + 1)²`.
///
/// ```
/// use attitude::scalar::wide::isqrt_u64_newton;
/// for n in [0u64, 1, 2, 3, 4, 99, 1 << 62, (1 << 62) - 1, u64::MAX] {
///     assert_eq!(isqrt_u64_newton(n), n.isqrt());
/// }
/// ```
pub const fn isqrt_u64_newton(n: u64) -> u64 {
    if n == 0 {
        return 0;
    }
    let k = leading_zeros_u64(n) / 2;
    let m = n << (2 * k);
    let y0 = RSQRT_SEED[((m >> 56) - 64) as usize] as u32; // Q15
    let t = ((m >> 48) as u32).wrapping_mul(y0.wrapping_mul(y0) >> 16); // z·y0², Q30
    let y1 = y0.wrapping_mul((3u32 << 30).wrapping_sub(t) >> 16); // y0(3 − t)/2, Q30
    let mut s = (umul32((m >> 32) as u32, y1) >> 30) as i64; // √z, Q32
    let mut i = 0;
    while i < 2 {
        let sc = if s > u32::MAX as i64 {
            u32::MAX
        } else if s < 0 {
            0
        } else {
            s as u32
        };
        // (m − s²)/2^32: |m − s²| ≈ 2·2^64·(relative error of s), far below 2^63.
        let d = ((m.wrapping_sub(umul32(sc, sc)) as i64) >> 32) as i32;
        // Δs = d·y/2 with y = y1/2^30: d·(y1/2)/2^30.
        s = sc as i64 + (smul32(d, (y1 >> 1) as i32) >> 30);
        i += 1;
    }
    let s = if s > u32::MAX as i64 {
        u32::MAX
    } else if s < 0 {
        0
    } else {
        s as u32
    };
    let mut r = (s >> k) as u64;
    let mut rr = umul32(r as u32, r as u32);
    while rr > n {
        rr -= 2 * r - 1;
        r -= 1;
    }
    while r < u32::MAX as u64 && rr + 2 * r < n {
        // (r + 1)² = rr + 2r + 1 ≤ n
        rr += 2 * r + 1;
        r += 1;
    }
    r
}

/// `⌊√n⌋`: [`u64::isqrt`], or [`isqrt_u64_newton`] on targets without a long multiply (where the
/// former divides). Same value on every target.
#[inline(always)]
pub const fn isqrt_u64(n: u64) -> u64 {
    if NO_LONG_MUL || cfg!(target_arch = "arm") {
        isqrt_u64_newton(n)
    } else {
        n.isqrt()
    }
}
