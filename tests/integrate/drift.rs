//! Drift and precision tracking (issue #5, item 1): per scalar type (f64, f32, I8F24, I16F16,
//! I16F48) × integrator (forward, exponential) × renormalisation policy (never, Premerlani every
//! 10 steps, orthogonal projection every 10 steps) × input (constant rate, seeded random rates,
//! the course trajectory), orthonormality error and attitude error against the exact or `f64`
//! reference, from [`attitude::precision::drift_table`].
//!
//! * Default run (`cargo test --test integrate drift::`): 10², 10³, 10⁴ steps.
//! * Long run, opt-in: `cargo test --release --test integrate -- --ignored drift::` adds 10⁵ and 10⁶ steps
//!   (about 35 s on one core) and asserts the same bounds; `--nocapture` prints the table
//!   (measured values: tests/integrate/drift_table.md).
//!
//! Inputs, all at Δt = 0.02 s (the course's 50 Hz), from `R₀ = I`:
//! * constant `ω = (10, −20, 30) °/s` (θ = |ω|Δt = 0.01306 rad per step);
//! * random: each axis uniform in ±1 rad/s, a new draw every step, seed 5 (θ ≤ 0.0346);
//! * course: the true rates of `sim::CourseTrajectory` (seed 167), six 180° out-and-back
//!   manoeuvres per 3330-sample cycle, repeated (two axes at 51.4 °/s: θ ≤ 0.0254).
//!
//! Every bound is `bound(...)` below, each term with its reason. `ε` is the type's resolution
//! (`Real::EPSILON_F64`). The constants were set from the measured table (printed by the long
//! run) with a margin of at least 2× on the worst measured case in the fixed-point formats; for
//! floats the N-linear terms are conservative (their rounding errors mostly add like √N).

use attitude::integrate::{Exponential, ForwardEuler, Integrator, RenormMethod, RenormPolicy};
use attitude::precision::{drift_table, DriftRow, RateInput, COURSE_CONSTANT_RATE};
use attitude::scalar::{I16F16, I16F48, I8F24};
use attitude::Real;
use std::f64::consts::PI;

const DT: f64 = 0.02;
const RANDOM_MAX: f64 = 1.0;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Input {
    Constant,
    Random,
    Course,
}

impl Input {
    fn rate_input(self) -> RateInput<'static> {
        match self {
            Input::Constant => RateInput::Constant(COURSE_CONSTANT_RATE),
            Input::Random => RateInput::Random {
                seed: 5,
                max_rate: RANDOM_MAX,
            },
            Input::Course => RateInput::Course { seed: 167 },
        }
    }
    /// Largest rotation per step, rad.
    fn theta_max(self) -> f64 {
        match self {
            Input::Constant => {
                let w = COURSE_CONSTANT_RATE;
                (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt() * DT
            }
            Input::Random => 3f64.sqrt() * RANDOM_MAX * DT,
            Input::Course => 2f64.sqrt() * (180.0f64 / 3.5).to_radians() * DT,
        }
    }
}

