//! Precision tracking: how far an integrated DCM drifts, per scalar type, integrator and
//! renormalisation policy, as the number of steps grows.
//!
//! [`drift_table`] integrates a rate sequence ([`RateInput`]) from `R₀ = I` with
//! [`Propagator<T, I>`](crate::integrate::Propagator) and, at each requested step count, reports
//! a [`DriftRow`]:
//!
//! * `orthonormality`: `‖RᵀR − I‖_F` of the stored `R` (evaluated in `f64` on the stored values,
//!   so it measures the matrix, not the type's rounding of the metric);
//! * `attitude_error`: the angle between the nearest rotation to `R` (its orthogonal polar
//!   factor, computed in `f64`) and the **true** attitude — closed form `Rexp(ω, NΔt)` for a
//!   constant rate, otherwise the product of exact `f64` increments `Rexp(ω_k, Δt)` (a
//!   reference whose own drift is that of `f64`, about `N·1e-16`);
//! * `f64_error`: the angle between `R` and the same integrator and policy run in `f64` on the
//!   same inputs: the precision lost to the type alone (zero for `T = f64`);
//! * `closed_form_orthonormality`: for [`ForwardEuler`](crate::integrate::ForwardEuler) on a
//!   constant rate without renormalisation, the exact `√2((1 + θ²)^N − 1)`.
//!
//! The rates and `Δt` enter as `f64` and are rounded to `T` once per step (as a user's data
//! would be), so the table shows the whole effect of the type, quantisation of `Δt` and `ω`
//! included. A fixed-point run that saturates stops there (`stopped_at`); later rows repeat its
//! last state with `valid = false`.
//!
//! No allocation: rows are handed to a callback, so the function runs on `no_std` targets.
//!
//! ```
//! use attitude::integrate::{Exponential, RenormPolicy};
//! use attitude::precision::{drift_table, RateInput, COURSE_CONSTANT_RATE};
//! use attitude::scalar::I8F24;
//! let mut rows = [None; 2];
//! let mut i = 0;
//! drift_table::<I8F24, Exponential>(
//!     &RateInput::Constant(COURSE_CONSTANT_RATE),
//!     0.02,
//!     RenormPolicy::never(),
//!     &[100, 1000],
//!     |row| { rows[i] = Some(*row); i += 1; },
//! );
//! let r = rows[1].unwrap();
//! assert_eq!(r.steps, 1000);
//! // without renormalisation I8F24 drifts by about 1.3 LSB (6e-8) per step
//! assert!(r.valid && r.orthonormality < 2e-4 && r.attitude_error < 1e-4);
//! ```

use crate::integrate::{Exponential, Integrator, Propagator, RenormPolicy};
use crate::sim::{CourseTrajectory, Rng};
use crate::so3::{
    determinant, orthonormality_error, rexp, rotation_angle_between, Matrix3, Vector3,
};
use crate::Real;

/// The constant rate of the course's open-loop oracle: `ω = (10, −20, 30) °/s`, in rad/s.
pub const COURSE_CONSTANT_RATE: [f64; 3] = [
    10.0 * core::f64::consts::PI / 180.0,
    -20.0 * core::f64::consts::PI / 180.0,
    30.0 * core::f64::consts::PI / 180.0,
];

/// The step counts of the published table: 10², 10³, 10⁴, 10⁵, 10⁶.
pub const DEFAULT_CHECKPOINTS: [u64; 5] = [100, 1_000, 10_000, 100_000, 1_000_000];

/// Where the body rates come from (all in rad/s).
#[derive(Clone, Copy)]
pub enum RateInput<'a> {
    /// A constant rate; the truth is the closed form `Rexp(ω, NΔt)`.
    Constant([f64; 3]),
    /// A new rate every step, each axis uniform in `[−max_rate, max_rate]`, from
    /// [`sim::Rng`](crate::sim::Rng) seeded with `seed`.
    Random {
        /// PRNG seed.
        seed: u64,
        /// Largest rate per axis, rad/s.
        max_rate: f64,
    },
    /// The true (noise-free) rates of [`CourseTrajectory`] (`seed` as there; the six-segment
    /// cycle repeats for long runs). Use its `Δt`, 0.02 s.
    Course {
        /// Trajectory seed.
        seed: u64,
    },
    /// Any sequence: the rate of step `k` (0-based).
    Custom(&'a dyn Fn(u64) -> [f64; 3]),
}

