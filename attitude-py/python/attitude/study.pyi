"""Type stubs of attitude.study."""

from typing import Any, Dict, Literal, Optional, Sequence

import numpy.typing as npt

from . import Scalar, Vec3

def drift_table(
    scalar: Scalar = "f64",
    integrator: Literal["exponential", "forward"] = "exponential",
    input: Literal["constant", "random", "course"] = "constant",
    dt: float = 0.02,
    checkpoints: Optional[Sequence[int]] = None,
    renorm_every: int = 0,
    renorm_method: Literal["premerlani_bizard", "orthogonal"] = "premerlani_bizard",
    seed: int = 0,
    max_rate: float = 1.0,
    rate: Optional[Vec3] = None,
) -> Dict[str, npt.NDArray[Any]]:
    """One entry per checkpoint: steps, orthonormality, attitude_error, f64_error,
    closed_form_orthonormality, valid, stopped_at."""
