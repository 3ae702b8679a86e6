"""The sampled-data loop: references, sensing, the closed-loop simulation and its result.

Third stage of the data path: it drives a plant with a controller; it depends on the
model, the plant and the controllers' public interface.
"""

from typing import TYPE_CHECKING

from fcc_pin.lazy import lazy_exports

if TYPE_CHECKING:  # imported on first use: the loop's modules (fcc_pin.loop.memory) stay cheap
    from fcc_pin.loop.result import Result
    from fcc_pin.loop.simulation import simulate

__getattr__, __dir__ = lazy_exports(
    __name__, {"Result": "fcc_pin.loop.result", "simulate": "fcc_pin.loop.simulation"}
)

__all__ = ["Result", "simulate"]