impl core::fmt::Debug for RateInput<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RateInput::Constant(w) => write!(f, "Constant({w:?})"),
            RateInput::Random { seed, max_rate } => {
                write!(f, "Random {{ seed: {seed}, max_rate: {max_rate} }}")
            }
            RateInput::Course { seed } => write!(f, "Course {{ seed: {seed} }}"),
            RateInput::Custom(_) => f.write_str("Custom(..)"),
        }
    }
}

impl RateInput<'_> {
    /// Short name for reports: `"constant"`, `"random"`, `"course"`, `"custom"`.
    pub fn name(&self) -> &'static str {
        match self {
            RateInput::Constant(_) => "constant",
            RateInput::Random { .. } => "random",
            RateInput::Course { .. } => "course",
            RateInput::Custom(_) => "custom",
        }
    }
}

/// One line of the drift table (see the module docs for each quantity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriftRow {
    /// Number of steps taken.
    pub steps: u64,
    /// `‖RᵀR − I‖_F` of the stored DCM.
    pub orthonormality: f64,
    /// Angle (rad) between the nearest rotation to `R` and the true attitude.
    pub attitude_error: f64,
    /// Angle (rad) between `R` and the same integrator and policy run in `f64`.
    pub f64_error: f64,
    /// `√2((1 + θ²)^N − 1)` for forward Euler, constant rate, no renormalisation.
    pub closed_form_orthonormality: Option<f64>,
    /// `false` once the run in `T` stopped (saturation or an invalid step).
    pub valid: bool,
    /// The step at which the run in `T` stopped, if it did.
    pub stopped_at: Option<u64>,
}

/// The nearest rotation (orthogonal polar factor) of `m` in `f64`, by the scaled Newton
/// iteration `X⁺ = (γX + X⁻ᵀ/γ)/2`, `γ = (‖X⁻¹‖_F/‖X‖_F)^½` (Higham), which converges in a
/// handful of iterations for any condition number. `None` when `det m ≤ 0` or not finite.
pub fn nearest_rotation_f64(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let fro = |a: &Matrix3<f64>| libm::sqrt(a.iter().map(|x| x * x).sum::<f64>());
    let mut x = *m;
    let s = fro(&x);
    if !(s > 0.0) || !s.is_finite() {
        return None;
    }
    x /= s;
    for _ in 0..100 {
        let d = determinant(&x);
        if !(d > 0.0) || !d.is_finite() {
            return None;
        }
        let (r1, r2, r3) = (x.row(0), x.row(1), x.row(2));
        let (a, b, c) = (r2.cross(&r3) / d, r3.cross(&r1) / d, r1.cross(&r2) / d);
        let inv_t = Matrix3::new(a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]);
        let g = libm::sqrt(fro(&inv_t) / fro(&x));
        let next = (x * g + inv_t / g) * 0.5;
        let step = fro(&(next - x));
        x = next;
        if step <= 4.0 * f64::EPSILON {
            break;
        }
    }
    Some(x)
}

fn to_f64<T: Real>(m: &Matrix3<T>) -> Matrix3<f64> {
    m.map(|e| e.to_f64())
}

