//! The course lab's simulated trajectory (UCSC ECE 167 `CreateTrajectoryData`, restated).

use super::Rng;
use crate::so3::{rexp, Euler, Matrix3, Vector3};

/// Course gyro scale: `(2^15 − 1)/250 = 131.068` counts per °/s (16 bit, ±250 °/s).
pub const COURSE_GYRO_COUNTS_PER_DPS: f64 = 131.068;
/// Course magnetic field in NED, nT: `[22770, 5329, 41510.2]` (|He| = 47 644 nT, dip 60.6°).
pub const COURSE_HE_NT: [f64; 3] = [22770.0, 5329.0, 41510.2];

/// One simulated sample. Row `i` holds the true attitude `R_i`; the gyro sample is the rate that
/// carries `R_i` to `R_{i+1}` (the course's indexing).
#[derive(Clone, Copy, Debug)]
pub struct CourseSample {
    /// Time `i·Δt`, s.
    pub t: f64,
    /// True DCM `R_i` (NED → body).
    pub r_true: Matrix3<f64>,
    /// True Euler angles of `R_i`.
    pub euler_true: Euler<f64>,
    /// Gravity direction in body, `R_i Ge` (+ noise), not renormalised: the course's
    /// "accelerometer" reads `[0, 0, +1]` when level.
    pub acc: Vector3<f64>,
    /// Field direction in body, `R_i Hu` (+ noise), not renormalised.
    pub mag: Vector3<f64>,
    /// Gyro counts `floor(scale·(ω_deg + b + n))`.
    pub gyro_counts: [i32; 3],
    /// True body rate ω_i, rad/s (un-quantised, no bias, no noise).
    pub omega_true: Vector3<f64>,
}

impl CourseSample {
    /// The gyro reading in rad/s, from the counts: `counts / scale · π/180`.
    pub fn gyro_rad_s(&self) -> Vector3<f64> {
        let k = core::f64::consts::PI / 180.0 / COURSE_GYRO_COUNTS_PER_DPS;
        Vector3::new(
            self.gyro_counts[0] as f64 * k,
            self.gyro_counts[1] as f64 * k,
            self.gyro_counts[2] as f64 * k,
        )
    }
}

/// The course trajectory: segments of 555 samples at 50 Hz, each 1 s rest, a 180° rotation
/// (0.5 s smoothstep `3x² − 2x³` ramp up, 3 s at 180/3.5 °/s per active axis, 0.5 s ramp down),
/// 1 s rest, the same rotation backwards, 1 s rest. Segment axes cycle through
/// `[0,0,w] [0,w,0] [w,0,0] [w,0,−w] [0,−w,w] [−w,w,0]` (six segments, 66.6 s; longer runs repeat
/// the cycle). Noise (when enabled): gyro bias uniform ±5 °/s per axis (constant), gyro noise
/// N(0, 0.1²) °/s, accelerometer N(0, 0.008²), magnetometer N(0, 0.01²) per component.
///
/// ```
/// use attitude::sim::CourseTrajectory;
/// let traj = CourseTrajectory::new(167, true);
/// assert_eq!(traj.len(), 3330);
/// let last = traj.iter().last().unwrap();
/// assert!((last.t - 66.58).abs() < 1e-9);
/// ```
#[derive(Clone, Debug)]
pub struct CourseTrajectory {
    /// Sample interval, s (course: 0.02).
    pub dt: f64,
    /// Number of samples (course: 3330 = six segments).
    pub samples: usize,
    /// Add bias and noise.
    pub noisy: bool,
    /// Initial attitude `R_0`.
    pub r0: Matrix3<f64>,
    /// Constant gyro bias, °/s.
    pub gyro_bias_dps: Vector3<f64>,
    /// Gyro noise standard deviation, °/s.
    pub gyro_noise_dps: f64,
    /// Accelerometer noise standard deviation per component.
    pub acc_noise: f64,
    /// Magnetometer noise standard deviation per component.
    pub mag_noise: f64,
    /// Gravity direction in NED (course `Ge = [0, 0, 1]`).
    pub gravity_ned: Vector3<f64>,
    /// Unit field direction in NED (course `He/|He|`).
    pub field_ned: Vector3<f64>,
    seed: u64,
}

/// Samples per segment: 51 rest + 201 rotation + 51 rest + 201 rotation + 51 rest.
const SEGMENT: usize = 555;
/// Segment axes (signs of `[p, q, r]`).
const AXES: [[f64; 3]; 6] = [
    [0.0, 0.0, 1.0],
    [0.0, 1.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 0.0, -1.0],
    [0.0, -1.0, 1.0],
    [-1.0, 1.0, 0.0],
];

