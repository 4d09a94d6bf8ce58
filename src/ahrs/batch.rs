//! The [`Estimator`] interface of [`Ahrs`], and its batch path.
//!
//! `update_batch_into` (and so `update_batch`) takes the samples run by run: a run is the
//! samples of the current correction block (up to [`RUN`] of them) and ends with the sample that
//! completes the block.
//! Its samples are copied into columns (one array per quantity, a value per sample), and each
//! step of the per-sample path runs over the whole run before the next: the gyroscope steps
//! `exp(h)`, the orientation chain `q ← (q ⊗ exp(h)) f(q)` (the only part where a sample waits
//! for the previous one), the readings rotated by each sample's `q` and the rest test's
//! deviations, then the block sums, sample after sample. The steps whose samples are
//! independent are written as groups of [`LANES`] samples with the same operations on each,
//! which the compiler turns into SIMD instructions where the target has them. The
//! configuration's branches (known calibrations and mounting, a magnetometer or not), the
//! status and the counts are taken once per run.
//!
//! The copy into columns depends on nothing the correction computes (a block starts empty
//! after it), so the next block's run is gathered, into a second set of columns, before the
//! current block's correction: the processor then runs the copy alongside the correction's
//! long dependency chain instead of after it. The next block's other steps wait for the
//! correction (they need its `q`, bias or rest low-passes).
//!
//! Every value is computed by the kernels of the per-sample path ([`Ahrs::update`]) in the same
//! order, so the outputs are the per-sample path's bit for bit (`tests/ahrs/batch.rs`, in every
//! scalar type). What the runs do not cover goes through the per-sample path itself: the first
//! sample, a sample that fails a check (a step `Δt ≤ 0` or beyond `max_dt`, invalid readings,
//! a gyroscope step that cannot be integrated, a magnetometer present unlike in the run's first
//! sample), and the block-end sample's correction is [`Ahrs::correct`] as always.
//!
//! Floats check the block sums once per run instead of after each sample: an invalid value
//! propagates into every later sum, so valid last sums mean that every sample's were valid.
//! The per-sample check is the validity of the sum of a sample's six block sums (`sum_valid`),
//! and the run adds those up over its samples, so an invalid one makes the total invalid. A
//! total that is invalid (also, for readings near the type's largest value, one that
//! overflows from valid terms) sends the run through the per-sample path again, from the
//! state before it.

use super::gyro_calibration::GyroCalibrationEstimate;
use super::quat::{add3, dot3, qrot, scale3, sub3, Q, V};
use super::strapdown::{
    exp_exact, exp_series, inputs_valid, rot_scale, rotate_step, series_applies, sum_valid,
    sums_to_check, BlockEnd,
};
use super::{positive_w, Ahrs, Coeffs, State, Status};
use crate::estimator::{BatchCounts, BatchOutput, Estimator, Sample};
use crate::so3::Quaternion;
use crate::{Error, Real};

impl<T: Real> Estimator<T> for Ahrs<T> {
    #[inline]
    fn update(
        &mut self,
        gyr: [T; 3],
        acc: [T; 3],
        mag: Option<[T; 3]>,
        dt: T,
    ) -> Result<Status, Error> {
        Ahrs::update(self, gyr, acc, mag, dt)
    }
    fn quaternion(&self) -> Quaternion<T> {
        Ahrs::quaternion(self)
    }
    fn bias(&self) -> [T; 3] {
        self.s.bias
    }
    fn reset(&mut self) {
        Ahrs::reset(self)
    }
    fn gyro_calibration(&self) -> Option<GyroCalibrationEstimate<T>> {
        Some(Ahrs::gyro_calibration(self))
    }
    #[inline(always)]
    fn acc_input_scale(&self) -> f64 {
        self.c.acc_input_scale
    }

    /// See [`Estimator::update_batch_into`] (which [`Estimator::update_batch`] and
    /// [`Estimator::update_batch_with_outcomes`] call). `Ahrs` runs the samples correction
    /// block by correction block, each step of the per-sample path over a whole block before
    /// the next (the same operations in the same order: the same bits); two runs of up to 32
    /// samples (a block's and the next one's, gathered during its correction) live on the
    /// stack, about 8 KB for 32-bit scalar types, 16 KB for 64-bit ones.
    /// Only a correction (or a sample through the per-sample path) changes the bias and the
    /// status, so the samples of a run inside a block share one bias and one outcome, which
    /// are written after the run when asked for.
    fn update_batch_into(
        &mut self,
        samples: &[Sample<T>],
        mut out: BatchOutput<'_, T>,
    ) -> Result<BatchCounts, Error> {
        if !out.fits(samples.len()) {
            return Err(Error::LengthMismatch);
        }
        let mut counts = BatchCounts::default();
        let (mut run_a, mut run_b) = (Run::new(), Run::new());
        let (mut run, mut next) = (&mut run_a, &mut run_b);
        // `run` already holds the samples from `i` on (gathered during the previous block)
        let mut gathered = false;
        let mut i = 0;
        while i < samples.len() {
            let (rest, mut out) = (&samples[i..], out.tail(i));
            let (r, x, c, o) = (&mut *run, &mut *next, &mut counts, &mut out);
            // the run's configuration branches, taken once per run
            let (k, g) = match (self.c.adjust_inputs, rest[0].mag.is_some()) {
                (false, true) => self.run_block::<false, true>(r, x, gathered, rest, o, c),
                (false, false) => self.run_block::<false, false>(r, x, gathered, rest, o, c),
                (true, true) => self.run_block::<true, true>(r, x, gathered, rest, o, c),
                (true, false) => self.run_block::<true, false>(r, x, gathered, rest, o, c),
            };
            if g {
                core::mem::swap(&mut run, &mut next);
            }
            (i, gathered) = (i + k, g);
        }
        Ok(counts)
    }
}

