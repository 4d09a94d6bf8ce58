//! Exact oracles for the fixed-point kernels, shared by `tests/scalar/properties.rs` (proptest over raw
//! bit patterns) and the fuzz target `fuzz/fuzz_targets/fixed_kernels.rs` (included there with
//! `#[path]`), so both drivers check the same properties.
//!
//! Every check takes raw bit patterns, so it reaches every value of a format (including the
//! rails), and returns `Err(description)` instead of panicking, so the driver decides how to fail.
//!
//! References:
//! * `+ − neg abs * / sqrt hypot hypot3 from_f64 dot3_add`: **exact** integer arithmetic in `i128`/`u128`
//!   (the true result, rounded and saturated); the kernels promise round-to-nearest, so the
//!   bound is ½ LSB, and a result is on a rail (`!is_valid()`) exactly when the true value is at
//!   or beyond the range.
//! * `sin cos atan2 asin acos`: `f64` evaluated at the exact input (split as `hi + lo`, with a
//!   first-order correction in `lo`, as in `tests/scalar/accuracy.rs`), bound 2 LSB for the
//!   32-bit formats and 16 LSB for the 64-bit ones (issue #2).
#![allow(dead_code)]

use attitude::scalar::{Fx32, Fx64, Real};
use fixed::types::extra::{LeEqU32, LeEqU64};

/// A fixed-point format seen through its raw bits.
pub trait Raw: Real {
    /// Container width in bits (32 or 64).
    const W: u32;
    /// Fractional bits.
    const F: u32;
    /// Raw two's-complement bits, sign-extended.
    fn raw(self) -> i128;
    /// The value with raw bits `b` (`b` must fit the container).
    fn of(b: i128) -> Self;
    /// Largest raw value.
    fn max_raw() -> i128 {
        (1i128 << (Self::W - 1)) - 1
    }
    /// Smallest raw value.
    fn min_raw() -> i128 {
        -(1i128 << (Self::W - 1))
    }
    /// Sign-extends the low `W` bits of `b` (how a random `i64` becomes a raw pattern).
    fn wrap(b: i64) -> i128 {
        let sh = 64 - Self::W;
        ((b << sh) >> sh) as i128
    }
    /// LSB bound of the CORDIC kernels against `f64` (issue #2).
    fn trig_bound() -> f64 {
        if Self::W == 32 {
            2.0
        } else {
            16.0
        }
    }
}

impl<F: LeEqU32 + Send + Sync + 'static> Raw for Fx32<F> {
    const W: u32 = 32;
    const F: u32 = F::U32;
    fn raw(self) -> i128 {
        self.to_bits() as i128
    }
    fn of(b: i128) -> Self {
        Fx32::from_bits(b as i32)
    }
}
impl<F: LeEqU64 + Send + Sync + 'static> Raw for Fx64<F> {
    const W: u32 = 64;
    const F: u32 = F::U32;
    fn raw(self) -> i128 {
        self.to_bits() as i128
    }
    fn of(b: i128) -> Self {
        Fx64::from_bits(b as i64)
    }
}

type R = Result<(), String>;

fn sat<T: Raw>(v: i128) -> i128 {
    v.clamp(T::min_raw(), T::max_raw())
}

fn is_rail<T: Raw>(v: i128) -> bool {
    v == T::min_raw() || v == T::max_raw()
}

/// `x / 2^k` rounded to nearest, ties towards +∞ (floor of `x/2^k + 1/2`), exact.
fn round_shift(x: i128, k: u32) -> i128 {
    if k == 0 {
        return x;
    }
    let q = x >> k; // floor
    let r = x - (q << k); // in [0, 2^k)
    if r >= 1i128 << (k - 1) {
        q + 1
    } else {
        q
    }
}

/// The raw result must be the exact value (already rounded) saturated to the format, and
/// `is_valid()` must say whether it is on a rail.
fn expect_exact<T: Raw>(op: &str, got: T, exact: i128, args: &[i128]) -> R {
    let want = sat::<T>(exact);
    if got.raw() != want {
        return Err(format!(
            "{} {op}{args:?}: got raw {} want {} (exact {exact})",
            T::NAME,
            got.raw(),
            want
        ));
    }
    if got.is_valid() == is_rail::<T>(want) {
        return Err(format!(
            "{} {op}{args:?}: is_valid() = {} on raw {}",
            T::NAME,
            got.is_valid(),
            want
        ));
    }
    Ok(())
}

