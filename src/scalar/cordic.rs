//! Integer kernels behind the fixed-point [`Real`](super::Real) implementations.
//!
//! All kernels take and return raw two's-complement values with `frac` fractional bits, carried in
//! `i128`/`u128` so one implementation serves 32- and 64-bit formats. Internally:
//!
//! * **range reduction** `x = k·π/2 + r` in Q62 with a Cody–Waite pair for π/2 (192 bits of π/2
//!   in all), exact for every `|x| < 2^63` LSB;
//! * **CORDIC** in Q62 (`i64`), rotation mode for `sin`/`cos`, vectoring mode for `atan2`, with
//!   `frac + 6` iterations (at most 62), so the residual angle `≤ 2^-(frac+5)` is far below one
//!   LSB of the output;
//! * **square roots** with the integer `isqrt` of `core`, rounded to nearest.
//!
//! Every kernel is a fixed number of loop iterations: nothing can loop forever.

#[path = "cordic_tables.rs"]
mod tables;
pub(crate) use tables::*;

/// Shifts a Q62 value to `frac` fractional bits, rounding to nearest (ties up).
#[inline]
pub(crate) const fn q62_to_frac(v: i128, frac: u32) -> i128 {
    if frac >= 62 {
        v << (frac - 62)
    } else {
        let sh = 62 - frac;
        (v + (1i128 << (sh - 1))) >> sh
    }
}

/// Shifts a value with `frac` fractional bits to Q62 (rounding when `frac > 62`).
#[inline]
const fn frac_to_q62(v: i128, frac: u32) -> i128 {
    if frac <= 62 {
        v << (62 - frac)
    } else {
        let sh = frac - 62;
        (v + (1i128 << (sh - 1))) >> sh
    }
}

/// Number of CORDIC iterations for an output with `frac` fractional bits.
#[inline]
const fn iterations(frac: u32) -> usize {
    let n = frac as usize + 6;
    if n > 62 {
        62
    } else {
        n
    }
}

/// `round(sqrt(n))` for `n < 2^64`.
#[inline]
pub(crate) fn sqrt_round_u64(n: u64) -> u64 {
    let r = super::wide::isqrt_u64(n);
    // (r + 1/2)² = r² + r + 1/4: round up when n − r² > r. r < 2^32, so r² is a 32×32→64
    // product (four 16-bit multiplies on ARMv6-M instead of a call to __aeabi_lmul).
    if n - super::wide::umul32(r as u32, r as u32) > r {
        r + 1
    } else {
        r
    }
}

/// `round(sqrt(n))` for `n < 2^128`.
#[inline]
pub(crate) fn sqrt_round_u128(n: u128) -> u128 {
    let r = n.isqrt();
    if n - r * r > r {
        r + 1
    } else {
        r
    }
}

/// `(sin x, cos x)` for `x = x_bits / 2^frac` (`|x_bits| < 2^63`), results with `frac` fractional
/// bits, unsaturated (the caller saturates to its format).
pub(crate) fn sin_cos(x_bits: i128, frac: u32) -> (i128, i128) {
    let x = frac_to_q62(x_bits, frac);
    // k = round(x / (π/2)); |x| < 2^125, so the quotient fits easily.
    let half = FRAC_PI_2_Q62 / 2;
    let k = if x >= 0 {
        (x + half) / FRAC_PI_2_Q62
    } else {
        (x - half) / FRAC_PI_2_Q62
    };
    // r = x − k·π/2 with π/2 = HI + LO·2^-64 (Q62).
    let r = x - k * FRAC_PI_2_Q62_HI - ((k * FRAC_PI_2_Q62_LO) >> 64);
    let (s, c) = cordic_rotate(r as i64, iterations(frac));
    let (s, c) = (s as i128, c as i128);
    let (s, c) = match k.rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    (q62_to_frac(s, frac), q62_to_frac(c, frac))
}

