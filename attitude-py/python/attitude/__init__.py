"""IMU attitude estimation (AHRS) from NumPy, bit-identical to the Rust crate ``attitude``.

Estimators (each runs in a chosen scalar type: ``"f32"``, ``"f64"``, ``"i8f24"`` or
``"i16f48"`` fixed point):

* :class:`Ahrs` -- the accurate estimator (gyro bias, rest detection, acceleration and
  magnetic-disturbance rejection);
* :class:`ComplementaryFilter` -- Mahony's explicit complementary filter (the course's).

Both take ``update(gyr, acc, mag=None, dt=...)`` for one sample and
``update_batch(gyr, acc, mag=None, dt=...)`` for ``(N, 3)`` arrays (the loop runs in Rust with
the GIL released). Submodules: :mod:`attitude.wahba` (TRIAD, SVD, q-method),
:mod:`attitude.calibration` (ellipsoid, misalignment), :mod:`attitude.broad` (the BROAD
metric), :mod:`attitude.study` (drift tables).

Conventions: NED reference frame (or ENU with ``frame="enu"``), quaternions scalar first
``[w, x, y, z]`` with ``w >= 0`` rotating sensor vectors into the reference frame; rad, rad/s, s.
Every error of the Rust library raises :class:`AttitudeError` (a ``ValueError``) with the
library's message; wrong shapes, dtypes and lengths raise ``ValueError`` naming the argument.
"""

from ._attitude import (
    Ahrs,
    AttitudeError,
    ComplementaryFilter,
    __version__,
    dt_from_timestamps,
)
from . import broad, calibration, study, wahba

__all__ = [
    "Ahrs",
    "AttitudeError",
    "ComplementaryFilter",
    "__version__",
    "broad",
    "calibration",
    "dt_from_timestamps",
    "study",
    "wahba",
]
