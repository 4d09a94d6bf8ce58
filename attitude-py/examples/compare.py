"""Compares attitude, vqf and imufusion on the shipped BROAD trial and prints one table.

    python attitude-py/examples/compare.py [TRIAL.csv.gz]

Every estimator gets the same samples and is scored with the BROAD metric
(:func:`attitude.broad.rmse`: RMSE over the movement phase, degrees; quaternions sensor -> ENU).
``vqf`` (``pip install vqf``) and ``imufusion`` (``pip install imufusion``) are used when
installed and skipped otherwise. Times are wall-clock per sample of one pass (a batch call for
attitude and VQF, a Python loop for imufusion, which has no batch API); see ``bench.py`` for
the overhead measurement.
"""

import csv
import gzip
import sys
import time
from pathlib import Path

import numpy as np

import attitude

TRIAL = (
    Path(__file__).resolve().parents[2]
    / "tests"
    / "data"
    / "broad"
    / "02_undisturbed_slow_rotation_B.csv.gz"
)


def load_trial(path=TRIAL):
    """The BROAD columns of a trial (``t, gyr_*, acc_*, mag_*, qw..qz, movement``) as float64."""
    with gzip.open(path, "rt", newline="") as f:
        r = csv.reader(f)
        header = next(r)
        a = np.array([[float(x) for x in row] for row in r if row])
    c = {n: a[:, i] for i, n in enumerate(header)}
    xyz = lambda p: np.column_stack([c[p + "_x"], c[p + "_y"], c[p + "_z"]])
    return {
        "t": c["t"],
        "gyr": xyz("gyr"),
        "acc": xyz("acc"),
        "mag": xyz("mag"),
        "q_ref": np.column_stack([c["qw"], c["qx"], c["qy"], c["qz"]]),
        "movement": c["movement"],
    }


def run_attitude(d, scalar="f32", cls=attitude.Ahrs, mag=True):
    f = cls(scalar=scalar, frame="enu")
    dt = attitude.dt_from_timestamps(d["t"])
    t0 = time.perf_counter()
    out = f.update_batch(d["gyr"], d["acc"], d["mag"] if mag else None, dt=dt)
    return out["quaternion"], time.perf_counter() - t0


def run_vqf(d, mag=True):
    import vqf

    ts = float(np.median(np.diff(d["t"])))
    f = vqf.VQF(ts)
    args = [np.ascontiguousarray(d[k]) for k in ("gyr", "acc")]
    if mag:
        args.append(np.ascontiguousarray(d["mag"]))
    t0 = time.perf_counter()
    out = f.updateBatch(*args)
    return out["quat9D" if mag else "quat6D"], time.perf_counter() - t0


def enu_from_nwu(q):
    """``q_z(+90 deg) (x) q``: an NWU-referenced quaternion as an ENU-referenced one."""
    h = np.sqrt(0.5)
    w, x, y, z = q.T
    return np.column_stack([h * (w - z), h * (x - y), h * (y + x), h * (z + w)])


def imufusion_filter(rate, gain=0.5):
    """x-io Fusion (imufusion 1.3.3) with the settings of the BROAD README's "advanced" rows
    (the Fusion README's recommended ones): gain, gyroscope range 2000 deg/s, acceleration and
    magnetic rejection 10 deg, rejection timeout 5 s (imufusion 1.3.3 takes it in seconds, as
    its C header says: ``float rejectionTimeout; // seconds``, converted to samples with
    ``sample_rate``), NWU convention, and its gyroscope Bias algorithm. Returns
    ``(ahrs, bias)``: per sample, ``ahrs.update(bias.update(gyr), acc, mag)``."""
    import imufusion

    ahrs = imufusion.Ahrs()
    ahrs.set_settings(
        imufusion.AhrsSettings(
            sample_rate=rate,
            convention=imufusion.CONVENTION_NWU,
            gain=gain,
            gyroscope_range=2000.0,
            acceleration_rejection=10.0,
            magnetic_rejection=10.0,
            rejection_timeout=5.0,
        )
    )
    bias = imufusion.Bias()
    bias.set_settings(imufusion.BiasSettings(sample_rate=rate))
    return ahrs, bias


def run_imufusion(d, gain=0.5):
    """Fusion as :func:`imufusion_filter` sets it up, gyroscope in deg/s, accelerometer in g;
    its quaternion is NWU-referenced, converted to ENU for the metric."""
    rate = 1.0 / float(np.median(np.diff(d["t"])))
    ahrs, bias = imufusion_filter(rate, gain)
    gyr = np.rad2deg(d["gyr"])
    acc = d["acc"] / 9.81
    mag = d["mag"]
    q = np.empty((len(gyr), 4))
    t0 = time.perf_counter()
    for i in range(len(gyr)):
        ahrs.update(bias.update(gyr[i]), acc[i], mag[i])
        q[i] = ahrs.get_quaternion()
    secs = time.perf_counter() - t0
    return enu_from_nwu(q), secs


def main(path=TRIAL):
    d = load_trial(path)
    n = len(d["t"])
    runs = [
        ("attitude Ahrs f64", lambda: run_attitude(d, "f64")),
        ("attitude Ahrs f32", lambda: run_attitude(d, "f32")),
        ("attitude Ahrs i8f24", lambda: run_attitude(d, "i8f24")),
        ("attitude Ahrs f32 6D", lambda: run_attitude(d, "f32", mag=False)),
        (
            "attitude ComplementaryFilter f32",
            lambda: run_attitude(d, "f32", attitude.ComplementaryFilter),
        ),
        ("vqf VQF (updateBatch)", lambda: run_vqf(d)),
        ("vqf VQF 6D (updateBatch)", lambda: run_vqf(d, mag=False)),
        ("imufusion (loop, gain 0.5)", lambda: run_imufusion(d, 0.5)),
        ("imufusion (loop, gain 0.1)", lambda: run_imufusion(d, 0.1)),
    ]
    print(f"{Path(path).name}: {n} samples, BROAD RMSE over the movement phase [deg]")
    print(f"{'estimator':34} {'total':>8} {'heading':>8} {'inclin.':>8} {'ns/sample':>10}")
    for name, run in runs:
        try:
            q, secs = run()
        except ImportError as e:
            print(f"{name:34} skipped ({e.name} not installed)")
            continue
        r = attitude.broad.rmse(q, d["q_ref"], d["movement"])
        print(
            f"{name:34} {r['total']:8.3f} {r['heading']:8.3f} {r['inclination']:8.3f} "
            f"{secs / n * 1e9:10.1f}"
        )


if __name__ == "__main__":
    main(*sys.argv[1:])
