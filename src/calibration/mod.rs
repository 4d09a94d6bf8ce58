//! Sensor calibration: the accelerometer–magnetometer misalignment and the ellipsoid fit.
//!
//! * [`misalignment`]: the course's iterated Wahba solver (and a Gauss–Newton solver of the same
//!   problem) for the rotation between the primary (accelerometer) and secondary (magnetometer)
//!   axes: measured secondary `= R_mis ·` true secondary, aligned magnetometer `= R_misᵀ m`.
//! * [`ellipsoid`]: iterated least-squares ellipsoid calibration (Dorveaux et al. 2009),
//!   `x̂ = A x + B` with `|x̂| ≈ 1`.

pub mod ellipsoid;
pub mod gyro_aided;
pub mod misalignment;

/// The mean `(1/n) Σ x_k` accumulated in blocks: up to [`BLOCK`] terms are summed unscaled, then
/// the block sum is scaled by `1/n` and added to the total. Each term keeps the full resolution of
/// the type (in fixed point, scaling every term by a small `1/n` first would round away most of
/// its bits), and no partial sum exceeds `BLOCK` times the largest term.
pub(crate) struct BlockMean<T, M> {
    total: M,
    partial: M,
    count: usize,
    w: T,
}

/// Terms per block of [`BlockMean`] (partial sums of unit-size terms stay below 16).
pub(crate) const BLOCK: usize = 16;

impl<T: crate::Real, M: Copy + core::ops::AddAssign + core::ops::Mul<T, Output = M>>
    BlockMean<T, M>
{
    pub(crate) fn new(zero: M, n: usize) -> Self {
        Self::with_weight(zero, T::from_f64(1.0 / n as f64))
    }
    /// Accumulates `w Σ x_k` instead of the mean.
    pub(crate) fn with_weight(zero: M, w: T) -> Self {
        BlockMean {
            total: zero,
            partial: zero,
            count: 0,
            w,
        }
    }
    pub(crate) fn add(&mut self, x: M, zero: M) {
        self.partial += x;
        self.count += 1;
        if self.count == BLOCK {
            self.total += self.partial * self.w;
            self.partial = zero;
            self.count = 0;
        }
    }
    pub(crate) fn finish(mut self) -> M {
        if self.count > 0 {
            self.total += self.partial * self.w;
        }
        self.total
    }
}
