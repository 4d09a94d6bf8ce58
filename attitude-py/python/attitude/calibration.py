"""Sensor calibration.

* :func:`ellipsoid` -- the iterated least-squares ellipsoid fit (Dorveaux et al. 2009):
  ``A``, ``B`` with ``|A x + B| ~ 1``;
* :func:`misalignment` -- the rotation between the accelerometer and magnetometer axes
  (Gauss-Newton or the course's iterated Wahba solver);
* :func:`gyro_aided` -- the magnetometer's hard and soft iron from a recording with a
  gyroscope (the reading minus the hard iron turns with the gyroscope);
* :func:`field_norm` -- the magnetometer's hard and soft iron from its readings alone (the
  field's norm is constant).

The magnetometer calibrations return ``a``, ``b`` in the form ``Ahrs(mag_calibration=...)``
takes: the calibrated reading is ``mag @ a.T + b``.
"""

from ._attitude import calibration as _native

ellipsoid = _native.ellipsoid
misalignment = _native.misalignment
gyro_aided = _native.gyro_aided
field_norm = _native.field_norm

__all__ = ["ellipsoid", "misalignment", "gyro_aided", "field_norm"]
