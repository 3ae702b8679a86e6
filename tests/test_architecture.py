"""The package follows the data path: every import points one way (docs/architecture.md).

Each module's ``fcc_pin`` imports — at the top or inside functions — are read with
:mod:`ast` and checked against the stage rules: model → plant → loop ← controllers →
runs → experiments → report / viz → pipeline, with the shared ``errors``, ``vectors``,
``text``, ``presets``, ``progress``, ``lazy``, ``atomic`` and ``config`` (over its
``config_values``) below
everything and the CLI and ``fcc_pin/__init__`` on top. Only the run layer
(``fcc_pin/runs/``) creates process pools or Dask clients. Inside the package no module
imports itself back through others (no import cycle), and the report sees the
experiments only through the analysis stage's findings.
"""

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "fcc_pin"
SHARED = {"errors", "vectors", "text", "version", "presets", "progress", "lazy", "atomic"}
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "atomic": set(),
    "vectors": {"errors"},
    "text": set(),
    "version": set(),
    "presets": {"errors", "presets"},
    "progress": {"errors", "progress"},
    "lazy": set(),
    "controllers": SHARED | {"controllers"},
    "config_values": SHARED | {"config_values", "controllers"},
    "config": SHARED | {"config", "config_values", "controllers"},
    "model": SHARED | {"model"},
    "plant": SHARED | {"model", "plant"},
    "loop": SHARED | {"config", "model", "plant", "controllers", "loop"},
    "runs": SHARED | {"config", "model", "loop", "runs"},
    "identification": SHARED | {"config", "model", "plant", "identification"},
    "experiments": SHARED
    | {"config", "model", "plant", "controllers", "loop", "runs", "identification", "experiments"},
    "report": SHARED
    | {"config", "model", "plant", "controllers", "loop", "runs", "experiments", "report"},
    "viz": SHARED | {"config", "model", "loop", "runs", "viz"},
    "benchmark": SHARED
    | {"config", "model", "plant", "controllers", "loop", "runs", "experiments", "benchmark"},
    "pipeline": SHARED
    | {"config", "model", "plant", "controllers", "loop", "runs", "experiments", "report", "viz"},
}
POOL_MODULES = ("concurrent.futures", "multiprocessing", "distributed", "dask.distributed")
"""What only the run layer may import (process pools, Dask clients)."""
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