/// Samples per run of the batch path (a block longer than this is run in several).
const RUN: usize = 32;
/// Samples computed side by side in the phases whose samples are independent.
const LANES: usize = 4;

/// The four lanes of a group, unrolled: each lane is one sample, and the same operations on
/// consecutive samples are what a SIMD unit runs side by side.
macro_rules! lanes {
    ($l:ident, $body:block) => {{
        {
            let $l = 0;
            $body
        }
        {
            let $l = 1;
            $body
        }
        {
            let $l = 2;
            $body
        }
        {
            let $l = 3;
            $body
        }
    }};
}

/// A column of a run: one value per sample.
type Col<T> = [T; RUN];

/// The samples of a run, column by column, and what its phases compute from them.
struct Run<T> {
    /// Samples in the run (the last one may end the block).
    n: usize,
    /// The last sample ends the block.
    ends_block: bool,
    /// Its samples have a magnetometer reading (all of them, or none).
    with_mag: bool,
    gyr: [Col<T>; 3],
    acc: [Col<T>; 3],
    mag: [Col<T>; 3],
    dt: Col<T>,
    /// The scale of the sample's rotated readings: `Δt rot_scale()` inside the block (its
    /// terms of the block sums), `rot_scale()` for the block-end sample (as [`BlockEnd::new`]
    /// rotates them).
    kd: Col<T>,
    /// The block's duration with the sample.
    t: Col<T>,
    h: [Col<T>; 3],
    h2: Col<T>,
    /// `exp(h)` by the series.
    dq: [Col<T>; 4],
    q: [Col<T>; 4],
    /// The readings rotated by the sample's `q`, times `Δt`.
    a_i: [Col<T>; 3],
    m_i: [Col<T>; 3],
    /// The squared deviations of the rest test.
    dev_g: Col<T>,
    dev_a: Col<T>,
}

/// Sample `j` of the columns `c`.
#[inline(always)]
fn get<T: Real, const N: usize>(c: &[Col<T>; N], j: usize) -> [T; N] {
    core::array::from_fn(|i| c[i][j])
}
/// `v` into sample `j` of the columns `c`.
#[inline(always)]
fn put<T: Real, const N: usize>(c: &mut [Col<T>; N], j: usize, v: &[T; N]) {
    for i in 0..N {
        c[i][j] = v[i];
    }
}

impl<T: Real> Run<T> {
    /// An empty run (its columns are overwritten by each [`Run::gather`]).
    fn new() -> Self {
        let z = [T::zero(); RUN];
        Run {
            n: 0,
            ends_block: false,
            with_mag: false,
            gyr: [z; 3],
            acc: [z; 3],
            mag: [z; 3],
            dt: z,
            kd: z,
            t: z,
            h: [z; 3],
            h2: z,
            dq: [z; 4],
            q: [z; 4],
            a_i: [z; 3],
            m_i: [z; 3],
            dev_g: z,
            dev_a: z,
        }
    }

    /// Groups of lanes that hold the run's samples (the lanes past them hold values of earlier
    /// runs: computed with the run's, never used).
    #[inline(always)]
    fn groups(&self) -> usize {
        self.n.div_ceil(LANES).min(RUN / LANES)
    }

