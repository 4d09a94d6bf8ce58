//! The error budgets the tests assert, per scalar type, in one table (as libm's test suite keeps
//! its ULP allowances: one row per checked quantity, one column per type, the reason beside it).
//!
//! A budget is in the unit its row names: `ε` is the type's resolution ([`Real::EPSILON_F64`]:
//! machine epsilon for floats, one LSB for fixed point); `ε/s` divides it by the sine of the
//! angle between the two reference directions (TRIAD's conditioning); degrees are an angle
//! against another type's result. Every bound was set from a measurement with a margin of at
//! least 2× on the largest value seen, except where the row says it is the target; the
//! row's reason gives the measurement and the argument.
//!
//! Not in the table: the kernels' own bounds (½ LSB exact rounding, 2 or 16 LSB trigonometry),
//! which `tests/scalar/oracles.rs` keeps beside its exact oracles because the fuzz target
//! shares that file, and the drift bounds, which `tests/integrate/drift.rs` derives from a
//! model of each integrator's growth instead of a constant.

use attitude::Real;

/// A quantity the tests bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// `rexp`: orthonormality and `|det − 1|` (ε).
    Rexp,
    /// `Euler::to_dcm`: orthonormality and `|det − 1|` (ε).
    EulerToDcm,
    /// `Quaternion::normalized` (`|‖q‖ − 1|`) and `Quaternion::to_dcm` orthonormality (ε).
    Quaternion,
    /// `orthogonalize`: orthonormality of the result (ε).
    Orthogonalize,
    /// `renormalize_premerlani`: residual beyond the second-order term `10·δ²` (ε).
    Premerlani,
    /// Euler round trip per angle, `err ≤ k·ε·(1 + 1/cos θ)` (ε).
    EulerRoundTrip,
    /// DCM-level round trips, Euler and quaternion (ε).
    DcmRoundTrip,
    /// `rotation_angle_between` against the exact angle of a known increment (ε).
    AngleBetween,
    /// TRIAD: orthonormality and `|det − 1|` of the result (ε/s).
    TriadOrthonormality,
    /// TRIAD: the anchor direction matched (ε/s).
    TriadAnchor,
    /// TRIAD: recovery of the true rotation from noise-free pairs (ε/s).
    TriadRecovery,
    /// TRIAD on the course trajectory: the anchor (the magnetometer) matched (ε).
    TriadCourseAnchor,
    /// The complementary filter's single-sensor feedback orthogonal to that sensor (ε).
    FeedbackOrthogonality,
    /// The complementary filter's DCM orthonormality over 33 300 updates, renormalising every 8
    /// (ε).
    RenormalisedOrthonormality,
    /// The misalignment solvers in reduced precision against their `f64` answer, `‖R − R₆₄‖_F`
    /// (ε).
    MisalignmentAgainstF64,
    /// `Ahrs` on a BROAD trial, every metric against the f32 run's (degrees).
    BroadAgainstF32,
    /// `Ahrs`'s inclination and heading after its first sample, against the truth (degrees).
    AhrsFirstSample,
    /// `Ahrs`'s `| |q|² − 1 |` after any accepted update of an arbitrary stream.
    AhrsUnitNorm,
}

/// One row: a budget per type (`None`: not checked in that type) and its reason.
struct Row {
    budget: Budget,
    f64: Option<f64>,
    f32: Option<f64>,
    /// I8F24, I16F16, I4F28.
    fixed32: Option<f64>,
    /// I16F48, I32F32.
    fixed64: Option<f64>,
    reason: &'static str,
}

const fn row(
    budget: Budget,
    [f64, f32, fixed32, fixed64]: [Option<f64>; 4],
    reason: &'static str,
) -> Row {
    Row {
        budget,
        f64,
        f32,
        fixed32,
        fixed64,
        reason,
    }
}

const fn all(k: f64) -> [Option<f64>; 4] {
    [Some(k), Some(k), Some(k), Some(k)]
}

