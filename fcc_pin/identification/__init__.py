"""Measured logs against a model: replay the predicted torque, identify joint friction.

The stage reads a CSV log (:mod:`~fcc_pin.identification.log`), estimates q̇ and q̈ with
one zero-phase local-polynomial filter (:mod:`~fcc_pin.identification.filtering`),
predicts τ = RNEA(q, q̇, q̈) + τ_f(q̇) with the configured robot and friction
(:mod:`~fcc_pin.identification.replay`) and fits a friction law to the residual
τ − RNEA (:mod:`~fcc_pin.identification.fit`). It imports the model, the plant's
friction laws and the config only.
"""

from fcc_pin.identification.filtering import local_polynomial
from fcc_pin.identification.fit import FRICTION_LAWS, identify
from fcc_pin.identification.log import Log, read_log
from fcc_pin.identification.replay import ReplayResult, replay

__all__ = [
    "FRICTION_LAWS",
    "Log",
    "ReplayResult",
    "identify",
    "local_polynomial",
    "read_log",
    "replay",
]
