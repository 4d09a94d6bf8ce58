//! The filter the firmware runs, behind the replay's [`Estimator`] trait.
//!
//! STAND-IN until `attitude::filter::ComplementaryFilter` lands on main: the course's closed loop
//! (DESIGN.md §4) written with the library's so3 functions.

use crate::replay::Estimator;
use attitude::so3::{normalize, rexp, Matrix3, Quaternion, Vector3};
use attitude::{Error, Real};

/// The closed loop `ω = g − b + Kp (w_a + w_m)`, `R⁺ = Rexp(ω, Δt) R`, `b⁺ = b − Ki (w_a + w_m) Δt`.
pub struct Filter<T: Real> {
    r: Matrix3<T>,
    b: Vector3<T>,
    kp: T,
    ki: T,
    acc_ref: Vector3<T>,
    mag_ref: Vector3<T>,
}

impl<T: Real> Filter<T> {
    /// Defaults: Kp 1, Ki 0.01, references `[0, 0, −1]` and `[1, 0, 0]`.
    pub fn new() -> Self {
        Filter {
            r: Matrix3::identity(),
            b: Vector3::zeros(),
            kp: T::one(),
            ki: T::from_f64(0.01),
            acc_ref: Vector3::new(T::zero(), T::zero(), -T::one()),
            mag_ref: Vector3::new(T::one(), T::zero(), T::zero()),
        }
    }
}

impl<T: Real> Default for Filter<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> Estimator<T> for Filter<T> {
    fn update(
        &mut self,
        gyr: &Vector3<T>,
        acc: &Vector3<T>,
        mag: Option<&Vector3<T>>,
        dt: T,
    ) -> Result<(), Error> {
        attitude::integrate::check_dt(dt)?;
        let a = normalize(acc)?;
        let mut w = a.cross(&(self.r * self.acc_ref));
        if let Some(m) = mag {
            let m = normalize(m)?;
            w += m.cross(&(self.r * self.mag_ref));
        }
        let omega = gyr - self.b + w * self.kp;
        self.r = rexp(&omega, dt) * self.r;
        self.b -= w * (self.ki * dt);
        Ok(())
    }
    fn dcm(&self) -> Matrix3<T> {
        self.r
    }
    fn quaternion(&self) -> Quaternion<T> {
        Quaternion::from_dcm(&self.r).unwrap_or_else(|_| Quaternion::identity())
    }
}
