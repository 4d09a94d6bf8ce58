//! `Ahrs::update_batch` against the per-sample path, in every scalar type: the same quaternion
//! after every sample (bit for bit), the same counts, the same final state. On the shipped
//! BROAD trial as recorded (9D, 6D, mounted and calibrated, correcting every sample) and on its
//! first samples with faults injected at fixed positions: invalid and out-of-range readings of
//! every sensor, steps that are zero, negative or beyond `max_dt`, rotations too fast for the
//! series or for the type, magnetometer readings that come and go, blocks longer than the
//! batch path's run, and float readings whose block sums overflow.

use crate::support::recording::Broad;
use attitude::ahrs::mag_calibration::Calibration;
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::scalar::{I16F48, I8F24};
use attitude::so3::Quaternion;
use attitude::{BatchCounts, Estimator, Real, Sample};

/// One sample of the streams below, in `f64` (converted by `sample_from_f64`).
#[derive(Clone, Copy)]
struct Raw {
    gyr: [f64; 3],
    acc: [f64; 3],
    mag: Option<[f64; 3]>,
    dt: f64,
}

fn recorded(rows: &[[f64; 9]], dt: f64, with_mag: bool) -> Vec<Raw> {
    rows.iter()
        .map(|r| Raw {
            gyr: [r[0], r[1], r[2]],
            acc: [r[3], r[4], r[5]],
            mag: with_mag.then_some([r[6], r[7], r[8]]),
            dt,
        })
        .collect()
}

/// The first `n` rows with a fault every few samples (each kind at its own period), and a
/// stretch of short steps whose blocks hold hundreds of samples.
fn faulty(rows: &[[f64; 9]], dt: f64, n: usize) -> Vec<Raw> {
    let mut out = recorded(&rows[..n], dt, true);
    for (i, s) in out.iter_mut().enumerate() {
        let big = 3.0e38;
        match i {
            _ if i % 97 == 5 => s.acc[1] = f64::NAN,
            _ if i % 131 == 7 => s.mag = None,
            _ if i % 173 == 11 => s.mag = Some([f64::INFINITY, 0.0, 1.0]),
            _ if i % 199 == 13 => s.mag = Some([1.0e6, 2.0e6, -1.0e6]),
            _ if i % 211 == 17 => s.dt = 0.0,
            _ if i % 223 == 19 => s.dt = 2.0,
            _ if i % 227 == 23 => s.dt = -0.001,
            _ if i % 229 == 29 => s.dt = f64::NAN,
            _ if i % 251 == 31 => s.gyr[2] = f64::NAN,
            _ if i % 269 == 37 => s.gyr = [3.0e4, -2.0e4, 1.0e4],
            _ if i % 281 == 41 => s.gyr = [60.0, -40.0, 30.0],
            _ if i % 307 == 43 => s.acc = [big, -big, big],
            _ if i % 311 == 47 => s.acc = [1.0e6, 0.0, -1.0e6],
            _ if i % 313 == 53 => s.acc = [0.0; 3],
            _ if i % 317 == 59 => s.mag = Some([0.0; 3]),
            _ => {}
        }
        // an overflow of the float block sums that cancels later in the block
        if (1500..1504).contains(&i) {
            s.acc = if i % 2 == 0 { [big; 3] } else { [-big; 3] };
        }
        if (2000..2600).contains(&i) {
            s.dt = 1.0e-4;
        }
        // a magnetometer that is absent for a while (6D runs inside a 9D stream)
        if (3000..3100).contains(&i) {
            s.mag = None;
        }
    }
    out
}

/// The per-sample path: quaternions, counts (as `update_batch` counts) and the estimator.
fn per_sample<T: Real>(
    e: &mut Ahrs<T>,
    samples: &[Sample<T>],
) -> (Vec<Quaternion<T>>, BatchCounts) {
    let mut c = BatchCounts::default();
    let q = samples
        .iter()
        .map(|s| {
            match e.update_sample(s) {
                Ok(st) => {
                    c.accepted += 1;
                    c.acc_rejected += usize::from(st.acc_rejected);
                    c.mag_rejected += usize::from(st.mag_rejected);
                    c.rest += usize::from(st.rest);
                    c.mag_disturbed += usize::from(st.mag_disturbed);
                }
                Err(_) => c.rejected += 1,
            }
            e.quaternion()
        })
        .collect();
    (q, c)
}

