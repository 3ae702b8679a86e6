"""Named sensing presets: ``sensing.preset = "ideal"`` or ``"realistic"``.

A preset sets the ``sensing`` keys listed in :data:`SENSING_PRESETS`; every other
sensing key takes its default. In a config file, keys given next to ``preset`` in the
same ``[sensing]`` table override the preset's; on the command line,
``--set sensing.preset=realistic`` replaces every sensing key and later
``--set sensing.*`` change single keys. Every command reads configs the same way, so
``reproduce``, ``simulate``, ``sweep``, ``tune`` and the benchmarks share the presets.

``ideal`` is the exact sampled state with the period-mean TDE acceleration (the
defaults). ``realistic`` is what the joint controller of a common industrial or
collaborative arm measures. Its values are *typical of that class of hardware*, not
taken from one datasheet:

- ``quantization = 524288``: a 19-bit (2¹⁹ counts/rev, 1.2e-5 rad per count)
  absolute encoder on the joint. Joint and servo-motor encoders are sold from 17 to
  26 bit; 19 bit is a middle value and the one DESIGN §10 measured with.
- ``velocity = "backward-difference"`` and ``acceleration = "finite-difference"``: no
  tachometer and no accelerometer. q̇ and the TDE's q̈_{k−1} are differences of encoder
  readings, unfiltered (``acceleration_filter = 0``), as the paper's eq. 12 writes them.
- ``delay = 1``: the controller acts on the reading of the previous cycle (fieldbus
  transfer plus computation take one cycle of a 1-kHz joint loop).
- ``noise.position = 6e-6`` rad: read-out jitter of σ ≈ ½ count. This value is our
  assumption: encoder datasheets give resolution and accuracy, not noise.
  ``noise.velocity`` stays 0 because the velocity is differenced from noisy positions.
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Mapping
from typing import Any

from fcc_pin.errors import ConfigError

__all__ = ["SENSING_PRESETS", "expand_sensing_preset"]

SENSING_PRESETS: dict[str, dict[str, Any]] = {
    "ideal": {},
    "realistic": {
        "acceleration": "finite-difference",
        "velocity": "backward-difference",
        "quantization": 524288,
        "delay": 1,
        "noise": {"position": 6e-6},
    },
}
"""Preset name → the ``sensing`` keys it sets (see the module docstring for sources)."""


def expand_sensing_preset(table: Mapping[str, Any], key: str = "sensing") -> dict[str, Any]:
    """A ``sensing`` table with its ``preset`` key replaced by the preset's keys.

    Args:
        table: A ``sensing`` table holding ``preset`` (and maybe other keys, which win
            over the preset's, key by key inside ``noise`` too).
        key: Dotted key of the table, for the error message.

    Returns:
        The table without ``preset``.

    Raises:
        ConfigError: For an unknown preset name.
    """
    name = table["preset"]
    if not isinstance(name, str) or name not in SENSING_PRESETS:
        close = difflib.get_close_matches(str(name), list(SENSING_PRESETS), n=1)
        hint = f" (did you mean {json.dumps(close[0])}?)" if close else ""
        raise ConfigError(
            f"{key}.preset = {json.dumps(name) if isinstance(name, str) else repr(name)}: "
            f"expected one of {', '.join(json.dumps(n) for n in SENSING_PRESETS)}{hint}"
        )
    out: dict[str, Any] = json.loads(json.dumps(SENSING_PRESETS[name]))
    for k, value in table.items():
        if k == "preset":
            continue
        if isinstance(value, Mapping) and isinstance(out.get(k), dict):
            out[k] = {**out[k], **value}
        else:
            out[k] = value
    return out
