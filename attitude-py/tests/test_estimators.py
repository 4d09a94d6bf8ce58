"""The estimator classes: update vs update_batch, rejected samples, argument validation,
configuration keywords, the GIL."""

import threading
import time

import numpy as np
import pytest

import attitude

N = 4000


@pytest.fixture(scope="module")
def piece(trial):
    """The first N samples, with a few bad ones: a NaN gyro, a zero step, a long gap, an
    out-of-range (for I8F24) magnetometer reading and an infinite accelerometer reading."""
    gyr, acc, mag = (trial[k][:N].copy() for k in ("gyr", "acc", "mag"))
    dt = attitude.dt_from_timestamps(trial["t"][:N]).copy()
    gyr[100, 1] = np.nan
    dt[200] = 0.0
    dt[300] = 5.0
    mag[400] = [200.0, 0.0, 0.0]
    acc[500, 2] = np.inf
    return gyr, acc, mag, dt


def loop(f, gyr, acc, mag, dt):
    q, b, rej = [], [], []
    for i in range(len(dt)):
        try:
            f.update(gyr[i], acc[i], None if mag is None else mag[i], dt=float(dt[i]))
            rej.append(False)
        except attitude.AttitudeError:
            rej.append(True)
        q.append(f.quaternion)
        b.append(f.bias)
    return np.array(q), np.array(b), np.array(rej)


@pytest.mark.parametrize("cls", [attitude.Ahrs, attitude.ComplementaryFilter])
@pytest.mark.parametrize("scalar", ["f32", "i8f24", "f64", "i16f48"])
@pytest.mark.parametrize("with_mag", [True, False])
def test_update_loop_equals_batch(piece, cls, scalar, with_mag):
    gyr, acc, mag, dt = piece
    mag = mag if with_mag else None
    out = cls(scalar=scalar, frame="enu").update_batch(gyr, acc, mag, dt=dt)
    q, b, rej = loop(cls(scalar=scalar, frame="enu"), gyr, acc, mag, dt)
    assert out["quaternion"].dtype == q.dtype and out["bias"].dtype == b.dtype
    assert np.array_equal(out["quaternion"], q)
    assert np.array_equal(out["bias"], b)
    assert np.array_equal(out["rejected"], rej)


@pytest.mark.parametrize("cls", [attitude.Ahrs, attitude.ComplementaryFilter])
def test_dtype_of_the_estimates(piece, cls):
    gyr, acc, mag, dt = piece
    defaults = {"f32": np.float32, "f64": np.float64, "i8f24": np.float64, "i16f48": np.float64}
    for scalar, expected in defaults.items():
        f = cls(scalar=scalar)
        assert f.dtype == np.dtype(expected).name and f'dtype="{f.dtype}"' in repr(f)
        out = f.update_batch(gyr[:300], acc[:300], mag[:300], dt=dt[:300])
        for a in (out["quaternion"], out["bias"], f.quaternion, f.euler, f.bias):
            assert a.dtype == expected
    # every spelling numpy.dtype takes; the values are the float64 ones rounded
    wide = cls(scalar="f64").update_batch(gyr, acc, mag, dt=dt)
    for spelling in ("float32", np.float32, np.dtype("float32"), "f4"):
        f = cls(scalar="f64", dtype=spelling)
        out = f.update_batch(gyr, acc, mag, dt=dt)
        assert f.dtype == "float32"
        for k in ("quaternion", "bias"):
            assert np.array_equal(out[k], wide[k].astype(np.float32))
        assert np.array_equal(f.quaternion, wide["quaternion"][-1].astype(np.float32))
    narrow = cls(scalar="f32", dtype=np.float64).update_batch(gyr, acc, mag, dt=dt)
    default = cls(scalar="f32").update_batch(gyr, acc, mag, dt=dt)
    assert narrow["quaternion"].dtype == np.float64
    assert np.array_equal(default["quaternion"], narrow["quaternion"].astype(np.float32))
    for bad in ("int8", "float16", "complex128", "not a dtype", 3.5):
        with pytest.raises(ValueError, match="^dtype: expected None, 'float32' or 'float64'"):
            cls(dtype=bad)