/// The batch path on `samples` in slices of the given lengths (the rest in one).
fn batch<T: Real>(
    e: &mut Ahrs<T>,
    samples: &[Sample<T>],
    slices: &[usize],
) -> (Vec<Quaternion<T>>, BatchCounts) {
    let mut q = vec![Quaternion::new(T::zero(), T::zero(), T::zero(), T::zero()); samples.len()];
    let mut c = BatchCounts::default();
    let mut start = 0usize;
    for len in slices.iter().copied().chain([usize::MAX]) {
        let end = start.saturating_add(len).min(samples.len());
        let part = e
            .update_batch(&samples[start..end], &mut q[start..end])
            .unwrap();
        c.accepted += part.accepted;
        c.rejected += part.rejected;
        c.acc_rejected += part.acc_rejected;
        c.mag_rejected += part.mag_rejected;
        c.rest += part.rest;
        c.mag_disturbed += part.mag_disturbed;
        start = end;
    }
    (q, c)
}

fn bits<T: Real>(q: &Quaternion<T>) -> String {
    format!("{:?}", [q.w, q.x, q.y, q.z])
}

/// Both paths on `raw` with `cfg`: identical outputs, counts and final state. Returns the
/// counts.
fn same<T: Real>(cfg: &AhrsConfig, raw: &[Raw], slices: &[usize], what: &str) -> BatchCounts {
    let mut one = Ahrs::<T>::new(cfg).unwrap();
    let samples: Vec<Sample<T>> = raw
        .iter()
        .map(|r| one.sample_from_f64(r.gyr, r.acc, r.mag, r.dt))
        .collect();
    let mut all = one;
    let (q1, c1) = per_sample(&mut one, &samples);
    let (q2, c2) = batch(&mut all, &samples, slices);
    for (i, (a, b)) in q1.iter().zip(&q2).enumerate() {
        assert_eq!(bits(a), bits(b), "{} {what}: sample {i}", T::NAME);
    }
    assert_eq!(c1, c2, "{} {what}: counts", T::NAME);
    assert_eq!(bits(&one.quaternion()), bits(&all.quaternion()));
    assert_eq!(format!("{:?}", one.bias()), format!("{:?}", all.bias()));
    assert_eq!(one.status(), all.status(), "{} {what}: status", T::NAME);
    assert_eq!(
        format!("{:?}", one.mag_reference()),
        format!("{:?}", all.mag_reference())
    );
    c1
}

fn mounted() -> AhrsConfig {
    let mut cfg = AhrsConfig::default();
    // z-up sensor: half a turn about x
    cfg.mounting = Some([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]);
    cfg.mag_calibration = Some(Calibration {
        a: [[1.02, 0.01, 0.0], [0.01, 0.98, 0.0], [0.0, 0.0, 1.0]],
        b: [0.5, -0.3, 0.2],
    });
    cfg.gyro_calibration = Some(Calibration {
        a: [[0.99, 0.002, 0.0], [0.0, 1.01, 0.0], [0.0, 0.0, 1.0]],
        b: [0.001, 0.0, -0.002],
    });
    cfg
}

/// Both online calibrations learning (they run in the correction, which both paths share).
fn learning() -> AhrsConfig {
    let mut cfg = AhrsConfig::default();
    cfg.mag_online_calibration = true;
    cfg.gyro_online_calibration = true;
    cfg
}

fn check_type<T: Real>() {
    let trial = Broad::load("02_undisturbed_slow_rotation_B");
    let (rows, dt) = (trial.imu, trial.dt);
    let slices = [1, 7, 100, 3, 1000, 31, 32, 33];
    let c = same::<T>(
        &AhrsConfig::default(),
        &recorded(&rows, dt, true),
        &slices,
        "9D",
    );
    assert_eq!((c.accepted, c.rejected), (rows.len(), 0));
    assert!(c.rest > 0 && c.rest < rows.len(), "{c:?}");
    same::<T>(
        &AhrsConfig::default(),
        &recorded(&rows, dt, false),
        &[],
        "6D",
    );
    same::<T>(
        &mounted(),
        &recorded(&rows[..8000], dt, true),
        &slices,
        "mounted",
    );
    same::<T>(&learning(), &recorded(&rows, dt, true), &slices, "learning");
    let mut every = AhrsConfig::default();
    every.correction_interval = 0.0;
    same::<T>(
        &every,
        &recorded(&rows[..3000], dt, true),
        &[],
        "interval 0",
    );

    let faults = faulty(&rows, dt, 6000);
    let c = same::<T>(&AhrsConfig::default(), &faults, &slices, "faults");
    // every kind of fault happened: whole samples rejected, single sensors counted as absent
    assert!(
        c.rejected >= 6000 / 211 && c.acc_rejected > 0 && c.mag_rejected > 0,
        "{c:?}"
    );
    same::<T>(&mounted(), &faults, &[], "faults, mounted");
}

#[test]
fn batch_equals_per_sample_f32() {
    check_type::<f32>();
}

#[test]
fn batch_equals_per_sample_f64() {
    check_type::<f64>();
}

#[test]
fn batch_equals_per_sample_i8f24() {
    check_type::<I8F24>();
}

#[test]
fn batch_equals_per_sample_i16f48() {
    check_type::<I16F48>();
}
