//! The complementary filter fed arbitrary streams of gyro, accelerometer and magnetometer samples,
//! time steps and gains, in every scalar type, with both integrators. Properties:
//! * no panic (overflow checks on); the configuration is accepted or refused with a typed error;
//! * every update either succeeds with a valid state (finite / unsaturated `R`, bias, Euler
//!   angles and quaternion) or fails with a typed error and leaves `R`, the bias and the step
//!   count bit for bit unchanged;
//! * with the exponential integrator and renormalisation every N ≤ 16 updates, `‖RᵀR − I‖_F`
//!   stays within the baseline left by the TRIAD initialisation (or 64ε) plus
//!   `Σ 8ε·max(1, θ_k²)` per update (tests/filter/properties.rs's bound).
#![no_main]

use arbitrary::Arbitrary;
use attitude::filter::{ComplementaryFilter, Config};
use attitude::integrate::{Exponential, ForwardEuler, Integrator, RenormMethod, RenormPolicy};
use attitude::so3::Vector3;
use attitude::Real;
use attitude_fuzz::{mf, orth, same, with_type, ImuSample, Num};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    ty: u8,
    exponential: bool,
    course: bool,
    gains: [Num; 4],
    renorm_every: u8,
    orthogonal: bool,
    triad_init: bool,
    estimate_dip: bool,
    samples: Vec<ImuSample>,
}

fn v3<T: Real>(v: &[Num; 3]) -> Vector3<T> {
    Vector3::new(
        T::from_f64(v[0].get()),
        T::from_f64(v[1].get()),
        T::from_f64(v[2].get()),
    )
}

fn run<T: Real, I: Integrator>(inp: &Input) {
    let mut c: Config<T> = if inp.course {
        Config::course()
    } else {
        Config::default()
    };
    if !inp.course {
        c.kp_acc = T::from_f64(inp.gains[0].get());
        c.ki_acc = T::from_f64(inp.gains[1].get());
        c.kp_mag = T::from_f64(inp.gains[2].get());
        c.ki_mag = T::from_f64(inp.gains[3].get());
        c.triad_init = inp.triad_init;
        c.estimate_dip = inp.estimate_dip;
    }
    let every = (inp.renorm_every % 17) as u32;
    let method = if inp.orthogonal {
        RenormMethod::Orthogonal
    } else {
        RenormMethod::PremerlaniBizard
    };
    c.renorm = RenormPolicy::every(every, method);
    let mut f = match ComplementaryFilter::<T, I>::new(c) {
        Ok(f) => f,
        Err(_) => return, // a typed refusal (negative / invalid gain, saturated value, …)
    };
    let eps = T::EPSILON_F64;
    let mut growth = 64.0 * eps;
    for s in inp.samples.iter().take(200) {
        let (r0, b0, n0) = (*f.dcm(), *f.bias(), f.steps());
        let dt = T::from_f64(s.dt.get());
        match f.update(v3(&s.gyr), v3(&s.acc), s.mag.as_ref().map(v3), dt) {
            Err(_) => {
                assert!(same(&r0, f.dcm()), "R changed on error");
                assert!(
                    (0..3).all(|i| b0[i].to_f64().to_bits() == f.bias()[i].to_f64().to_bits()),
                    "bias changed on error"
                );
                assert_eq!(f.steps(), n0, "step counted on error");
            }
            Ok(fb) => {
                assert!(f.dcm().iter().all(|x| x.is_valid()), "invalid R");
                assert!(f.bias().iter().all(|x| x.is_valid()), "invalid bias");
                let e = f.euler();
                assert!(
                    [e.yaw, e.pitch, e.roll].iter().all(|x| x.is_valid()),
                    "invalid Euler {e:?}"
                );
                assert!(
                    f.quaternion().to_array().iter().all(|x| x.is_valid()),
                    "invalid quaternion"
                );
                let th2: f64 = fb
                    .rate
                    .iter()
                    .map(|x| (x.to_f64() * dt.to_f64()).powi(2))
                    .sum();
                growth += 8.0 * eps * th2.max(1.0);
                if fb.initialised {
                    growth = (2.0 * orth(&mf(f.dcm()))).max(64.0 * eps) + 8.0 * eps * th2.max(1.0);
                }
                if I::NAME == "exponential" && every > 0 {
                    let o = orth(&mf(f.dcm()));
                    assert!(
                        o <= growth,
                        "{}: ‖RᵀR − I‖ = {o:e} > {growth:e} after {} updates",
                        T::NAME,
                        f.steps()
                    );
                }
            }
        }
    }
}

fuzz_target!(|inp: Input| {
    with_type!(inp.ty, T => {
        if inp.exponential {
            run::<T, Exponential>(&inp)
        } else {
            run::<T, ForwardEuler>(&inp)
        }
    });
});
