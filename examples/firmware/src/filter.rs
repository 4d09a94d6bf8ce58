//! The estimators the firmware runs, through the library's [`Estimator`] trait.
//!
//! * The replays use the host replay's default estimator, [`attitude::ahrs::Ahrs`] with
//!   `AhrsConfig::default()` (whose `max_dt` is the host's gap limit, 1 s).
//! * The board binary runs the library's [`ComplementaryFilter`] with the exponential integrator
//!   and builds its configuration from `board_config.rs` (calibration, misalignment).

use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::filter::ComplementaryFilter;
use attitude::integrate::Exponential;
use attitude::{Error, Real};

/// The complementary filter type of the board binary.
pub type Filter<T> = ComplementaryFilter<T, Exponential>;

/// The host replay's default estimator (`Ahrs` with `AhrsConfig::default()`).
pub fn default_filter<T: Real>() -> Result<Ahrs<T>, Error> {
    Ahrs::new(&AhrsConfig::default())
}
