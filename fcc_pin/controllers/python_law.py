"""Plain-Python controller plugins: a typed config built from the class, and an adapter.

A plugin of this kind is any class with ``__init__(n_joints, period, **params)``,
``step(q, dq, q_des, dq_des, ddq_des) -> u`` (rad, rad/s, rad/s² in; N·m out, one
value per joint) and an optional ``reset()``. :func:`python_spec` turns it into a
registry entry: its ``controller.*`` keys are the keyword parameters of ``__init__``
(typed by their defaults) and the keys of its class attribute ``tuning``
(``{"kp": ("log", 1.0, 1e4)}``: floats, searchable by the tuning protocol; a key
without a default starts at the range's geometric mean, or its midpoint for
``"linear"``). :class:`PythonController` drives the instance from the observation
matrix, one Python call per sample, and turns anything wrong into a one-line
:class:`~fcc_pin.errors.PluginError` that fails only its own run.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Mapping
from typing import Any, ClassVar, Literal

import numpy as np

from fcc_pin.controllers.base import (
    DDQ_D,
    DQ,
    DQ_D,
    Q_D,
    Controller,
    ControllerConfig,
    ControllerSpec,
    Q,
)
from fcc_pin.errors import PluginError

__all__ = ["PLUGIN_MODULE", "PythonController", "one_line", "parse_tuning", "python_spec"]

PLUGIN_MODULE = "fcc_pin.controllers.plugins"
"""Module the generated classes live in (they pickle by name and re-resolve there)."""

_SCALES = ("log", "linear")
_KEY_TYPES = (bool, int, float, str)


def one_line(exc: BaseException, limit: int = 300) -> str:
    """``exc`` as ``Type: message`` on one line, at most ``limit`` characters."""
    text = " ".join(str(exc).split()) or "(no message)"
    text = f"{type(exc).__name__}: {text}"
    return text if len(text) <= limit else text[: limit - 1] + "…"


def parse_tuning(
    name: str, origin: str, tuning: object, keys: set[str] | None
) -> tuple[tuple[str, str, float, float], ...]:
    """Check a plugin's ``tuning`` attribute; ``((key, scale, lo, hi), …)``.

    Args:
        name: The plugin's registry name (for messages).
        origin: Its entry point value (for messages).
        tuning: The attribute: a mapping key → ``(scale, lo, hi)``.
        keys: The parameters it may name (``None``: any).

    Raises:
        PluginError: For a malformed entry, naming the key and value.
    """
    if tuning is None:
        return ()
    where = f"controller plugin {name!r} ({origin}): tuning"
    if not isinstance(tuning, Mapping):
        raise PluginError(f"{where} = {tuning!r}: expected a dict key -> (scale, lo, hi)")
    ranges = []
    for key, value in tuning.items():
        if not isinstance(key, str) or (keys is not None and key not in keys):
            known = ", ".join(sorted(keys or ()))
            raise PluginError(f"{where}[{key!r}]: not a parameter of the controller ({known})")
        ok = isinstance(value, (tuple, list)) and len(value) == 3 and value[0] in _SCALES
        lo = hi = math.nan
        if ok:
            try:
                lo, hi = float(value[1]), float(value[2])
            except (TypeError, ValueError):
                ok = False
        if not ok or not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise PluginError(
                f'{where}[{key!r}] = {value!r}: expected ("log" or "linear", lo, hi), lo < hi'
            )
        if value[0] == "log" and lo <= 0.0:
            raise PluginError(f'{where}[{key!r}] = {value!r}: a "log" range needs lo > 0')
        ranges.append((key, str(value[0]), lo, hi))
    return tuple(ranges)


def _range_start(scale: str, lo: float, hi: float) -> float:
    middle = math.sqrt(lo * hi) if scale == "log" else 0.5 * (lo + hi)
    return float(f"{middle:.4g}")


def _parameters(name: str, origin: str, cls: type) -> tuple[list[tuple[str, type, Any]], tuple]:
    """The config fields ``(key, type, default)`` of class ``cls`` and its tuning ranges."""
    where = f"controller plugin {name!r} ({origin})"
    try:
        signature = inspect.signature(cls.__init__)
    except (TypeError, ValueError) as exc:
        raise PluginError(f"{where}: cannot read __init__'s signature ({one_line(exc)})") from exc
    params = list(signature.parameters.values())[1:]  # drop self
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if len(positional) < 2 and not any(p.kind is p.VAR_POSITIONAL for p in params):
        raise PluginError(f"{where}: expected __init__(self, n_joints, period, **params)")
    own = [p for p in params[2:] if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    open_keys = any(p.kind is p.VAR_KEYWORD for p in params)
    names = {p.name for p in own}
    ranges = parse_tuning(name, origin, getattr(cls, "tuning", None), None if open_keys else names)
    tuned = {key: (scale, lo, hi) for key, scale, lo, hi in ranges}
    fields: list[tuple[str, type, Any]] = []
    for p in own:
        if p.name == "name":
            raise PluginError(f"{where}: __init__ parameter 'name' is reserved (controller.name)")
        if p.name in tuned:
            default = _range_start(*tuned[p.name]) if p.default is p.empty else p.default
            if isinstance(default, bool) or not isinstance(default, (int, float)):
                raise PluginError(f"{where}: parameter {p.name!r} has a tuning range but default "
                                  f"{default!r}; expected a number")  # fmt: skip
            fields.append((p.name, float, float(default)))
        elif p.default is p.empty:
            raise PluginError(f"{where}: parameter {p.name!r} has no default and no tuning range")
        elif type(p.default) not in _KEY_TYPES:
            raise PluginError(f"{where}: parameter {p.name!r} = {p.default!r}: expected a default "
                              "of type float, int, bool or str")  # fmt: skip
        else:
            fields.append((p.name, type(p.default), p.default))
    fields += [(key, float, _range_start(*r)) for key, r in tuned.items() if key not in names]
    return fields, ranges


def python_spec(name: str, origin: str, cls: type) -> ControllerSpec:
    """The registry entry of plain-Python controller class ``cls`` under ``name``.

    Raises:
        PluginError: When ``cls``'s parameters cannot be typed or its ranges are malformed.
    """
    fields, ranges = _parameters(name, origin, cls)
    config = dataclasses.make_dataclass(
        f"_config_{name}",
        [("name", Literal[name], dataclasses.field(default=name))]  # type: ignore[valid-type]
        + [(key, tp, dataclasses.field(default=default)) for key, tp, default in fields],
        bases=(ControllerConfig,),
        frozen=True,
    )
    config.__module__ = PLUGIN_MODULE
    config.__doc__ = f"Parameters of controller plugin {name!r} ({origin})."
    controller = type(
        f"_controller_{name}",
        (PythonController,),
        {"name": name, "law_class": cls, "origin": origin, "__module__": PLUGIN_MODULE},
    )
    doc = (inspect.getdoc(cls) or "").strip().splitlines()
    summary = str(getattr(cls, "summary", "") or (doc[0] if doc else f"plugin {origin}"))
    return ControllerSpec(config, controller, summary, tuning=ranges, origin=origin)


class PythonController(Controller):
    """Adapter: a plain-Python law behind the :class:`Controller` interface.

    Each sample calls the law's ``step`` with copies of the observed q, q̇ and the
    reference (the law may keep them), checks the answer and writes it to ``out``. It
    has no batched law: the batch engine steps its runs together and calls it run by
    run.
    """

    law_class: ClassVar[type] = object
    origin: ClassVar[str] = ""

    def __init__(self, config: ControllerConfig, n_joints: int, period: float) -> None:
        super().__init__(config, n_joints, period)
        params = {f.name: getattr(config, f.name) for f in dataclasses.fields(config)}
        params.pop("name")
        try:
            self.law = self.law_class(self.n_joints, self.period, **params)
        except Exception as exc:  # noqa: BLE001 - the plugin's own failure, one line
            raise self._error(f"__init__ raised {one_line(exc)}") from exc
        self._law_step = self.law.step
        self._law_reset = getattr(self.law, "reset", None)
        self._sample = 0

    def _error(self, what: str) -> PluginError:
        return PluginError(f"controller plugin {self.name!r} ({self.origin}): {what}")

    def _reset_state(self) -> None:
        self._sample = 0
        if self._law_reset is not None:
            try:
                self._law_reset()
            except Exception as exc:  # noqa: BLE001
                raise self._error(f"reset raised {one_line(exc)}") from exc

    def compute(self, row: int, obs: np.ndarray, out: np.ndarray) -> None:  # noqa: ARG002
        """Write the law's u_k (N·m) into ``out``.

        Raises:
            PluginError: When ``step`` raises, or returns anything but ``n_joints``
                finite numbers.
        """
        k = self._sample
        seen = obs.copy()  # one fresh copy per sample: the law may keep its rows
        try:
            u = self._law_step(seen[Q], seen[DQ], seen[Q_D], seen[DQ_D], seen[DDQ_D])
            u = np.asarray(u, dtype=float)
        except Exception as exc:  # noqa: BLE001
            raise self._error(f"step raised {one_line(exc)} at sample {k}") from exc
        if u.shape != (self.n_joints,):
            raise self._error(f"step returned shape {u.shape} at sample {k}; expected "
                              f"({self.n_joints},), one torque per joint (N·m)")  # fmt: skip
        if not math.isfinite(u.sum()) and not np.isfinite(u).all():
            raise self._error(f"step returned a non-finite torque {u.tolist()} at sample {k} "
                              f"(t = {k * self.period:.6g} s)")  # fmt: skip
        out[:] = u
        self._sample = k + 1
