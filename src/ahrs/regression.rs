//! [`RecursiveRegression`]: a recursive linear-regression (Kalman) estimator of a constant or
//! slowly drifting parameter vector, generic over [`Real`] and its size, with fixed-size arrays
//! (no allocation) and gating hooks.
//!
//! # Model
//! Parameters `x ∈ ℝᴺ` with covariance `P` (a Kalman filter whose state transition is the
//! identity). A measurement is a group of `M` scalar equations
//! `y_j = h_jᵀ x + v_j`, `v_j ~ N(0, r)` independent. Between groups the parameters may drift
//! by a random walk: [`RecursiveRegression::add_process_noise`] adds to `P`'s diagonal.
//!
//! # Update (covariance form, sequential)
//! The `M` equations of a group are processed one after the other (`u = P h`,
//! `s = hᵀ u + r`, `k = u / s`, `x ← x + k ν`, `P ← P − k uᵀ`, `ν = y − hᵀ x`), which gives the
//! same result as the joint update. The sum of the normalised sequential innovations,
//! `d² = Σ ν_j² / s_j`, equals the joint Mahalanobis distance `νᵀ S⁻¹ ν` of the group: the
//! chi-square gate (`M` degrees of freedom) is applied to it, and a group that fails the gate
//! leaves the estimator unchanged (all or nothing). `P` is updated symmetrically (the upper
//! triangle is computed and mirrored) and its diagonal is kept at or above a floor
//! ([`RecursiveRegression::floor_variances`]; adding a non-negative diagonal keeps a covariance
//! positive semi-definite). `s` is at least `r`, so nothing divides by zero even when rounding
//! (fixed point) has cost `P` its definiteness.
//!
//! # Gating hooks
//! The caller decides which groups are informative (its physical gates: disturbance,
//! excitation) before calling [`RecursiveRegression::update`]; the estimator applies the
//! statistical gate (chi-square on the innovation) itself and reports the distance.
//!
//! # Scaling
//! The caller chooses the units: in fixed point, parameters, regressors and `P` must stay
//! well inside the type's range (for `I8F24`, ±128: keep `|x|`, `|h|` of order 1 and
//! `P ≤ 16`). An update whose result is not valid (an overflow) is discarded. An innovation
//! whose chi-square distance exceeds the type's range (in I8F24 a distance above 128, e.g. a
//! large innovation against a small `s`) is an outlier, not an invalid input: it exceeds every
//! gate the type can hold.
//!
//! Users: the magnetometer calibrations ([`super::mag_calibration`]) and the gyroscope
//! calibration ([`super::gyro_calibration`]), each with its own regressor.

// matrices and vectors indexed together: a range loop is the clearest form
#![allow(clippy::needless_range_loop)]

use crate::Real;

/// Why a measurement group was not used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rejection<T> {
    /// The chi-square distance of the group's innovation exceeded the gate (carries it; the
    /// type's infinity, saturated in fixed point, when the distance exceeds the type's range).
    Outlier(T),
    /// An input or the result was not a valid number (or beyond the type's range).
    Invalid,
}

/// A recursive linear-regression estimator of `N` parameters (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecursiveRegression<T, const N: usize> {
    estimate: [T; N],
    covariance: [[T; N]; N],
}

impl<T: Real, const N: usize> RecursiveRegression<T, N> {
    /// An estimator at `estimate` with a diagonal covariance `variances`.
    pub fn new(estimate: [T; N], variances: [T; N]) -> Self {
        let mut covariance = [[T::zero(); N]; N];
        for (i, row) in covariance.iter_mut().enumerate() {
            row[i] = variances[i];
        }
        RecursiveRegression {
            estimate,
            covariance,
        }
    }

    /// An estimator with a full covariance (symmetric positive semi-definite; not checked).
    pub fn with_covariance(estimate: [T; N], covariance: [[T; N]; N]) -> Self {
        RecursiveRegression {
            estimate,
            covariance,
        }
    }

    /// The parameter estimate `x`.
    pub fn estimate(&self) -> &[T; N] {
        &self.estimate
    }

    /// The covariance `P` of the estimate.
    pub fn covariance(&self) -> &[[T; N]; N] {
        &self.covariance
    }

    /// Random-walk drift between groups: `P_ii += q_i`.
    pub fn add_process_noise(&mut self, noise: &[T; N]) {
        self.add_process_noise_to(0, noise);
    }

    /// Random-walk drift of some parameters: `P_ii += q_{i − first}` for `i` from `first` on
    /// (as many as `noise` holds; indices beyond `N` are ignored).
    ///
    /// ```
    /// use attitude::ahrs::regression::RecursiveRegression;
    /// let mut r = RecursiveRegression::<f64, 3>::new([0.0; 3], [1.0; 3]);
    /// r.add_process_noise_to(1, &[0.5, 0.25, 9.0]); // the third is beyond N: ignored
    /// let p = r.covariance();
    /// assert_eq!([p[0][0], p[1][1], p[2][2]], [1.0, 1.5, 1.25]);
    /// ```
    pub fn add_process_noise_to(&mut self, first: usize, noise: &[T]) {
        for (k, &q) in noise.iter().enumerate() {
            let i = first + k;
            if i >= N {
                return;
            }
            let p = self.covariance[i][i] + q;
            if p.is_valid() {
                self.covariance[i][i] = p;
            }
        }
    }