    /// The samples up to the block's end, the first one that needs the per-sample path (not
    /// included), the first whose magnetometer presence differs from the first one's, or
    /// [`RUN`] samples. `t_blk`: the block's duration before the run.
    #[inline(always)]
    fn gather<const ADJUST: bool, const MAG: bool>(
        &mut self,
        c: &Coeffs<T>,
        samples: &[Sample<T>],
        t_blk: T,
    ) {
        let r = self;
        let (mut n, mut ends_block) = (0, false);
        let mut t_prev = t_blk;
        for (j, sample) in samples.iter().take(RUN).enumerate() {
            let (gyr, acc, mag) = if ADJUST {
                c.adjusted(sample.gyr, sample.acc, sample.mag)
            } else {
                (sample.gyr, sample.acc, sample.mag)
            };
            let dt = sample.dt;
            if mag.is_some() != MAG
                || !(dt <= c.max_dt && dt > T::zero())
                || !inputs_valid(&gyr, &acc, mag.as_ref(), dt)
            {
                break;
            }
            put(&mut r.gyr, j, &gyr);
            put(&mut r.acc, j, &acc);
            if let Some(m) = mag {
                put(&mut r.mag, j, &m);
            }
            let t = t_prev + dt;
            (r.dt[j], r.t[j], n) = (dt, t, j + 1);
            if !(t + dt * T::HALF < c.interval) {
                r.kd[j] = rot_scale();
                ends_block = true;
                break;
            }
            r.kd[j] = dt * rot_scale::<T>();
            t_prev = t;
        }
        (r.n, r.ends_block, r.with_mag) = (n, ends_block, MAG);
    }

    /// The half rotation vectors `h` and their `exp(h)` by the series (independent samples).
    #[inline(always)]
    fn steps(&mut self, bias: &V<T>) {
        for k in 0..self.groups() {
            lanes!(l, {
                let j = LANES * k + l;
                let g = [self.gyr[0][j], self.gyr[1][j], self.gyr[2][j]];
                let h = scale3(&sub3(&g, bias), self.dt[j] * T::HALF);
                put(&mut self.h, j, &h);
                self.h2[j] = dot3(&h, &h);
            });
        }
        for k in 0..self.groups() {
            lanes!(l, {
                let j = LANES * k + l;
                let dq = exp_series(&get(&self.h, j), self.h2[j]);
                put(&mut self.dq, j, &dq);
            });
        }
    }

    /// The orientations after each sample (the chain that runs sample after sample), written
    /// into `out` too; the run ends before a sample whose step cannot be integrated.
    #[inline(always)]
    fn orientations(&mut self, q0: &Q<T>, out: &mut [Quaternion<T>]) {
        let mut q = *q0;
        for (j, o) in out.iter_mut().enumerate().take(self.n.min(RUN)) {
            let dq = if series_applies(self.h2[j]) {
                get(&self.dq, j)
            } else {
                match exp_exact(&get(&self.h, j)) {
                    Some(dq) => dq,
                    None => {
                        (self.n, self.ends_block) = (j, false);
                        return;
                    }
                }
            };
            q = rotate_step(&q, &dq);
            put(&mut self.q, j, &q);
            *o = positive_w(q);
        }
    }

    /// The rotated readings, times `kd`, and the rest test's deviations (independent samples).
    #[inline(always)]
    fn rotations<const MAG: bool>(&mut self, s: &State<T>) {
        for k in 0..self.groups() {
            lanes!(l, {
                let j = LANES * k + l;
                let kd = self.kd[j];
                let a = qrot(&get(&self.q, j), &scale3(&get(&self.acc, j), kd));
                put(&mut self.a_i, j, &a);
            });
        }
        if MAG {
            for k in 0..self.groups() {
                lanes!(l, {
                    let j = LANES * k + l;
                    let kd = self.kd[j];
                    let m = qrot(&get(&self.q, j), &scale3(&get(&self.mag, j), kd));
                    put(&mut self.m_i, j, &m);
                });
            }
        }
        for k in 0..self.groups() {
            lanes!(l, {
                let j = LANES * k + l;
                let dg = sub3(&get(&self.gyr, j), &s.gyr_lp);
                let da = sub3(&get(&self.acc, j), &s.acc_lp_s);
                (self.dev_g[j], self.dev_a[j]) = (dot3(&dg, &dg), dot3(&da, &da));
            });
        }
    }
}

impl<T: Real> Ahrs<T> {
    /// Sample `j` through the per-sample path, counted and its outputs written.
    #[inline(never)]
    fn run_one(
        &mut self,
        sample: &Sample<T>,
        out: &mut BatchOutput<'_, T>,
        j: usize,
        counts: &mut BatchCounts,
    ) {
        let outcome = self.update_sample(sample);
        counts.add(&outcome);
        out.write(j, self.quaternion(), || self.s.bias, outcome);
    }