const fn float_fixed(float: f64, fixed: f64) -> [Option<f64>; 4] {
    [Some(float), Some(float), Some(fixed), Some(fixed)]
}

/// The table. Floats: a few dozen operations, each rounded to ≤ 1 ulp (libm is faithful).
/// Fixed point: each product rounds to ½ LSB and `sin_cos` to ≤ 2 LSB, so elements carry a few
/// LSB. The so3 rows' measurements are over 50 000–200 000 random draws per property and type
/// (`cargo test --test so3 -- --ignored --nocapture measure` prints them).
const TABLE: &[Row] = &[
    row(
        Budget::Rexp,
        float_fixed(16.0, 32.0),
        "measured 8.5 (f64), 7.0 (f32), 16.3 (I8F24): 9 sums of 3 rounded products, and for \
         fixed point the 2-LSB trigonometry and the series",
    ),
    row(
        Budget::EulerToDcm,
        float_fixed(8.0, 16.0),
        "measured 3.4 (floats), 6.5 (fixed): three products of elementary rotations, each \
         sin_cos ≤ 2 LSB",
    ),
    row(
        Budget::Quaternion,
        float_fixed(40.0, 40.0),
        "measured 17.2 (floats), 19.1 (fixed): the norm ≤ 2 ε off after one division per \
         component, and the DCM's 1 − 2(y² + z²) quadruples it",
    ),
    row(
        Budget::Orthogonalize,
        float_fixed(8.0, 16.0),
        "measured 3.3 (floats), 5.7 (fixed): Newton stops when a step is ≤ 16 ε, the residual \
         is a few ε",
    ),
    row(
        Budget::Premerlani,
        float_fixed(8.0, 16.0),
        "measured 2.2 (floats), 5.1 (fixed)",
    ),
    row(
        Budget::EulerRoundTrip,
        float_fixed(4.0, 4.0),
        "measured 1.06 (floats), 1.5 (fixed); yaw and roll lose conditioning as 1/cos θ near the \
         gimbal lock, which the form of the bound carries",
    ),
    row(
        Budget::DcmRoundTrip,
        float_fixed(10.0, 16.0),
        "measured 4.5 (floats), 7.9 (fixed): angles of matrices with a few-ε element errors",
    ),
    row(
        Budget::AngleBetween,
        float_fixed(8.0, 16.0),
        "measured 4.0 (floats), 6.5 (fixed)",
    ),
    row(
        Budget::TriadOrthonormality,
        float_fixed(16.0, 48.0),
        "measured 6.5 (floats), 21.6 (I32F32) over 50 000 draws",
    ),
    row(
        Budget::TriadAnchor,
        float_fixed(6.0, 16.0),
        "measured 2.5 (floats), 6.4 (I32F32) over 50 000 draws",
    ),
    row(
        Budget::TriadRecovery,
        float_fixed(6.0, 32.0),
        "measured 1.9 (floats), 12.5 (I16F16) over 50 000 draws",
    ),
    row(
        Budget::TriadCourseAnchor,
        [Some(2.0), Some(3.0), Some(4.0), Some(4.0)],
        "R r₁ = Σ tᵢ (sᵢ·r₁) with s₁ = r̂₁: 2–3 roundings of 1 ulp in floats; in fixed point each \
         of the 9 products and the sums round by ≤ ½ LSB, plus the normalisation (isqrt, 1 LSB) \
         of each triad vector. Measured 1 ulp (f32), 2 LSB (I8F24, I16F48)",
    ),
    row(
        Budget::FeedbackOrthogonality,
        all(4.0),
        "e = û × (R v) is orthogonal to û by construction; the dot product of a cross product \
         with one of its factors is a few roundings of the product's magnitude (≤ 1). Measured \
         0.26 (floats), 1.4 (I8F24), 1.3 (I16F48)",
    ),
    row(
        Budget::RenormalisedOrthonormality,
        [None, Some(16.0), Some(64.0), None],
        "the growth between two renormalisations (8 updates × ~0.2 ε, or ~0.6 LSB: fixed-point \
         rounding of the matrix product is biased) plus the rounding of the renormalisation \
         itself, times 2–3. Measured 6.9 (f32), 21 (I8F24); without renormalisation 533 and \
         20 497",
    ),
    row(
        Budget::MisalignmentAgainstF64,
        [None, Some(300.0), Some(300.0), Some(300.0)],
        "stopping when the update falls below the 16 ε tolerance leaves up to tol·ρ/(1 − ρ) = \
         64 ε (contraction ρ ≈ 0.8), and one iteration's rounding (≈ 10 ε) is amplified by \
         1/(1 − ρ) = 5: ≈ 115 ε. Measured 75 (f32), 45–95 (I8F24), 70 (I16F48)",
    ),
    row(
        Budget::BroadAgainstF32,
        [Some(0.01), None, Some(0.05), None],
        "the issue's cross-type targets (f64 within 0.01°, I8F24 within 0.05° of f32); the \
         filters differ only by rounding, measured below 0.002°",
    ),
    row(
        Budget::AhrsFirstSample,
        [Some(1e-9), Some(2e-4), Some(2e-3), None],
        "the running-mean gains start at 1, so the first sample sets the orientation: its \
         rounding through a few rotations and one square root; 24 fraction bits in I8F24, and \
         the first correction is a large rotation",
    ),
    row(
        Budget::AhrsUnitNorm,
        [Some(1e-9), Some(1e-5), Some(1e-3), None],
        "each sample's strapdown product carries the previous quaternion's Newton factor \
         (3 − |q|²)/2, and each correction one Newton step, so the norm stays within a few \
         roundings of 1; the bounds leave room for the large rotations (rates to 30 rad/s, \
         steps to 0.1 s) of arbitrary streams",
    ),
];

