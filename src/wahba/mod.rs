//! Wahba's problem: the rotation that best maps weighted reference vectors onto body vectors.
//!
//! Convention (course `whabaSVD`): minimise `Σ w_k |e_k − R b_k|²` over rotations (`det R = +1`);
//! `R` maps the references `b_k` onto the body vectors `e_k`. For attitude with this crate's DCM
//! (`v_b = R v_n`) the references are NED directions and the body vectors the readings.
//!
//! * [`problem`]: [`WeightedPair`], the attitude profile matrix and the degeneracy checks.
//! * [`svd`]: a 3×3 Jacobi SVD for any [`Real`](crate::Real) and the SVD solution.
//! * [`qmethod`]: Davenport's q-method with a 4×4 Jacobi eigen-solver.
//!
//! Both optimal solvers are generic over the scalar type (they run in fixed point) and agree.

pub mod problem;
pub mod qmethod;
pub mod svd;

pub use problem::{attitude_profile, WeightedPair};
pub use qmethod::{quaternion_from_profile, solve_q_method, solve_q_method_dcm};
pub use svd::{rotation_from_profile_svd, solve_svd, svd3, Svd3};