@pytest.mark.parametrize("scalar", ["f32", "i8f24"])
def test_rejected_samples_are_flagged_and_hold_the_state(piece, scalar):
    gyr, acc, mag, dt = piece
    out = attitude.Ahrs(scalar=scalar).update_batch(gyr, acc, mag, dt=dt)
    # a NaN gyroscope, a zero step and a long gap reject the sample; a bad accelerometer (500)
    # or magnetometer (400, out of I8F24's range) reading only counts as absent
    bad = {100, 200, 300}
    assert set(np.flatnonzero(out["rejected"])) == bad
    for i in bad:
        assert np.array_equal(out["quaternion"][i], out["quaternion"][i - 1])
        assert np.array_equal(out["bias"][i], out["bias"][i - 1])
    assert np.isfinite(out["quaternion"]).all()
    assert out["quaternion"].shape == (N, 4) and out["bias"].shape == (N, 3)
    for k in ("rest", "mag_disturbed", "rejected"):
        assert out[k].shape == (N,) and out[k].dtype == np.bool_
    # the flags come from the estimator's status: rest is detected on this (resting) start
    assert out["rest"][: N // 2].any()
    # per-sensor validity, as the status reports it
    f = attitude.Ahrs(scalar=scalar)
    for i in range(501):
        try:
            f.update(gyr[i], acc[i], mag[i], dt=float(dt[i]))
        except attitude.AttitudeError:
            assert i in bad
        if i == 400:
            assert f.status["mag_rejected"] is (scalar == "i8f24")
    assert f.status["acc_rejected"] is True and f.status["mag_rejected"] is False


def test_single_update_raises_the_library_error():
    f = attitude.Ahrs()
    with pytest.raises(attitude.AttitudeError, match="time step must be positive and finite") as e:
        f.update([0, 0, 0], [0, 0, -9.81], dt=0.0)
    assert e.value.kind == "InvalidTimeStep"
    assert isinstance(e.value, ValueError)
    with pytest.raises(attitude.AttitudeError, match="input is not finite") as e:
        f.update([0, 0, np.nan], [0, 0, -9.81], dt=0.01)
    assert e.value.kind == "NonFinite"
    # the state is untouched: still the initial one
    assert np.array_equal(f.quaternion, [1, 0, 0, 0])
    assert f.status["corrected"] is False


def test_float32_and_non_contiguous_inputs(piece):
    gyr, acc, mag, dt = piece
    ref = attitude.Ahrs(scalar="f32").update_batch(gyr, acc, mag, dt=dt)
    wide = np.zeros((N, 9))
    wide[:, 0:9:3], wide[:, 1:9:3], wide[:, 2:9:3] = gyr, acc, mag
    g, a, m = wide[:, 0:9:3], wide[:, 1:9:3], wide[:, 2:9:3]
    assert not g.flags.c_contiguous
    out = attitude.Ahrs(scalar="f32").update_batch(g, a, m, dt=dt[::1])
    assert np.array_equal(out["quaternion"], ref["quaternion"])
    fortran = attitude.Ahrs(scalar="f32").update_batch(
        np.asfortranarray(gyr), acc, mag, dt=dt
    )
    assert np.array_equal(fortran["quaternion"], ref["quaternion"])
    # float32 arrays: the same as their exact float64 values
    g32, a32, m32 = (x.astype(np.float32) for x in (gyr, acc, mag))
    o32 = attitude.Ahrs(scalar="f32").update_batch(g32, a32, m32, dt=dt.astype(np.float32))
    o64 = attitude.Ahrs(scalar="f32").update_batch(
        g32.astype(np.float64), a32.astype(np.float64), m32.astype(np.float64),
        dt=dt.astype(np.float32).astype(np.float64),
    )
    for k in o64:
        assert np.array_equal(o32[k], o64[k]), k
    # float32 read as it is in every layout (strided, the other byte order, mixed with
    # float64): the same outputs
    wide32 = wide.astype(np.float32)
    dt32 = dt.astype(np.float32)
    strided = attitude.Ahrs(scalar="f32").update_batch(
        wide32[:, 0:9:3], wide32[:, 1:9:3], wide32[:, 2:9:3], dt=dt32
    )
    swapped = attitude.Ahrs(scalar="f32").update_batch(
        g32.astype(">f4"), a32, m32.astype(">f4"), dt=dt32.astype(">f4")
    )
    mixed = attitude.Ahrs(scalar="f32").update_batch(
        g32, a32.astype(np.float64), m32, dt=dt32.astype(np.float64)
    )
    for o in (strided, swapped, mixed):
        for k in o64:
            assert np.array_equal(o[k], o64[k]), k
    # a constant dt
    c1 = attitude.Ahrs().update_batch(gyr[:50], acc[:50], mag[:50], dt=0.0035)
    c2 = attitude.Ahrs().update_batch(gyr[:50], acc[:50], mag[:50], dt=np.full(50, 0.0035))
    assert np.array_equal(c1["quaternion"], c2["quaternion"])


@pytest.mark.parametrize("cls", [attitude.Ahrs, attitude.ComplementaryFilter])
@pytest.mark.parametrize("scalar", ["f32", "i8f24"])
def test_outputs_selects_the_arrays(piece, cls, scalar):
    gyr, acc, mag, dt = piece
    full = cls(scalar=scalar).update_batch(gyr, acc, mag, dt=dt)
    assert list(full) == ["quaternion", "bias", "rest", "mag_disturbed", "rejected"]
    for outputs in (
        "quaternion",
        ["bias"],
        ("rest", "quaternion"),
        ("mag_disturbed",),
        ["rejected", "rejected"],
        ("bias", "rest", "mag_disturbed", "rejected", "quaternion"),
        {"rest": 1, "bias": 2},
    ):
        names = [outputs] if isinstance(outputs, str) else list(outputs)
        f = cls(scalar=scalar)
        out = f.update_batch(gyr, acc, mag, dt=dt, outputs=outputs)
        assert set(out) == set(names)
        for k in out:
            assert out[k].dtype == full[k].dtype and np.array_equal(out[k], full[k])
        # the state is the same whatever is returned
        assert np.array_equal(f.quaternion, full["quaternion"][-1])
    # nothing returned: the state still advances, to the same final estimate
    f = cls(scalar=scalar)
    assert f.update_batch(gyr, acc, mag, dt=dt, outputs=()) == {}
    assert np.array_equal(f.quaternion, full["quaternion"][-1])
    assert np.array_equal(f.bias, full["bias"][-1])
    # a split batch gives the same flags: the last accepted sample's flags carry over
    f = cls(scalar=scalar)
    half = N // 2
    a = f.update_batch(gyr[:half], acc[:half], mag[:half], dt=dt[:half], outputs="quaternion")
    b = f.update_batch(gyr[half:], acc[half:], mag[half:], dt=dt[half:], outputs=["rest"])
    assert np.array_equal(a["quaternion"], full["quaternion"][:half])
    assert np.array_equal(b["rest"], full["rest"][half:])
    for bad, message in (
        ("euler", "unknown array 'euler'"),
        (["quaternion", "q"], "unknown array 'q'"),
        ([1], "expected names of arrays"),
        (3, "expected None, a name or a sequence of names"),
    ):
        with pytest.raises(ValueError, match=f"^outputs: {message}"):
            cls(scalar=scalar).update_batch(gyr, acc, mag, dt=dt, outputs=bad)


GOOD = np.zeros((10, 3))


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(gyr=np.zeros((10, 4))), "gyr"),
        (dict(gyr=np.zeros(30)), "gyr"),
        (dict(gyr=np.zeros((10, 3, 1))), "gyr"),
        (dict(gyr=np.zeros((10, 3), dtype=np.int64)), "gyr"),
        (dict(gyr=np.zeros((10, 3), dtype=np.complex128)), "gyr"),
        (dict(gyr="abc"), "gyr"),
        (dict(acc=np.zeros((9, 3))), "acc"),
        (dict(acc=np.zeros((10, 3), dtype=np.float16)), "acc"),
        (dict(mag=np.zeros((11, 3))), "mag"),
        (dict(mag=np.zeros((10, 2))), "mag"),
        (dict(dt=np.zeros(9)), "dt"),
        (dict(dt=np.zeros((10, 1))), "dt"),
        (dict(dt=np.zeros(10, dtype=np.int32)), "dt"),
    ],
)
@pytest.mark.parametrize("cls", [attitude.Ahrs, attitude.ComplementaryFilter])
def test_bad_arguments_raise_value_error_naming_them(cls, kwargs, name):
    args = dict(gyr=GOOD, acc=GOOD, mag=GOOD, dt=np.full(10, 0.01))
    args.update(kwargs)
    f = cls()
    with pytest.raises(ValueError, match=f"^{name}: "):
        f.update_batch(args["gyr"], args["acc"], args["mag"], dt=args["dt"])
    # the estimator is untouched and usable
    assert np.array_equal(f.quaternion, [1, 0, 0, 0])


