"""attitude.wahba, attitude.calibration, attitude.broad and attitude.study."""

import numpy as np
import pytest

import attitude
from attitude import broad, calibration, study, wahba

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
