"""Calls to count with callgrind (the instruction counts of ``docs/python.md``), on the shipped
BROAD trial, f32 9D:

    valgrind --tool=callgrind --collect-atstart=no --toggle-collect=FUNCTION \\
        python attitude-py/examples/callgrind_calls.py MODE [CALLS]

MODE ``python``: CALLS calls (default 1) of ``attitude.Ahrs(scalar="f32").update_batch`` on the
float64 arrays (FUNCTION ``*Core::update_batch*``; the second call's count is the two-call
count minus the one-call count); ``python32``: the same on float32 arrays; ``converted``,
``f64``, ``f64_all``: one pass of ``attitude._attitude._bench_rust_loop`` in that mode
(FUNCTION ``*native_pass_converted*``, ``*native_pass_from_f64*``,
``*native_pass_all_outputs*``: the timed region alone). Divide the collected total by the
number of samples (53 240) and by CALLS.
"""

import sys

import numpy as np

import attitude
from compare import load_trial


def main(mode, calls=1):
    d = load_trial()
    gyr, acc, mag = (np.ascontiguousarray(d[k]) for k in ("gyr", "acc", "mag"))
    dt = attitude.dt_from_timestamps(d["t"])
    g32, a32, m32 = (x.astype(np.float32) for x in (gyr, acc, mag))
    for _ in range(int(calls)):
        if mode == "python":
            attitude.Ahrs(scalar="f32").update_batch(gyr, acc, mag, dt=dt)
        elif mode == "python32":
            attitude.Ahrs(scalar="f32").update_batch(g32, a32, m32, dt=dt)
        else:
            attitude._attitude._bench_rust_loop(gyr, acc, mag, dt, "f32", 1, mode)


if __name__ == "__main__":
    main(*sys.argv[1:])
