//! Shared by the benches: a slice of BROAD trial 02 (`tests/data/broad`), from the start of the
//! movement phase, and a warmed-up filter (it has run over the initial rest and settled).

use attitude::ahrs::{Ahrs, AhrsConfig, Status};
use attitude::Error;
use attitude::Real;
// The benches read only the BROAD trial of the tests' loaders.
#[allow(dead_code)]
#[path = "../tests/support/recording.rs"]
mod recording;

/// First sample of the movement phase of trial 02.
pub const MOVEMENT_START: usize = 11449;

/// `[gyr, acc, mag]` rows `0..n` of trial 02 as f64 (the tests' loader).
pub fn rows(n: usize) -> Vec<[f64; 9]> {
    let mut imu = recording::Broad::load("02_undisturbed_slow_rotation_B").imu;
    imu.truncate(n);
    imu
}

/// One input sample in `T`.
pub type Sample<T> = ([T; 3], [T; 3], [T; 3]);

/// Converts rows to `T`.
pub fn convert<T: Real>(rows: &[[f64; 9]]) -> Vec<Sample<T>> {
    let c = |v: &[f64]| [T::from_f64(v[0]), T::from_f64(v[1]), T::from_f64(v[2])];
    rows.iter()
        .map(|r| (c(&r[0..3]), c(&r[3..6]), c(&r[6..9])))
        .collect()
}

/// A filter that has run over `warm` (9D or 6D), and the `count` samples that follow.
pub fn setup<T: Real>(nine: bool, count: usize) -> (Ahrs<T>, Vec<Sample<T>>, T) {
    let all = convert::<T>(&rows(MOVEMENT_START + count));
    let dt = T::from_f64(0.0035);
    let mut f = Ahrs::<T>::new(&AhrsConfig::default()).unwrap();
    for s in &all[..MOVEMENT_START] {
        step(&mut f, nine, s, dt).unwrap();
    }
    (f, all[MOVEMENT_START..].to_vec(), dt)
}

/// One update of `f` with sample `s`: 9D ([`Ahrs::update`]) or 6D ([`Ahrs::update_6d`]).
#[inline(always)]
pub fn step<T: Real>(f: &mut Ahrs<T>, nine: bool, s: &Sample<T>, dt: T) -> Result<Status, Error> {
    if nine {
        f.update(s.0, s.1, Some(s.2), dt)
    } else {
        f.update_6d(s.0, s.1, dt)
    }
}
