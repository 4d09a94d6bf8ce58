"""attitude.wahba, attitude.calibration, attitude.broad and attitude.study."""

import gzip
import json
import subprocess

import numpy as np
import pytest

import attitude
from attitude import broad, calibration, study, wahba
from conftest import REPO, TRIAL, load_trial

SCALARS = ["f64", "f32", "i8f24", "i16f48"]
TOL = {"f64": 1e-13, "f32": 1e-5, "i8f24": 1e-5, "i16f48": 1e-12}


def rot(axis, angle):
    """The rotation matrix expm(-[axis x] angle) (the crate's Rexp: NED -> body for a body
    turned by +angle)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) - np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


R_TRUE = rot([0.3, -0.5, 0.8], 1.1)


@pytest.mark.parametrize("scalar", SCALARS)
def test_triad_is_exact_on_noise_free_data(scalar):
    g, h = np.array([0.0, 0.0, 1.0]), np.array([0.5, 0.1, 0.85])
    r = wahba.triad(R_TRUE @ g, g, R_TRUE @ h, h, anchor="second", scalar=scalar)
    assert r.shape == (3, 3)
    np.testing.assert_allclose(r, R_TRUE, atol=TOL[scalar])


def test_triad_errors():
    g = np.array([0.0, 0.0, 1.0])
    with pytest.raises(attitude.AttitudeError, match="vectors are parallel") as e:
        wahba.triad(g, g, 2 * g, g)
    assert e.value.kind == "ParallelVectors"
    with pytest.raises(attitude.AttitudeError, match="zero length"):
        wahba.triad([0, 0, 0], g, [1, 0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match="^first_body: "):
        wahba.triad([0, 1], g, g, g)
    with pytest.raises(ValueError, match="^anchor: "):
        wahba.triad(g, g, [1, 0, 0], [1, 0, 0], anchor="acc")


@pytest.mark.parametrize("scalar", SCALARS)
def test_optimal_solvers_agree(scalar):
    rng = np.random.default_rng(7)
    ref = rng.normal(size=(6, 3))
    body = ref @ R_TRUE.T + 1e-3 * rng.normal(size=(6, 3))
    w = rng.uniform(0.5, 2.0, size=6)
    r = wahba.solve_svd(body, ref, w, scalar=scalar)
    q = wahba.solve_q_method(body, ref, weights=w, scalar=scalar)
    assert q.shape == (4,) and q[0] >= 0
    # the q-method's quaternion rotates body into NED: its DCM (NED -> body) is R
    w0, x, y, z = q
    rq = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y + w0 * z), 2 * (x * z - w0 * y)],
            [2 * (x * y - w0 * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w0 * x)],
            [2 * (x * z + w0 * y), 2 * (y * z - w0 * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    np.testing.assert_allclose(rq, r, atol=100 * TOL[scalar])
    np.testing.assert_allclose(r, R_TRUE, atol=5e-3)
    noise_free = wahba.solve_svd(ref @ R_TRUE.T, ref, scalar=scalar)
    np.testing.assert_allclose(noise_free, R_TRUE, atol=100 * TOL[scalar])


def test_wahba_argument_errors():
    with pytest.raises(ValueError, match="^reference: "):
        wahba.solve_svd(np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="^weights: "):
        wahba.solve_q_method(np.eye(3), np.eye(3), weights=[1.0, 1.0])
    with pytest.raises(attitude.AttitudeError, match="weight is zero, negative or not finite"):
        wahba.solve_svd(np.eye(3), np.eye(3), weights=[1.0, -1.0, 1.0])
    with pytest.raises(attitude.AttitudeError, match="input is not finite"):
        wahba.solve_svd(np.eye(3) * np.nan, np.eye(3))
    # a value outside I8F24's range does not convert
    with pytest.raises(attitude.AttitudeError) as e:
        wahba.solve_svd(np.eye(3) * 1000, np.eye(3), scalar="i8f24")
    assert e.value.kind == "NonFinite"


def sphere(n):
    # the Rust doctest's points (a Fibonacci sphere)
    i = np.arange(n)
    t, f = i * 2.39996, np.arccos(1 - 2 * (i + 0.5) / n)
    return np.column_stack([np.sin(f) * np.cos(t), np.sin(f) * np.sin(t), np.cos(f)])


@pytest.mark.parametrize("scalar", ["f64", "f32"])
def test_ellipsoid_maps_the_points_onto_the_sphere(scalar):
    dist = np.array([[2.0, 0.1, 0.0], [0.0, 1.5, 0.2], [0.0, 0.0, 0.8]])
    pts = sphere(200) @ dist.T + [0.3, -0.2, 0.5]
    c = calibration.ellipsoid(pts, iterations=40, scalar=scalar)
    assert c["a"].shape == (3, 3) and c["b"].shape == (3,)
    norms = np.linalg.norm(pts @ c["a"].T + c["b"], axis=1)
    assert np.abs(norms - 1).max() < (1e-9 if scalar == "f64" else 1e-4)
    with pytest.raises(attitude.AttitudeError, match="too few observations") as e:
        calibration.ellipsoid(pts[:3])
    assert e.value.kind == "TooFewObservations"
    with pytest.raises(ValueError, match="^points: "):
        calibration.ellipsoid(pts[:, :2])


@pytest.mark.parametrize("method", ["gauss_newton", "iterated"])
def test_misalignment_recovers_a_known_rotation(method):
    r_mis = rot([0.02, -0.01, 0.03], np.linalg.norm([0.02, -0.01, 0.03]))
    dip = np.deg2rad(60.0)
    p_n, s_n = np.array([0.0, 0.0, 1.0]), np.array([np.cos(dip), 0.0, np.sin(dip)])
    pb, sb = [], []
    for k in range(30):
        w = np.array([0.3 * k, 1.0 - 0.1 * k, 0.5])
        r = rot(w, np.linalg.norm(w))
        pb.append(r @ p_n)
        sb.append(r_mis @ (r @ s_n))
    m = calibration.misalignment(np.array(pb), np.array(sb), p_n, s_n, method=method)
    assert m["converged"] and m["iterations"] > 0
    np.testing.assert_allclose(m["r_mis"], r_mis, atol=1e-12)
    assert m["residual"] < 1e-12
    with pytest.raises(ValueError, match="^secondary: "):
        calibration.misalignment(np.array(pb), np.array(sb)[:5], p_n, s_n)
    with pytest.raises(ValueError, match="^method: "):
        calibration.misalignment(np.array(pb), np.array(sb), p_n, s_n, method="newton")


def test_broad_errors_of_a_heading_rotation():
    h = np.deg2rad(5.0)
    e = broad.errors([[np.cos(h), 0, 0, np.sin(h)]], [[1.0, 0, 0, 0]])
    np.testing.assert_allclose(np.rad2deg(e[0]), [10.0, 10.0, 0.0], atol=1e-9)
    r = broad.rmse([[np.cos(h), 0, 0, np.sin(h)], [1, 0, 0, 0]], [[1.0, 0, 0, 0]] * 2, [1, 0])
    assert r["rows"] == 1 and abs(r["heading"] - 10.0) < 1e-9
    with pytest.raises(ValueError, match="^q_ref: "):
        broad.rmse(np.zeros((3, 4)), np.zeros((2, 4)), np.zeros(3))
    with pytest.raises(ValueError, match="^movement: "):
        broad.rmse(np.zeros((3, 4)), np.zeros((3, 4)), np.zeros(2))


def test_drift_table():
    t = study.drift_table(scalar="i8f24", checkpoints=[100, 1000])
    assert list(t["steps"]) == [100, 1000] and t["valid"].all()
    assert (t["stopped_at"] == -1).all()
    # without renormalisation I8F24 drifts by about 1.3 LSB per step (the Rust doctest)
    assert t["orthonormality"][1] < 2e-4 and t["attitude_error"][1] < 1e-4
    assert np.isnan(t["closed_form_orthonormality"]).all()
    f = study.drift_table(scalar="f64", integrator="forward", checkpoints=[10, 100])
    np.testing.assert_allclose(f["orthonormality"], f["closed_form_orthonormality"], rtol=1e-6)
    assert (f["f64_error"] == 0).all()
    r = study.drift_table(scalar="f32", input="random", seed=3, max_rate=2.0,
                          renorm_every=8, checkpoints=[500])
    assert r["orthonormality"][0] < 1e-5
    c = study.drift_table(scalar="f32", input="course", checkpoints=[200])
    assert c["valid"][0]
    with pytest.raises(ValueError, match="^integrator: "):
        study.drift_table(integrator="rk4")
    with pytest.raises(ValueError, match="^input: "):
        study.drift_table(input="sine")


def test_submodules_import_and_document():
    import importlib

    for name in ("wahba", "calibration", "broad", "study"):
        m = importlib.import_module("attitude." + name)
        assert m.__doc__ and all(getattr(m, f).__doc__ for f in m.__all__)
    for cls in (attitude.Ahrs, attitude.ComplementaryFilter):
        assert cls.__doc__ and cls.update_batch.__doc__ and cls.quaternion.__doc__


def test_type_stubs_ship_with_the_package():
    from pathlib import Path

    d = Path(attitude.__file__).parent
    for f in ("py.typed", "__init__.pyi", "wahba.pyi", "calibration.pyi", "broad.pyi", "study.pyi"):
        assert (d / f).is_file(), f


def tumble(seconds=60.0, rate=100.0):
    """A synthetic tumble: the body turns at ``w(t)`` (rad/s, body frame, every axis excited) in
    a constant field ``B`` (inertial frame, |B| = 50). Returns (gyr, field in the body frame, dt)."""
    dt = 1.0 / rate
    n = int(seconds * rate)
    t = np.arange(n) * dt
    w = np.column_stack([1.2 * np.sin(0.9 * t), 0.9 * np.cos(0.6 * t), 0.7 * np.sin(1.3 * t + 0.4)])
    b_inertial = 50.0 * np.array([np.cos(1.1), 0.0, np.sin(1.1)])
    q = np.array([1.0, 0.0, 0.0, 0.0])  # body -> inertial
    body = np.empty((n, 3))
    for k in range(n):
        w0, x, y, z = q
        r = np.array(  # the rotation matrix of q (body -> inertial)
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w0 * z), 2 * (x * z + w0 * y)],
                [2 * (x * y + w0 * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w0 * x)],
                [2 * (x * z - w0 * y), 2 * (y * z + w0 * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        body[k] = r.T @ b_inertial
        h = w[k] * dt
        a = np.linalg.norm(h)
        dq = np.concatenate([[np.cos(a / 2)], np.sin(a / 2) * h / a]) if a > 0 else np.array([1.0, 0, 0, 0])
        q = np.array(  # q <- q * dq (the body turns by w dt in its own frame)
            [
                q[0] * dq[0] - q[1] * dq[1] - q[2] * dq[2] - q[3] * dq[3],
                q[0] * dq[1] + q[1] * dq[0] + q[2] * dq[3] - q[3] * dq[2],
                q[0] * dq[2] - q[1] * dq[3] + q[2] * dq[0] + q[3] * dq[1],
                q[0] * dq[3] + q[1] * dq[2] - q[2] * dq[1] + q[3] * dq[0],
            ]
        )
    return w, body, dt


SOFT_IRON = np.array([[1.10, 0.05, 0.0], [0.05, 0.92, 0.03], [0.0, 0.03, 1.00]])
HARD_IRON = np.array([10.0, -5.0, 7.5])  # reading units: |b| = 0.27 |B|


def relative_spread(mag, c):
    n = np.linalg.norm(mag @ c["a"].T + c["b"], axis=1)
    return n.std() / n.mean()


@pytest.mark.parametrize("scalar", ["f64", "f32", "i8f24"])
def test_gyro_aided_recovers_hard_and_soft_iron(scalar):
    # Oracle: the distortion applied. The hard iron within 0.5 % of |B|; the calibrated field's
    # norm constant within 0.2 % (the raw readings' spread is 10 %); the estimate determined.
    gyr, field, dt = tumble()
    mag = field @ SOFT_IRON.T + HARD_IRON
    c = calibration.gyro_aided(gyr, mag, dt, scalar=scalar)
    assert c["a"].shape == (3, 3) and c["hard_iron_sigma"].shape == (3,)
    assert c["determined"]
    assert np.linalg.norm(c["hard_iron"] - HARD_IRON) < 0.005 * 50.0, c["hard_iron"]
    assert relative_spread(mag, c) < 0.002 < 0.05 < relative_spread(mag, {"a": np.eye(3), "b": 0})
    # per-sample steps give the same estimate as the constant step they repeat
    e = calibration.gyro_aided(gyr, mag, np.full(len(gyr), dt), scalar=scalar)
    np.testing.assert_array_equal(e["hard_iron"], c["hard_iron"])


def test_gyro_aided_errors():
    gyr, field, dt = tumble(seconds=2.0)
    with pytest.raises(ValueError, match="^mag: "):
        calibration.gyro_aided(gyr, field[:-1], dt)
    with pytest.raises(ValueError, match="^dt: "):
        calibration.gyro_aided(gyr, field, np.full(3, dt))
    with pytest.raises(attitude.AttitudeError) as e:
        calibration.gyro_aided(gyr, field, -dt)
    assert e.value.kind == "InvalidTimeStep"
    bad = field.copy()
    bad[5, 1] = np.nan
    with pytest.raises(attitude.AttitudeError) as e:
        calibration.gyro_aided(gyr, bad, dt)
    assert e.value.kind == "NonFinite"
    with pytest.raises(attitude.AttitudeError) as e:  # no rotation: nothing to learn from
        calibration.gyro_aided(np.zeros_like(gyr), field, dt)
    assert e.value.kind == "TooFewObservations"


@pytest.mark.parametrize("scalar", ["f64", "f32", "i8f24"])
def test_field_norm_recovers_hard_and_soft_iron(scalar):
    # Oracle: as above, from the readings alone; invalid readings are skipped.
    _, field, _ = tumble()
    mag = field @ SOFT_IRON.T + HARD_IRON
    mag[100] = np.nan
    c = calibration.field_norm(mag, scalar=scalar)
    assert c["determined"] and c["accepted"] > 150
    assert np.linalg.norm(c["hard_iron"] - HARD_IRON) < 0.005 * 50.0, c["hard_iron"]
    good = np.isfinite(mag).all(axis=1)
    assert relative_spread(mag[good], c) < 0.002
    assert c["field_norm"] == pytest.approx(np.linalg.norm(mag[good] @ c["a"].T + c["b"], axis=1).mean(), rel=0.01)
    with pytest.raises(ValueError, match="^mag: "):
        calibration.field_norm(mag[:, :2])


def test_gyro_aided_equals_the_command_line(tmp_path):
    # The shipped trial, its magnetometer distorted, written with exact (shortest round-trip)
    # numbers: `attitude calibrate gyro-aided --json` reads the same values and, skipping the
    # first sample as it does, computes the same estimate bit for bit.
    tr = load_trial()
    norm = np.linalg.norm(tr["mag"][:2000], axis=1).mean()
    mag = tr["mag"] @ SOFT_IRON.T + np.array([0.20, -0.10, 0.15]) * norm
    path = tmp_path / "distorted.csv"
    with gzip.open(TRIAL, "rt") as f:
        header = f.readline().strip()
    with open(path, "w") as f:
        f.write(header + "\n")
        for k in range(len(mag)):
            row = [tr["t"][k], *tr["gyr"][k], *tr["acc"][k], *mag[k], *tr["q_ref"][k], tr["movement"][k]]
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    cmd = ["cargo", "run", "--release", "--quiet", "-p", "attitude-cli", "--", "calibrate",
           "gyro-aided", "--json", str(path)]
    p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=True)
    rust = json.loads(p.stdout)
    dt = attitude.dt_from_timestamps(tr["t"])
    c = calibration.gyro_aided(tr["gyr"][1:], mag[1:], dt[1:])
    np.testing.assert_array_equal(c["a"], np.array(rust["a"]))
    np.testing.assert_array_equal(c["b"], np.array(rust["b"]))
    np.testing.assert_array_equal(c["hard_iron"], np.array(rust["hard_iron"]))
    assert c["determined"] == rust["determined"]
