"""Type stubs of attitude.wahba."""

from typing import Literal, Optional

import numpy as np
import numpy.typing as npt

from . import ArrayLike, Scalar, Vec3

def triad(
    first_body: Vec3,
    first_reference: Vec3,
    second_body: Vec3,
    second_reference: Vec3,
    anchor: Literal["first", "second"] = "first",
    scalar: Scalar = "f64",
) -> npt.NDArray[np.float64]:
    """R (NED -> body), (3, 3), the anchor pair matched exactly."""

def solve_svd(
    body: ArrayLike,
    reference: ArrayLike,
    weights: Optional[ArrayLike] = None,
    scalar: Scalar = "f64",
) -> npt.NDArray[np.float64]:
    """The optimal R (NED -> body), (3, 3)."""

def solve_q_method(
    body: ArrayLike,
    reference: ArrayLike,
    weights: Optional[ArrayLike] = None,
    scalar: Scalar = "f64",
) -> npt.NDArray[np.float64]:
    """The optimal attitude as a quaternion [w, x, y, z] (body -> NED), (4,)."""