def test_bad_single_sample_shapes():
    f = attitude.Ahrs()
    with pytest.raises(ValueError, match="^gyr: expected shape"):
        f.update([0, 0], [0, 0, -9.81], dt=0.01)
    with pytest.raises(ValueError, match="^mag: expected shape"):
        f.update([0, 0, 0], [0, 0, -9.81], [[1, 2, 3]], dt=0.01)
    with pytest.raises(ValueError, match="^acc: dtype must be float64 or float32"):
        f.update([0, 0, 0], np.array([0, 0, 1]), dt=0.01)


def test_scalar_and_frame_are_checked():
    with pytest.raises(ValueError, match="^scalar: "):
        attitude.Ahrs(scalar="f16")
    with pytest.raises(ValueError, match="^frame: "):
        attitude.ComplementaryFilter(frame="nwu")
    with pytest.raises(ValueError, match="^preset: "):
        attitude.ComplementaryFilter(preset="fast")


def test_ahrs_config_keywords():
    cfg = attitude.Ahrs().config
    assert cfg["gravity"] == 9.81 and cfg["tau_acc"] == 3.0 and cfg["mag_field"] is None
    assert cfg["max_dt"] == 1.0 and cfg["correction_interval"] == 0.04
    assert np.isclose(cfg["rest_th_gyr"], np.deg2rad(2.0))
    with pytest.raises(TypeError, match="tau_accc"):
        attitude.Ahrs(tau_accc=3.0)
    with pytest.raises(ValueError, match="^tau_acc: expected a number"):
        attitude.Ahrs(tau_acc="slow")
    with pytest.raises(attitude.AttitudeError, match="configuration value out of its allowed range") as e:
        attitude.Ahrs(tau_acc=-1.0)
    assert e.value.kind == "InvalidConfig"
    f = attitude.Ahrs(mag_field=[20.0, 0.0, 40.0], tau_acc=2.0, max_dt=0.5)
    assert f.config["tau_acc"] == 2.0 and list(f.config["mag_field"]) == [20.0, 0.0, 40.0]
    with pytest.raises(attitude.AttitudeError):
        f.update([0, 0, 0], [0, 0, -9.81], dt=0.6)
    f.update([0, 0, 0], [0, 0, -9.81], dt=0.4)


