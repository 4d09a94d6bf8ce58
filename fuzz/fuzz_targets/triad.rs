//! TRIAD on arbitrary vector pairs in every scalar type. Properties:
//! * any inputs: `Ok` only with valid elements and a rotation within `k·ε/max(s, √ε)` (s the
//!   smaller sine between the two directions, in f64; k = 16 floats / 48 fixed point, the
//!   bounds of tests/filter/properties.rs), otherwise one of the documented errors; no panic;
//! * noise-free pairs `b = R r` built from arbitrary Euler angles: the anchor is matched and the
//!   true `R` recovered within `k·ε/s` (6/16 and 6/32, prop_filter's bounds) plus the rounding of
//!   `b = R r` (`8ε/m` per direction, divided by s about the anchor; m the shorter vector), when both
//!   directions are representable and at least 0.05 rad from parallel.
#![no_main]

use arbitrary::Arbitrary;
use attitude::so3::{rotation_angle_between, Euler, Vector3};
use attitude::wahba::{triad, Anchor, VectorPair};
use attitude::{Error, Real};
use attitude_fuzz::{det, mf, orth, with_type, Num};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    ty: u8,
    first: bool,
    v: [[Num; 3]; 4],
    angles: [Num; 3],
}

fn vf<T: Real>(v: &Vector3<T>) -> Vector3<f64> {
    v.map(|x| x.to_f64())
}
fn nrm(a: &Vector3<f64>) -> f64 {
    a.dot(a).sqrt()
}
fn sine(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let s = nrm(&a.cross(b)) / (nrm(a) * nrm(b));
    if s.is_finite() {
        s
    } else {
        0.0
    }
}

fn run<T: Real>(inp: &Input) {
    let float = T::NAME.starts_with('f');
    let eps = T::EPSILON_F64;
    let v: Vec<Vector3<T>> = inp
        .v
        .iter()
        .map(|c| {
            Vector3::new(
                T::from_f64(c[0].get()),
                T::from_f64(c[1].get()),
                T::from_f64(c[2].get()),
            )
        })
        .collect();
    let anchor = if inp.first {
        Anchor::First
    } else {
        Anchor::Second
    };
    match triad(
        &VectorPair::new(v[0], v[1]),
        &VectorPair::new(v[2], v[3]),
        anchor,
    ) {
        Ok(r) => {
            assert!(r.iter().all(|x| x.is_valid()), "invalid element");
            let s = sine(&vf(&v[0]), &vf(&v[2])).min(sine(&vf(&v[1]), &vf(&v[3])));
            let k = if float { 16.0 } else { 48.0 };
            let lim = k * eps / s.max(eps.sqrt()) + 16.0 * eps;
            let rf = mf(&r);
            let e = orth(&rf).max((det(&rf) - 1.0).abs());
            assert!(
                e <= lim,
                "{}: not a rotation, {e:e} > {lim:e} (s = {s:e})",
                T::NAME
            );
        }
        Err(Error::NonFinite | Error::ZeroVector | Error::ParallelVectors | Error::Saturated) => {}
        Err(e) => panic!("unexpected {e}"),
    }

    // noise-free: b = R r with the references v[1], v[3]
    let a = inp.angles.map(|x| x.get());
    if a.iter()
        .all(|x| x.is_finite() && x.abs() <= 1e3 && x.abs() < 0.5 * T::MAX_F64)
    {
        let r_true = Euler::new(T::from_f64(a[0]), T::from_f64(a[1]), T::from_f64(a[2])).to_dcm();
        let (g, h) = (v[1], v[3]);
        let (gf, hf) = (vf(&g), vf(&h));
        let big = gf.amax().max(hf.amax());
        // representable, not tiny (the direction of a few-LSB vector is itself quantised)
        let ok =
            big < 0.3 * T::MAX_F64 && gf.amax() > 1e3 * eps.sqrt() && hf.amax() > 1e3 * eps.sqrt();
        if ok && g.iter().chain(h.iter()).all(|x| x.is_valid()) && sine(&gf, &hf) > 0.05 {
            let (bg, bh) = (r_true * g, r_true * h);
            let s = sine(&gf, &hf).min(sine(&vf(&bg), &vf(&bh)));
            if let Ok(r) = triad(&VectorPair::new(bg, g), &VectorPair::new(bh, h), anchor) {
                let rf = mf(&r);
                let (ka, kr) = if float { (6.0, 6.0) } else { (16.0, 32.0) };
                let (ra, ba) = if inp.first {
                    (gf, vf(&bg))
                } else {
                    (hf, vf(&bh))
                };
                let anchor_err = (rf * (ra / nrm(&ra)) - ba / nrm(&ba)).amax();
                assert!(
                    anchor_err <= ka * eps / s + 1e-300,
                    "{}: anchor {anchor_err:e} (s {s:e})",
                    T::NAME
                );
                let ang = rotation_angle_between(&rf, &mf(&r_true));
                // plus the rounding of b = R r itself: a direction error δ ≤ 8ε/m (m the shorter
                // vector, capped at 1; fixed-point rounding is absolute) tilts the anchor by δ
                // and, through t2 = t1 × v/|t1 × v|, turns the frame about it by δ/s
                let m = nrm(&gf).min(nrm(&hf)).min(1.0);
                let lim = (kr * eps + 8.0 * eps / m) / s + 8.0 * eps / m;
                assert!(ang <= lim, "{}: recovery {ang:e} > {lim:e}", T::NAME);
            }
        }
    }
}

fuzz_target!(|inp: Input| {
    with_type!(inp.ty, T => run::<T>(&inp));
});