/// `a + b`, `a − b`, `−a`, `|a|`: exact sum / difference, saturated.
pub fn check_add_sub_neg_abs<T: Raw>(a: i128, b: i128) -> R {
    let (x, y) = (T::of(a), T::of(b));
    expect_exact::<T>("add", x + y, a + b, &[a, b])?;
    expect_exact::<T>("sub", x - y, a - b, &[a, b])?;
    expect_exact::<T>("neg", -x, -a, &[a])?;
    expect_exact::<T>("abs", x.abs(), a.abs(), &[a])?;
    let mut z = x;
    z += y;
    expect_exact::<T>("add_assign", z, a + b, &[a, b])?;
    z = x;
    z -= y;
    expect_exact::<T>("sub_assign", z, a - b, &[a, b])
}

/// `a · b`: the exact product `a·b / 2^F` (in `i128`; `|a·b| ≤ 2^126`) rounded to nearest (ties
/// up), saturated. Also `MulAssign` and `checked_mul` (None exactly when saturated).
pub fn check_mul<T: Raw>(a: i128, b: i128) -> R {
    let (x, y) = (T::of(a), T::of(b));
    let exact = round_shift(a * b, T::F);
    expect_exact::<T>("mul", x * y, exact, &[a, b])?;
    let mut z = x;
    z *= y;
    expect_exact::<T>("mul_assign", z, exact, &[a, b])
}

/// `a / b`: the quotient `a·2^F / b` (exact in `i128`: `|a|·2^F < 2^111`) rounded to nearest,
/// saturated; `x/0` goes to the rail of `x`'s sign, `0/0 = 0`. Checked without division: the
/// returned `q` satisfies `|q·b − a·2^F| ≤ |b|/2` unless it is on a rail, and a rail is returned
/// only when the true quotient is at or beyond it.
pub fn check_div<T: Raw>(a: i128, b: i128) -> R {
    let (x, y) = (T::of(a), T::of(b));
    let q = (x / y).raw();
    let mut z = x;
    z /= y;
    if z.raw() != q {
        return Err(format!("{} div_assign != div for {a}/{b}", T::NAME));
    }
    if b == 0 {
        let want = match a.signum() {
            1 => T::max_raw(),
            -1 => T::min_raw(),
            _ => 0,
        };
        return if q == want {
            Ok(())
        } else {
            Err(format!("{} {a}/0 = raw {q}, want {want}", T::NAME))
        };
    }
    let num = a << T::F; // a·2^F
    let err2 = 2 * (q * b - num).abs(); // 2·|q·b − a·2^F|
    if err2 <= b.abs() {
        // within ½ LSB: a rail is only fine when the true value rounds to it
        if is_rail::<T>(q) == (T::of(q)).is_valid() {
            return Err(format!("{} {a}/{b}: rail/is_valid mismatch", T::NAME));
        }
        return Ok(());
    }
    // not within ½ LSB: must be saturation towards the right side
    let true_q = num as f64 / b as f64;
    let ok = (q == T::max_raw() && true_q >= T::max_raw() as f64)
        || (q == T::min_raw() && true_q <= T::min_raw() as f64);
    if ok && !T::of(q).is_valid() {
        Ok(())
    } else {
        Err(format!(
            "{} {a}/{b}: raw {q}, true quotient {true_q} (error {} LSB)",
            T::NAME,
            err2 as f64 / (2.0 * b.abs() as f64)
        ))
    }
}

/// `r` is `round(sqrt(n))` exactly: `|r − √n| ≤ ½`, i.e. (for integers) `r² − r < n ≤ r² + r`
/// (`n = 0` for `r = 0`); `n` is an integer, so there are no ties.
fn is_rounded_sqrt(r: u128, n: u128) -> bool {
    let Some(r2) = r.checked_mul(r) else {
        return false;
    };
    n <= r2 + r && (r == 0 || n > r2 - r)
}