/// The column of `T` in the table.
fn column<T: Real>(row: &Row) -> Option<f64> {
    match T::NAME {
        "f64" => row.f64,
        "f32" => row.f32,
        "I8F24" | "I16F16" | "I4F28" => row.fixed32,
        "I16F48" | "I32F32" => row.fixed64,
        other => panic!("no budget column for the type {other}"),
    }
}

/// The budget of `quantity` in the type `T`. Panics (a broken test, not a failed check) when the
/// table has no such row or does not check that type.
pub fn budget<T: Real>(quantity: Budget) -> f64 {
    let row = TABLE
        .iter()
        .find(|r| r.budget == quantity)
        .unwrap_or_else(|| panic!("no budget row for {quantity:?}"));
    column::<T>(row).unwrap_or_else(|| panic!("{quantity:?} has no budget for {}", T::NAME))
}

/// The reason of `quantity`'s budget, for failure messages.
pub fn reason(quantity: Budget) -> &'static str {
    TABLE
        .iter()
        .find(|r| r.budget == quantity)
        .map_or("no reason recorded", |r| r.reason)
}

/// `Ok` when `value ≤ budget::<T>(quantity)`, else the failure message with the budget's reason.
/// NaN fails.
pub fn within<T: Real>(quantity: Budget, value: f64) -> Result<(), String> {
    let bound = budget::<T>(quantity);
    if value <= bound {
        Ok(())
    } else {
        Err(format!(
            "{quantity:?} in {}: {value:e} > budget {bound:e} ({})",
            T::NAME,
            reason(quantity)
        ))
    }
}

/// Every row is unique and every budget is finite and non-negative.
#[test]
fn budget_table_is_well_formed() {
    for (i, r) in TABLE.iter().enumerate() {
        assert!(
            TABLE[i + 1..].iter().all(|s| s.budget != r.budget),
            "{:?} twice",
            r.budget
        );
        for v in [r.f64, r.f32, r.fixed32, r.fixed64].into_iter().flatten() {
            assert!(v.is_finite() && v >= 0.0, "{:?}: {v}", r.budget);
        }
        assert!(!r.reason.is_empty());
    }
}
