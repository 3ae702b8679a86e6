"""Sphinx configuration of the fcc-pin documentation (MyST Markdown, autodoc + napoleon)."""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fcc_pin  # noqa: E402

project = "fcc-pin"
author = "the fcc-pin developers"
copyright = "2026, the fcc-pin developers"
release = fcc_pin.__version__
version = release

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_copybutton",
]

source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "**.ipynb_checkpoints", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = "off"

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options: dict[str, bool] = {}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False


html_theme = "furo"
html_title = f"fcc-pin {release}"

_LITERAL = re.compile(r"(``.+?``|`[^`]+`)")


def _escape_bars(line: str) -> str:
    """Escape ``|`` (absolute values such as |e| in our docstrings) outside literals.

    The docstrings are plain Google style and use |x| for absolute values and norms;
    reStructuredText would read them as substitution references. Table rows (a line
    that starts with ``|`` or ``+``) and inline literals are left alone.
    """
    if line.lstrip().startswith(("|", "+")):
        return line
    parts = _LITERAL.split(line)
    return "".join(p if _LITERAL.fullmatch(p) else p.replace("|", r"\|") for p in parts)


def _process_docstring(app, what, name, obj, options, lines):  # noqa: ARG001 - Sphinx API
    lines[:] = [_escape_bars(line) for line in lines]


API_PAGES: tuple[tuple[str, str, str], ...] = (
    ("fcc_pin", "fcc_pin", "The top-level API"),
    ("model", "fcc_pin.model", "Robot models"),
    ("plant", "fcc_pin.plant", "The simulated arm"),
    ("loop", "fcc_pin.loop", "The sampled-data loop"),
    ("controllers", "fcc_pin.controllers", "Controllers"),
    ("runs", "fcc_pin.runs", "The run layer"),
    ("progress", "fcc_pin.progress", "Time estimates and progress bars"),
    ("experiments", "fcc_pin.experiments", "Experiments"),
    ("analysis", "fcc_pin.experiments.analysis", "Analysis: the Findings"),
    ("tuning", "fcc_pin.experiments.tuning", "Equal tuning and fair verdicts"),
    ("sweep", "fcc_pin.experiments.sweep", "Sweeps"),
    ("stability", "fcc_pin.experiments.stability", "Stability boundaries"),
    ("studies", "fcc_pin.experiments.studies", "Open-choice studies"),
    ("identification", "fcc_pin.identification", "Identification from measured logs"),
    ("benchmark", "fcc_pin.benchmark", "The benchmark"),
    ("report", "fcc_pin.report", "The report"),
    ("viz", "fcc_pin.viz", "Visualisation"),
)
"""(page, module, title) of the API reference, in the order of the data path."""


def _directive(obj: object) -> str:
    if inspect.isclass(obj):
        return "autoexception" if issubclass(obj, BaseException) else "autoclass"
    if callable(obj):
        return "autofunction"
    return "autodata"


def _defining_module(name: str, fallback: str) -> str:
    """The fcc_pin module whose source assigns ``name`` at top level (data has no __module__)."""
    pattern = re.compile(rf"^{re.escape(name)}\s*[:=]", re.M)
    for module_name, module in sorted(sys.modules.items()):
        if not module_name.startswith("fcc_pin") or getattr(module, "__file__", None) is None:
            continue
        if pattern.search(Path(module.__file__).read_text(encoding="utf-8")):
            return module_name
    return fallback


def write_api_pages(out: Path) -> None:
    """Write one page per entry of :data:`API_PAGES` into ``out``.

    Each name of a module's ``__all__`` is documented once, on the first page that
    exports it (its home); later pages link to it. So a class exported at the top level
    and by its sub-package has one description and every cross-reference one target.
    """
    out.mkdir(parents=True, exist_ok=True)
    home: dict[int, str] = {}
    toc = []
    for page, module_name, title in API_PAGES:
        module = importlib.import_module(module_name)
        lines = [
            f"# {title}: `{module_name}`",
            "",
            "```{eval-rst}",
            f".. automodule:: {module_name}",
            "",
        ]
        also = []
        for name in module.__all__:
            if name.startswith("_"):
                continue
            obj = getattr(module, name)
            key = id(obj)
            if key in home and not isinstance(obj, (int, float, str, tuple)):
                also.append(f"- :py:obj:`{name} <{home[key]}>`")
                continue
            directive = _directive(obj)
            where = _defining_module(name, module_name) if directive == "autodata" else module_name
            target = f"{where}.{name}"
            home.setdefault(key, target)
            lines.append(f".. {directive}:: {target}")
            if directive in ("autoclass", "autoexception"):
                lines += ["   :members:", "   :show-inheritance:"]
            elif directive == "autodata":
                lines.append("   :no-value:")
            lines.append("")
        if also:
            lines += ["Also exported here, documented on their home page:", "", *also, ""]
        lines.append("```")
        (out / f"{page}.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
        toc.append(page)
    index = [
        "# API reference",
        "",
        "Everything in `fcc_pin.__all__`, then the documented entry points of each",
        "sub-package (their `__all__`), in the order of the data path. Each object is",
        "described once, on the first page that exports it.",
        "",
        "```{toctree}",
        ":maxdepth: 1",
        *toc,
        "```",
        "",
    ]
    (out / "index.md").write_text("\n".join(index), encoding="utf-8")


def setup(app):
    """Register the docstring hook; generate the API pages."""
    app.connect("autodoc-process-docstring", _process_docstring)
    write_api_pages(Path(__file__).resolve().parent / "api")
