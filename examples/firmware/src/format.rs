//! Output formatting shared by the firmware replays (and meant for the host replay, so that both
//! write the same bytes).
//!
//! One line per input row: `t,qw,qx,qy,qz`. Every number is written with `core::fmt`'s `{}` of
//! an `f64`: the shortest decimal string that parses back to the same `f64`. `core::fmt`'s float
//! formatting is integer code, identical on every target, and the value written is exact and
//! lossless for every scalar type (`f32` and the fixed formats up to 53 significant bits convert
//! to `f64` exactly), so equal bytes mean equal bits.

use attitude::so3::Quaternion;
use attitude::Real;
use core::fmt::{self, Write};

/// The output header line (with its newline).
pub const HEADER: &str = "t,qw,qx,qy,qz\n";

/// Writes one output line `t,qw,qx,qy,qz\n`.
pub fn write_row<T: Real, W: Write>(w: &mut W, t: f64, q: &Quaternion<T>) -> fmt::Result {
    writeln!(
        w,
        "{},{},{},{},{}",
        t,
        q.w.to_f64(),
        q.x.to_f64(),
        q.y.to_f64(),
        q.z.to_f64()
    )
}
