"""The simulated arm: friction laws, sub-step integrators, disturbances and the plant.

Second stage of the data path: it depends on the model only. Controllers never import
anything from here.
"""

from fcc_pin.plant.friction import JointFriction
from fcc_pin.plant.plant import INTEGRATORS, PayloadChange, Plant

__all__ = ["INTEGRATORS", "JointFriction", "PayloadChange", "Plant"]
