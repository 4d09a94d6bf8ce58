//! `Ahrs<f32>` (`update_batch` and the per-sample `update`) against x-io Fusion's C core (its
//! README's advanced settings and its defaults, gain 0.5) and VQF 2.1.2 (double and float), on
//! one recording, in one process: interleaved timed passes in rotating order, per-round ratios.
//! `fusion-bench one V` runs one pass of variant V (for callgrind: 0 batch, 1 per-sample loop,
//! 2/3 Fusion advanced/defaults, 4/5 VQF double/float). Built and run by `run.sh`.
use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::so3::Quaternion;
use attitude::{Estimator, Sample};
use std::ffi::c_void;
use std::hint::black_box;
use std::time::Instant;

extern "C" {
    fn fusion_ahrs_size() -> usize;
    fn fusion_init_advanced(a: *mut c_void, rate: f32, gain: f32);
    fn fusion_init_default(a: *mut c_void, rate: f32);
    fn fusion_run(a: *mut c_void, g: *const f32, acc: *const f32, m: *const f32, n: usize, q: *mut f32);
    fn vqf_new_f64(ts: f64) -> *mut c_void;
    fn vqf_free_f64(p: *mut c_void);
    fn vqf_run_f64(p: *mut c_void, g: *const f64, a: *const f64, m: *const f64, n: usize, q: *mut f64);
    fn vqf_new_f32(ts: f64) -> *mut c_void;
    fn vqf_free_f32(p: *mut c_void);
    fn vqf_run_f32(p: *mut c_void, g: *const f32, a: *const f32, m: *const f32, n: usize, q: *mut f32);
}

struct Data {
    n: usize,
    dt: f64,
    rows: Vec<[f64; 9]>,
}

/// The recording (BROAD columns, uncompressed CSV) named by `$FUSION_BENCH_DATA`.
fn load() -> Data {
    let path = std::env::var("FUSION_BENCH_DATA").expect("FUSION_BENCH_DATA: run through run.sh");
    let s = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut rows = Vec::new();
    let mut t = Vec::new();
    for l in s.lines().skip(1) {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
        t.push(v[0]);
        let mut r = [0.0; 9];
        r.copy_from_slice(&v[1..10]);
        rows.push(r);
    }
    let dt = t[1] - t[0];
    Data { n: rows.len(), dt, rows }
}

// ---- the timed bodies (inline(never) so callgrind can toggle on them) ----
#[inline(never)]
fn att_batch(f: &mut Ahrs<f32>, s: &[Sample<f32>], q: &mut [Quaternion<f32>]) -> u64 {
    let c = f.update_batch(s, q).unwrap();
    black_box(&c);
    0
}
#[inline(never)]
fn att_loop(f: &mut Ahrs<f32>, s: &[Sample<f32>], q: &mut [Quaternion<f32>]) -> u64 {
    let mut rej = 0u64;
    for (x, o) in s.iter().zip(q.iter_mut()) {
        if f.update(x.gyr, x.acc, x.mag, x.dt).is_err() {
            rej += 1;
        }
        *o = f.quaternion();
    }
    rej
}
#[inline(never)]
fn fus_run(a: *mut c_void, g: &[f32], acc: &[f32], m: &[f32], q: &mut [f32]) {
    unsafe { fusion_run(a, g.as_ptr(), acc.as_ptr(), m.as_ptr(), g.len() / 3, q.as_mut_ptr()) }
}
#[inline(never)]
fn vqf64_run(p: *mut c_void, g: &[f64], a: &[f64], m: &[f64], q: &mut [f64]) {
    unsafe { vqf_run_f64(p, g.as_ptr(), a.as_ptr(), m.as_ptr(), g.len() / 3, q.as_mut_ptr()) }
}
#[inline(never)]
fn vqf32_run(p: *mut c_void, g: &[f32], a: &[f32], m: &[f32], q: &mut [f32]) {
    unsafe { vqf_run_f32(p, g.as_ptr(), a.as_ptr(), m.as_ptr(), g.len() / 3, q.as_mut_ptr()) }
}