def test_complementary_config_keywords(piece):
    gyr, acc, mag, dt = piece
    cfg = attitude.ComplementaryFilter().config
    assert cfg["kp_acc"] == 1.0 and cfg["triad_init"] is True and cfg["renorm_every"] == 8
    assert list(cfg["acc_reference"]) == [0, 0, -1]
    course = attitude.ComplementaryFilter(preset="course").config
    assert course["kp_acc"] == 10.0 and course["triad_anchor"] == "second"
    with pytest.raises(TypeError, match="gain"):
        attitude.ComplementaryFilter(gain=1.0)
    with pytest.raises(ValueError, match="^initial_dcm: expected a 3x3 array"):
        attitude.ComplementaryFilter(initial_dcm=[1.0, 0.0, 0.0])
    with pytest.raises(attitude.AttitudeError, match="not close to a rotation"):
        attitude.ComplementaryFilter(triad_init=False, initial_dcm=np.diag([1.0, 1.0, -1.0]))
    same = attitude.ComplementaryFilter(kp_acc=1.0, ki_acc=0.01).update_batch(gyr, acc, mag, dt=dt)
    ref = attitude.ComplementaryFilter().update_batch(gyr, acc, mag, dt=dt)
    assert np.array_equal(same["quaternion"], ref["quaternion"])
    other = attitude.ComplementaryFilter(kp_acc=2.0).update_batch(gyr, acc, mag, dt=dt)
    assert not np.array_equal(other["quaternion"], ref["quaternion"])


def test_properties_and_reset(piece):
    gyr, acc, mag, dt = piece
    f = attitude.Ahrs(scalar="f32")
    first = f.update_batch(gyr, acc, mag, dt=dt)
    assert f.quaternion.shape == (4,) and f.bias.shape == (3,) and f.euler.shape == (3,)
    assert np.array_equal(f.quaternion, first["quaternion"][-1])
    assert set(f.status) == {
        "corrected",
        "rest",
        "mag_disturbed",
        "mag_used",
        "mag_reference",
        "acc_rejected",
        "mag_rejected",
    }
    assert f.scalar == "f32" and f.frame == "ned" and "Ahrs" in repr(f)
    # yaw, pitch, roll of the NED quaternion
    w, x, y, z = f.quaternion
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    assert abs(f.euler[0] - yaw) < 1e-5
    f.reset()
    assert np.array_equal(f.quaternion, [1, 0, 0, 0])
    again = f.update_batch(gyr, acc, mag, dt=dt)
    assert np.array_equal(again["quaternion"], first["quaternion"])
    c = attitude.ComplementaryFilter()
    c.update_batch(gyr[:10], acc[:10], mag[:10], dt=dt[:10])
    assert c.status == {"initialised": True, "steps": 10}


