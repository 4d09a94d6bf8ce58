"""The BROAD benchmark's orientation error metric (Laidig et al., Data 6(7):72, 2021).

* :func:`rmse` -- per-trial RMSE (degrees) of the total, heading and inclination errors over
  the rows with ``movement == 1``, exactly as BROAD's ``calculateRMSE``;
* :func:`errors` -- the per-sample errors (radians).

BROAD's quaternions are sensor -> ENU: run the estimators with ``frame="enu"``.
"""

from ._attitude import broad as _native

rmse = _native.rmse
errors = _native.errors

__all__ = ["rmse", "errors"]
