//! Wahba's problem: the rotation `R` (NED → body) that best maps reference (inertial) directions
//! `r_k` onto their body-frame observations `b_k`, `b_k ≈ R r_k`.
//!
//! Convention (course `whabaSVD`): minimise `Σ w_k |b_k − R r_k|²` over rotations (`det R = +1`).
//!
//! * [`triad`]: the deterministic two-vector solution (TRIAD), exact on the anchor vector.
//! * [`problem`]: [`WeightedPair`], the attitude profile matrix and the degeneracy checks.
//! * [`svd`]: a 3×3 Jacobi SVD for any [`Real`](crate::Real) and the SVD solution.
//! * [`qmethod`]: Davenport's q-method with a 4×4 Jacobi eigen-solver.
//!
//! Every solver normalises its inputs and returns [`Error`](crate::Error) for zero, non-finite or
//! parallel (degenerate) observations; none returns NaN. The optimal solvers are generic over the
//! scalar type (they run in fixed point) and agree with each other.

pub mod problem;
pub mod qmethod;
pub mod svd;
mod triad;

pub use problem::{attitude_profile, WeightedPair};
pub use qmethod::{quaternion_from_profile, solve_q_method, solve_q_method_dcm};
pub use svd::{rotation_from_profile_svd, solve_svd, svd3, Svd3};
pub use triad::{triad, Anchor, VectorPair};
