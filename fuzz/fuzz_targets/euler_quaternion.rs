//! Euler ↔ DCM ↔ quaternion conversions on arbitrary inputs in every scalar type. Properties:
//! * `Euler::from_dcm` / `Quaternion::from_dcm` of **any** matrix (raw bit patterns for fixed
//!   point, any `f64` for floats): `Err(NonFinite)` exactly when an element is invalid; otherwise
//!   valid angles with `|ψ|, |φ| ≤ π`, `|θ| ≤ π/2`; a quaternion, when returned, is valid, has
//!   `w ≥ 0` and unit norm within 40ε (prop_so3's bound);
//! * any angles: `Euler::to_dcm` is a rotation (16ε), and the DCM-level round trips through
//!   Euler angles and quaternions reproduce it within 16ε (prop_so3's bounds; every pitch,
//!   gimbal lock included);
//! * any quaternion: `normalized` is `Ok` with unit norm (40ε) or a typed error.
#![no_main]

use arbitrary::Arbitrary;
use attitude::so3::{rotation_angle_between, Euler, Matrix3, Quaternion};
use attitude::{Error, Real};
use attitude_fuzz::{det, mf, orth, with_type, Num};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    ty: u8,
    raw_matrix: [u64; 9],
    use_raw: bool,
    matrix: [Num; 9],
    angles: [Num; 3],
    quat: [Num; 4],
}

trait FromRaw: Real {
    fn from_raw(b: u64) -> Self;
}
impl FromRaw for f64 {
    fn from_raw(b: u64) -> Self {
        f64::from_bits(b)
    }
}
impl FromRaw for f32 {
    fn from_raw(b: u64) -> Self {
        f32::from_bits(b as u32)
    }
}
impl<F: fixed::types::extra::LeEqU32 + Send + Sync + 'static> FromRaw
    for attitude::scalar::Fx32<F>
{
    fn from_raw(b: u64) -> Self {
        Self::from_bits(b as i32)
    }
}
impl<F: fixed::types::extra::LeEqU64 + Send + Sync + 'static> FromRaw
    for attitude::scalar::Fx64<F>
{
    fn from_raw(b: u64) -> Self {
        Self::from_bits(b as i64)
    }
}

fn unit_norm<T: Real>(q: &Quaternion<T>) -> f64 {
    let n = q
        .to_array()
        .iter()
        .map(|c| c.to_f64().powi(2))
        .sum::<f64>()
        .sqrt();
    (n - 1.0).abs() / T::EPSILON_F64
}

fn run<T: FromRaw>(inp: &Input) {
    // 1. any matrix
    let m: Matrix3<T> = if inp.use_raw {
        Matrix3::from_iterator(inp.raw_matrix.iter().map(|b| T::from_raw(*b)))
    } else {
        Matrix3::from_iterator(inp.matrix.iter().map(|x| T::from_f64(x.get())))
    };
    let valid = m.iter().all(|e| e.is_valid());
    match Euler::from_dcm(&m) {
        Err(Error::NonFinite) => assert!(!valid, "valid matrix rejected"),
        Err(e) => panic!("Euler::from_dcm: unexpected {e}"),
        Ok(a) => {
            assert!(valid, "invalid matrix accepted");
            for (x, lim) in [(a.yaw, T::PI), (a.pitch, T::FRAC_PI_2), (a.roll, T::PI)] {
                assert!(x.is_valid() && x.abs() <= lim, "angle {x} beyond {lim}");
            }
        }
    }
    match Quaternion::from_dcm(&m) {
        Ok(q) => {
            assert!(valid, "quaternion from an invalid matrix");
            assert!(
                q.to_array().iter().all(|c| c.is_valid()) && q.w >= T::zero(),
                "{q:?}"
            );
            assert!(
                unit_norm(&q) <= 40.0,
                "from_dcm: |‖q‖ − 1| = {} ε",
                unit_norm(&q)
            );
        }
        Err(Error::NonFinite) if !valid => {}
        Err(Error::ZeroVector) | Err(Error::NonFinite) => {}
        Err(e) => panic!("Quaternion::from_dcm: unexpected {e}"),
    }

    // 2. any angles (only representable ones: from_f64 saturates; |angle| ≤ 1e4 rad keeps the
    //    float argument reduction exact enough)
    let a = [
        inp.angles[0].get(),
        inp.angles[1].get(),
        inp.angles[2].get(),
    ];
    if a.iter()
        .all(|x| x.is_finite() && x.abs() < T::MAX_F64 * 0.5 && x.abs() <= 1e4)
    {
        let e = Euler::new(T::from_f64(a[0]), T::from_f64(a[1]), T::from_f64(a[2]));
        let r = e.to_dcm();
        let rf = mf(&r);
        let eps = T::EPSILON_F64;
        assert!(
            orth(&rf) <= 16.0 * eps && (det(&rf) - 1.0).abs() <= 16.0 * eps,
            "to_dcm {rf}"
        );
        let back = Euler::from_dcm(&r).expect("from_dcm of a rotation");
        let d = rotation_angle_between(&rf, &mf(&back.to_dcm()));
        assert!(
            d <= 16.0 * eps,
            "Euler DCM round trip {d:e} ({e:?} → {back:?})"
        );
        let q = Quaternion::from_dcm(&r).expect("quaternion of a rotation");
        let d = rotation_angle_between(&rf, &mf(&q.to_dcm()));
        assert!(d <= 16.0 * eps, "quaternion DCM round trip {d:e}");
    }

    // 3. any quaternion
    let q = Quaternion::new(
        T::from_f64(inp.quat[0].get()),
        T::from_f64(inp.quat[1].get()),
        T::from_f64(inp.quat[2].get()),
        T::from_f64(inp.quat[3].get()),
    );
    match q.normalized() {
        Ok(u) => {
            assert!(u.w >= T::zero());
            assert!(
                unit_norm(&u) <= 40.0,
                "normalized: |‖q‖ − 1| = {} ε",
                unit_norm(&u)
            );
        }
        Err(Error::NonFinite) | Err(Error::ZeroVector) => {}
        Err(e) => panic!("normalized: unexpected {e}"),
    }
}

fuzz_target!(|inp: Input| {
    with_type!(inp.ty, T => run::<T>(&inp));
});
