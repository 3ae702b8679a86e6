"""The package follows the data path: every import points one way (docs/architecture.md).

Each module's ``fcc_pin`` imports — at the top or inside functions — are read with
:mod:`ast` and checked against the stage rules: model → plant → loop ← controllers →
experiments → report / viz, with the shared ``errors``, ``vectors``, ``presets`` and ``config``
below everything and the CLI and ``fcc_pin/__init__`` on top.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "fcc_pin"
SHARED = {"errors", "vectors"}
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "vectors": {"errors"},
    "controllers": SHARED | {"controllers"},
    "presets": {"errors", "presets"},
    "config": SHARED | {"config", "controllers", "presets"},
    "model": SHARED | {"model"},
    "plant": SHARED | {"model", "plant"},
    "loop": SHARED | {"config", "presets", "model", "plant", "controllers", "loop"},
    "experiments": SHARED
    | {"config", "presets", "model", "plant", "controllers", "loop", "experiments"},
    "report": SHARED
    | {"config", "presets", "model", "plant", "controllers", "loop", "experiments", "report"},
    "viz": SHARED | {"config", "presets", "model", "loop", "viz"},
}
TOP = {"cli", "__init__", "__main__"}


def stage_of(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return parts[0]


def fcc_pin_imports(path: Path) -> set[str]:
    """First component under ``fcc_pin`` of every module ``path`` imports."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            parts = node.module.split(".")
            if parts[0] != "fcc_pin":
                continue
            if len(parts) > 1:
                found.add(parts[1])
            else:  # from fcc_pin import x
                found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "fcc_pin" and len(parts) > 1:
                    found.add(parts[1])
    return found


MODULES = sorted(p for p in PACKAGE.rglob("*.py") if stage_of(p) not in TOP)


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_point_down_the_data_path(path):
    stage = stage_of(path)
    imported = fcc_pin_imports(path) - {"__version__"}
    forbidden = imported - ALLOWED[stage]
    assert not forbidden, f"{path.relative_to(PACKAGE)} ({stage}) imports {sorted(forbidden)}"


def test_no_controller_sees_the_plant_or_the_model():
    for path in (PACKAGE / "controllers").glob("*.py"):
        assert not fcc_pin_imports(path) & {"plant", "model", "loop"}, path.name


def test_no_module_is_over_600_lines():
    long = {str(p.relative_to(PACKAGE)): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 600}  # fmt: skip
    assert not long, long


def test_every_stage_is_a_package_with_a_docstring():
    for stage in ("model", "plant", "loop", "controllers", "experiments", "report", "viz"):
        init = PACKAGE / stage / "__init__.py"
        assert ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))), stage
