//! The estimator the QEMU replays run, through the library's [`attitude::Estimator`] trait:
//! [`attitude::ahrs::Ahrs`] with `AhrsConfig::default()` (whose `max_dt` is the host's gap
//! limit, 1 s) but without the online magnetometer calibration, the configuration the
//! instruction budgets are checked on, so that the outputs compare byte for byte with
//! `attitude replay --mag-cal off`. With the feature `mag-online-calibration` it runs the
//! default itself (`AhrsConfig::mag_online_calibration` on), to count what the calibration
//! costs (`replay.sh --features mag-online-calibration`); the outputs then compare with
//! `attitude replay` without `--mag-cal off`.

use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::{Error, Real};

/// The replays' estimator (`Ahrs` with `AhrsConfig::default()`, the online magnetometer
/// calibration only with the feature `mag-online-calibration`).
pub fn default_filter<T: Real>() -> Result<Ahrs<T>, Error> {
    let mut config = AhrsConfig::default();
    config.mag_online_calibration = cfg!(feature = "mag-online-calibration");
    Ahrs::new(&config)
}
