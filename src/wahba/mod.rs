//! Wahba's problem: the rotation `R` (NED → body) that best maps reference (inertial) directions
//! `r_k` onto their body-frame observations `b_k`, `b_k ≈ R r_k`.
//!
//! * [`triad`]: the deterministic two-vector solution (TRIAD), exact on the anchor vector.
//!
//! Every solver normalises its inputs and returns [`Error`](crate::Error) for zero, non-finite or
//! parallel (degenerate) observations; none returns NaN.

mod triad;

pub use triad::{triad, Anchor, VectorPair};
