//! Wall-clock cost of one `Ahrs` update plus reading the quaternion (what the peers' figures in
//! `tests/data/broad` measure), per scalar type and mode, on real samples (BROAD trial 02,
//! movement phase, 4096 samples cycled). `cargo bench --bench ahrs_update`.

use attitude::scalar::I8F24;
use attitude::Real;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

#[path = "ahrs_data.rs"]
mod ahrs_data;

const N: usize = 4096;

fn bench_type<T: Real>(c: &mut Criterion) {
    for nine in [true, false] {
        let (mut f, data, dt) = ahrs_data::setup::<T>(nine, N);
        let name = format!("ahrs_update/{}/{}", T::NAME, if nine { "9D" } else { "6D" });
        let mut i = 0usize;
        c.bench_function(&name, |b| {
            b.iter(|| {
                let s = &data[i % N];
                i += 1;
                let r = if nine {
                    f.update(
                        black_box(s.0),
                        black_box(s.1),
                        black_box(s.2),
                        black_box(dt),
                    )
                } else {
                    f.update_6d(black_box(s.0), black_box(s.1), black_box(dt))
                };
                let _ = black_box(r);
                black_box(f.quaternion())
            })
        });
    }
}

fn benches(c: &mut Criterion) {
    bench_type::<f32>(c);
    bench_type::<f64>(c);
    bench_type::<I8F24>(c);
}

criterion_group!(ahrs, benches);
criterion_main!(ahrs);
