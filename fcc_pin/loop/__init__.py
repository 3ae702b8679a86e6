"""The sampled-data loop: references, sensing, the closed-loop simulation and its result.

Third stage of the data path: it drives a plant with a controller; it depends on the
model, the plant and the controllers' public interface.
"""

from fcc_pin.loop.result import Result
from fcc_pin.loop.simulation import simulate

__all__ = ["Result", "simulate"]
