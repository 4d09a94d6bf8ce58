//! Deterministic text output of numbers, shared by the host tools and the firmware.
//!
//! A value of any scalar type is converted to `f64` ([`Real::to_f64`](crate::Real::to_f64), exact
//! for `f32` and for fixed formats with at most 53 significant bits) and written with a fixed
//! number of decimals by `core::fmt` (`{:.N}`), which rounds the exact binary value correctly
//! (ties to even) on every target. So the same value gives the same bytes on the host and on a
//! microcontroller: a firmware replay can be compared with the host's byte for byte.

use core::fmt::{self, Write};

/// Decimals written by the replay tool for every number (time, quaternion, degrees).
pub const DECIMALS: usize = 9;

/// Writes `x` with `decimals` digits after the point, e.g. `-0.250000000`.
///
/// Rules (all deterministic): a value that rounds to zero is written without a sign
/// (`0.000000000`, never `-0.000000000`); NaN is written `nan`, infinities `inf` / `-inf`.
///
/// ```
/// let mut s = String::new();
/// attitude::report::write_decimal(&mut s, -1.0 / 3.0, 9).unwrap();
/// s.push(',');
/// attitude::report::write_decimal(&mut s, -1e-12, 9).unwrap();
/// assert_eq!(s, "-0.333333333,0.000000000");
/// ```
pub fn write_decimal<W: Write>(w: &mut W, x: f64, decimals: usize) -> fmt::Result {
    if x.is_nan() {
        return w.write_str("nan");
    }
    if x.is_infinite() {
        return w.write_str(if x > 0.0 { "inf" } else { "-inf" });
    }
    // Does |x| round to zero at this precision? Then drop the sign.
    let mut probe = Probe::default();
    write!(probe, "{:.*}", decimals, x)?;
    if probe.all_zero {
        write!(w, "{:.*}", decimals, 0.0f64)
    } else {
        write!(w, "{:.*}", decimals, x)
    }
}

/// Records whether every digit written is a zero (sign and point ignored).
struct Probe {
    all_zero: bool,
}

impl Default for Probe {
    fn default() -> Self {
        Probe { all_zero: true }
    }
}

impl Write for Probe {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        if s.bytes().any(|b| b.is_ascii_digit() && b != b'0') {
            self.all_zero = false;
        }
        Ok(())
    }
}
