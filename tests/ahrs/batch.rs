//! `Ahrs`'s batch path (`update_batch`, `update_batch_with_outcomes` and `update_batch_into`
//! with every output) against the per-sample path, in every scalar type: the same quaternion,
//! bias and outcome after every sample (bit for bit), the same counts, the same final state. On the shipped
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
use attitude::{BatchCounts, BatchOutput, Error, Estimator, Real, Sample, Status};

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

/// What a path wrote for each sample: the quaternion, the bias and the outcome.
struct Outputs<T> {
    quaternions: Vec<Quaternion<T>>,
    biases: Vec<[T; 3]>,
    outcomes: Vec<Result<Status, Error>>,
}

impl<T: Real> Outputs<T> {
    fn new(n: usize) -> Self {
        let z = T::zero();
        Outputs {
            quaternions: vec![Quaternion::new(z, z, z, z); n],
            biases: vec![[z; 3]; n],
            outcomes: vec![Err(Error::Degenerate); n],
        }
    }
}

/// The per-sample path: what it gives after each sample, the counts (as `update_batch` counts
/// them). The returned status is the estimator's `status()` after an accepted sample.
fn per_sample<T: Real>(e: &mut Ahrs<T>, samples: &[Sample<T>]) -> (Outputs<T>, BatchCounts) {
    let mut c = BatchCounts::default();
    let mut out = Outputs::new(samples.len());
    for (i, s) in samples.iter().enumerate() {
        let outcome = e.update_sample(s);
        match outcome {
            Ok(st) => {
                assert_eq!(st, e.status(), "{}: sample {i}", T::NAME);
                c.accepted += 1;
                c.acc_rejected += usize::from(st.acc_rejected);
                c.mag_rejected += usize::from(st.mag_rejected);
                c.rest += usize::from(st.rest);
                c.mag_disturbed += usize::from(st.mag_disturbed);
            }
            Err(_) => c.rejected += 1,
        }
        (out.quaternions[i], out.biases[i], out.outcomes[i]) = (e.quaternion(), e.bias(), outcome);
    }
    (out, c)
}

/// Which outputs a batch writes.
#[derive(Clone, Copy, Debug)]
enum Ask {
    /// `update_batch`: the quaternions.
    Quaternions,
    /// `update_batch_with_outcomes`: and the outcomes.
    Outcomes,
    /// `update_batch_into` with every output.
    All,
}

/// The batch path on `samples` in slices of the given lengths (the rest in one), writing what
/// `ask` says (the outputs it does not write keep `Outputs::new`'s values).
fn batch<T: Real>(
    e: &mut Ahrs<T>,
    samples: &[Sample<T>],
    slices: &[usize],
    ask: Ask,
) -> (Outputs<T>, BatchCounts) {
    let mut out = Outputs::new(samples.len());
    let mut c = BatchCounts::default();
    let mut start = 0usize;
    for len in slices.iter().copied().chain([usize::MAX]) {
        let end = start.saturating_add(len).min(samples.len());
        let (s, q) = (&samples[start..end], &mut out.quaternions[start..end]);
        let (b, o) = (&mut out.biases[start..end], &mut out.outcomes[start..end]);
        let part = match ask {
            Ask::Quaternions => e.update_batch(s, q),
            Ask::Outcomes => e.update_batch_with_outcomes(s, q, o),
            Ask::All => e.update_batch_into(s, BatchOutput::new(q).with_biases(b).with_outcomes(o)),
        }
        .unwrap();
        c.accepted += part.accepted;
        c.rejected += part.rejected;
        c.acc_rejected += part.acc_rejected;
        c.mag_rejected += part.mag_rejected;
        c.rest += part.rest;
        c.mag_disturbed += part.mag_disturbed;
        start = end;
    }
    (out, c)
}

fn bits<T: Real>(q: &Quaternion<T>) -> String {
    format!("{:?}", [q.w, q.x, q.y, q.z])
}

/// The per-sample path and the batch path, each way of asking for outputs, on `raw` with
/// `cfg`: identical outputs after every sample (bit for bit), counts and final state. Returns
/// the counts.
fn same<T: Real>(cfg: &AhrsConfig, raw: &[Raw], slices: &[usize], what: &str) -> BatchCounts {
    let mut one = Ahrs::<T>::new(cfg).unwrap();
    let samples: Vec<Sample<T>> = raw
        .iter()
        .map(|r| one.sample_from_f64(r.gyr, r.acc, r.mag, r.dt))
        .collect();
    let fresh = one;
    let (o1, c1) = per_sample(&mut one, &samples);
    for ask in [Ask::All, Ask::Quaternions, Ask::Outcomes] {
        let mut all = fresh;
        let (o2, c2) = batch(&mut all, &samples, slices, ask);
        for (i, (a, b)) in o1.quaternions.iter().zip(&o2.quaternions).enumerate() {
            assert_eq!(bits(a), bits(b), "{} {what} {ask:?}: sample {i}", T::NAME);
        }
        if matches!(ask, Ask::All) {
            for (i, (a, b)) in o1.biases.iter().zip(&o2.biases).enumerate() {
                let (a, b) = (format!("{a:?}"), format!("{b:?}"));
                assert_eq!(a, b, "{} {what}: bias after sample {i}", T::NAME);
            }
        }
        if matches!(ask, Ask::All | Ask::Outcomes) {
            for (i, (a, b)) in o1.outcomes.iter().zip(&o2.outcomes).enumerate() {
                assert_eq!(a, b, "{} {what} {ask:?}: outcome of sample {i}", T::NAME);
            }
        }
        assert_eq!(c1, c2, "{} {what} {ask:?}: counts", T::NAME);
        assert_eq!(bits(&one.quaternion()), bits(&all.quaternion()));
        assert_eq!(format!("{:?}", one.bias()), format!("{:?}", all.bias()));
        assert_eq!(one.status(), all.status(), "{} {what}: status", T::NAME);
        assert_eq!(
            format!("{:?}", one.mag_reference()),
            format!("{:?}", all.mag_reference())
        );
    }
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

/// A slice of the outputs whose length differs from the samples' is refused before anything
/// runs, whichever it is.
#[test]
fn output_lengths_are_checked() {
    let mut e = Ahrs::<f32>::new(&AhrsConfig::default()).unwrap();
    let sample = Sample::new([0.0; 3], [0.0, 0.0, -9.81], None, 0.01);
    let samples = [sample; 4];
    let (mut q, mut q3) = ([Quaternion::identity(); 4], [Quaternion::identity(); 3]);
    let (mut b, mut b5) = ([[0.0f32; 3]; 4], [[0.0f32; 3]; 5]);
    let (mut o, mut o3) = ([Ok(Status::default()); 4], [Ok(Status::default()); 3]);
    let refused = [
        e.update_batch_into(&samples, BatchOutput::new(&mut q3)),
        e.update_batch_into(&samples, BatchOutput::new(&mut q).with_biases(&mut b5)),
        e.update_batch_into(&samples, BatchOutput::new(&mut q).with_outcomes(&mut o3)),
    ];
    for r in refused {
        assert_eq!(r, Err(Error::LengthMismatch));
    }
    assert_eq!(e.quaternion(), Quaternion::identity());
    let out = BatchOutput::new(&mut q)
        .with_biases(&mut b)
        .with_outcomes(&mut o);
    let counts = e.update_batch_into(&samples, out).unwrap();
    assert_eq!(counts.accepted, 4);
    assert!(o.iter().all(|o| o.is_ok()));
}