def test_update_batch_releases_the_gil(trial):
    reps = 20
    gyr, acc, mag = (np.tile(trial[k], (reps, 1)) for k in ("gyr", "acc", "mag"))
    dt = np.tile(attitude.dt_from_timestamps(trial["t"]), reps)
    f = attitude.Ahrs(scalar="f64")
    ticks = []
    running = threading.Event()
    stop = threading.Event()

    def counter():
        running.set()
        while not stop.is_set():
            ticks.append(time.perf_counter())

    th = threading.Thread(target=counter)
    th.start()
    running.wait()
    t0 = time.perf_counter()
    out = f.update_batch(gyr, acc, mag, dt=dt)
    t1 = time.perf_counter()
    stop.set()
    th.join()
    during = [t for t in ticks if t0 < t < t1]
    assert not out["rejected"].any()
    assert t1 - t0 > 0.05, "the batch is too short to tell"
    # with the GIL held for the whole call the other thread could not run at all inside it
    # (Python switches threads only between bytecodes); it ran thousands of iterations
    assert len(during) > 1000, (len(during), t1 - t0)


def test_dt_from_timestamps_is_the_replay_rule():
    t = np.array([0.0, 0.5, 1.5, np.nan, 2.0, 2.0, 1.0, 4.0])
    dt = attitude.dt_from_timestamps(t)
    expected = [0.5, 0.5, 1.0, np.nan, 0.5, 0.0, -1.0, 3.0]
    np.testing.assert_array_equal(dt, expected)
    assert np.isnan(attitude.dt_from_timestamps([1.0])[0])
    with pytest.raises(ValueError, match="^t: "):
        attitude.dt_from_timestamps(np.zeros((2, 2)))


@pytest.mark.parametrize("cls", [attitude.Ahrs, attitude.ComplementaryFilter])
@pytest.mark.parametrize("scalar", ["f32", "f64", "i8f24", "i16f48"])
def test_hostile_inputs_never_raise_mid_batch(cls, scalar):
    rng = np.random.default_rng(11)
    n = 3000
    special = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e-300, 1e300, 3e38, 127.9, 128.0])

    def column():
        x = rng.normal(scale=rng.choice([1e-3, 1.0, 50.0, 1e4]), size=(n, 3))
        mask = rng.random((n, 3)) < 0.05
        x[mask] = rng.choice(special, size=mask.sum())
        return x

    dt = rng.choice([0.01, 0.0035, 0.0, -0.01, np.nan, 2.0, 1e-9, np.inf], size=n,
                    p=[0.6, 0.2, 0.04, 0.04, 0.04, 0.04, 0.02, 0.02])
    gyr, acc, mag = column(), column(), column()
    out = cls(scalar=scalar).update_batch(gyr, acc, mag, dt=dt)
    q = out["quaternion"]
    assert np.isfinite(q).all() and np.isfinite(out["bias"]).all()
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-3)
    assert out["rejected"].any() and not out["rejected"].all()
    # the batch (chunks of converted rows) is the per-sample path, special values included
    q1, b1, rej1 = loop(cls(scalar=scalar), gyr, acc, mag, dt)
    assert np.array_equal(q, q1) and np.array_equal(out["bias"], b1)
    assert np.array_equal(out["rejected"], rej1)


