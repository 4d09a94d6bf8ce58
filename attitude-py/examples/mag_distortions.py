"""Issue 13's distortions of the magnetometer, m' = S m + b, on the three shipped BROAD trials,
through ``attitude.Ahrs`` (f32 by default, ENU, ``mag_online_calibration`` off and on):

    python attitude-py/examples/mag_distortions.py [SEED] [SCALAR]
    python attitude-py/examples/mag_distortions.py --write DIR


The first case is the issue's (b = [0.20, -0.10, 0.15] |B|, its S); the others draw, with
NumPy's generator seeded by SEED (default 13), a random direction of b, per-axis scale factors
within +-scale and symmetric off-diagonal terms of sin(skew) with random signs. |B| is the mean
field norm of the first 2000 samples. Prints one Markdown table: the BROAD 9D total (deg) over
the movement phase with the calibration off and on, over the second half of the movement
phase with it on and undistorted, how long after the start of motion the calibration was
first applied (to the 2000 samples of a chunk), and the distance of the final hard-iron
estimate from the truth relative to |B|. The batch outputs are those of the Rust replay
(``attitude replay --mag-cal on``).

``--write DIR`` writes the issue's case of each trial as a recording instead
(``DIR/NN_issue13.csv``, the trial's columns with the magnetometer distorted), for the replay
tools (``attitude replay``, ``examples/firmware/replay.sh``).
"""

import csv
import gzip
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
CHUNK = 2000


def load(name):
    with gzip.open(DATA / f"{name}.csv.gz", "rt") as f:
        r = csv.reader(f)
        header = next(r)
        a = np.array([[float(x) for x in row] for row in r if row])
    c = {k: i for i, k in enumerate(header)}

    def pick(*keys):
        return np.ascontiguousarray(a[:, [c[k] for k in keys]])

    return dict(
        t=a[:, c["t"]],
        gyr=pick("gyr_x", "gyr_y", "gyr_z"),
        acc=pick("acc_x", "acc_y", "acc_z"),
        mag=pick("mag_x", "mag_y", "mag_z"),
        q=pick("qw", "qx", "qy", "qz"),
        movement=a[:, c["movement"]] == 1,
    )


def run(d, mag, online, scalar):
    """(whole, second half, final estimate, seconds from motion start to first application)."""
    f = attitude.Ahrs(scalar=scalar, frame="enu", dtype="float64", mag_online_calibration=online)
    dt = attitude.dt_from_timestamps(d["t"])
    n, parts, applied = len(dt), [], None
    for s in range(0, n, CHUNK):
        e = slice(s, s + CHUNK)
        parts.append(f.update_batch(d["gyr"][e], d["acc"][e], mag[e], dt=dt[e])["quaternion"])
        if online and applied is None and f.mag_calibration["applied"]:
            applied = d["t"][min(s + CHUNK, n) - 1]
    q = np.concatenate(parts)
    rows = np.flatnonzero(d["movement"])
    second = np.zeros_like(d["movement"])
    second[rows[len(rows) // 2]:] = d["movement"][rows[len(rows) // 2]:]
    whole = attitude.broad.rmse(q, d["q"], d["movement"])["total"]
    half = attitude.broad.rmse(q, d["q"], second)["total"]
    start = d["t"][rows[0]]
    return whole, half, f.mag_calibration, None if applied is None else applied - start


def cases(rng):
    s = np.array([[1.10, 0.05, 0.0], [0.05, 0.92, 0.03], [0.0, 0.03, 1.00]])
    yield "issue 13's S", 0.27, s, np.array([0.20, -0.10, 0.15])
    for b, scale, skew in [(0.5, 0.10, 3.0), (1.0, 0.10, 3.0), (0.27, 0.20, 5.0), (1.0, 0.20, 5.0)]:
        k = rng.uniform(-scale, scale, 3)
        off = np.sin(np.deg2rad(skew)) * rng.choice([-1, 1], 3)
        s = np.diag(1 + k) + np.array(
            [[0, off[0], off[1]], [off[0], 0, off[2]], [off[1], off[2], 0]]
        )
        label = f"±{scale * 100:.0f} % ({', '.join(f'{x * 100:+.0f}' for x in k)}), {skew:.0f}°"
        yield label, b, s, rng.normal(size=3)


def write(folder):
    """The issue's case of each trial as a CSV recording in `folder`."""
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    label, size, s, direction = next(cases(np.random.default_rng(13)))
    for t in TRIALS:
        d = load(t)
        field = np.linalg.norm(d["mag"][:2000], axis=1).mean()
        b = size * field * direction / np.linalg.norm(direction)
        mag = d["mag"] @ s.T + b
        columns = np.column_stack(
            [d["t"], d["gyr"], d["acc"], mag, d["q"], d["movement"].astype(float)]
        )
        path = folder / f"{t[:2]}_issue13.csv"
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(
                ["t", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z", "mag_x", "mag_y",
                 "mag_z", "qw", "qx", "qy", "qz", "movement"]
            )
            for row in columns:
                w.writerow([repr(float(x)) for x in row[:-1]] + [str(int(row[-1]))])
        print(f"{path}: {label}, |b| = {size:.2f} |B| = {size * field:.4f}")


def main(seed=13, scalar="f32"):
    data = {t: load(t) for t in TRIALS}
    print(
        "| trial | \\|b\\|/\\|B\\| | scale, skew | off: 9D | on: 9D | on: 2nd half "
        "| undistorted 2nd half | applied after [s] | hard-iron error [\\|B\\|] |"
    )
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|")
    for label, size, s, direction in cases(np.random.default_rng(int(seed))):
        for t in TRIALS:
            d = data[t]
            field = np.linalg.norm(d["mag"][:2000], axis=1).mean()
            b = size * field * direction / np.linalg.norm(direction)
            mag = d["mag"] @ s.T + b
            off = run(d, mag, False, scalar)[0]
            whole, half, cal, when = run(d, mag, True, scalar)
            clean = run(d, d["mag"], False, scalar)[1]
            error = np.linalg.norm(cal["hard_iron"] - b) / field
            print(
                f"| {t[:2]} | {size:.2f} | {label} | {off:.2f} | {whole:.2f} | {half:.2f} "
                f"| {clean:.2f} | {'never' if when is None else f'{when:.1f}'} | {error:.3f} |"
            )


if __name__ == "__main__":
    if sys.argv[1:2] == ["--write"] and len(sys.argv) == 3:
        write(sys.argv[2])
    else:
        main(*sys.argv[1:])
