//! The estimators the firmware runs, behind the replay's [`Estimator`] trait.
//!
//! * The replays use the host replay's default estimator, [`attitude::ahrs::Ahrs`] with
//!   `AhrsConfig::default()` (`cargo run --example replay -- --scalar f32 FILE`), including the
//!   host's rule that a gap longer than `Config::default().max_dt` (1 s) is rejected.
//! * The board binary runs the library's [`ComplementaryFilter`] with the exponential integrator
//!   and builds its configuration from `board_config.rs` (calibration, misalignment).

use crate::replay::Estimator;
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::so3::{Matrix3, Quaternion, Vector3};
use attitude::{Error, Real};

/// The complementary filter type of the board binary.
pub type Filter<T> = ComplementaryFilter<T, Exponential>;

/// The host replay's default estimator plus its gap limit.
pub struct ReplayFilter<T: Real> {
    ahrs: Ahrs<T>,
    max_dt: T,
}

/// The host replay's default estimator (`Ahrs` with `AhrsConfig::default()`).
pub fn default_filter<T: Real>() -> Result<ReplayFilter<T>, Error> {
    Ok(ReplayFilter {
        ahrs: Ahrs::new(&AhrsConfig::default())?,
        max_dt: Config::<T>::default().max_dt,
    })
}

impl<T: Real> Estimator<T> for ReplayFilter<T> {
    // called through a pointer to the filter, as a board's control loop does: inlined into the
    // replay loop, whose frame holds kilobytes of buffers, every state access would first need
    // an address computation (two instructions instead of one)
    #[inline(never)]
    fn update(
        &mut self,
        gyr: Vector3<T>,
        acc: Vector3<T>,
        mag: Option<Vector3<T>>,
        dt: T,
    ) -> Result<(), Error> {
        // the host compares `dt.to_f64() > max_dt.to_f64()`: exact conversions, same result
        if dt > self.max_dt {
            return Err(Error::InvalidTimeStep);
        }
        let v = |x: Vector3<T>| [x[0], x[1], x[2]];
        match mag {
            Some(m) => self.ahrs.update(v(gyr), v(acc), v(m), dt),
            None => self.ahrs.update_6d(v(gyr), v(acc), dt),
        }
        .map(|_| ())
    }
    fn quaternion(&self) -> Quaternion<T> {
        self.ahrs.quaternion()
    }
    fn dcm(&self) -> Matrix3<T> {
        self.ahrs.dcm()
    }
}

impl<T: Real> Estimator<T> for Filter<T> {
    #[inline(never)] // as for `ReplayFilter`
    fn update(
        &mut self,
        gyr: Vector3<T>,
        acc: Vector3<T>,
        mag: Option<Vector3<T>>,
        dt: T,
    ) -> Result<(), Error> {
        ComplementaryFilter::update(self, gyr, acc, mag, dt).map(|_| ())
    }
    fn quaternion(&self) -> Quaternion<T> {
        ComplementaryFilter::quaternion(self)
    }
    fn dcm(&self) -> Matrix3<T> {
        *ComplementaryFilter::dcm(self)
    }
}