    /// A run of `samples` (see [`Run::gather`]), then the block's correction if it ends the
    /// block, or else the next sample through the per-sample path; their outputs written
    /// into `out`. Returns how many samples it ran (at least one; `samples` is not empty).
    #[inline(always)]
    fn run_block<const ADJUST: bool, const MAG: bool>(
        &mut self,
        r: &mut Run<T>,
        next: &mut Run<T>,
        gathered: bool,
        samples: &[Sample<T>],
        out: &mut BatchOutput<'_, T>,
        counts: &mut BatchCounts,
    ) -> (usize, bool) {
        if !self.s.started {
            self.run_one(&samples[0], out, 0, counts);
            return (1, false);
        }
        if !gathered {
            r.gather::<ADJUST, MAG>(&self.c, samples, self.s.blk_t);
        }
        r.steps(&self.s.bias);
        r.orientations(&self.s.q, out.quaternions);
        r.rotations::<MAG>(&self.s);
        let n_in = r.n - usize::from(r.ends_block);
        let Some(n) = self.take_run::<MAG>(r, n_in) else {
            // an invalid value entered the block sums: the per-sample path sorts it out
            let n = samples.len().min(n_in + 1);
            for (j, sample) in samples.iter().enumerate().take(n) {
                self.run_one(sample, out, j, counts);
            }
            return (n, false);
        };
        if n > 0 {
            let status = self.s.status;
            counts.accepted += n;
            counts.rest += if status.rest { n } else { 0 };
            counts.mag_disturbed += if status.mag_disturbed { n } else { 0 };
            // the samples inside the block: the bias and the status the run left
            if let Some(b) = out.biases.as_deref_mut() {
                b[..n].fill(self.s.bias);
            }
            if let Some(o) = out.outcomes.as_deref_mut() {
                o[..n].fill(Ok(status));
            }
        }
        if n == samples.len() {
            return (n, false);
        }
        let gathered = match self.block_end(r, n, n_in) {
            Some(e) => {
                // the next run's samples, which do not depend on the correction (a block
                // starts after it), gathered before it so that the two overlap
                let after = &samples[n + 1..];
                let pre = after.first().is_some_and(|x| x.mag.is_some() == MAG);
                if pre {
                    next.gather::<ADJUST, MAG>(&self.c, after, T::zero());
                }
                let outcome = self.correct(&e);
                counts.add(&outcome);
                out.write(n, self.quaternion(), || self.s.bias, outcome);
                pre && outcome.is_ok()
            }
            None => {
                self.run_one(&samples[n], out, n, counts);
                false
            }
        };
        (n + 1, gathered)
    }

    /// The run's sample `j`, if it ends the block and passes its check (`n_in`: the samples
    /// inside the block).
    #[inline(always)]
    fn block_end(&self, r: &Run<T>, j: usize, n_in: usize) -> Option<BlockEnd<T>> {
        if !(j == n_in && r.ends_block && j < RUN) {
            return None;
        }
        let c = &self.c;
        let still = self.s.blk_still && r.dev_g[j] < c.rest_th_gyr2 && r.dev_a[j] < c.rest_th_acc2;
        let mag_n = r.with_mag.then(|| get(&r.m_i, j));
        let (gyr, a_n, q) = (get(&r.gyr, j), get(&r.a_i, j), get(&r.q, j));
        BlockEnd::from_rotated(&gyr, a_n, mag_n, r.dt[j], r.t[j], q, still)
    }

    /// The block sums of the run's first `n_in` samples (those inside the block), sample after
    /// sample, into the state. Returns how many were taken (fixed point stops before a sample
    /// whose sums are invalid), or `None`, state untouched, when an invalid value entered the
    /// float sums.
    #[inline(always)]
    fn take_run<const MAG: bool>(&mut self, r: &Run<T>, n_in: usize) -> Option<usize> {
        let (c, s) = (&self.c, &self.s);
        let mut still = s.blk_still;
        let (mut sum_h, mut sum_a, mut sum_m, mut t_mag) = (s.blk_h, s.blk_an, s.blk_mn, s.blk_tm);
        let mut check = T::zero();
        let mut n = 0;
        for j in 0..n_in.min(RUN) {
            let a = add3(&sum_a, &get(&r.a_i, j));
            let (m, tm) = if MAG {
                (add3(&sum_m, &get(&r.m_i, j)), t_mag + r.dt[j])
            } else {
                (sum_m, t_mag)
            };
            let sums = sums_to_check(&a, &m);
            if T::INVALID_PROPAGATES {
                check += sums.iter().fold(T::zero(), |x, y| x + *y);
            } else if !sum_valid(&sums) {
                break;
            }
            still = still && r.dev_g[j] < c.rest_th_gyr2 && r.dev_a[j] < c.rest_th_acc2;
            (sum_h, sum_a, sum_m, t_mag) = (add3(&sum_h, &get(&r.h, j)), a, m, tm);
            n = j + 1;
        }
        if !check.is_valid() {
            return None;
        }
        if n > 0 {
            let s = &mut self.s;
            (s.q, s.blk_t, s.blk_still) = (get(&r.q, n - 1), r.t[n - 1], still);
            (s.blk_h, s.blk_an, s.blk_mn, s.blk_tm) = (sum_h, sum_a, sum_m, t_mag);
            s.set_in_block_status();
        }
        Some(n)
    }
}