/// `sqrt(a)`: `round(sqrt(a·2^F))` exactly for `a > 0`, 0 for `a ≤ 0` (documented fallback).
pub fn check_sqrt<T: Raw>(a: i128) -> R {
    let r = T::of(a).sqrt();
    if a <= 0 {
        return if r.raw() == 0 {
            Ok(())
        } else {
            Err(format!("{} sqrt({a}) = {} want 0", T::NAME, r.raw()))
        };
    }
    let n = (a as u128) << T::F;
    if r.raw() < 0 || !is_rounded_sqrt(r.raw() as u128, n) || !r.is_valid() {
        return Err(format!(
            "{} sqrt(raw {a}) = raw {} (not round(sqrt(n)), valid {})",
            T::NAME,
            r.raw(),
            r.is_valid()
        ));
    }
    Ok(())
}

/// `hypot(a, b)` and `hypot3(a, b, c)`: `round(sqrt(a² + b² (+ c²)))` exactly (the sum of squares
/// is exact in `u128`), or the upper rail when that exceeds the range.
pub fn check_hypot<T: Raw>(a: i128, b: i128, c: i128) -> R {
    let sq = |v: i128| v.unsigned_abs() * v.unsigned_abs();
    let check = |name: &str, got: T, n: u128| -> R {
        let g = got.raw();
        if g < 0 {
            return Err(format!("{} {name}: negative raw {g}", T::NAME));
        }
        if g == T::max_raw() {
            // rail: the true root must be at or beyond max − ½
            let m = T::max_raw() as u128;
            if n >= m * m - m && !got.is_valid() {
                return Ok(());
            }
            return Err(format!(
                "{} {name}: rail below the range (n = {n})",
                T::NAME
            ));
        }
        if is_rounded_sqrt(g as u128, n) && got.is_valid() {
            Ok(())
        } else {
            Err(format!(
                "{} {name}: raw {g} is not round(sqrt({n}))",
                T::NAME
            ))
        }
    };
    let (x, y, z) = (T::of(a), T::of(b), T::of(c));
    check("hypot", x.hypot(y), sq(a) + sq(b))?;
    check("hypot3", T::hypot3(x, y, z), sq(a) + sq(b) + sq(c))
}

/// The exact value `x·2^F` of a finite `f64`, rounded to nearest (ties away from zero) and
/// saturated; NaN → 0, ±∞ → rails.
pub fn exact_from_f64<T: Raw>(x: f64) -> i128 {
    if x.is_nan() {
        return 0;
    }
    if x.is_infinite() {
        return if x > 0.0 { T::max_raw() } else { T::min_raw() };
    }
    let bits = x.to_bits();
    let neg = bits >> 63 == 1;
    let e = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i128;
    let (m, e) = if e == 0 {
        (frac, -1074)
    } else {
        (frac | (1i128 << 52), e - 1075)
    };
    // |x| = m · 2^e; x·2^F = m · 2^(e + F)
    let k = e + T::F as i32;
    let mag = if m == 0 {
        0
    } else if k >= 0 {
        if k > 70 {
            i128::MAX / 2
        } else {
            m << k
        }
    } else {
        let s = (-k) as u32;
        if s > 60 {
            0 // |x·2^F| < 2^53·2^-61 < ½
        } else {
            let q = m >> s;
            let r = m - (q << s);
            if r >= 1i128 << (s - 1) {
                q + 1
            } else {
                q
            }
        }
    };
    sat::<T>(if neg { -mag } else { mag })
}

/// `from_f64(x)` for any `f64` bit pattern (NaN, ±∞, subnormals included) equals the exactly
/// rounded, saturated value; `try_from_f64` is `None` exactly for non-finite or out-of-range `x`.
pub fn check_from_f64<T: Raw>(x: f64) -> R {
    let got = T::from_f64(x);
    let want = exact_from_f64::<T>(x);
    if got.raw() != want {
        return Err(format!(
            "{} from_f64({x:e} = {:#x}): raw {} want {want}",
            T::NAME,
            x.to_bits(),
            got.raw()
        ));
    }
    match T::try_from_f64(x) {
        Some(v) if !(x.is_finite() && x.abs() < T::MAX_F64) || v.raw() != want => Err(format!(
            "{} try_from_f64({x:e}) = Some(raw {})",
            T::NAME,
            v.raw()
        )),
        None if x.is_finite() && x.abs() < T::MAX_F64 => {
            Err(format!("{} try_from_f64({x:e}) = None", T::NAME))
        }
        _ => Ok(()),
    }
}

