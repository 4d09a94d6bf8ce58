"""Type stubs of the attitude package (the classes live in the native module)."""

from typing import Any, Dict, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import broad as broad
from . import calibration as calibration
from . import study as study
from . import wahba as wahba

__version__: str

Scalar = Literal["f32", "f64", "i8f24", "i16f48"]
Frame = Literal["ned", "enu"]
Output = Literal["quaternion", "bias", "rest", "mag_disturbed", "rejected"]
ArrayLike = Union[npt.NDArray[np.float64], npt.NDArray[np.float32], Sequence[Any]]
DType = Union[None, str, type, np.dtype[Any]]
Vec3 = Union[npt.NDArray[np.float64], npt.NDArray[np.float32], Sequence[float]]

class AttitudeError(ValueError):
    """An error of the Rust library, with its message; ``kind`` names the variant."""

    kind: str

class _Estimator:
    def update(
        self, gyr: Vec3, acc: Vec3, mag: Optional[Vec3] = None, *, dt: float
    ) -> None:
        """One sample; raises AttitudeError when it is rejected (state unchanged)."""
    def update_batch(
        self,
        gyr: ArrayLike,
        acc: ArrayLike,
        mag: Optional[ArrayLike] = None,
        *,
        dt: Union[float, ArrayLike],
        outputs: Union[None, Output, Sequence[Output]] = None,
    ) -> Dict[str, npt.NDArray[Any]]:
        """(N, 3) arrays in; dict of "quaternion" (N, 4), "bias" (N, 3) (in ``dtype``), "rest",
        "mag_disturbed", "rejected" (N,) out, or only the arrays ``outputs`` names (the others
        are not computed). Never raises for a rejected sample."""
    @property
    def quaternion(self) -> npt.NDArray[np.floating[Any]]:
        """[w, x, y, z], w >= 0, sensor -> NED (or ENU), in ``dtype``."""
    @property
    def euler(self) -> npt.NDArray[np.floating[Any]]:
        """[yaw, pitch, roll] (rad), 3-2-1, of the NED orientation, in ``dtype``."""
    @property
    def bias(self) -> npt.NDArray[np.floating[Any]]:
        """Gyroscope bias estimate (rad/s), in ``dtype``."""
    @property
    def dtype(self) -> Literal["float32", "float64"]:
        """The dtype of the estimate arrays (default: float32 for scalar="f32", else float64)."""
    @property
    def status(self) -> Dict[str, Union[bool, int]]:
        """Status of the last accepted update."""
    @property
    def scalar(self) -> Scalar: ...
    @property
    def frame(self) -> Frame: ...
    @property
    def config(self) -> Dict[str, Any]:
        """The configuration in force, by keyword."""
    def reset(self) -> None:
        """Back to the initial state (same configuration)."""

class Ahrs(_Estimator):
    """The accurate estimator; keywords are AhrsConfig's fields (SI units) and max_dt."""

    def __init__(
        self,
        scalar: Scalar = "f64",
        frame: Frame = "ned",
        dtype: DType = None,
        *,
        gravity: float = ...,
        tau_acc: float = ...,
        tau_mag: float = ...,
        mag_min_rate: float = ...,
        rest_th_gyr: float = ...,
        rest_th_acc: float = ...,
        rest_filter_tau: float = ...,
        rest_min_time: float = ...,
        tau_bias_rest: float = ...,
        tau_bias_motion: float = ...,
        bias_clip: float = ...,
        mag_norm_th: float = ...,
        mag_dip_th: float = ...,
        tau_mag_ref: float = ...,
        mag_min_undisturbed_time: float = ...,
        mag_new_time: float = ...,
        mag_new_first_time: float = ...,
        mag_new_min_gyr: float = ...,
        mag_max_rejection_time: float = ...,
        mag_rejection_factor: float = ...,
        mag_field: Optional[Vec3] = ...,
        correction_interval: float = ...,
        mounting: Optional[Sequence[Sequence[float]]] = ...,
        mag_calibration: Optional[Dict[str, Any]] = ...,
        acc_calibration: Optional[Dict[str, Any]] = ...,
        mag_online_calibration: bool = ...,
        gyro_calibration: Optional[Dict[str, Any]] = ...,
        gyro_online_calibration: bool = ...,
        max_dt: float = ...,
    ) -> None: ...
    @property
    def gyro_calibration(self) -> Dict[str, Any]:
        """The online gyroscope calibration's estimate: "correction" (3, 3), the matrix A
        applied to the rate, "estimate" and "sigma" (3, 3) of E = I - A (fractions), "applied"
        (3, 3) booleans."""
    @property
    def mag_calibration(self) -> Dict[str, Any]:
        """The online magnetometer calibration's estimate: "a" (3, 3), "b" (3,) of
        x^ = A x + B, "hard_iron", "hard_iron_sigma" (3,), "determined", "applied"."""

class ComplementaryFilter(_Estimator):
    """Mahony's explicit complementary filter (the course's), exponential integrator."""

    def __init__(
        self,
        scalar: Scalar = "f64",
        frame: Frame = "ned",
        preset: Literal["default", "course"] = "default",
        dtype: DType = None,
        *,
        kp_acc: float = ...,
        ki_acc: float = ...,
        kp_mag: float = ...,
        ki_mag: float = ...,
        acc_reference: Vec3 = ...,
        mag_reference: Vec3 = ...,
        misalignment: ArrayLike = ...,
        initial_dcm: ArrayLike = ...,
        initial_bias: Vec3 = ...,
        triad_init: bool = ...,
        triad_anchor: Literal["first", "second"] = ...,
        estimate_dip: bool = ...,
        max_dt: float = ...,
        renorm_every: int = ...,
        renorm_method: Literal["premerlani_bizard", "orthogonal"] = ...,
    ) -> None: ...

def dt_from_timestamps(t: ArrayLike) -> npt.NDArray[np.float64]:
    """The Rust replay's steps from timestamps (backward differences; first row looks ahead)."""
