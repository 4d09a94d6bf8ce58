//! The magnetometer-only calibration [`FieldNormCalibration`] fed arbitrary streams of readings
//! in every scalar type: readings on a distorted sphere (a tumble through a hard and soft iron
//! the input chooses, so the gates, the re-centring and the determination are reached) mixed
//! with arbitrary ones, and a save / restore. Properties:
//! * no panic (overflow checks on);
//! * a reading reported [`BlockOutcome::Invalid`] leaves the state unchanged (compared with
//!   `PartialEq`);
//! * after every reading the estimate (calibration, hard iron, its sigma, field norm) holds only
//!   valid numbers, and `calibrate` of a valid reading is valid;
//! * the saved state is valid and restores (`set_state` accepts it once started).
#![no_main]

use arbitrary::Arbitrary;
use attitude::ahrs::mag_calibration::{BlockOutcome, FieldNormCalibration};
use attitude::Real;
use attitude_fuzz::{with_type, Num};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
enum Reading {
    /// A direction (two angles) on the distorted sphere.
    Tumble(u16, u16),
    /// Any reading.
    Raw([Num; 3]),
}

#[derive(Arbitrary, Debug)]
struct Input {
    ty: u8,
    /// The field's norm in the reading's unit (`1 + x/16`).
    field: u8,
    /// Hard iron (units of the field).
    hard_iron: [Num; 3],
    /// Soft iron: the diagonal `1 + x/256` and the off-diagonal `x/512`.
    soft_iron: [i8; 6],
    readings: Vec<Reading>,
    /// Restore the saved state halfway.
    restore: bool,
}

fn reading(inp: &Input, r: &Reading) -> [f64; 3] {
    match r {
        Reading::Tumble(a, b) => {
            let (t, p) = (*a as f64 * 1e-4, *b as f64 * 5e-5);
            let u = [p.sin() * t.cos(), p.sin() * t.sin(), p.cos()];
            let f = 1.0 + inp.field as f64 / 16.0;
            let s = inp.soft_iron.map(|x| x as f64);
            let m = [
                [1.0 + s[0] / 256.0, s[3] / 512.0, s[4] / 512.0],
                [s[3] / 512.0, 1.0 + s[1] / 256.0, s[5] / 512.0],
                [s[4] / 512.0, s[5] / 512.0, 1.0 + s[2] / 256.0],
            ];
            core::array::from_fn(|i| {
                f * (m[i][0] * u[0] + m[i][1] * u[1] + m[i][2] * u[2] + inp.hard_iron[i].get())
            })
        }
        Reading::Raw(v) => v.map(|x| x.get()),
    }
}

fn check<T: Real>(cal: &FieldNormCalibration<T>) {
    let e = cal.estimate();
    let c = &e.calibration;
    let all =
        c.a.iter()
            .flatten()
            .chain(&c.b)
            .chain(&e.hard_iron)
            .chain(&e.hard_iron_sigma);
    assert!(
        all.copied().all(|x| x.is_valid()),
        "{}: invalid estimate {e:?}",
        T::NAME
    );
    if let Some(f) = cal.field_norm() {
        assert!(f.is_valid(), "{}: invalid field norm", T::NAME);
    }
    let s = cal.state();
    assert!(
        s.scale.is_valid()
            && T::all_valid(&s.origin)
            && T::all_valid(&s.parameters)
            && T::all_valid(&s.variances),
        "{}: invalid state {s:?}",
        T::NAME
    );
}

fn run<T: Real>(inp: &Input) {
    let mut cal = FieldNormCalibration::<T>::new();
    let n = inp.readings.len().min(2000);
    for (k, r) in inp.readings.iter().take(n).enumerate() {
        let m = reading(inp, r).map(T::from_f64);
        let before = cal;
        if cal.learn(&m) == BlockOutcome::Invalid {
            assert_eq!(
                cal,
                before,
                "{}: state changed on an invalid reading",
                T::NAME
            );
        }
        check(&cal);
        if T::all_valid(&m) {
            let out = cal.calibrate(&m);
            assert!(
                T::all_valid(&out),
                "{}: invalid calibrated reading",
                T::NAME
            );
        }
        if inp.restore && k == n / 2 {
            let saved = cal.state();
            let mut next = FieldNormCalibration::<T>::new();
            let ok = next.set_state(&saved).is_ok();
            let started = saved.scale > T::zero();
            assert!(ok || !started, "{}: saved state refused", T::NAME);
            if ok {
                check(&next);
                cal = next;
            }
        }
    }
}

fuzz_target!(|inp: Input| {
    with_type!(inp.ty, T => run::<T>(&inp));
});
