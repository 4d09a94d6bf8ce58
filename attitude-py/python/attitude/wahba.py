"""Wahba's problem: the rotation R (NED -> body, ``b = R r``) from vector observations.

* :func:`triad` -- two observations, one matched exactly (the anchor);
* :func:`solve_svd` -- the optimal rotation for any number of weighted pairs (3x3 SVD);
* :func:`solve_q_method` -- the same optimum as a quaternion (Davenport's q-method).

All take ``scalar="f64"`` (or ``"f32"``, ``"i8f24"``, ``"i16f48"``) and raise
:class:`attitude.AttitudeError` for zero, non-finite or parallel (degenerate) observations.
"""

from ._attitude import wahba as _native

triad = _native.triad
solve_svd = _native.solve_svd
solve_q_method = _native.solve_q_method

__all__ = ["triad", "solve_svd", "solve_q_method"]
