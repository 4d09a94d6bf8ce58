//! The filter the firmware runs: the library's [`ComplementaryFilter`] with the exponential
//! integrator, behind the replay's [`Estimator`] trait.
//!
//! The replays use [`Config::default`], the same configuration as the host replay
//! (`cargo run --example replay -- --scalar f32 FILE`, preset `default`); the board binary builds
//! its configuration from `board_config.rs` (calibration, misalignment).

use crate::replay::Estimator;
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::Exponential;
use attitude::so3::{Matrix3, Quaternion, Vector3};
use attitude::{Error, Real};

/// The filter type of the firmware.
pub type Filter<T> = ComplementaryFilter<T, Exponential>;

/// The host replay's default filter (`Config::default()`).
pub fn default_filter<T: Real>() -> Result<Filter<T>, Error> {
    Filter::new(Config::default())
}

impl<T: Real> Estimator<T> for Filter<T> {
    #[inline]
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
