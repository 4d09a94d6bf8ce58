"""Issue 17's distortions of the gyroscope, g' = (I + S) g, on the three shipped BROAD trials,
through ``attitude.Ahrs`` (f32, ENU, the default magnetometer calibration):

    python attitude-py/examples/gyro_distortions.py [SCALAR]
    python attitude-py/examples/gyro_distortions.py --early [SCALAR]
    python attitude-py/examples/gyro_distortions.py --write DIR

The settings: s1 = diag(+1, -1, +1) %, s2 = diag(+2, -1.5, +0.5) %, and s2m = s2 plus
+-0.3 % off the diagonal ([[0, +.3, -.3], [-.3, 0, +.3], [+.3, -.3, 0]] %). The default prints
one Markdown table: the BROAD 9D total and 6D inclination (deg, movement phase) of each trial and
setting with ``gyro_online_calibration`` off and on. The batch outputs are those of the Rust
replay (``attitude replay --gyro-cal on|off``, ``--no-mag`` for 6D).

``--early`` prints, for trial 02 with s2 in 6D, how fast the calibration would have to be
learnt: the inclination error over the first T seconds of motion (s2, off) and from T on (clean;
s2, on), the whole phase if a perfect calibration replaced the uncalibrated error from T on, and
the standard deviations of the three scale factors after the first T seconds of motion.

``--write DIR`` writes every distorted trial as a recording instead (``DIR/NN_SETTING.csv``, the
trial's columns with the gyroscope distorted), for ``attitude replay``.
"""

import csv
import gzip
import math
import pathlib
import sys

import numpy as np

import attitude

DATA = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "broad"
TRIALS = [
    "02_undisturbed_slow_rotation_B",
    "16_undisturbed_fast_translation_B",
    "29_disturbed_stationary_magnet_B",
]
MISALIGNMENT = np.array([[0.0, 0.3, -0.3], [-0.3, 0.0, 0.3], [0.3, -0.3, 0.0]])
SETTINGS = {
    "clean": np.zeros((3, 3)),
    "s1": np.diag([1.0, -1.0, 1.0]),
    "s2": np.diag([2.0, -1.5, 0.5]),
    "s2m": np.diag([2.0, -1.5, 0.5]) + MISALIGNMENT,
}
EARLY = [2.0, 5.0, 10.0, 20.0, 30.0, 60.0]


def load(name):
    with gzip.open(DATA / f"{name}.csv.gz", "rt") as f:
        r = csv.reader(f)
        header = next(r)
        rows = [row for row in r if row]
    a = np.array([[float(x) for x in row] for row in rows])
    c = {k: i for i, k in enumerate(header)}

    def pick(*keys):
        return np.ascontiguousarray(a[:, [c[k] for k in keys]])

    return dict(
        header=header,
        rows=rows,
        t=a[:, c["t"]],
        gyr=pick("gyr_x", "gyr_y", "gyr_z"),
        acc=pick("acc_x", "acc_y", "acc_z"),
        mag=pick("mag_x", "mag_y", "mag_z"),
        q=pick("qw", "qx", "qy", "qz"),
        movement=a[:, c["movement"]] == 1,
    )


def distorted(d, setting):
    """The gyroscope read through (I + S), S the setting in percent."""
    m = np.eye(3) + SETTINGS[setting] / 100.0
    return np.ascontiguousarray(d["gyr"] @ m.T)


def run(d, gyr, online, nine, scalar, rows=None):
    """The quaternions (sensor -> ENU) and the final estimator, over the first `rows` rows."""
    e = slice(None, rows)
    f = attitude.Ahrs(scalar=scalar, frame="enu", dtype="float64", gyro_online_calibration=online)
    dt = attitude.dt_from_timestamps(d["t"][e])
    mag = d["mag"][e] if nine else None
    q = f.update_batch(gyr[e], d["acc"][e], mag, dt=dt)["quaternion"]
    return q, f


def table(scalar="f32"):
    print("| trial | setting | off: 9D | on: 9D | off: 6D incl. | on: 6D incl. |")
    print("|---|---|---:|---:|---:|---:|")
    for name in TRIALS:
        d = load(name)
        for setting in SETTINGS:
            gyr = distorted(d, setting)
            cells = []
            for nine, key in ((True, "total"), (False, "inclination")):
                for online in (False, True):
                    q, _ = run(d, gyr, online, nine, scalar)
                    cells.append(attitude.broad.rmse(q, d["q"], d["movement"])[key])
            print(f"| {name[:2]} | {setting} | " + " | ".join(f"{x:.4f}" for x in cells) + " |")


def early(scalar="f32"):
    d = load(TRIALS[0])
    clean = d["gyr"]
    s2 = distorted(d, "s2")
    q_off, _ = run(d, s2, False, False, scalar)
    q_on, _ = run(d, s2, True, False, scalar)
    q_clean, _ = run(d, clean, False, False, scalar)
    moving = d["movement"]
    since = d["t"] - d["t"][np.flatnonzero(moving)[0]]
    n = moving.sum()

    def inclination(q, mask):
        return attitude.broad.rmse(q, d["q"], mask)["inclination"]

    print("| T [s] | s2, off: before T | clean: from T on | s2, on: from T on "
          "| perfect calibration at T, whole phase | sigma of the x / y / z scale after T [%] |")
    print("|---:|---:|---:|---:|---:|---|")
    for t in EARLY:
        before, after = moving & (since < t), moving & (since >= t)
        e1, e2 = inclination(q_off, before), inclination(q_clean, after)
        bound = math.sqrt((before.sum() * e1**2 + after.sum() * e2**2) / n)
        _, f = run(d, s2, True, False, scalar, rows=int(np.searchsorted(since, t)))
        sigma = np.diag(f.gyro_calibration["sigma"]) * 100.0
        print(f"| {t:g} | {e1:.4f} | {e2:.4f} | {inclination(q_on, after):.4f} | {bound:.4f} | "
              + " / ".join(f"{s:.2f}" for s in sigma) + " |")


def write(folder):
    out = pathlib.Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    for name in TRIALS:
        d = load(name)
        c = [d["header"].index(k) for k in ("gyr_x", "gyr_y", "gyr_z")]
        for setting in SETTINGS:
            if setting == "clean":
                continue
            gyr = distorted(d, setting)
            with open(out / f"{name[:2]}_{setting}.csv", "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(d["header"])
                for row, g in zip(d["rows"], gyr):
                    row = list(row)
                    for i, x in zip(c, g):
                        row[i] = repr(float(x))
                    w.writerow(row)


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--write"] and len(args) == 2:
        write(args[1])
    elif args[:1] == ["--early"] and len(args) <= 2:
        early(*args[1:])
    elif len(args) <= 1 and not any(a.startswith("--") for a in args):
        table(*args)
    else:
        sys.exit(__doc__)