def test_online_magnetometer_calibration_estimate(trial):
    """Issue 13's distortion m' = S m + b on the shipped trial, the online calibration on: at
    the end its hard iron is within 2 % of |B| of the truth and it is applied (measured 0.6 %);
    it is the default; off, nothing is learnt; the keywords round-trip through `config`."""
    gyr, acc, mag = trial["gyr"], trial["acc"], trial["mag"]
    dt = attitude.dt_from_timestamps(trial["t"])
    norm = np.linalg.norm(mag[:2000], axis=1).mean()
    b = np.array([0.20, -0.10, 0.15]) * norm
    s = np.array([[1.10, 0.05, 0.0], [0.05, 0.92, 0.03], [0.0, 0.03, 1.00]])
    distorted = mag @ s.T + b
    on = attitude.Ahrs(scalar="f32", mag_online_calibration=True)
    q_on = on.update_batch(gyr, acc, distorted, dt=dt)["quaternion"]
    e = on.mag_calibration
    default = attitude.Ahrs(scalar="f32")
    assert default.config["mag_online_calibration"] is True
    q_default = default.update_batch(gyr, acc, distorted, dt=dt)["quaternion"]
    assert np.array_equal(q_on, q_default)
    assert e["a"].shape == (3, 3) and e["b"].shape == (3,)
    assert e["determined"] and e["applied"]
    assert np.linalg.norm(e["hard_iron"] - b) / norm < 0.02
    assert np.all(e["hard_iron_sigma"] > 0)
    off = attitude.Ahrs(scalar="f32", mag_online_calibration=False)
    off.update_batch(gyr, acc, distorted, dt=dt)
    assert not off.mag_calibration["applied"]
    # the learnt estimate starts the next run calibrated (as a device keeps it across power
    # cycles): its dict is a known calibration, applied from the first sample; the whole
    # movement phase is then within issue 13's +1 deg of the undistorted 1.309 (measured
    # 1.112), against 24.1 deg learning from a cold start
    metric = lambda f: attitude.broad.rmse(
        f.update_batch(gyr, acc, distorted, dt=dt)["quaternion"],
        trial["q_ref"], trial["movement"],
    )["total"]
    cold = metric(attitude.Ahrs(scalar="f32", frame="enu", mag_online_calibration=True))
    warm = metric(attitude.Ahrs(scalar="f32", frame="enu", mag_calibration=e))
    assert cold > 20.0 and warm < 1.309 + 1.0, (cold, warm)
    assert on.config["mag_online_calibration"] is True and off.config["mounting"] is None
    assert attitude.ComplementaryFilter().config is not None
    with pytest.raises((TypeError, ValueError)):
        attitude.Ahrs(mag_online_calibration=1.5)


def test_gyroscope_calibrations(trial):
    """Issue 17's gyroscope distortion g' = (I + diag(s)) g, s = (+2, -1.5, +0.5) %, on the
    shipped trial: the known inverse (gyro_calibration) gives the undistorted estimates within
    1e-6 in every quaternion component (f64, the inverse is exact to 1e-16); the online estimate
    (gyro_online_calibration) learns the x and y scale factors of the distortion within 0.1 %
    of the truth relative to the undistorted trial's own estimate (docs/accuracy.md: 0.003 and
    0.004 % measured), and applies them; the keywords round-trip through `config`."""
    gyr, acc, mag = trial["gyr"], trial["acc"], trial["mag"]
    dt = attitude.dt_from_timestamps(trial["t"])
    s = np.array([0.02, -0.015, 0.005])
    distorted = gyr * (1.0 + s)
    known = {"a": np.diag(1.0 / (1.0 + s)), "b": np.zeros(3)}
    clean = attitude.Ahrs(scalar="f64").update_batch(gyr, acc, mag, dt=dt)["quaternion"]
    fixed = attitude.Ahrs(scalar="f64", gyro_calibration=known)
    q = fixed.update_batch(distorted, acc, mag, dt=dt)["quaternion"]
    assert np.max(np.abs(q - clean)) < 1e-6
    assert np.allclose(fixed.config["gyro_calibration"]["a"], known["a"])
    learnt = {}
    for name, g in (("clean", gyr), ("distorted", distorted)):
        f = attitude.Ahrs(scalar="f32", gyro_online_calibration=True)
        f.update_batch(g, acc, mag, dt=dt)
        learnt[name] = f.gyro_calibration
    e, c = learnt["distorted"], learnt["clean"]
    assert e["correction"].shape == (3, 3) and e["applied"].dtype == bool
    truth = s / (1.0 + s)
    for i in (0, 1):
        assert abs(e["estimate"][i, i] - c["estimate"][i, i] - truth[i]) < 0.001
        assert e["applied"][i, i]
    assert attitude.Ahrs().config["gyro_online_calibration"] is False
    with pytest.raises(ValueError, match="gyro_calibration"):
        attitude.Ahrs(gyro_calibration={"a": np.eye(3)})
    with pytest.raises(ValueError, match="gyro_calibration"):
        attitude.Ahrs(gyro_calibration={"a": np.eye(2), "b": np.zeros(3)})
