//! The accurate estimator [`Ahrs`] fed arbitrary streams of gyro, accelerometer and magnetometer
//! samples (9D or 6D per sample), time steps and configuration changes, in every scalar type.
//! Properties:
//! * no panic (overflow checks on); the configuration is accepted or refused with
//!   `InvalidConfig`;
//! * every accepted update leaves a valid state: the quaternion (9D and 6D) valid with
//!   `| |q|² − 1 | ≤ 1e-9 + 256ε` (one Newton renormalisation per sample keeps the norm within a
//!   few ε of one; 256ε leaves room for the rounding of the products in fixed point), the bias
//!   valid and within the configured clip, `mag_used` only once a 9D update was accepted (a
//!   correction uses the block's magnetometer readings whichever update closes the block);
//! * every rejected update returns a typed error and leaves the whole state bit for bit
//!   unchanged (its `Debug` form, which prints every field, is compared);
//! * the online calibrations (magnetometer, gyroscope) hold valid estimates;
//! * per-sensor validity: a sample with a valid gyroscope and a valid `0 < Δt ≤ max_dt` is only
//!   rejected as `Saturated` (an invalid accelerometer or magnetometer counts as absent).
#![no_main]

use arbitrary::Arbitrary;
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::{Error, Real};
use attitude_fuzz::{with_type, ImuSample, Num};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    ty: u8,
    /// Scale of the accelerometer (its unit: 1 = g, else m/s² with gravity 9.81).
    unit_g: bool,
    /// Scale of the magnetometer readings (µT-like when set, else unit vectors).
    mag_scale: u8,
    /// Optional changes of time constants (seconds, `Num` values; non-positive ones refused).
    tau_acc: Option<Num>,
    tau_mag: Option<Num>,
    /// The heading filter's drift floor (rad/s).
    mag_min_rate: Option<Num>,
    correction_interval: Option<Num>,
    known_field: Option<[Num; 3]>,
    /// The online magnetometer calibration (issue 13) on.
    mag_online_calibration: bool,
    /// The online gyroscope calibration (issue 17) on.
    gyro_online_calibration: bool,
    samples: Vec<ImuSample>,
}

fn v3<T: Real>(v: &[Num; 3], k: f64) -> [T; 3] {
    [
        T::from_f64(v[0].get() * k),
        T::from_f64(v[1].get() * k),
        T::from_f64(v[2].get() * k),
    ]
}

fn run<T: Real>(inp: &Input) {
    let mut cfg = AhrsConfig::default();
    let g = if inp.unit_g { 1.0 } else { 9.81 };
    cfg.gravity = g;
    if let Some(t) = inp.tau_acc {
        cfg.tau_acc = t.get();
    }
    if let Some(t) = inp.tau_mag {
        cfg.tau_mag = t.get();
    }
    if let Some(w) = inp.mag_min_rate {
        cfg.mag_min_rate = w.get();
    }
    if let Some(t) = inp.correction_interval {
        cfg.correction_interval = t.get();
    }
    cfg.mag_field = inp.known_field.map(|f| f.map(|x| x.get()));
    cfg.mag_online_calibration = inp.mag_online_calibration;
    cfg.gyro_online_calibration = inp.gyro_online_calibration;
    let mut f = match Ahrs::<T>::new(&cfg) {
        Ok(f) => f,
        Err(e) => {
            assert_eq!(e, Error::InvalidConfig, "config refused with {e:?}");
            return;
        }
    };
    let tol = 1e-9 + 256.0 * T::EPSILON_F64;
    let clip = cfg.bias_clip * (1.0 + 1e-6) + T::EPSILON_F64;
    let mag_k = 1.0 + inp.mag_scale as f64 / 4.0;
    // accepted 9D updates so far: the heading loop runs on the magnetometer readings of a block,
    // whichever update closes it, and a status between corrections is the last correction's
    let mut mag_seen = false;
    for s in inp.samples.iter().take(300) {
        let before = format!("{f:?}");
        let (gyr, acc) = (v3::<T>(&s.gyr, 1.0), v3::<T>(&s.acc, g));
        let dt = T::from_f64(s.dt.get());
        let r = match &s.mag {
            Some(m) => f.update(gyr, acc, Some(v3(m, mag_k)), dt),
            None => f.update_6d(gyr, acc, dt),
        };
        match r {
            Err(e) => {
                assert_eq!(before, format!("{f:?}"), "state changed on error");
                let dt_ok = dt.is_valid() && dt > T::zero() && dt.to_f64() <= cfg.max_dt;
                if dt_ok && gyr.iter().all(|x| x.is_valid()) {
                    assert_eq!(e, Error::Saturated, "a valid gyroscope sample rejected");
                }
            }
            Ok(st) => {
                mag_seen |= s.mag.is_some() && !st.mag_rejected;
                for q in [f.quaternion(), f.quaternion_6d()] {
                    let c = q.to_array();
                    assert!(c.iter().all(|x| x.is_valid()), "invalid quaternion {q:?}");
                    let n2: f64 = c.iter().map(|x| x.to_f64().powi(2)).sum();
                    assert!(
                        (n2 - 1.0).abs() <= tol,
                        "{}: |q|² = {n2} (tol {tol:e})",
                        T::NAME
                    );
                }
                let b = f.bias();
                assert!(b.iter().all(|x| x.is_valid()), "invalid bias");
                assert!(
                    b.iter().all(|x| x.to_f64().abs() <= clip),
                    "{}: bias {:?} beyond the clip {clip}",
                    T::NAME,
                    b.map(|x| x.to_f64())
                );
                assert!(!st.mag_used || mag_seen, "magnetometer used in a 6D stream");
                let e = f.mag_calibration();
                let c = &e.calibration;
                let all =
                    c.a.iter()
                        .flatten()
                        .chain(&c.b)
                        .chain(&e.hard_iron)
                        .chain(&e.hard_iron_sigma);
                assert!(
                    all.copied().all(|x| x.is_valid()),
                    "invalid magnetometer calibration {e:?}"
                );
                let g = f.gyro_calibration();
                let all = g.correction.iter().chain(&g.estimate).chain(&g.sigma);
                assert!(
                    all.flatten().copied().all(|x| x.is_valid()),
                    "invalid gyroscope calibration {g:?}"
                );
            }
        }
    }
}

fuzz_target!(|inp: Input| {
    with_type!(inp.ty, T => run::<T>(&inp));
});
