//! `Propagator` (forward and exponential, every renormalisation policy) fed arbitrary streams of
//! rates and time steps in every scalar type. Properties:
//! * no panic (overflow checks on);
//! * a rejected step (`Err`) leaves the state bit for bit unchanged and does not count;
//! * an accepted step leaves a valid matrix (finite / unsaturated);
//! * exponential steps from `I` whose increments are representable (`|ωΔt|² < MAX`) keep
//!   `‖RᵀR − I‖_F ≤ 64ε + 5nε·e^{nε/2} + Σ_k 64ε·max(1, θ_k²)` without renormalisation
//!   (tests/integrate/drift.rs; the last term because `B = (1 − cos θ)/θ²` is rounded to ½ LSB absolute
//!   and multiplied by `[v×]² ~ θ²`: one step of θ = 19.6 rad in I16F16 is 146 LSB off, found
//!   by this target) and `≤ 64ε·max(1, θ²)` right after an orthogonal projection, with
//!   `|det R − 1|` alike.
#![no_main]

use arbitrary::Arbitrary;
use attitude::integrate::{
    Exponential, ForwardEuler, Integrator, Propagator, RenormMethod, RenormPolicy,
};
use attitude::so3::{is_valid_matrix, Matrix3, Vector3};
use attitude::Real;
use attitude_fuzz::{det, mf, orth, same, with_type, Dt, Num};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    ty: u8,
    exponential: bool,
    every: u8,
    orthogonal: bool,
    steps: Vec<([Num; 3], Dt)>,
}

fn run<T: Real, I: Integrator>(inp: &Input) {
    let every = (inp.every % 12) as u32;
    let method = if inp.orthogonal {
        RenormMethod::Orthogonal
    } else {
        RenormMethod::PremerlaniBizard
    };
    let policy = RenormPolicy::every(every, method);
    let mut p = Propagator::new(Matrix3::<T>::identity(), I::default(), policy);
    let eps = T::EPSILON_F64;
    let mut representable = true;
    let mut theta_term = 0.0f64;
    for (w, dt) in inp.steps.iter().take(256) {
        let wt = Vector3::new(
            T::from_f64(w[0].get()),
            T::from_f64(w[1].get()),
            T::from_f64(w[2].get()),
        );
        let dtt = T::from_f64(dt.get());
        let before = *p.dcm();
        let n_before = p.steps();
        match p.step(&wt, dtt) {
            Err(_) => {
                assert!(same(&before, p.dcm()), "state changed on error");
                assert_eq!(p.steps(), n_before, "step counted on error");
            }
            Ok(()) => {
                assert!(is_valid_matrix(p.dcm()), "invalid state {:?}", p.dcm());
                assert_eq!(p.steps(), n_before + 1);
                // |v|² of the increment the type applied, exactly, in f64
                let v: f64 = wt.iter().map(|x| (x.to_f64() * dtt.to_f64()).powi(2)).sum();
                // (false for a NaN too)
                let in_range = v < 0.5 * T::MAX_F64 && v <= 1e6;
                if !in_range {
                    representable = false;
                }
                theta_term += 64.0 * eps * v.max(1.0);
                if I::NAME == "exponential" && representable {
                    let n = p.steps() as f64;
                    let r = mf(p.dcm());
                    let renormed = every > 0 && p.steps() % every as u64 == 0;
                    let lim = if renormed && inp.orthogonal {
                        64.0 * eps * v.max(1.0)
                    } else {
                        64.0 * eps + 5.0 * n * eps * (0.5 * n * eps).exp() + theta_term
                    };
                    let e = orth(&r).max((det(&r) - 1.0).abs());
                    assert!(
                        e <= lim,
                        "{}: ‖RᵀR − I‖ = {e:e} > {lim:e} after {n} steps (last ω {wt:?}, dt {dtt:?})",
                        T::NAME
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