const NAMES: [&str; 7] = [
    "attitude Ahrs<f32> update_batch",
    "attitude Ahrs<f32> update loop",
    "Fusion advanced (C, gcc -O2)",
    "Fusion defaults (C, gcc -O2)",
    "VQF 2.1.2 f64 (C++, g++ -O2)",
    "VQF 2.1.2 f32 (C++, g++ -O2)",
    "attitude update_batch, mag cal. on",
];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let d = load();
    let n = d.n;
    let rate = (1.0 / d.dt) as f32;
    // like for like with Fusion and VQF, which do not calibrate the magnetometer: the default
    // configuration without its online magnetometer calibration (variant 6 runs the default)
    let mut like_peers = AhrsConfig::default();
    like_peers.mag_online_calibration = false;
    let f0 = Ahrs::<f32>::new(&like_peers).unwrap();
    let f_cal = Ahrs::<f32>::new(&AhrsConfig::default()).unwrap();
    let mut qc = vec![Quaternion::<f32>::default(); n];
    let samples: Vec<Sample<f32>> = d
        .rows
        .iter()
        .map(|r| f0.sample_from_f64([r[0], r[1], r[2]], [r[3], r[4], r[5]], Some([r[6], r[7], r[8]]), d.dt))
        .collect();
    // Fusion inputs: deg/s, g (9.81 m/s², as attitude's default gravity), mag as given; sensor frame unchanged
    let r2d = 180.0 / std::f64::consts::PI;
    let mut fg = Vec::with_capacity(3 * n);
    let mut fa = Vec::with_capacity(3 * n);
    let mut fm = Vec::with_capacity(3 * n);
    let (mut vg, mut va, mut vm) = (Vec::new(), Vec::new(), Vec::new());
    for r in &d.rows {
        for k in 0..3 {
            fg.push((r[k] * r2d) as f32);
            fa.push((r[3 + k] / 9.81) as f32);
            fm.push(r[6 + k] as f32);
            vg.push(r[k]);
            va.push(r[3 + k]);
            vm.push(r[6 + k]);
        }
    }
    let vg32: Vec<f32> = vg.iter().map(|&x| x as f32).collect();
    let va32: Vec<f32> = va.iter().map(|&x| x as f32).collect();
    let vm32: Vec<f32> = vm.iter().map(|&x| x as f32).collect();
    let fsize = unsafe { fusion_ahrs_size() };
    let mut fstate = vec![0u64; fsize / 8 + 1];
    let fp = fstate.as_mut_ptr() as *mut c_void;

    let mut qa = vec![Quaternion::<f32>::default(); n];
    let mut qb = vec![Quaternion::<f32>::default(); n];
    let mut qf = vec![0f32; 4 * n];
    let mut qd = vec![0f32; 4 * n];
    let mut qv64 = vec![0f64; 4 * n];
    let mut qv32 = vec![0f32; 4 * n];

    // one pass of variant v; returns seconds
    let mut run = |v: usize| -> f64 {
        match v {
            0 => {
                let mut f = black_box(f0);
                let t = Instant::now();
                att_batch(&mut f, black_box(&samples), &mut qa);
                let e = t.elapsed().as_secs_f64();
                black_box(&qa);
                e
            }
            1 => {
                let mut f = black_box(f0);
                let t = Instant::now();
                let r = att_loop(&mut f, black_box(&samples), &mut qb);
                let e = t.elapsed().as_secs_f64();
                black_box((r, &qb));
                e
            }
            2 | 3 => {
                unsafe {
                    if v == 2 { fusion_init_advanced(fp, rate, 0.5) } else { fusion_init_default(fp, rate) }
                }
                let out = if v == 2 { &mut qf } else { &mut qd };
                let t = Instant::now();
                fus_run(fp, black_box(&fg), black_box(&fa), black_box(&fm), out);
                let e = t.elapsed().as_secs_f64();
                black_box(&out);
                e
            }
            4 => {
                let p = unsafe { vqf_new_f64(d.dt) };
                let t = Instant::now();
                vqf64_run(p, black_box(&vg), black_box(&va), black_box(&vm), &mut qv64);
                let e = t.elapsed().as_secs_f64();
                unsafe { vqf_free_f64(p) };
                black_box(&qv64);
                e
            }
            5 => {
                let p = unsafe { vqf_new_f32(d.dt) };
                let t = Instant::now();
                vqf32_run(p, black_box(&vg32), black_box(&va32), black_box(&vm32), &mut qv32);
                let e = t.elapsed().as_secs_f64();
                unsafe { vqf_free_f32(p) };
                black_box(&qv32);
                e
            }
            _ => {
                let mut f = black_box(f_cal);
                let t = Instant::now();
                att_batch(&mut f, black_box(&samples), &mut qc);
                let e = t.elapsed().as_secs_f64();
                black_box(&qc);
                e
            }
        }
    };

    if args.get(1).map(|s| s.as_str()) == Some("one") {
        // for callgrind: one pass of one variant
        let v: usize = args[2].parse().unwrap();
        let e = run(v);
        println!("{} one pass {:.1} ns/sample", NAMES[v], e * 1e9 / n as f64);
        return;
    }

    let passes: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let vars: Vec<usize> = vec![0, 1, 2, 3, 4, 5, 6];
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); 7];
    // 2 warm-up rounds discarded; order rotates each round
    for round in 0..passes + 2 {
        for j in 0..vars.len() {
            let v = vars[(j + round) % vars.len()];
            let e = run(v);
            if round >= 2 {
                times[v].push(e * 1e9 / n as f64);
            }
        }
    }
    println!("n = {n} samples, dt = {} s, passes = {passes} per variant (interleaved, rotating order)", d.dt);
    let stats = |v: &Vec<f64>| {
        let mut s = v.clone();
        s.sort_by(|a, b| a.partial_cmp(b).unwrap());
        (s[0], s[s.len() / 2], s[s.len() - 1])
    };
    for &v in &vars {
        let (mn, md, mx) = stats(&times[v]);
        println!("{:40} min {:7.2}  median {:7.2}  max {:7.2} ns/sample", NAMES[v], mn, md, mx);
    }
    // per-round ratios (same round => same machine load)
    let ratio = |a: usize, b: usize| {
        let r: Vec<f64> = times[a].iter().zip(&times[b]).map(|(x, y)| x / y).collect();
        stats(&r)
    };
    for (a, b) in [(0, 2), (1, 2), (0, 3), (1, 0), (4, 2), (5, 2), (0, 4), (0, 5), (6, 2), (6, 0)] {
        let (mn, md, mx) = ratio(a, b);
        println!("ratio {:>32} / {:<30} per-round min {:.3} median {:.3} max {:.3}", NAMES[a], NAMES[b], mn, md, mx);
    }
    let (a0, a2) = (stats(&times[0]), stats(&times[2]));
    println!("ratio of mins batch/Fusion-adv {:.3}, of medians {:.3}", a0.0 / a2.0, a0.1 / a2.1);
    let (a1, _) = (stats(&times[1]), 0);
    println!("ratio of mins loop/Fusion-adv {:.3}, of medians {:.3}", a1.0 / a2.0, a1.1 / a2.1);

    // sanity: outputs identical batch vs loop; angle attitude (body->NED) vs Fusion (NWU) and VQF (ENU)
    let same = qa.iter().zip(&qb).all(|(x, y)| x == y);
    println!("batch == loop bit-identical: {same}");
    let nan_f = qf.iter().filter(|x| !x.is_finite()).count();
    let nan_d = qd.iter().filter(|x| !x.is_finite()).count();
    println!("non-finite Fusion outputs: advanced {nan_f}, defaults {nan_d}; Fusion q[last] adv {:?} def {:?}", &qf[4*n-4..], &qd[4*n-4..]);
    let ang = |q1: [f64; 4], q2: [f64; 4]| {
        let nn = |q: &[f64; 4]| (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        let dot = ((q1[0] * q2[0] + q1[1] * q2[1] + q1[2] * q2[2] + q1[3] * q2[3]) / (nn(&q1) * nn(&q2))).abs().min(1.0);
        2.0 * dot.acos() * r2d
    };
    for &i in &[5000usize, 20000, 40000, n - 1] {
        let a = [qa[i].w as f64, qa[i].x as f64, qa[i].y as f64, qa[i].z as f64];
        let f = [qf[4 * i] as f64, qf[4 * i + 1] as f64, qf[4 * i + 2] as f64, qf[4 * i + 3] as f64];
        // NWU -> NED: q_x(180) ⊗ q = (-x, w, -z, y)
        let f_ned = [-f[1], f[0], -f[3], f[2]];
        let v = [qv64[4 * i], qv64[4 * i + 1], qv64[4 * i + 2], qv64[4 * i + 3]];
        // ENU -> NED: (N,E,D) = (y, x, -z); q_ned = q_c ⊗ q_enu with q_c = (0, s, s, 0), s = sqrt(0.5)
        let s = 0.5f64.sqrt();
        let v_ned = [-s * v[1] - s * v[2], s * v[0] + s * v[3], s * v[0] - s * v[3], s * v[2] - s * v[1]];
        println!(
            "sample {i}: angle(attitude, Fusion->NED) {:.2} deg, angle(attitude, VQF->NED) {:.2} deg",
            ang(a, f_ned),
            ang(a, v_ned)
        );
    }
}
