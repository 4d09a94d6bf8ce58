"""Type stubs of attitude.calibration."""

from typing import Any, Dict, Literal, Optional, Union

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

def gyro_aided(
    gyr: ArrayLike,
    mag: ArrayLike,
    dt: Union[float, ArrayLike],
    block: float = 0.04,
    scalar: Scalar = "f64",
) -> Dict[str, Any]:
    """{"a": (3, 3), "b": (3,), "hard_iron": (3,), "hard_iron_sigma": (3,), "determined",
    "applied"}; the calibrated reading is mag @ a.T + b."""

def field_norm(mag: ArrayLike, scalar: Scalar = "f64") -> Dict[str, Any]:
    """The keys of gyro_aided plus "field_norm" (float or None) and "accepted" (int)."""
