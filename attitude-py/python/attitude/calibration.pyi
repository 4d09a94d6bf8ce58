"""Type stubs of attitude.calibration."""

from typing import Any, Dict, Literal, Optional

from . import ArrayLike, Scalar, Vec3

def ellipsoid(
    points: ArrayLike, iterations: int = 20, scalar: Scalar = "f64"
) -> Dict[str, Any]:
    """{"a": (3, 3), "b": (3,)} with |a @ x + b| ~ 1."""

def misalignment(
    primary: ArrayLike,
    secondary: ArrayLike,
    p_ref: Vec3,
    s_ref: Vec3,
    method: Literal["gauss_newton", "iterated"] = "gauss_newton",
    tolerance: Optional[float] = None,
    max_iterations: int = 1000,
    scalar: Scalar = "f64",
) -> Dict[str, Any]:
    """{"r_mis", "iterations", "converged", "last_step", "residual"}."""
