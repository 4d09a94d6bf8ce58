//! Integrators for the kinematics `Ṙ = −[ω×] R`, and a renormalisation policy.
//!
//! * [`ForwardEuler`]: `R⁺ = R⁻ − [ω×] R⁻ Δt` (first order; inflates `R` every step).
//! * [`Exponential`]: `R⁺ = Rexp(ω, Δt) R⁻` (exact for a rate constant over the step; only
//!   rounding drifts).
//!
//! [`Propagator`] owns a DCM, steps it with an integrator and applies a [`RenormPolicy`].
//!
//! ```
//! use attitude::integrate::{Exponential, Propagator, RenormPolicy};
//! use attitude::so3::{Euler, Matrix3, Vector3};
//! let mut p = Propagator::new(Matrix3::identity(), Exponential, RenormPolicy::never());
//! let yaw_rate = Vector3::new(0.0, 0.0, 10f64.to_radians());
//! for _ in 0..500 {
//!     p.step(&yaw_rate, 0.02).unwrap();
//! }
//! let e = Euler::from_dcm(p.dcm()).unwrap();
//! assert!((e.yaw.to_degrees() - 100.0).abs() < 1e-12);
//! ```

use crate::so3::{
    exponential_step, forward_step, is_valid_matrix, is_valid_vector, orthogonalize,
    renormalize_premerlani, Matrix3, Vector3,
};
use crate::{Error, Real};
use core::fmt::Debug;

/// One step of the attitude kinematics with a body rate held over `Δt`.
pub trait Integrator: Copy + Debug + Default {
    /// Short name for reports, e.g. `"exponential"`.
    const NAME: &'static str;
    /// The DCM after one step of `Δt` at body rate `ω` (rad/s). No input checks here: see
    /// [`Propagator::step`] for the checked version.
    fn step<T: Real>(&self, r: &Matrix3<T>, omega: &Vector3<T>, dt: T) -> Matrix3<T>;
}

/// Forward (Euler) integration: `R⁺ = R⁻ − [ω×] R⁻ Δt`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ForwardEuler;

impl Integrator for ForwardEuler {
    const NAME: &'static str = "forward";
    #[inline]
    fn step<T: Real>(&self, r: &Matrix3<T>, omega: &Vector3<T>, dt: T) -> Matrix3<T> {
        forward_step(r, omega, dt)
    }
}

/// Exponential integration: `R⁺ = Rexp(ω, Δt) R⁻` ([`crate::so3::rexp`]), evaluated as
/// `R⁻ + (Rexp − I) R⁻` ([`crate::so3::rexp_delta`]) to keep the small part's bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Exponential;

impl Integrator for Exponential {
    const NAME: &'static str = "exponential";
    #[inline]
    fn step<T: Real>(&self, r: &Matrix3<T>, omega: &Vector3<T>, dt: T) -> Matrix3<T> {
        exponential_step(r, omega, dt)
    }
}

/// How a drifted DCM is brought back to a rotation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RenormMethod {
    /// [`renormalize_premerlani`]: cheap, first order.
    #[default]
    PremerlaniBizard,
    /// [`orthogonalize`]: the exact orthogonal projection (nearest rotation).
    Orthogonal,
}

/// Renormalise every `every` steps (0 = never) with `method`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenormPolicy {
    /// Steps between renormalisations; 0 disables renormalisation.
    pub every: u32,
    /// The method used.
    pub method: RenormMethod,
}

impl RenormPolicy {
    /// No renormalisation.
    pub const fn never() -> Self {
        RenormPolicy {
            every: 0,
            method: RenormMethod::PremerlaniBizard,
        }
    }
    /// Renormalise every `n` steps with `method`.
    pub const fn every(n: u32, method: RenormMethod) -> Self {
        RenormPolicy { every: n, method }
    }
    /// Applies the method to `r` (used by the policy and by the filter).
    pub fn apply<T: Real>(&self, r: &Matrix3<T>) -> Matrix3<T> {
        match self.method {
            RenormMethod::PremerlaniBizard => renormalize_premerlani(r),
            RenormMethod::Orthogonal => {
                orthogonalize(r).unwrap_or_else(|_| renormalize_premerlani(r))
            }
        }
    }
}

/// Checks a time step: positive and valid.
#[inline]
pub fn check_dt<T: Real>(dt: T) -> Result<(), Error> {
    if dt.is_valid() && dt > T::zero() {
        Ok(())
    } else {
        Err(Error::InvalidTimeStep)
    }
}

/// A DCM stepped by an integrator under a renormalisation policy.
#[derive(Clone, Copy, Debug)]
pub struct Propagator<T: Real, I: Integrator> {
    r: Matrix3<T>,
    integrator: I,
    policy: RenormPolicy,
    steps: u64,
}

impl<T: Real, I: Integrator> Propagator<T, I> {
    /// Starts at `r0`.
    pub fn new(r0: Matrix3<T>, integrator: I, policy: RenormPolicy) -> Self {
        Propagator {
            r: r0,
            integrator,
            policy,
            steps: 0,
        }
    }

    /// The current DCM.
    pub fn dcm(&self) -> &Matrix3<T> {
        &self.r
    }

    /// Number of accepted steps.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One checked step. On error the state is unchanged.
    ///
    /// # Errors
    /// [`Error::InvalidTimeStep`] for `Δt ≤ 0` or invalid `Δt`, [`Error::NonFinite`] for an
    /// invalid rate, [`Error::Saturated`] when the result would not be representable.
    pub fn step(&mut self, omega: &Vector3<T>, dt: T) -> Result<(), Error> {
        check_dt(dt)?;
        if !is_valid_vector(omega) {
            return Err(Error::NonFinite);
        }
        let mut next = self.integrator.step(&self.r, omega, dt);
        if self.policy.every > 0 && (self.steps + 1).is_multiple_of(self.policy.every as u64) {
            next = self.policy.apply(&next);
        }
        if !is_valid_matrix(&next) {
            return Err(Error::Saturated);
        }
        self.r = next;
        self.steps += 1;
        Ok(())
    }
}