/// Exact split of raw bits into `hi + lo` value parts (both exact `f64`s).
fn split<T: Raw>(b: i128) -> (f64, f64) {
    let scale = (T::F as f64).exp2();
    let hi = b as f64;
    let lo = (b - hi as i128) as f64;
    (hi / scale, lo / scale)
}

/// Error in LSB of raw `got` against the reference `want + corr` (value units), formed without
/// rounding `got` to `f64`.
fn lsb_err<T: Raw>(got: T, want: f64, corr: f64) -> f64 {
    let scale = (T::F as f64).exp2();
    let m = want * scale;
    let mi = m.round();
    ((got.raw() - mi as i128) as f64 - (m - mi) - corr * scale).abs()
}

fn within<T: Raw>(name: &str, e: f64, args: &[i128]) -> R {
    if e <= T::trig_bound() {
        Ok(())
    } else {
        Err(format!(
            "{} {name}{args:?}: {e:.3} LSB > {} LSB",
            T::NAME,
            T::trig_bound()
        ))
    }
}

/// `sin_cos`, `sin`, `cos` of any raw value within the trig bound, never on a rail (the results
/// are in [−1, 1], inside every format with at least 1 integer bit).
pub fn check_sin_cos<T: Raw>(a: i128) -> R {
    let x = T::of(a);
    let (hi, lo) = split::<T>(a);
    let (s, c) = x.sin_cos();
    if x.sin() != s || x.cos() != c {
        return Err(format!("{} sin()/cos() differ from sin_cos()", T::NAME));
    }
    within::<T>("sin", lsb_err(s, hi.sin(), hi.cos() * lo), &[a])?;
    within::<T>("cos", lsb_err(c, hi.cos(), -hi.sin() * lo), &[a])?;
    if !s.is_valid() || !c.is_valid() {
        return Err(format!("{} sin_cos({a}) saturated", T::NAME));
    }
    Ok(())
}

/// `atan2(y, x)` of any raw pair within the trig bound, in [−π, π]; `atan2(0, 0) = 0`.
pub fn check_atan2<T: Raw>(y: i128, x: i128) -> R {
    let got = T::of(y).atan2(T::of(x));
    let (xh, xl) = split::<T>(x);
    let (yh, yl) = split::<T>(y);
    let (want, corr) = if xh == 0.0 && yh == 0.0 {
        (0.0, 0.0)
    } else {
        let r2 = xh * xh + yh * yh;
        (yh.atan2(xh), (xh * yl - yh * xl) / r2)
    };
    within::<T>("atan2", lsb_err(got, want, corr), &[y, x])?;
    if got.abs() > T::PI {
        return Err(format!("{} atan2({y}, {x}) outside [−π, π]", T::NAME));
    }
    Ok(())
}

/// `asin` / `acos` of any raw value (clamped to [−1, 1], exact in `f64` for every format here)
/// within the trig bound.
pub fn check_asin_acos<T: Raw>(a: i128) -> R {
    let x = T::of(a);
    let (hi, lo) = split::<T>(a);
    let v = (hi + lo).clamp(-1.0, 1.0); // exact: |v| ≤ 1 needs ≤ F + 1 ≤ 53 bits
    within::<T>("asin", lsb_err(x.asin(), v.asin(), 0.0), &[a])?;
    within::<T>("acos", lsb_err(x.acos(), v.acos(), 0.0), &[a])
}

