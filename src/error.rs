//! The crate's one error type. Every fallible entry point returns [`Error`]; none panics on input.

use core::fmt;

/// Why an operation refused its input or could not produce a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Error {
    /// An input value is NaN or infinite (floats) or saturated (fixed point).
    NonFinite,
    /// A vector that must be normalised has zero (or unrepresentably small) length.
    ZeroVector,
    /// Two vectors that must span a plane are parallel (or anti-parallel).
    ParallelVectors,
    /// A weight is zero, negative or not finite (observation weights must be positive).
    InvalidWeight,
    /// Fewer observations than the estimate needs (e.g. fewer than two vector pairs).
    TooFewObservations,
    /// Two input sequences that must pair up element by element have different lengths.
    LengthMismatch,
    /// The time step is zero, negative or not finite.
    InvalidTimeStep,
    /// A matrix that must be (close to) a rotation is singular or has a negative determinant.
    NotARotation,
    /// A fixed-point computation saturated: the result is outside the format's range.
    Saturated,
    /// Too few or degenerate observations for the requested estimate.
    Degenerate,
    /// An iterative method stopped at its iteration cap without meeting its tolerance.
    NotConverged,
    /// A configuration value is out of its allowed range (e.g. a negative gain).
    InvalidConfig,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Error::NonFinite => {
                "input is not finite (NaN, infinity or a saturated fixed-point value)"
            }
            Error::ZeroVector => "vector has zero length and cannot be normalised",
            Error::ParallelVectors => "vectors are parallel and do not define a plane",
            Error::InvalidWeight => "weight is zero, negative or not finite",
            Error::TooFewObservations => "too few observations for this estimate",
            Error::LengthMismatch => "paired input sequences have different lengths",
            Error::InvalidTimeStep => "time step must be positive and finite",
            Error::NotARotation => "matrix is not close to a rotation (singular or det < 0)",
            Error::Saturated => "fixed-point computation saturated",
            Error::Degenerate => "observations are degenerate for this estimate",
            Error::NotConverged => "iteration cap reached before convergence",
            Error::InvalidConfig => "configuration value out of its allowed range",
        })
    }
}

/// `core::error::Error` (stable since Rust 1.81), so `?` converts an [`Error`] into a
/// `Box<dyn std::error::Error>` in a user's `main` without any feature.
impl core::error::Error for Error {}
