"""Shared fixtures: the shipped BROAD trial, and the Rust replay tool's output on it.

The Rust reference is obtained by running the replay tool; the command is in ONE place,
:data:`REPLAY_COMMAND` (``attitude replay`` of the command-line crate).
"""

import csv
import functools
import gzip
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
TRIAL = REPO / "tests" / "data" / "broad" / "02_undisturbed_slow_rotation_B.csv.gz"

#: The Rust replay tool, run from the repository root, with `AhrsConfig::default()` (the
#: Python defaults: the replay's own default turns the online magnetometer calibration on);
#: options and the file follow.
REPLAY_COMMAND = [
    "cargo", "run", "--release", "--quiet", "-p", "attitude-cli", "--", "replay", "--mag-cal", "off"
]


@functools.lru_cache(maxsize=None)
def load_trial():
    """The trial's columns as float64 arrays, parsed with Python's correctly rounded
    ``float`` (as the replay parses them with Rust's ``f64::from_str``)."""
    with gzip.open(TRIAL, "rt", newline="") as f:
        r = csv.reader(f)
        header = next(r)
        rows = [[float(x) for x in row] for row in r if row]
    a = np.array(rows, dtype=np.float64)
    col = {name: a[:, i] for i, name in enumerate(header)}
    three = lambda p: np.column_stack([col[p + "_x"], col[p + "_y"], col[p + "_z"]])
    return {
        "t": col["t"],
        "gyr": three("gyr"),
        "acc": three("acc"),
        "mag": three("mag"),
        "q_ref": np.column_stack([col["qw"], col["qx"], col["qy"], col["qz"]]),
        "movement": col["movement"],
    }


@functools.lru_cache(maxsize=None)
def rust_replay(*options):
    """Runs the Rust replay tool with ``options`` on the trial; returns (output lines without
    the header, stderr text)."""
    out = Path(os.environ.get("PYTEST_REPLAY_DIR", REPO / "target")) / (
        "py-replay-" + "-".join(o.strip("-") for o in options) + ".csv"
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = REPLAY_COMMAND + list(options) + ["--out", str(out), str(TRIAL)]
    p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=False)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    lines = out.read_text().splitlines()
    assert lines[0] == "t,qw,qx,qy,qz"
    return lines[1:], p.stderr


def decimal(x):
    """The replay's number format (``attitude::report::write_decimal`` with 9 decimals):
    correctly rounded, no sign on a value that rounds to zero, ``nan``/``inf``/``-inf``."""
    if np.isnan(x):
        return "nan"
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    s = "%.9f" % x
    if s.lstrip("-").replace(".", "").strip("0") == "":
        return "0.000000000"
    return s


def replay_lines(t, q):
    """Rows ``t,qw,qx,qy,qz`` as the replay writes them."""
    return [",".join(decimal(v) for v in (ti, *qi)) for ti, qi in zip(t.tolist(), q.tolist())]


@pytest.fixture(scope="session")
def trial():
    return load_trial()