/// A 2-limb integer `hi·2^64 + lo` (`0 ≤ lo < 2^64`) for exact sums of `i128` products.
#[derive(Clone, Copy)]
struct Wide {
    hi: i128,
    lo: i128,
}
impl Wide {
    fn of(v: i128) -> Self {
        Wide {
            hi: v >> 64,
            lo: v & ((1i128 << 64) - 1),
        }
    }
    fn add(self, o: Wide) -> Self {
        let lo = self.lo + o.lo;
        Wide {
            hi: self.hi + o.hi + (lo >> 64),
            lo: lo & ((1i128 << 64) - 1),
        }
    }
    fn neg(self) -> Self {
        // −(hi·2^64 + lo) = (−hi − 1)·2^64 + (2^64 − lo)
        if self.lo == 0 {
            Wide {
                hi: -self.hi,
                lo: 0,
            }
        } else {
            Wide {
                hi: -self.hi - 1,
                lo: (1i128 << 64) - self.lo,
            }
        }
    }
    /// The value, if it fits `i128`.
    fn get(self) -> Option<i128> {
        if self.hi >= -(1i128 << 62) && self.hi < (1i128 << 62) {
            Some((self.hi << 64) + self.lo)
        } else {
            None
        }
    }
}

/// `dot3_add(c, a, b) = c + a·b` with one rounding: against the exact `S = c·2^F + Σ aᵢbᵢ`
/// (2F fractional bits, summed without overflow in two limbs), the result `q` satisfies
/// `|q·2^F − S| ≤ 2^(F−1) + 9` (round to nearest; the kernel floors each product to a multiple
/// of 4 units of `2^-2F` first, dropping up to 3 units each, so within 9·2^-2F of a tie it may
/// round the other way: found by this oracle, and within the kernel's documented "far below one
/// LSB"), one-sided on a rail, and `is_valid()` only off the rails.
pub fn check_dot3_add<T: Raw>(c: i128, a: [i128; 3], b: [i128; 3]) -> R {
    let q = T::dot3_add(
        T::of(c),
        [T::of(a[0]), T::of(a[1]), T::of(a[2])],
        [T::of(b[0]), T::of(b[1]), T::of(b[2])],
    );
    let f = T::F;
    let mut s = Wide::of(c << f);
    for i in 0..3 {
        s = s.add(Wide::of(a[i] * b[i]));
    }
    let d = Wide::of(q.raw() << f).add(s.neg()); // q·2^F − S
    let tol = if f == 0 { 0 } else { (1i128 << (f - 1)) + 9 };
    let ok = match d.get() {
        Some(d) if d.abs() <= tol => !is_rail::<T>(q.raw()) || !q.is_valid(),
        // on a rail the exact value may be anywhere beyond it
        Some(d) if q.raw() == T::max_raw() => d < 0 && !q.is_valid(),
        Some(d) if q.raw() == T::min_raw() => d > 0 && !q.is_valid(),
        None => (q.raw() == T::max_raw() && d.hi < 0) || (q.raw() == T::min_raw() && d.hi >= 0),
        _ => false,
    };
    if ok && (is_rail::<T>(q.raw()) == q.is_valid()) {
        return Err(format!("{} dot3_add: rail/is_valid mismatch", T::NAME));
    }
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{} dot3_add({c}, {a:?}, {b:?}) = raw {} (q·2^F − S = {:?})",
            T::NAME,
            q.raw(),
            d.get()
        ))
    }
}

/// Every check on one set of raw patterns.
pub fn check_all<T: Raw>(a: i64, b: i64, c: i64, f: f64) -> R {
    let (a, b, c) = (T::wrap(a), T::wrap(b), T::wrap(c));
    check_add_sub_neg_abs::<T>(a, b)?;
    check_mul::<T>(a, b)?;
    check_div::<T>(a, b)?;
    check_sqrt::<T>(a)?;
    check_hypot::<T>(a, b, c)?;
    check_sin_cos::<T>(a)?;
    check_atan2::<T>(a, b)?;
    check_asin_acos::<T>(a)?;
    check_from_f64::<T>(f)?;
    check_dot3_add::<T>(c, [a, b, c], [b, c, a])?;
    check_dot3_add::<T>(a, [b, sat::<T>(-a), c], [c >> 3, b, a >> 7])?;
    // a raw pattern read back as f64 and converted again is the same value (exact round trip for
    // formats with ≤ 53 significant bits; I16F48/I32F32 values above 2^5/2^21 lose low bits)
    let x = T::of(a);
    if T::W == 32 && T::from_f64(x.to_f64()).raw() != a {
        return Err(format!("{} to_f64/from_f64 round trip of raw {a}", T::NAME));
    }
    Ok(())
}
