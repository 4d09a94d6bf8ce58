"""The Python overhead of ``Ahrs.update_batch`` (f32, 9D) over the Rust batch path, side by
side in one process on the shipped BROAD trial, with VQF's ``updateBatch`` and a per-sample
``imufusion`` loop when installed.

    python attitude-py/examples/bench.py [REPEATS]

The rows (``attitude._attitude._bench_rust_loop`` times the Rust ones, GIL released):

* "Rust update_batch, converted": the library's batch path, ``Estimator::update_batch`` of
  ``Ahrs<f32>``, over samples converted to f32 before the clock starts; it writes the
  quaternion in f32 only. The strictest baseline: it does none of the conversion.
* "Rust update_batch, from f64": the same batch path fed from the same float64 rows the Python
  call gets, the conversion (``sample_from_f64``, 128 rows at a time) timed too. The fair
  baseline: what a Rust user with these arrays runs.
* "Rust update_batch_into, from f64, all outputs": the same, the library writing each
  sample's bias and outcome too (``Estimator::update_batch_into``, into a chunk's buffers):
  exactly what the bindings ask of the library, without their conversion of the outputs.
* "bindings' loop from Rust": the bindings' own batch (``Engine::update_batch``: conversion,
  the replay's step check, the quaternion in float64, the bias and the flags) called from
  Rust, outputs in memory written before: the difference to the Python row is the Python call.
* "attitude.Ahrs f32 update_batch": the whole call from Python (argument checks, the batch,
  the output arrays).

Each figure is the fastest of REPEATS passes (default 7), interleaved so all see the same
machine load; the imufusion loop (with ``compare.py``'s settings) runs REPEATS // 3 passes.
"""

import sys
import time

import numpy as np

import attitude
from compare import imufusion_filter, load_trial


def best(f, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(repeats=7):
    repeats = int(repeats)
    d = load_trial()
    n = len(d["t"])
    gyr, acc, mag = (np.ascontiguousarray(d[k]) for k in ("gyr", "acc", "mag"))
    dt = attitude.dt_from_timestamps(d["t"])
    ts = float(np.median(dt))
    bench = attitude._attitude._bench_rust_loop
    res = {"python": [], "rust": [], "rust_f64": [], "rust_all": [], "engine": []}
    for _ in range(repeats):
        res["python"].append(
            best(lambda: attitude.Ahrs(scalar="f32").update_batch(gyr, acc, mag, dt=dt), 1) / n
        )
        res["rust"].append(bench(gyr, acc, mag, dt, "f32", 1, "converted")[0])
        res["rust_f64"].append(bench(gyr, acc, mag, dt, "f32", 1, "f64")[0])
        res["rust_all"].append(bench(gyr, acc, mag, dt, "f32", 1, "f64_all")[0])
        res["engine"].append(bench(gyr, acc, mag, dt, "f32", 1, "engine")[0])
    py, rs, rf, ra, en = (min(res[k]) for k in ("python", "rust", "rust_f64", "rust_all", "engine"))
    rows = [
        ("Rust update_batch, converted", rs),
        ("Rust update_batch, from f64", rf),
        ("Rust update_batch_into, all outputs", ra),
        ("bindings' loop from Rust", en),
        ("attitude.Ahrs f32 update_batch", py),
    ]
    try:
        import vqf

        v = best(lambda: vqf.VQF(ts).updateBatch(gyr, acc, mag), repeats) / n
        rows.append(("vqf.VQF.updateBatch 9D", v))
    except ImportError:
        print("vqf not installed: skipped")
    try:
        g, a = np.rad2deg(gyr), acc / 9.81

        def fusion():
            ahrs, bias = imufusion_filter(1.0 / ts)
            for i in range(n):
                ahrs.update(bias.update(g[i]), a[i], mag[i])
                ahrs.get_quaternion()

        rows.append(("imufusion per-sample loop", best(fusion, max(1, repeats // 3)) / n))
    except ImportError:
        print("imufusion not installed: skipped")
    print(f"{n} samples, fastest of {repeats} passes")
    head = f"{'ns/sample':>10} {'/ converted':>12} {'/ from f64':>11} {'/ update_batch':>15}"
    print(f"{'':34} {head}")
    for name, s in rows:
        print(f"{name:34} {s * 1e9:10.1f} {s / rs:12.3f} {s / rf:11.3f} {s / py:15.3f}")
    over = lambda base: f"{100 * (py / base - 1):+.1f} %"
    print(f"update_batch over the Rust batch path from the same f64 rows: {over(rf)}")
    print(f"update_batch over the Rust batch path on converted samples: {over(rs)}")
    print(f"update_batch over the Rust batch path with all outputs: {over(ra)}")
    print(f"update_batch over its own loop run from Rust: {over(en)}")


if __name__ == "__main__":
    main(*sys.argv[1:])