    /// Forgets parameter `i` and starts it afresh at `value` with variance `variance`,
    /// uncorrelated with the others (the marginal of the others is unchanged: their
    /// covariance keeps what they learnt, with or without the old parameter). An index beyond
    /// `N` changes nothing.
    pub fn restart_parameter(&mut self, i: usize, value: T, variance: T) {
        if i >= N {
            return;
        }
        for j in 0..N {
            self.covariance[i][j] = T::zero();
            self.covariance[j][i] = T::zero();
        }
        self.covariance[i][i] = variance;
        self.estimate[i] = value;
    }

    /// Moves parameter `i` by a known `delta` (a change of its definition: `x_i ← x_i + δ`,
    /// the covariance unchanged). An index beyond `N`, or a result that is not valid, changes
    /// nothing.
    pub fn shift_parameter(&mut self, i: usize, delta: T) {
        if i >= N {
            return;
        }
        let x = self.estimate[i] + delta;
        if x.is_valid() {
            self.estimate[i] = x;
        }
    }

    /// Keeps every variance at or above its floor: `P_ii ← max(P_ii, floor_i)`.
    pub fn floor_variances(&mut self, floor: &[T; N]) {
        for i in 0..N {
            if self.covariance[i][i] < floor[i] {
                self.covariance[i][i] = floor[i];
            }
        }
    }

    /// The chi-square distance the group would have, without updating: `Σ ν_j²/s_j` of the
    /// sequential form (equal to `νᵀ S⁻¹ ν`), computed on a copy.
    pub fn distance<const M: usize>(&self, rows: &[[T; N]; M], y: &[T; M], noise: T) -> Option<T> {
        let mut copy = *self;
        copy.sequential(rows, y, noise).ok()
    }

    /// Updates with the group `y_j = rowsⱼ · x + v_j` (variance `noise` each) unless its
    /// chi-square distance exceeds `gate`. Returns the distance. On `Err` the estimator is
    /// unchanged.
    pub fn update<const M: usize>(
        &mut self,
        rows: &[[T; N]; M],
        y: &[T; M],
        noise: T,
        gate: T,
    ) -> Result<T, Rejection<T>> {
        // in place; any `Err` restores the state before
        let before = *self;
        let result = match self.sequential(rows, y, noise) {
            Ok(d2) if !(d2 <= gate) => Err(Rejection::Outlier(d2)),
            Ok(_) if !self.is_valid() => Err(Rejection::Invalid),
            result => result,
        };
        if result.is_err() {
            *self = before;
        }
        result
    }

    /// The sequential scalar updates. [`Rejection::Outlier`] (carrying the type's infinity,
    /// saturated in fixed point) when an innovation is valid but its normalised square exceeds
    /// the type's range (it exceeds any gate the type can hold); [`Rejection::Invalid`] when a
    /// value is invalid.
    fn sequential<const M: usize>(
        &mut self,
        rows: &[[T; N]; M],
        y: &[T; M],
        noise: T,
    ) -> Result<T, Rejection<T>> {
        let zero = T::zero();
        let mut d2 = zero;
        for (h, &yj) in rows.iter().zip(y.iter()) {
            // u = P h, s = hᵀ u + r (at least r), ν = y − hᵀ x
            let mut u = [zero; N];
            let mut pred = zero;
            for i in 0..N {
                let mut acc = zero;
                for j in 0..N {
                    acc += self.covariance[i][j] * h[j];
                }
                u[i] = acc;
                pred += h[i] * self.estimate[i];
            }
            let mut s = noise;
            for i in 0..N {
                s += h[i] * u[i];
            }
            if !(s >= noise) {
                s = noise;
            }
            let nu = yj - pred;
            if !nu.is_valid() || !s.is_valid() {
                return Err(Rejection::Invalid);
            }
            // ν²/s as ν·(ν/s); where ν/s alone overflows (fixed point: |ν| > 128 s, s small)
            // but the distance may not, as ν²/s (ν² overflows only if the distance does)
            let w = nu / s;
            let term = if w.is_valid() { nu * w } else { (nu * nu) / s };
            d2 += term;
            if !term.is_valid() || !d2.is_valid() {
                return Err(Rejection::Outlier(T::from_f64(f64::INFINITY)));
            }
            for i in 0..N {
                let k = u[i] / s;
                self.estimate[i] += k * nu;
                for j in i..N {
                    let p = self.covariance[i][j] - k * u[j];
                    self.covariance[i][j] = p;
                    self.covariance[j][i] = p;
                }
            }
        }
        Ok(d2)
    }

    /// Changes to units `gain` times finer (`x ← gain x`, `P ← gain² P`) if every value
    /// stays valid (the variances non-negative); returns whether it did. In place: the values
    /// are checked first, then written.
    pub fn to_finer_units(&mut self, gain: T) -> bool {
        let g2 = gain * gain;
        let estimate_ok = self.estimate.iter().all(|&v| (v * gain).is_valid());
        let covariance_ok =
            self.covariance.iter().enumerate().all(|(i, row)| {
                row.iter().all(|&v| (v * g2).is_valid()) && row[i] * g2 >= T::zero()
            });
        if !(estimate_ok && covariance_ok) {
            return false;
        }
        for v in self.estimate.iter_mut() {
            *v *= gain;
        }
        for row in self.covariance.iter_mut() {
            for v in row.iter_mut() {
                *v *= g2;
            }
        }
        true
    }

    /// Are the estimate and the covariance valid numbers, with non-negative variances?
    pub fn is_valid(&self) -> bool {
        let mut ok = T::all_valid(&self.estimate);
        for (i, row) in self.covariance.iter().enumerate() {
            ok = ok && T::all_valid(row) && row[i] >= T::zero();
        }
        ok
    }
}
