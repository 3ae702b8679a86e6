"""Fair tuning: one protocol and one budget for every compared controller, per sensing.

- :mod:`~fcc_pin.experiments.tuning.space`: each controller's declared parameter
  ranges and the seeded Latin-hypercube candidates.
- :mod:`~fcc_pin.experiments.tuning.cases`: the tuning cases and the paper's
  evaluation cases (a tuning case equal to an evaluation case is refused).
- :mod:`~fcc_pin.experiments.tuning.protocol`: :class:`TuningProtocol`,
  :func:`run_tuning` (all runs in one sweep-engine call) and the judging rules.
- :mod:`~fcc_pin.experiments.tuning.cache`: ``fcc_pin/data/tuned.json``, read back with
  its protocol version and configuration hash checked.
- :mod:`~fcc_pin.experiments.tuning.verdicts`: the paper's cases run with the paper's
  and with the tuned parameters under ideal and realistic sensing, and the three
  verdicts of each controller-comparison claim.
"""

from fcc_pin.experiments.tuning.cache import DEFAULT_PATH, load_tuning, save_tuning
from fcc_pin.experiments.tuning.cases import EVALUATION_CASES, TUNING_CASES, Case, check_cases
from fcc_pin.experiments.tuning.protocol import (
    CHATTER_FACTOR,
    DEFAULT_BUDGET,
    PROTOCOL_VERSION,
    TUNED_CONTROLLERS,
    Candidate,
    TunedController,
    TuningProtocol,
    TuningResult,
    judge,
    run_tuning,
    tuning_config,
)
from fcc_pin.experiments.tuning.space import SEARCH_SPACES, ParameterRange, candidates

__all__ = [
    "CHATTER_FACTOR",
    "DEFAULT_BUDGET",
    "DEFAULT_PATH",
    "EVALUATION_CASES",
    "PROTOCOL_VERSION",
    "SEARCH_SPACES",
    "TUNED_CONTROLLERS",
    "TUNING_CASES",
    "Candidate",
    "Case",
    "ParameterRange",
    "TunedController",
    "TuningProtocol",
    "TuningResult",
    "candidates",
    "check_cases",
    "judge",
    "load_tuning",
    "run_tuning",
    "save_tuning",
    "tuning_config",
]
