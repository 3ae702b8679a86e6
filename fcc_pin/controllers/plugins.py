"""Third-party controllers: entry points in group ``fcc_pin.controllers``.

A package declares, in its ``pyproject.toml``::

    [project.entry-points."fcc_pin.controllers"]
    mypd = "mypkg.control:MyPD"

and after ``pip install`` the name ``mypd`` is a ``controller.name`` like ``tdc``
(docs/plugins.md has complete example packages). The class is one of two kinds:

- a :class:`~fcc_pin.controllers.base.Controller` subclass (a compiled law like the
  built-ins, its ``batch_law`` used by the batch engine) with a class attribute
  ``config_class``: its frozen :class:`ControllerConfig` dataclass, whose ``name``
  defaults to the entry point's name; optional ``model_based``, ``summary`` and
  ``tuning`` class attributes;
- a plain Python class with ``__init__(n_joints, period, **params)`` and
  ``step(q, dq, q_des, dq_des, ddq_des) -> u`` (:mod:`fcc_pin.controllers.python_law`).

Entry points are read once per process, lazily: on the first look-up of a name that
is not built in, or the first listing of the registry (:func:`registered`). Spawned
worker processes read them again the same way (they inherit ``sys.path``; a Dask
worker needs the package installed). A name that collides with a built-in is refused
(the built-in stays) with a one-line :class:`~fcc_pin.errors.FccPinWarning` and is
listed by :func:`plugin_errors`; a plugin that fails to import or to validate stays
registered under its name but every run that uses it fails with that message.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import inspect
import re
import threading
import warnings
from collections.abc import Iterator, Mapping
from typing import Any, Literal

from fcc_pin.controllers.base import Controller, ControllerConfig, ControllerSpec
from fcc_pin.controllers.python_law import PLUGIN_MODULE, one_line, parse_tuning, python_spec
from fcc_pin.errors import FccPinWarning, PluginError

__all__ = ["GROUP", "ControllerRegistry", "UnusablePlugin", "discover"]

GROUP = "fcc_pin.controllers"
"""The entry point group controller plugins register in."""

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


def _compiled_spec(name: str, origin: str, cls: type[Controller]) -> ControllerSpec:
    """The registry entry of a :class:`Controller` subclass (kind a)."""
    where = f"controller plugin {name!r} ({origin})"
    config = getattr(cls, "config_class", None)
    if not (isinstance(config, type) and issubclass(config, ControllerConfig)
            and dataclasses.is_dataclass(config) and config.__dataclass_params__.frozen):  # type: ignore[attr-defined]  # fmt: skip
        raise PluginError(f"{where}: config_class = {config!r}; expected a frozen dataclass "
                          "subclassing fcc_pin.controllers.ControllerConfig")  # fmt: skip
    try:
        default = config()
    except Exception as exc:  # noqa: BLE001
        raise PluginError(f"{where}: {config.__name__}() raised {one_line(exc)}") from exc
    if default.name != name:
        raise PluginError(f"{where}: {config.__name__}().name = {default.name!r}; expected "
                          f"{name!r}, the entry point's name")  # fmt: skip
    keys = {f.name for f in dataclasses.fields(config)} - {"name"}
    ranges = parse_tuning(name, origin, getattr(cls, "tuning", None), keys)
    doc = (inspect.getdoc(cls) or "").strip().splitlines()
    summary = str(getattr(cls, "summary", "") or (doc[0] if doc else f"plugin {origin}"))
    return ControllerSpec(config, cls, summary, bool(getattr(cls, "model_based", False)),
                          tuning=ranges, origin=origin)  # fmt: skip


def _broken_spec(name: str, origin: str, message: str) -> ControllerSpec:
    """A registry entry whose every run fails with ``message`` (a plugin that did not load)."""
    config = dataclasses.make_dataclass(
        f"_config_{name}",
        [("name", Literal[name], dataclasses.field(default=name))],  # type: ignore[valid-type]
        bases=(ControllerConfig,),
        frozen=True,
    )
    config.__module__ = PLUGIN_MODULE

    controller = type(f"_controller_{name}", (UnusablePlugin,),
                      {"name": name, "message": message, "__module__": PLUGIN_MODULE})  # fmt: skip
    return ControllerSpec(config, controller, f"unusable plugin: {message}", origin=origin)


class UnusablePlugin(Controller):
    """Stands for a plugin that did not load: building it raises its one-line message."""

    message: str = ""

    def __init__(self, *_args: Any, **_kwargs: Any) -> None:  # noqa: D107
        raise PluginError(self.message)

    def compute(self, row: int, obs: Any, out: Any) -> None:  # pragma: no cover - never built
        """Never called: the controller cannot be built."""
        raise PluginError(self.message)


def _spec(name: str, origin: str, obj: object) -> ControllerSpec:
    if isinstance(obj, type) and issubclass(obj, Controller):
        return _compiled_spec(name, origin, obj)
    if isinstance(obj, type) and callable(getattr(obj, "step", None)):
        return python_spec(name, origin, obj)
    raise PluginError(
        f"controller plugin {name!r} ({origin}) names {obj!r}: expected a Controller "
        "subclass or a class with step(q, dq, q_des, dq_des, ddq_des)"
    )


def discover(builtins: Mapping[str, Any]) -> tuple[dict[str, ControllerSpec], dict[str, str]]:
    """Read the entry points of group :data:`GROUP` and import each plugin.

    Args:
        builtins: The built-in names (a plugin may not take one).

    Returns:
        The plugins' registry entries (name → spec; one that failed to load has an
        entry whose runs fail with its message) and the problems (name → one line).
    """
    plugins: dict[str, ControllerSpec] = {}
    errors: dict[str, str] = {}
    seen: dict[str, str] = {}
    for ep in importlib.metadata.entry_points(group=GROUP):
        name, origin = ep.name, ep.value
        if seen.get(name) == origin:  # the same distribution twice on sys.path
            continue
        if name in builtins:
            errors[name] = (
                f"controller plugin {name!r} ({origin}) refused: the name collides with the "
                f"built-in controller {name!r}; rename its entry point"
            )
            warnings.warn(errors[name], FccPinWarning, stacklevel=2)
            continue
        if not _NAME.match(name):
            errors[name] = (f"controller plugin {name!r} ({origin}) refused: expected a name of "
                            "letters, digits, '_' and '-', starting with a letter")  # fmt: skip
            warnings.warn(errors[name], FccPinWarning, stacklevel=2)
            continue
        if name in seen:
            errors[name] = (f"controller plugin {name!r} refused: defined twice, by {seen[name]} "
                            f"and {origin}")  # fmt: skip
            plugins[name] = _broken_spec(name, origin, errors[name])
            continue
        seen[name] = origin
        try:
            obj = ep.load()
        except Exception as exc:  # noqa: BLE001 - recorded; fails only the plugin's runs
            errors[name] = (
                f"controller plugin {name!r} ({origin}) failed to import: {one_line(exc)}"
            )
            plugins[name] = _broken_spec(name, origin, errors[name])
            continue
        try:
            plugins[name] = _spec(name, origin, obj)
        except PluginError as exc:
            errors[name] = str(exc)
            plugins[name] = _broken_spec(name, origin, errors[name])
    return plugins, errors


class ControllerRegistry(Mapping[str, ControllerSpec]):
    """``controller.name`` → :class:`ControllerSpec`: the built-ins, then the plugins.

    Looking up a built-in name never loads plugins; any other look-up, iteration or
    ``len`` loads them once (:meth:`load`).
    """

    def __init__(self, builtins: Mapping[str, ControllerSpec]) -> None:
        self._builtins = dict(builtins)
        self._plugins: dict[str, ControllerSpec] | None = None
        self._errors: dict[str, str] = {}
        self._lock = threading.RLock()
        self._loading = False
        global _ACTIVE  # noqa: PLW0603 - the registry the generated classes resolve in
        _ACTIVE = self

    def load(self, reload: bool = False) -> None:
        """Discover the plugins (once; ``reload=True`` reads the entry points again)."""
        with self._lock:
            if (self._plugins is not None and not reload) or self._loading:
                return
            self._loading = True  # a plugin importing fcc_pin sees the built-ins meanwhile
            try:
                importlib.invalidate_caches()
                self._plugins, self._errors = discover(self._builtins)
            finally:
                self._loading = False

    def _all(self) -> dict[str, ControllerSpec]:
        self.load()
        return {**self._builtins, **(self._plugins or {})}

    def __getitem__(self, name: str) -> ControllerSpec:
        if name in self._builtins:
            return self._builtins[name]
        return self._all()[name]

    def __contains__(self, name: object) -> bool:
        return name in self._builtins or name in self._all()

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())

    @property
    def builtins(self) -> dict[str, ControllerSpec]:
        """The built-in controllers only (no loading)."""
        return dict(self._builtins)

    @property
    def plugins(self) -> dict[str, ControllerSpec]:
        """The plugins' entries (loading them first), unusable ones included."""
        self.load()
        return dict(self._plugins or {})

    @property
    def errors(self) -> dict[str, str]:
        """Plugin name → the one-line reason it was refused or cannot run."""
        self.load()
        return dict(self._errors)


_ACTIVE: ControllerRegistry | None = None
"""The registry (``fcc_pin.controllers.CONTROLLERS``) once it exists."""


def __getattr__(attribute: str) -> Any:
    """Resolve the generated ``_config_<name>`` / ``_controller_<name>`` classes (pickle).

    A worker process may unpickle a plugin's config before anything built the registry
    there (it loads lazily, :mod:`fcc_pin.controllers`): build it first, then look up.
    """
    for prefix, part in (("_config_", "config"), ("_controller_", "controller")):
        if attribute.startswith(prefix):
            name = attribute[len(prefix) :]
            if _ACTIVE is None:  # by name, like the package's other lazy exports
                importlib.import_module("fcc_pin.controllers.registry")
            spec = _ACTIVE.plugins.get(name) if _ACTIVE is not None else None
            if spec is not None:
                return getattr(spec, part)
    raise AttributeError(f"module {__name__!r} has no attribute {attribute!r}")