impl CourseTrajectory {
    /// The six-segment course trajectory with a random initial attitude
    /// (`R0 = Rexp(u, 1)`, `u` uniform in [−π, π]³) and, if `noisy`, a random bias, both drawn
    /// from `seed`.
    pub fn new(seed: u64, noisy: bool) -> Self {
        let mut rng = Rng::new(seed);
        let u = Vector3::new(
            rng.uniform_in(-core::f64::consts::PI, core::f64::consts::PI),
            rng.uniform_in(-core::f64::consts::PI, core::f64::consts::PI),
            rng.uniform_in(-core::f64::consts::PI, core::f64::consts::PI),
        );
        let b = Vector3::new(
            10.0 * (rng.uniform() - 0.5),
            10.0 * (rng.uniform() - 0.5),
            10.0 * (rng.uniform() - 0.5),
        );
        let he = Vector3::new(COURSE_HE_NT[0], COURSE_HE_NT[1], COURSE_HE_NT[2]);
        let hn = libm::sqrt(he.dot(&he));
        CourseTrajectory {
            dt: 0.02,
            samples: 6 * SEGMENT,
            noisy,
            r0: rexp(&u, 1.0),
            gyro_bias_dps: if noisy { b } else { Vector3::zeros() },
            gyro_noise_dps: 0.1,
            acc_noise: 0.008,
            mag_noise: 0.01,
            gravity_ned: Vector3::new(0.0, 0.0, 1.0),
            field_ned: he / hn,
            seed: seed.wrapping_add(0x5EED),
        }
    }

    /// The same trajectory with `n` samples (repeating the six-segment cycle).
    pub fn with_samples(mut self, n: usize) -> Self {
        self.samples = n;
        self
    }

    /// The same trajectory starting from `r0`.
    pub fn with_r0(mut self, r0: Matrix3<f64>) -> Self {
        self.r0 = r0;
        self
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// The true body rate (rad/s) of sample `i`.
    pub fn rate(&self, i: usize) -> Vector3<f64> {
        let seg = (i / SEGMENT) % AXES.len();
        let j = i % SEGMENT;
        let w = (180.0 / 3.5f64).to_radians();
        // 51 rest, 201 forward (j = 51..=251), 51 rest, 201 backward (303..=503), 51 rest
        let (k, sign) = if (51..=251).contains(&j) {
            (j - 51, 1.0)
        } else if (303..=503).contains(&j) {
            (j - 303, -1.0)
        } else {
            return Vector3::zeros();
        };
        let t = k as f64 * self.dt;
        let smooth = |x: f64| x * x * (3.0 - 2.0 * x);
        let f = if t < 0.5 {
            smooth(t / 0.5)
        } else if t <= 3.5 {
            1.0
        } else {
            smooth(((4.0 - t) / 0.5).max(0.0))
        };
        let a = AXES[seg];
        Vector3::new(a[0], a[1], a[2]) * (sign * w * f)
    }

    /// The samples, generated lazily.
    pub fn iter(&self) -> CourseIter<'_> {
        CourseIter {
            traj: self,
            i: 0,
            r: self.r0,
            rng: Rng::new(self.seed),
        }
    }
}

/// Iterator over [`CourseTrajectory`] samples.
#[derive(Clone, Debug)]
pub struct CourseIter<'a> {
    traj: &'a CourseTrajectory,
    i: usize,
    r: Matrix3<f64>,
    rng: Rng,
}

impl Iterator for CourseIter<'_> {
    type Item = CourseSample;

    fn next(&mut self) -> Option<CourseSample> {
        let tr = self.traj;
        if self.i >= tr.samples {
            return None;
        }
        let w = tr.rate(self.i);
        let mut acc = self.r * tr.gravity_ned;
        let mut mag = self.r * tr.field_ned;
        let mut counts = [0i32; 3];
        let wd = w * (180.0 / core::f64::consts::PI);
        for k in 0..3 {
            let mut dps = wd[k];
            if tr.noisy {
                dps += tr.gyro_bias_dps[k] + tr.gyro_noise_dps * self.rng.normal();
            }
            counts[k] = libm::floor(COURSE_GYRO_COUNTS_PER_DPS * dps) as i32;
        }
        if tr.noisy {
            for k in 0..3 {
                acc[k] += tr.acc_noise * self.rng.normal();
                mag[k] += tr.mag_noise * self.rng.normal();
            }
        }
        let sample = CourseSample {
            t: self.i as f64 * tr.dt,
            r_true: self.r,
            euler_true: Euler::from_dcm(&self.r).unwrap_or_default(),
            acc,
            mag,
            gyro_counts: counts,
            omega_true: w,
        };
        self.r = rexp(&w, tr.dt) * self.r;
        self.i += 1;
        Some(sample)
    }
}
