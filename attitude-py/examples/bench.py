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
* "Rust program, fresh outputs": what a Rust program replaying this recording from these f64
  arrays runs to get the outputs the Python call returns: the rows converted and collected
  into a vector of samples, one ``update_batch_into`` into vectors of quaternions, biases and
  outcomes, all allocated in the timed region (fresh memory, as the Python call's outputs).
* "bindings' loop from Rust": the bindings' own batch (``Engine::update_batch_f32``:
  conversion, the replay's step check, the quaternion, the bias and the flags in float32, the
  default dtype of scalar="f32") called from Rust, outputs in memory written before: the
  difference to the Python row is the Python call. "..., float64 outputs": the same with
  ``dtype="float64"``.
* "attitude.Ahrs f32 update_batch": the whole call from Python (argument checks, the batch,
  the output arrays), in the default dtype (float32); "..., dtype=float64": float64 outputs.
* "..., outputs='quaternion'": the same call returning the quaternion only, the output of the
  Rust batch path (``update_batch(..., outputs="quaternion")``): the same work as the
  baseline "from f64", so the difference is what the Python call adds.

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
    keys = (
        "python", "python_f64", "python_q", "rust", "rust_f64", "rust_all", "rust_fresh",
        "engine", "engine_f64",
    )
    res = {k: [] for k in keys}
    for _ in range(repeats):
        for key, dtype, outputs in (
            ("python", None, None),
            ("python_f64", "float64", None),
            ("python_q", None, "quaternion"),
        ):
            call = lambda: attitude.Ahrs(scalar="f32", dtype=dtype).update_batch(
                gyr, acc, mag, dt=dt, outputs=outputs
            )
            res[key].append(best(call, 1) / n)
        for key, mode in (
            ("rust", "converted"),
            ("rust_f64", "f64"),
            ("rust_all", "f64_all"),
            ("rust_fresh", "fresh"),
            ("engine", "engine"),
            ("engine_f64", "engine_f64"),
        ):
            res[key].append(bench(gyr, acc, mag, dt, "f32", 1, mode)[0])
    py, py64, pyq, rs, rf, ra, rfr, en, en64 = (min(res[k]) for k in keys)
    rows = [
        ("Rust update_batch, converted", rs),
        ("Rust update_batch, from f64", rf),
        ("Rust update_batch_into, all outputs", ra),
        ("Rust program, fresh outputs", rfr),
        ("bindings' loop from Rust", en),
        ("bindings' loop, float64 outputs", en64),
        ("attitude.Ahrs f32 update_batch", py),
        ("..., dtype=float64", py64),
        ("..., outputs='quaternion'", pyq),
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
    print(f"{'':36} {head}")
    for name, s in rows:
        print(f"{name:36} {s * 1e9:10.1f} {s / rs:12.3f} {s / rf:11.3f} {s / py:15.3f}")
    over = lambda t, base: f"{100 * (t / base - 1):+.1f} %"
    print(f"update_batch over the Rust batch path from the same f64 rows: {over(py, rf)}")
    print(f"update_batch over the Rust batch path on converted samples: {over(py, rs)}")
    print(f"update_batch over the Rust batch path with all outputs: {over(py, ra)}")
    print(f"update_batch over a Rust program writing the same outputs: {over(py, rfr)}")
    print(f"update_batch over its own loop run from Rust: {over(py, en)}")
    print(f"update_batch, dtype=float64, over the batch path from f64 rows: {over(py64, rf)}")
    print(f"update_batch, dtype=float64, over its own loop run from Rust: {over(py64, en64)}")
    print(
        "update_batch, outputs='quaternion', over the batch path from the same f64 rows: "
        f"{over(pyq, rf)}"
    )


if __name__ == "__main__":
    main(*sys.argv[1:])