fn rate_at(
    input: &RateInput<'_>,
    rng: &mut Rng,
    traj: &Option<CourseTrajectory>,
    k: u64,
) -> [f64; 3] {
    match input {
        RateInput::Constant(w) => *w,
        RateInput::Random { max_rate, .. } => [
            rng.uniform_in(-max_rate, *max_rate),
            rng.uniform_in(-max_rate, *max_rate),
            rng.uniform_in(-max_rate, *max_rate),
        ],
        RateInput::Course { .. } => match traj {
            Some(t) => {
                let w = t.rate((k % (t.len() as u64)) as usize);
                [w.x, w.y, w.z]
            }
            None => [0.0; 3],
        },
        RateInput::Custom(f) => f(k),
    }
}

/// Integrates `input` from `R₀ = I` with integrator `I` in scalar type `T` under `policy`, and
/// calls `row` once per entry of `checkpoints` (step counts, ascending; an entry not larger
/// than the previous one reports the same state again) with the [`DriftRow`] at that count.
///
/// `dt` is the step in seconds (rounded to `T` once; 0.02 s for the course inputs). The cost
/// is three propagations (in `T`, in `f64` with the same integrator, and the truth) per step up
/// to the last checkpoint.
pub fn drift_table<T: Real, I: Integrator>(
    input: &RateInput<'_>,
    dt: f64,
    policy: RenormPolicy,
    checkpoints: &[u64],
    mut row: impl FnMut(&DriftRow),
) {
    let seed = match input {
        RateInput::Random { seed, .. } => *seed,
        _ => 0,
    };
    let mut rng = Rng::new(seed);
    let traj = match input {
        RateInput::Course { seed } => Some(CourseTrajectory::new(*seed, false)),
        _ => None,
    };
    let constant = matches!(input, RateInput::Constant(_));
    let dt_t = T::from_f64(dt);
    let mut run = Propagator::new(Matrix3::<T>::identity(), I::default(), policy);
    let mut reference = Propagator::new(Matrix3::<f64>::identity(), I::default(), policy);
    let mut truth = Matrix3::<f64>::identity();
    let mut stopped_at: Option<u64> = None;
    let mut k: u64 = 0;
    for &target in checkpoints {
        while k < target {
            let w = rate_at(input, &mut rng, &traj, k);
            let wt = Vector3::new(T::from_f64(w[0]), T::from_f64(w[1]), T::from_f64(w[2]));
            if stopped_at.is_none() && run.step(&wt, dt_t).is_err() {
                stopped_at = Some(k);
            }
            let wf = Vector3::new(w[0], w[1], w[2]);
            // an f64 failure (overflow of an unrenormalised forward run) leaves it where it is
            let _ = reference.step(&wf, dt);
            if !constant {
                truth = Exponential.step(&truth, &wf, dt);
            }
            k += 1;
        }
        if constant {
            let w = rate_at(input, &mut rng, &traj, 0);
            truth = rexp(&Vector3::new(w[0], w[1], w[2]), dt * k as f64);
        }
        let r = to_f64(run.dcm());
        let attitude_error = match nearest_rotation_f64(&r) {
            Some(p) => rotation_angle_between(&p, &truth),
            None => core::f64::consts::PI,
        };
        let f64_error = match (
            nearest_rotation_f64(&r),
            nearest_rotation_f64(reference.dcm()),
        ) {
            (Some(a), Some(b)) => rotation_angle_between(&a, &b),
            _ => core::f64::consts::PI,
        };
        let closed_form_orthonormality = match input {
            RateInput::Constant(w) if I::NAME == "forward" && policy.every == 0 => {
                // θ of the increment the type actually applies: v = ω·Δt rounded in T
                let v =
                    Vector3::new(T::from_f64(w[0]), T::from_f64(w[1]), T::from_f64(w[2])) * dt_t;
                let th2: f64 = v.iter().map(|c| c.to_f64() * c.to_f64()).sum();
                Some(core::f64::consts::SQRT_2 * (libm::pow(1.0 + th2, k as f64) - 1.0))
            }
            _ => None,
        };
        row(&DriftRow {
            steps: k,
            orthonormality: orthonormality_error(&r),
            attitude_error,
            f64_error,
            closed_form_orthonormality,
            valid: stopped_at.is_none(),
            stopped_at,
        });
    }
}
