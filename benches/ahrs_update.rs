//! Wall-clock cost of one `Ahrs` update plus reading the quaternion (what the peers' figures in
//! `tests/data/broad` measure), per scalar type and mode, on real samples (BROAD trial 02,
//! movement phase, 4096 samples, each pass from the same warmed-up state), two ways:
//! `ahrs_update/*` one sample per iteration with `black_box` barriers (the latency of one update:
//! nothing overlaps), `ahrs_pass/*` one pass over the samples per iteration (the peers' loop:
//! throughput). `cargo bench --bench ahrs_update`.

use attitude::scalar::I8F24;
use attitude::Real;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

#[path = "ahrs_data.rs"]
mod ahrs_data;

const N: usize = 4096;

fn bench_type<T: Real>(c: &mut Criterion) {
    for nine in [true, false] {
        let (f0, data, dt) = ahrs_data::setup::<T>(nine, N);
        let mut f = f0;
        let name = format!("ahrs_update/{}/{}", T::NAME, if nine { "9D" } else { "6D" });
        let mut i = 0usize;
        c.bench_function(&name, |b| {
            b.iter(|| {
                // Each pass over the slice restarts from the warmed-up state: continuing across
                // the wrap would feed the filter a jump of the true attitude every N samples, and
                // the recovery (large-tilt corrections, a heading error beyond the small-error
                // path) would then dominate the timing instead of the steady state.
                if i.is_multiple_of(N) {
                    f = f0;
                }
                let s = &data[i % N];
                i += 1;
                let r = ahrs_data::step(&mut f, nine, &black_box(*s), black_box(dt));
                let _ = black_box(r);
                black_box(f.quaternion())
            })
        });
    }
}

/// The peers' method (tests/data/broad/README.md, "Peer speed"): a loop over the recording, one
/// update plus reading the quaternion per sample, with no barrier between samples, so the CPU
/// may overlap consecutive updates as it does in a real loop. One iteration = one pass over the
/// N samples from the warmed-up state; criterion's throughput is samples per second
/// (ns per sample = time / N).
fn bench_pass<T: Real>(c: &mut Criterion) {
    let mut g = c.benchmark_group("ahrs_pass");
    g.throughput(Throughput::Elements(N as u64));
    for nine in [true, false] {
        let (f0, data, dt) = ahrs_data::setup::<T>(nine, N);
        let data = black_box(data);
        let name = format!("{}/{}", T::NAME, if nine { "9D" } else { "6D" });
        g.bench_function(&name, |b| {
            b.iter(|| {
                let mut f = black_box(f0);
                let mut out = [T::zero(); 4];
                for s in &data {
                    let r = ahrs_data::step(&mut f, nine, s, dt);
                    let q = f.quaternion();
                    // consume every result (as a replay writing its output would)
                    if r.is_ok() {
                        out[0] += q.w;
                        out[1] += q.x;
                        out[2] += q.y;
                        out[3] += q.z;
                    }
                }
                black_box(out)
            })
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_type::<f32>(c);
    bench_type::<f64>(c);
    bench_type::<I8F24>(c);
    bench_pass::<f32>(c);
    bench_pass::<f64>(c);
    bench_pass::<I8F24>(c);
}

criterion_group!(ahrs, benches);
criterion_main!(ahrs);