/// CORDIC rotation mode: `(sin z, cos z)` in Q62 for `|z| ≤ 1.74` rad in Q62.
fn cordic_rotate(mut z: i64, n: usize) -> (i64, i64) {
    let mut x: i64 = CORDIC_INV_GAIN_Q62;
    let mut y: i64 = 0;
    let mut i = 0;
    while i < n {
        let (dx, dy) = (y >> i, x >> i);
        if z >= 0 {
            x -= dx;
            y += dy;
            z -= ATAN_Q62[i];
        } else {
            x += dx;
            y -= dy;
            z += ATAN_Q62[i];
        }
        i += 1;
    }
    // First-order correction with the residual angle: sin(a+z) ≈ sin a + z cos a.
    let zc = ((z as i128 * x as i128) >> 62) as i64;
    let zs = ((z as i128 * y as i128) >> 62) as i64;
    (y + zc, x - zs)
}

/// `atan2(y, x)` for two values in the same (arbitrary) scale; result with `frac` fractional bits
/// in (−π, π]. `atan2(0, 0) = 0`.
pub(crate) fn atan2(y: i128, x: i128, frac: u32) -> i128 {
    let m = y.unsigned_abs().max(x.unsigned_abs());
    if m == 0 {
        return 0;
    }
    // Normalise so that max(|x|, |y|) ∈ [2^60, 2^61): the vectoring gain (1.65·√2) stays < 2^63.
    let lz = m.leading_zeros() as i32; // m < 2^(128 - lz)
    let shift = (128 - lz) - 61; // bits above 2^61
    let (mut yy, mut xx) = if shift > 0 {
        (y >> shift, x >> shift)
    } else {
        (y << -shift, x << -shift)
    };
    // Pre-rotate into the right half plane by ±π/2.
    let mut z0: i128 = 0;
    if xx < 0 {
        if yy >= 0 {
            (xx, yy) = (yy, -xx);
            z0 = FRAC_PI_2_Q62;
        } else {
            (xx, yy) = (-yy, xx);
            z0 = -FRAC_PI_2_Q62;
        }
    }
    let (mut x, mut y) = (xx as i64, yy as i64);
    let mut z: i64 = 0;
    let n = iterations(frac);
    let mut i = 0;
    while i < n {
        let (dx, dy) = (y >> i, x >> i);
        if y > 0 {
            x += dx;
            y -= dy;
            z += ATAN_Q62[i];
        } else if y < 0 {
            x -= dx;
            y += dy;
            z -= ATAN_Q62[i];
        } else {
            break;
        }
        i += 1;
    }
    // Residual: atan(y/x) ≈ y/x for the tiny angle left.
    let resid = if x > 0 {
        ((y as i128) << 62) / x as i128
    } else {
        0
    };
    // Rounding can step just past ±π: clamp to [−π, π] (−π only for y < 0).
    let angle = (z0 + z as i128 + resid).clamp(-PI_Q62, PI_Q62);
    q62_to_frac(angle, frac)
}

/// `sqrt(1 − x²)` and `x`, both scaled to `62 − frac + frac = 62` … i.e. a pair `(x', c')` with a
/// common scale, as inputs for `atan2`, for `x = x_bits/2^frac` clamped to [−1, 1].
fn unit_pair(x_bits: i128, frac: u32) -> (i128, i128) {
    let one: i128 = 1i128 << frac;
    let x = x_bits.clamp(-one, one);
    let ax = x.unsigned_abs();
    // (1 − x)(1 + x) exactly, with 2·frac fractional bits; then 2S more bits so the root carries
    // frac + S fractional bits.
    let n = ((one as u128) - ax) * ((one as u128) + ax);
    let s = 62u32.saturating_sub(frac);
    let c = sqrt_round_u128(n << (2 * s)) as i128;
    (x << s, c)
}

/// `asin(x)` with `frac` fractional bits, the argument clamped to [−1, 1].
pub(crate) fn asin(x_bits: i128, frac: u32) -> i128 {
    let (x, c) = unit_pair(x_bits, frac);
    atan2(x, c, frac)
}

/// `acos(x)` with `frac` fractional bits, the argument clamped to [−1, 1].
pub(crate) fn acos(x_bits: i128, frac: u32) -> i128 {
    let (x, c) = unit_pair(x_bits, frac);
    atan2(c, x, frac)
}
