"""The precision study: how an integrated DCM drifts per scalar type, integrator and
renormalisation policy (:func:`drift_table`, the Rust ``attitude::precision::drift_table``).
"""

from ._attitude import study as _native

drift_table = _native.drift_table

__all__ = ["drift_table"]