fn policies() -> [(&'static str, RenormPolicy); 3] {
    [
        ("never", RenormPolicy::never()),
        (
            "premerlani/10",
            RenormPolicy::every(10, RenormMethod::PremerlaniBizard),
        ),
        (
            "orthogonal/10",
            RenormPolicy::every(10, RenormMethod::Orthogonal),
        ),
    ]
}

/// The asserted limits for one row.
#[derive(Debug)]
struct Bound {
    /// Upper limit of `orthonormality`.
    orth: f64,
    /// Upper limit of `attitude_error` (rad), `None` where only the closed form applies.
    att: f64,
    /// Upper limit of `f64_error` (rad).
    prec: f64,
}

/// Precision lost to the type alone, rad, after `n` steps (the `f64_error` limit):
/// * `θ_path · δdt`: `Δt` is rounded to the type once, so every rotation is scaled by
///   `1 + δdt` (δdt = 2.1e-4 for I16F16, 9.5e-7 for I8F24); bounded by the path length
///   `n·θ_max`;
/// * `1.5·n·ε`: rounding of the increment and of the rates, coherent from step to step
///   (measured ≤ 0.65·n·ε in I8F24, forward and exponential alike);
/// * `16ε`: the floor of the metric (nearest rotation of a matrix with few-ε elements).
fn precision<T: Real>(input: Input, n: f64) -> f64 {
    let eps = T::EPSILON_F64;
    let ddt = ((T::from_f64(DT).to_f64() - DT) / DT).abs();
    (n * input.theta_max() * ddt + 1.5 * n * eps + 16.0 * eps).min(PI)
}

fn bound<T: Real, I: Integrator>(input: Input, policy: RenormPolicy, n: u64) -> Bound {
    let eps = T::EPSILON_F64;
    let nf = n as f64;
    let th = input.theta_max();
    let forward = I::NAME == "forward";
    let prec = precision::<T>(input, nf);
    // Orthonormality
    let orth = match (forward, policy.every, policy.method) {
        // Exponential, never renormalised: each step's rounding adds ≲ 1.3ε of scale error
        // (measured 1.29·n·ε in I8F24 at 10⁶, 2.3·n·ε at 10² including the start-up), and once
        // n·ε is no longer small the scale error feeds back (I16F16 at 10⁶: 5.3e3).
        (false, 0, _) => 8.0 * eps + 5.0 * nf * eps * (0.5 * nf * eps).exp(),
        // Renormalised every 10 steps: reset to the renormaliser's floor (≤ 6ε, prop_so3) plus
        // ≤ 10 steps of drift (≤ 13ε): measured ≤ 4.2ε at the checkpoints.
        (false, _, _) => 32.0 * eps,
        // Forward, never: each step multiplies the largest singular value² by ≤ 1 + θ_max², so
        // ‖RᵀR − I‖_F ≤ √3((1 + θ_max²)^n − 1) (the constant rate meets √2(…) exactly, checked
        // separately against the closed form).
        (true, 0, _) => 3f64.sqrt() * ((1.0 + th * th).powf(nf) - 1.0) * 1.01 + 32.0 * eps,
        // Forward + Premerlani every 10: 10 steps inflate by δ ≈ √2((1 + θ²)^10 − 1), and the
        // first-order renormaliser leaves O(δ²) (measured 6.3e-6 for the constant rate, bound
        // 4·δ² = 2.3e-5).
        (true, _, RenormMethod::PremerlaniBizard) => {
            let d = 2f64.sqrt() * ((1.0 + th * th).powi(10) - 1.0);
            4.0 * d * d + 32.0 * eps
        }
        // Forward + orthogonal projection every 10: back to a rotation (measured ≤ 4.2ε).
        (true, _, RenormMethod::Orthogonal) => 32.0 * eps,
    };
    // Attitude error against the truth
    let att = if forward {
        // Forward's polar factor turns by atan θ instead of θ per step: n(θ − atan θ) ≤ n·θ³/3,
        // doubled for Premerlani's first-order correction (measured 2.07 rad at 10⁶ on the
        // course, n·θ_max³/3 = 5.5); 4e-3 covers Premerlani's start-up transient (measured
        // 3.8e-3 at 10²).
        (2.0 * nf * th.powi(3) / 3.0 + 4e-3 + prec).min(PI)
    } else {
        // The exponential is exact for piecewise-constant rates: only the type's precision
        // (the reference's own f64 drift is ≤ 3e-12 at 10⁶, inside 16ε for every type but
        // f64, for which `f64_error` is 0 and the truth is 3e-12 away: 1e-11 added).
        prec + 1e-11
    };
    Bound { orth, att, prec }
}

fn check_rows<T: Real, I: Integrator>(
    input: Input,
    pname: &str,
    policy: RenormPolicy,
    rows: &[DriftRow],
) {
    let eps = T::EPSILON_F64;
    for r in rows {
        let b = bound::<T, I>(input, policy, r.steps);
        let what = format!(
            "{} {} {:?} {} N={}: {:?} vs {:?}",
            T::NAME,
            I::NAME,
            input,
            pname,
            r.steps,
            r,
            b
        );
        for x in [r.orthonormality, r.attitude_error, r.f64_error] {
            assert!(!x.is_nan(), "NaN in {what}");
        }
        assert!(
            r.attitude_error <= PI + 1e-12 && r.f64_error <= PI + 1e-12,
            "{what}"
        );
        if !r.valid {
            // Only an unrenormalised forward run may stop (its matrix grows without bound):
            // the largest singular value grows by ≤ √(1 + θ_max²) per step, so no element can
            // reach the type's maximum before 2·ln(MAX)/ln(1 + θ_max²) steps.
            assert!(I::NAME == "forward" && policy.every == 0, "stopped: {what}");
            let th = input.theta_max();
            let n_min = 2.0 * T::MAX_F64.ln() / (1.0 + th * th).ln();
            let s = r.stopped_at.unwrap() as f64;
            assert!(s >= 0.95 * n_min, "stopped at {s} < {n_min}: {what}");
            if input == Input::Constant {
                // … and for the constant rate the elements grow exactly like (1 + θ²)^{n/2}:
                // the stop is within 10% of the predicted step.
                assert!(s <= 1.1 * n_min, "stopped late, {s} > {n_min}: {what}");
            }
            continue;
        }
        assert!(r.orthonormality <= b.orth, "orthonormality: {what}");
        assert!(r.attitude_error <= b.att, "attitude: {what}");
        assert!(r.f64_error <= b.prec, "precision: {what}");
        if let Some(cf) = r.closed_form_orthonormality {
            // Forward, constant rate, never renormalised: ‖RᵀR − I‖_F = √2((1 + θ²)^N − 1)
            // exactly (θ of the increment the type applies); the rounding of the elements adds
            // ≤ N·ε·(1 + cf) (measured 0.6·N·ε·cf in f64 at 10⁴, 0.07·N·ε in f32 at 10², 2e-4·cf
            // in I16F16 at 10⁵ where N·ε = 1.5).
            let dev = (r.orthonormality - cf).abs();
            let lim = r.steps as f64 * eps * (1.0 + cf) + 1e-12 * cf;
            assert!(dev <= lim, "closed form, deviation {dev} > {lim}: {what}");
            // and the attitude error is n(θ − atan θ) exactly (polar factor of the product)
            let th = input.theta_max();
            let want = r.steps as f64 * (th - th.atan());
            let want = want.rem_euclid(2.0 * PI);
            let want = if want > PI { 2.0 * PI - want } else { want };
            assert!(
                (r.attitude_error - want).abs() <= b.prec + 1e-9,
                "forward closed-form angle {want}: {what}"
            );
        }
    }
}

fn run<T: Real, I: Integrator>(checkpoints: &[u64], print: bool) {
    for input in [Input::Constant, Input::Random, Input::Course] {
        for (pname, policy) in policies() {
            let mut rows = Vec::new();
            drift_table::<T, I>(&input.rate_input(), DT, policy, checkpoints, |r| {
                rows.push(*r)
            });
            assert_eq!(rows.len(), checkpoints.len());
            if print {
                for r in &rows {
                    println!(
                        "| {:6} | {:11} | {:8} | {:13} | {:>7} | {:9.3e} | {:9.3e} | {:9.3e} | {} |",
                        T::NAME,
                        I::NAME,
                        format!("{input:?}").to_lowercase(),
                        pname,
                        r.steps,
                        r.orthonormality,
                        r.attitude_error,
                        r.f64_error,
                        match r.stopped_at {
                            Some(s) => format!("saturated at step {s}"),
                            None => String::new(),
                        }
                    );
                }
            }
            check_rows::<T, I>(input, pname, policy, &rows);
        }
    }
}

fn all_types(checkpoints: &[u64], print: bool) {
    if print {
        println!("| type | integrator | input | renormalisation | steps | ‖RᵀR−I‖_F | attitude error (rad) | vs f64 run (rad) | note |");
        println!("|---|---|---|---|---:|---:|---:|---:|---|");
    }
    macro_rules! each {
        ($($t:ty),*) => {$(
            run::<$t, ForwardEuler>(checkpoints, print);
            run::<$t, Exponential>(checkpoints, print);
        )*};
    }
    each!(f64, f32, I8F24, I16F16, I16F48);
}

/// 10², 10³, 10⁴ steps: every type, integrator, policy and input against its bound.
#[test]
fn drift_short_horizons() {
    all_types(&[100, 1_000, 10_000], false);
}

/// 10² … 10⁶ steps (opt-in: `cargo test --release --test integrate -- --ignored --nocapture drift::`);
/// prints the full table in Markdown.
#[test]
#[ignore]
fn drift_long_horizons() {
    all_types(&[100, 1_000, 10_000, 100_000, 1_000_000], true);
}

/// The table's f64 exponential row against the course's published long-run figure (issue #2:
/// 10⁶ exponential steps drift less than the course code did without renormalisation,
/// 1.15e-10). Opt-in with the long run.
#[test]
#[ignore]
fn f64_exponential_1e6_beats_course() {
    let mut last = None;
    drift_table::<f64, Exponential>(
        &RateInput::Constant(COURSE_CONSTANT_RATE),
        DT,
        RenormPolicy::never(),
        &[1_000_000],
        |r| last = Some(*r),
    );
    let r = last.unwrap();
    assert!(r.orthonormality < 1.15e-10, "{r:?}");
}
