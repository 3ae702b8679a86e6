"""Exports of a package imported on first use (PEP 562), so importing it stays cheap.

A package's ``__init__`` names what it re-exports and the module that defines each;
``from package import name`` and ``package.name`` import that module then, once. The
package's ``__init__`` keeps the same imports under ``if TYPE_CHECKING:`` for readers,
type checkers and the architecture test.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, exports: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package`` for its lazy ``exports``.

    Args:
        package: The package's ``__name__``.
        exports: Exported name → the module (dotted) that defines it.

    Returns:
        ``(__getattr__, __dir__)`` to assign in the package's ``__init__``.
    """
    import sys

    def getattr_(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        setattr(sys.modules[package], name, value)  # once: later lookups skip this
        return value

    def dir_() -> list[str]:
        return sorted({*vars(sys.modules[package]), *exports})

    return getattr_, dir_
