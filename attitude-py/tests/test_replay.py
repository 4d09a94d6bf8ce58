"""update_batch against the Rust replay tool on the shipped BROAD trial: the same numbers,
byte for byte in the replay's output format (9 decimals: finer than one LSB of f32 and I8F24
near 1, so distinct values of those types print differently), and the same BROAD metric."""

import re

import numpy as np
import pytest

import attitude
from conftest import replay_lines, rust_replay


def batch(trial, cls, scalar, frame, mag=True, **kw):
    f = cls(scalar=scalar, frame=frame, **kw)
    dt = attitude.dt_from_timestamps(trial["t"])
    return f.update_batch(trial["gyr"], trial["acc"], trial["mag"] if mag else None, dt=dt)


def first_difference(a, b):
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return f"row {i}: python {x!r} rust {y!r}"
    return f"lengths {len(a)} and {len(b)}"


@pytest.mark.parametrize(
    "scalar,frame,mag",
    [
        ("f32", "enu", True),
        ("i8f24", "enu", True),
        ("f32", "ned", True),
        ("i8f24", "ned", False),
        ("f64", "enu", True),
        ("i16f48", "enu", True),
    ],
)
def test_ahrs_batch_is_the_rust_replay(trial, scalar, frame, mag):
    opts = ("--scalar", scalar, "--frame", frame) + (() if mag else ("--no-mag",))
    rust, _ = rust_replay(*opts)
    out = batch(trial, attitude.Ahrs, scalar, frame, mag, dtype="float64")
    py = replay_lines(trial["t"], out["quaternion"])
    assert len(py) == len(rust) == len(trial["t"]) == 53240
    assert py == rust, first_difference(py, rust)
    assert not out["rejected"].any()
    # the default dtype: float32 for f32 (each value the float64 one rounded once, and in the
    # NED frame exactly it), float64 (these very values) otherwise
    default = batch(trial, attitude.Ahrs, scalar, frame, mag)
    expected = np.float32 if scalar == "f32" else np.float64
    for k in ("quaternion", "bias"):
        assert default[k].dtype == expected
        np.testing.assert_array_equal(default[k], out[k].astype(expected))
        if scalar == "f32" and (frame == "ned" or k == "bias"):
            np.testing.assert_array_equal(default[k].astype(np.float64), out[k])
    for k in ("rest", "mag_disturbed", "rejected"):
        np.testing.assert_array_equal(default[k], out[k])


@pytest.mark.parametrize("scalar", ["f32", "i8f24"])
def test_complementary_batch_is_the_rust_replay(trial, scalar):
    rust, _ = rust_replay("--scalar", scalar, "--frame", "enu", "--preset", "complementary")
    out = batch(trial, attitude.ComplementaryFilter, scalar, "enu", dtype="float64")
    py = replay_lines(trial["t"], out["quaternion"])
    assert py == rust, first_difference(py, rust)


def numpy_broad_rmse(q_est, q_ref, movement):
    """BROAD's calculateRMSE written with NumPy (the reference formulas)."""
    def norm(q):
        return q / np.linalg.norm(q, axis=1, keepdims=True)

    a, b = norm(q_est), norm(q_ref) * np.array([1, -1, -1, -1])
    w = a[:, 0] * b[:, 0] - a[:, 1] * b[:, 1] - a[:, 2] * b[:, 2] - a[:, 3] * b[:, 3]
    x = a[:, 0] * b[:, 1] + a[:, 1] * b[:, 0] + a[:, 2] * b[:, 3] - a[:, 3] * b[:, 2]
    y = a[:, 0] * b[:, 2] - a[:, 1] * b[:, 3] + a[:, 2] * b[:, 0] + a[:, 3] * b[:, 1]
    z = a[:, 0] * b[:, 3] + a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1] + a[:, 3] * b[:, 0]
    e = norm(np.column_stack([w, x, y, z]))
    w, z = e[:, 0], e[:, 3]
    total = 2 * np.arccos(np.clip(np.abs(w), 0, 1))
    heading = 2 * np.arctan(np.abs(z / w))
    incl = 2 * np.arccos(np.clip(np.sqrt(w * w + z * z), 0, 1))
    m = movement == 1
    return [np.rad2deg(np.sqrt(np.nanmean(v[m] ** 2))) for v in (total, heading, incl)]


@pytest.mark.parametrize("scalar", ["f32", "i8f24"])
def test_broad_metric_is_the_rust_one(trial, scalar):
    _, stderr = rust_replay("--scalar", scalar, "--frame", "enu")
    m = re.search(
        r"BROAD RMSE over (\d+) movement rows \[deg\]: 9D total ([\d.]+), heading ([\d.]+), "
        r"inclination ([\d.]+)",
        stderr,
    )
    assert m, stderr
    out = batch(trial, attitude.Ahrs, scalar, "enu", dtype="float64")
    r = attitude.broad.rmse(out["quaternion"], trial["q_ref"], trial["movement"])
    assert r["rows"] == int(m.group(1))
    # the replay prints 4 decimals
    assert ["%.4f" % r[k] for k in ("total", "heading", "inclination")] == [
        m.group(2),
        m.group(3),
        m.group(4),
    ]
    # and the formulas agree with BROAD's, written in NumPy, to rounding
    ref = numpy_broad_rmse(out["quaternion"], trial["q_ref"], trial["movement"])
    np.testing.assert_allclose([r["total"], r["heading"], r["inclination"]], ref, rtol=1e-12)
    # a boolean movement array is the same selection
    r2 = attitude.broad.rmse(out["quaternion"], trial["q_ref"], trial["movement"] == 1)
    assert r2 == r
