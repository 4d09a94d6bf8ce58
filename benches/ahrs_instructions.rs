//! Instruction counts (valgrind/callgrind through gungraun) of `Ahrs` updates: wall-clock
//! figures are noisy on a shared machine, instruction counts are not. Each benchmark runs
//! `N = 1000` updates plus quaternion reads on real samples (BROAD trial 02, movement phase,
//! after a warm-up run over the initial rest that is excluded from the count); divide by 1000
//! for instructions per sample.
//!
//! Needs valgrind and the runner of the same version:
//! `cargo install gungraun-runner --version 0.18.2`, then `cargo bench --bench ahrs_instructions`.

use attitude::ahrs::Ahrs;
use attitude::scalar::I8F24;
use attitude::Real;
use gungraun::{library_benchmark, library_benchmark_group, main};
use std::hint::black_box;

#[path = "ahrs_data.rs"]
mod ahrs_data;

const N: usize = 1000;

type Setup<T> = (Ahrs<T>, Vec<ahrs_data::Sample<T>>, T);

fn run<T: Real>(nine: bool, (mut f, data, dt): Setup<T>) -> T {
    let mut acc = T::zero();
    for s in &data {
        let r = ahrs_data::step(&mut f, nine, &black_box(*s), black_box(dt));
        let _ = black_box(r);
        acc += black_box(f.quaternion()).w;
    }
    acc
}

fn s9_f32() -> Setup<f32> {
    ahrs_data::setup::<f32>(true, N)
}
fn s6_f32() -> Setup<f32> {
    ahrs_data::setup::<f32>(false, N)
}
fn s9_f64() -> Setup<f64> {
    ahrs_data::setup::<f64>(true, N)
}
fn s6_f64() -> Setup<f64> {
    ahrs_data::setup::<f64>(false, N)
}
fn s9_fx() -> Setup<I8F24> {
    ahrs_data::setup::<I8F24>(true, N)
}
fn s6_fx() -> Setup<I8F24> {
    ahrs_data::setup::<I8F24>(false, N)
}

#[library_benchmark]
#[bench::nine_d(setup = s9_f32)]
fn f32_9d(s: Setup<f32>) -> f32 {
    black_box(run(true, s))
}
#[library_benchmark]
#[bench::six_d(setup = s6_f32)]
fn f32_6d(s: Setup<f32>) -> f32 {
    black_box(run(false, s))
}
#[library_benchmark]
#[bench::nine_d(setup = s9_f64)]
fn f64_9d(s: Setup<f64>) -> f64 {
    black_box(run(true, s))
}
#[library_benchmark]
#[bench::six_d(setup = s6_f64)]
fn f64_6d(s: Setup<f64>) -> f64 {
    black_box(run(false, s))
}
#[library_benchmark]
#[bench::nine_d(setup = s9_fx)]
fn i8f24_9d(s: Setup<I8F24>) -> I8F24 {
    black_box(run(true, s))
}
#[library_benchmark]
#[bench::six_d(setup = s6_fx)]
fn i8f24_6d(s: Setup<I8F24>) -> I8F24 {
    black_box(run(false, s))
}

library_benchmark_group!(
    name = ahrs_updates,
    benchmarks = [f32_9d, f32_6d, f64_9d, f64_6d, i8f24_9d, i8f24_6d]
);

main!(library_benchmark_groups = ahrs_updates);
