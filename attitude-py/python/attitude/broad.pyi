"""Type stubs of attitude.broad."""

from typing import Dict, Union

import numpy as np
import numpy.typing as npt

from . import ArrayLike

def rmse(
    q_est: ArrayLike, q_ref: ArrayLike, movement: ArrayLike
) -> Dict[str, Union[float, int]]:
    """{"total", "heading", "inclination"} (deg) and "rows" over movement == 1."""

def errors(q_est: ArrayLike, q_ref: ArrayLike) -> npt.NDArray[np.float64]:
    """Per-sample (total, heading, inclination) errors (rad), (N, 3)."""
