"""The controller interface: a streaming per-sample API over one observation matrix.

A controller sees, at each sample k, exactly what a real joint controller sees. It
holds one *observation* matrix :attr:`Controller.obs` of shape ``(OBS_ROWS, n)``
whose rows are

========== ===================================================================
``Q``      sampled joint positions q_k (rad)
``DQ``     sampled joint velocities q̇_k (rad/s)
``DDQ``    acceleration q̈_{k−1} of the last period, as sensed (rad/s²)
``U``      torque u_{k−1} actually applied in the last period, after saturation (N·m)
``Q_D``    desired position q_d(t_k) (rad)
``DQ_D``   desired velocity q̇_d(t_k) (rad/s)
``DDQ_D``  desired acceleration q̈_d(t_k) (rad/s²)
========== ===================================================================

The rows ``DDQ`` and ``U`` are the TDE memory. There are two ways to drive a
controller, and both run the same compiled law (:meth:`Controller.compute`):

- **Streaming** (anyone's loop): ``u = ctrl.step(q, dq, q_des, dq_des, ddq_des)`` fills
  ``obs`` itself, with q̈_{k−1} from the caller (``ddq=``) or from second differences
  of the sampled positions, and u_{k−1} from the last command or from
  :meth:`Controller.applied` when the caller saturates.
- **Simulation** (:func:`fcc_pin.simulate`, the hot path): the sensor writes the
  measured rows into ``ctrl.obs`` and the saturation writes ``U``, then the loop calls
  ``ctrl.compute(row, ctrl.obs, out)``.

A controller never receives the plant or its model; model-based baselines are given an
explicit model copy at construction. Internal signals (:attr:`Controller.trace_names`)
are kept for the last sample only, unless :meth:`Controller.enable_log` asks for a
ring buffer of the last ``capacity`` samples.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np

from fcc_pin.controllers.configs import ControllerConfig
from fcc_pin.errors import ConfigError

Q, DQ, DDQ, U, Q_D, DQ_D, DDQ_D = range(7)
OBS_ROWS = 7
NO_LOG = -1
"""Log row meaning "do not log this sample"."""


@numba.njit(cache=True)
def _fill_observation(obs, history, q, dq, q_des, dq_des, ddq_des, ddq, u_prev, first, period):  # noqa: ANN001, ANN202, E501
    """Write one sample into ``obs``; q̈_{k−1} from ``ddq`` or second differences.

    Returns 0, or 1 when an input's length is not the number of joints (nothing written).
    """
    n = obs.shape[1]
    if (q.shape[0] != n or dq.shape[0] != n or q_des.shape[0] != n or dq_des.shape[0] != n
            or ddq_des.shape[0] != n or (ddq.shape[0] != 0 and ddq.shape[0] != n)):
        return 1
    inv_period_sq = 1.0 / period**2
    for i in range(n):
        if first:  # constant velocity before the first sample: q̈_{−1} = 0
            history[0, i] = q[i] - period * dq[i]
            history[1, i] = q[i] - 2.0 * period * dq[i]
        obs[Q, i] = q[i]
        obs[DQ, i] = dq[i]
        if ddq.shape[0] == n:
            obs[DDQ, i] = ddq[i]
        else:
            obs[DDQ, i] = (q[i] - 2.0 * history[0, i] + history[1, i]) * inv_period_sq
        history[1, i] = history[0, i]
        history[0, i] = q[i]
        obs[U, i] = u_prev[i]
        obs[Q_D, i] = q_des[i]
        obs[DQ_D, i] = dq_des[i]
        obs[DDQ_D, i] = ddq_des[i]
    return 0


_NO_ACCELERATION = np.zeros(0)


class Controller(abc.ABC):
    """A sampled-data joint controller.

    Subclasses implement :meth:`compute` (the law, called once per control period: keep
    it allocation-free) and :meth:`_reset_state` for their own state.

    Args:
        config: The controller's parameters.
        n_joints: Number of controlled joints.
        period: Control period L (s).
    """

    name: ClassVar[str] = ""
    trace_names: ClassVar[tuple[str, ...]] = ()
    """Internal signals the law can log, one channel each (per joint)."""
    batch_law: ClassVar[Any] = None
    """The compiled law over a batch of controllers of this class, or ``None``.

    Signature ``law(obs, *arguments, row, log, out, active)``: ``obs`` of shape
    ``(B, OBS_ROWS, n)``, each of :meth:`batch_arguments` stacked along a new first axis,
    ``log`` ``(B, channels, rows, n)``, ``out`` ``(B, n)`` and ``active`` ``(B,)`` (runs
    with ``active[b] == 0`` are skipped). Run ``b`` computes exactly what :meth:`compute`
    computes for controller ``b``.
    """

    def __init__(self, config: ControllerConfig, n_joints: int, period: float) -> None:
        self.config = config
        self.n_joints = int(n_joints)
        self.period = float(period)
        self.obs = np.zeros((OBS_ROWS, self.n_joints))
        self.log = np.zeros((self.log_channels(), 1, self.n_joints))  # the last sample
        self._history = np.zeros((2, self.n_joints))
        self._command = np.zeros(self.n_joints)
        self._applied = np.zeros(self.n_joints)
        self._applied_given = False
        self._k = 0

    # ------------------------------------------------------------------ the law
    @abc.abstractmethod
    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:
        """Write the torque command u_k (N·m) for observation ``obs`` into ``out``.

        Args:
            row: Row of :attr:`log` to write the internal signals into, or ``NO_LOG``
                (rows outside the log are not written). :func:`fcc_pin.simulate` passes
                the sample's index within its chunk of 4096 samples, which is k only in
                runs shorter than one chunk.
            obs: The observation matrix (normally :attr:`obs`).
            out: Output torque (N·m), shape ``(n_joints,)``.
        """

    def batch_arguments(self) -> tuple[Any, ...]:
        """The per-controller arguments of :attr:`batch_law`, in order (arrays or floats).

        Arrays among them that the law updates (adapted parameters, integrals) are this
        controller's own state: a batch engine copies the stacked values back into them.
        """
        return ()

    def _reset_state(self) -> None:
        """Reset the law's own state (adapted parameters, integrals) to its initial value."""

    def log_channels(self) -> int:
        """Number of channels of :attr:`log` (the traces this controller writes)."""
        return len(self.trace_names)

    # ------------------------------------------------------------------ streaming
    def reset(self) -> None:
        """Forget the past: TDE memory (u_{k−1} = 0, q̈_{k−1} = 0), state and log position."""
        self._reset_state()
        self.obs[:] = 0.0
        self._command[:] = 0.0
        self._applied_given = False
        self._k = 0

    def step(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        q_des: np.ndarray,
        dq_des: np.ndarray,
        ddq_des: np.ndarray,
        ddq: np.ndarray | None = None,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """One control period: the torque u_k for the sample (q_k, q̇_k).

        Args:
            q: Sampled positions q_k (rad), float64, shape ``(n_joints,)``.
            dq: Sampled velocities q̇_k (rad/s).
            q_des: Desired positions q_d(t_k) (rad).
            dq_des: Desired velocities (rad/s).
            ddq_des: Desired accelerations (rad/s²).
            ddq: The acceleration of the *last* period q̈_{k−1} (rad/s²) when the caller
                has one; ``None`` uses (q_k − 2q_{k−1} + q_{k−2})/L² of the sampled
                positions (zero at the first sample after :meth:`reset`).
            out: Array to write u_k into (saves an allocation); ``None`` returns a new one.

        Returns:
            The command u_k (N·m). Unless :meth:`applied` is called before the next
            step, TDE takes it as the torque applied over this period.
        """
        previous = self._applied if self._applied_given else self._command
        if _fill_observation(
            self.obs, self._history, q, dq, q_des, dq_des, ddq_des,
            _NO_ACCELERATION if ddq is None else ddq, previous, self._k == 0, self.period,
        ):  # fmt: skip
            self._bad_input(q, dq, q_des, dq_des, ddq_des, ddq)
        self._applied_given = False
        rows = self.log.shape[1]
        self.compute(self._k % rows if rows else NO_LOG, self.obs, self._command)
        self._k += 1
        if out is None:
            return self._command.copy()
        out[:] = self._command
        return out

    def _bad_input(self, *arrays: np.ndarray | None) -> None:
        names = ("q", "dq", "q_des", "dq_des", "ddq_des", "ddq")
        for name, value in zip(names, arrays, strict=True):
            if value is not None and np.shape(value) != (self.n_joints,):
                raise ConfigError(
                    f"{self.name}.step: {name} has shape {np.shape(value)}; expected "
                    f"({self.n_joints},), one value per joint"
                )
        raise ConfigError(f"{self.name}.step: expected 1-D float arrays of {self.n_joints} values")

    def applied(self, u: np.ndarray) -> None:
        """Report the torque actually applied this period (N·m), e.g. after saturation.

        TDE uses it as u_{k−1} at the next :meth:`step`.
        """
        if np.shape(u) != (self.n_joints,):
            raise ConfigError(
                f"{self.name}.applied: u has shape {np.shape(u)}; expected ({self.n_joints},)"
            )
        self._applied[:] = u
        self._applied_given = True

    @property
    def samples(self) -> int:
        """Number of :meth:`step` calls since the last :meth:`reset`."""
        return self._k

    # ------------------------------------------------------------------ logging
    def enable_log(self, capacity: int) -> None:
        """Keep the internal signals of the last ``capacity`` samples (0 turns logging off).

        Raises:
            ConfigError: For a negative capacity.
        """
        if capacity < 0:
            raise ConfigError(f"log capacity = {capacity!r}: expected an integer >= 0")
        self.log = np.zeros((self.log_channels(), int(capacity), self.n_joints))

    def start(self, n_steps: int) -> None:
        """Reset and log ``n_steps`` samples (rows 0 … n_steps − 1 of :attr:`log`)."""
        self.reset()
        self.enable_log(n_steps)

    def traces(self) -> dict[str, np.ndarray]:
        """Logged internal signals, each of shape ``(samples, n_joints)``, oldest first.

        After :meth:`step` calls these are the last ``min(samples, capacity)`` samples;
        a log filled through :meth:`compute` directly is returned whole.
        """
        data = self.ordered_log()
        return {name: data[c] for c, name in enumerate(self.trace_names)}

    def ordered_log(self) -> np.ndarray:
        """:attr:`log` with its rows in time order, shape ``(channels, samples, n_joints)``."""
        rows = self.log.shape[1]
        if self._k == 0 or rows == 0:
            return self.log
        if self._k <= rows:
            return self.log[:, : self._k]
        return np.roll(self.log, -(self._k % rows), axis=1)

    def state(self) -> dict[str, Any]:
        """Final internal state (e.g. adapted parameters), JSON-serialisable."""
        return {}


@dataclass(frozen=True)
class ControllerSpec:
    """Registry entry: a controller's config type, implementation and summary.

    Attributes:
        config: The typed parameter set (``controller.*`` keys).
        controller: The controller class, built as ``controller(config, n, period)``
            (plus ``model=`` when ``model_based``).
        summary: One line for tables and ``--help``.
        model_based: It needs the robot's rigid-body model.
        friction_based: It also needs a copy of the plant's friction law (``friction=``)
            and of its payload change (``payload=``, ``None`` without one), as the oracle
            does.
        tuning: Declared search ranges of its own parameters, ``(key, scale, lo, hi)``
            with scale ``"log"`` or ``"linear"`` (plugins; the built-ins' ranges are in
            :mod:`fcc_pin.experiments.tuning.space`).
        origin: ``""`` for a built-in; for a plugin its entry point ``module:Class``.
    """

    config: type[ControllerConfig]
    controller: type[Controller]
    summary: str
    model_based: bool = False
    friction_based: bool = False
    tuning: tuple[tuple[str, str, float, float], ...] = ()
    origin: str = ""
