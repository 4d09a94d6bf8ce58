//! The [`Estimator`] interface of [`Ahrs`], and its batch path: `update_batch` runs the
//! strapdown step of every sample inlined into one loop (the trait's default, monomorphised
//! here), so a recording costs what the per-sample path costs without a call per sample, and
//! its outputs are the per-sample path's bit for bit.

use super::gyro_calibration::GyroCalibrationEstimate;
use super::{Ahrs, Status};
use crate::estimator::Estimator;
use crate::so3::Quaternion;
use crate::{Error, Real};

impl<T: Real> Estimator<T> for Ahrs<T> {
    #[inline]
    fn update(
        &mut self,
        gyr: [T; 3],
        acc: [T; 3],
        mag: Option<[T; 3]>,
        dt: T,
    ) -> Result<Status, Error> {
        Ahrs::update(self, gyr, acc, mag, dt)
    }
    fn quaternion(&self) -> Quaternion<T> {
        Ahrs::quaternion(self)
    }
    fn bias(&self) -> [T; 3] {
        self.s.bias
    }
    fn reset(&mut self) {
        Ahrs::reset(self)
    }
    fn gyro_calibration(&self) -> Option<GyroCalibrationEstimate<T>> {
        Some(Ahrs::gyro_calibration(self))
    }
    #[inline(always)]
    fn acc_input_scale(&self) -> f64 {
        self.c.acc_input_scale
    }
}
