"""Sensor calibration.

* :func:`ellipsoid` -- the iterated least-squares ellipsoid fit (Dorveaux et al. 2009):
  ``A``, ``B`` with ``|A x + B| ~ 1``;
* :func:`misalignment` -- the rotation between the accelerometer and magnetometer axes
  (Gauss-Newton or the course's iterated Wahba solver).
"""

from ._attitude import calibration as _native

ellipsoid = _native.ellipsoid
misalignment = _native.misalignment

__all__ = ["ellipsoid", "misalignment"]