def pool_imports(path: Path) -> set[str]:
    """Every module of :data:`POOL_MODULES` (or below one) that ``path`` imports."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        for name in names:
            found |= {m for m in POOL_MODULES if name == m or name.startswith(m + ".")}
    return found


def test_only_the_run_layer_creates_pools_or_dask_clients():
    outside = {str(p.relative_to(PACKAGE)): sorted(found) for p in PACKAGE.rglob("*.py")
               if stage_of(p) != "runs" and (found := pool_imports(p))}  # fmt: skip
    assert not outside, outside
    inside = set().union(*(pool_imports(p) for p in (PACKAGE / "runs").glob("*.py")))
    assert {"concurrent.futures", "multiprocessing", "distributed"} <= inside  # the test sees


def test_no_controller_sees_the_plant_or_the_model():
    for path in (PACKAGE / "controllers").glob("*.py"):
        assert not fcc_pin_imports(path) & {"plant", "model", "loop"}, path.name


def test_no_module_is_over_600_lines():
    long = {str(p.relative_to(PACKAGE)): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 600}  # fmt: skip
    assert not long, long


def test_every_stage_is_a_package_with_a_docstring():
    for stage in ("model", "plant", "loop", "controllers", "runs", "experiments", "report", "viz"):
        init = PACKAGE / stage / "__init__.py"
        assert ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))), stage


def module_name(path: Path) -> str:
    """``fcc_pin.a.b`` of ``fcc_pin/a/b.py`` (``fcc_pin.a`` of ``fcc_pin/a/__init__.py``)."""
    parts = ("fcc_pin", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


ALL_MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """Ids of the import nodes under ``if TYPE_CHECKING:`` (never executed)."""
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(n) for child in node.body for n in ast.walk(child))
    return skipped


def imported_modules(name: str) -> set[str]:
    """The ``fcc_pin`` modules ``name`` imports when it runs: at the top or in functions.

    ``from fcc_pin.a import b`` is an edge to ``fcc_pin.a.b`` when that is a module, else
    to ``fcc_pin.a``; relative imports are resolved; imports under ``TYPE_CHECKING`` are
    not executed and do not count.
    """
    path = ALL_MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    skipped = _type_checking_nodes(tree)
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join([*base, *([node.module] if node.module else [])])
            else:
                target = node.module or ""
            if not target.startswith("fcc_pin"):
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.add(sub if sub in ALL_MODULES else target)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name in ALL_MODULES)
    return found & set(ALL_MODULES) - {name}


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return cycles


def test_the_cycle_finder_finds_a_planted_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert import_cycles(graph) == [["a", "b", "c"]]


def test_no_import_cycle_anywhere_in_the_package():
    graph = {name: imported_modules(name) for name in ALL_MODULES}
    assert sum(len(v) for v in graph.values()) > 100  # the graph was read
    assert import_cycles(graph) == []


FINDINGS = "fcc_pin.experiments.analysis.findings"
"""The report's one window on the experiments: the findings' types."""


def _experiments_imports(name: str) -> set[str]:
    """Every ``fcc_pin.experiments`` module ``name`` imports, ``TYPE_CHECKING`` included."""
    tree = ast.parse(ALL_MODULES[name].read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            targets = [node.module]
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            continue
        found.update(t for t in targets if t.startswith("fcc_pin.experiments"))
    return found


def test_the_report_imports_from_the_experiments_only_the_findings():
    report = sorted(n for n in ALL_MODULES if n.startswith("fcc_pin.report"))
    assert len(report) > 15
    leaks = {n: sorted(_experiments_imports(n) - {FINDINGS}) for n in report}
    assert {n: v for n, v in leaks.items() if v} == {}
    # the report paths do use it: the rule is not met by importing nothing
    for name in ("markdown", "sweep_figures", "stability_figures"):
        assert _experiments_imports(f"fcc_pin.report.{name}") == {FINDINGS}, name


def test_the_report_takes_from_the_findings_only_what_they_export():
    from fcc_pin.experiments.analysis import findings

    taken = {}
    for name in (n for n in ALL_MODULES if n.startswith("fcc_pin.report")):
        for node in ast.walk(ast.parse(ALL_MODULES[name].read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module == FINDINGS:
                taken.update({alias.name: name for alias in node.names})
    assert {"SweepFindings", "Region"} <= set(taken)  # the sweep and stability figures' input
    assert {n: m for n, m in taken.items() if n not in findings.__all__} == {}


def test_findings_are_frozen_dataclasses():
    import dataclasses

    from fcc_pin.experiments.analysis import findings

    types = [getattr(findings, n) for n in ("Claim", "Criterion", "PaperNumber",
             "InputSmoothness", "TdeStatistics", "TdeFigure", "VarReading", "VarArgument",
             "Findings", "SweepFindings", "Region")]  # fmt: skip
    for cls in types:
        assert dataclasses.is_dataclass(cls), cls
        assert cls.__dataclass_params__.frozen, cls


STRING_BOUNDARY = {"fcc_pin.config", "fcc_pin.config_values", "fcc_pin.cli"}
"""Where dotted ``key=value`` strings are read (``--set``, ``--grid``, TOML)."""

DOTTED_KEY = re.compile(r"^(\w+|\{\})(\.(\w+|\{\}))+=")
"""``plant.friction.fv=``, ``controller.{}=``, ``{}.{}=``: a dotted key being assigned."""


def dotted_config_strings(source: str) -> list[str]:
    """Dotted ``key=value`` strings built from code, and ``apply_overrides`` calls.

    An f-string counts when its text, with every ``{…}`` as ``{}``, starts with a dotted
    key and ``=`` (``f"plant.friction.fv={level}"``); so does a string literal starting
    so that is concatenated (``"plant.friction.fv=" + str(level)``). ``f"{k}={v}"``
    (a bare name, e.g. a table's ``eta=2000``) does not.
    """
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.JoinedStr):
            text = "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in node.values)
            if DOTTED_KEY.match(text):
                found.append(ast.unparse(node))
        elif isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Mod)):
            left = node.left
            if isinstance(left, ast.Constant) and isinstance(left.value, str):
                if DOTTED_KEY.match(left.value.replace("%s", "{}")):
                    found.append(ast.unparse(node))
        elif isinstance(node, ast.Call):
            func = node.func
            name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", "")
            if name == "apply_overrides":
                found.append(ast.unparse(node))
    return found


def test_the_dotted_string_finder_finds_planted_ones():
    planted = """
a = f"plant.friction.fv={level}"
b = f"controller.{name}={value}"
c = f"{section}.{key}={value}"
d = "plant.friction.fc=" + str(level)
e = "sim.seed=%s" % seed
f = config_from_dict(cfg.apply_overrides(data, overrides))
g = apply_overrides(data, ["sim.duration=1"])
"""
    assert len(dotted_config_strings(planted)) == 7
    harmless = """
a = f"{k}={v:.4g}"
b = f"--set {text!r}: expected dotted.key=value"
c = f"{key} = {value}: expected a number"
d = cfg.with_(plant__friction__fv=level)
e = "η = " + str(eta)
"""
    assert dotted_config_strings(harmless) == []


def test_no_dotted_config_string_outside_the_config_and_cli_boundary():
    found = {name: hits for name, path in ALL_MODULES.items() if name not in STRING_BOUNDARY
             if (hits := dotted_config_strings(path.read_text(encoding="utf-8")))}  # fmt: skip
    assert found == {}
    # the finder does read the boundary: the CLI/TOML loader applies its --set strings
    assert dotted_config_strings(ALL_MODULES["fcc_pin.config"].read_text(encoding="utf-8"))


def test_no_module_level_cache_in_the_report():
    for name in (n for n in ALL_MODULES if n.startswith("fcc_pin.report")):
        text = ALL_MODULES[name].read_text(encoding="utf-8")
        assert "weakref" not in text and "lru_cache" not in text and "_CACHE" not in text, name
