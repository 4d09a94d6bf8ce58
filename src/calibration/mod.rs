//! Sensor calibration: the accelerometer–magnetometer misalignment and the ellipsoid fit.
//!
//! * [`misalignment`]: the course's iterated Wahba solver (and a Gauss–Newton solver of the same
//!   problem) for the rotation between the primary (accelerometer) and secondary (magnetometer)
//!   axes: measured secondary `= R_mis ·` true secondary, aligned magnetometer `= R_misᵀ m`.
//! * [`ellipsoid`]: iterated least-squares ellipsoid calibration (Dorveaux et al. 2009),
//!   `x̂ = A x + B` with `|x̂| ≈ 1`.

pub mod ellipsoid;
pub mod misalignment;
