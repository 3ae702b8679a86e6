"""Markdown → HTML for the report, with markdown-it-py (CommonMark plus pipe tables).

On top of CommonMark the report's HTML has

- an ``id`` on every heading (lower-case words joined by ``-``, see :func:`slug`), so
  sections can be linked;
- every image alone in its paragraph as a ``<figure>`` with the alt text as caption,
  optionally embedded as a ``data:`` URI (a self-contained page);
- every table in a ``<div class="table">`` that scrolls sideways when too wide;
- raw HTML in the Markdown escaped, not passed through.
"""

from __future__ import annotations

import base64
import html
import mimetypes
import re
from collections.abc import MutableMapping, Sequence
from pathlib import Path
from typing import Any
from urllib.parse import unquote

from markdown_it import MarkdownIt
from markdown_it.renderer import RendererHTML
from markdown_it.rules_core import StateCore
from markdown_it.token import Token
from markdown_it.utils import OptionsDict

__all__ = ["CSS", "html_page", "image_src", "markdown_to_html", "slug"]

EnvType = MutableMapping[str, Any]
"""markdown-it's ``env``: per-render data (here ``{"base": directory or None}``)."""

CSS = """
body { font-family: system-ui, sans-serif; max-width: 72rem; margin: 2rem auto;
       padding: 0 1rem; line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 0.5rem 0 1rem; font-size: 0.85rem; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.5rem; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
.table { overflow-x: auto; }
code { background: #f4f4f4; padding: 0 0.2rem; border-radius: 3px; }
pre { background: #f4f4f4; padding: 0.75rem; overflow-x: auto; font-size: 0.8rem; }
pre code { background: none; padding: 0; }
figure { margin: 1rem 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.85rem; color: #555; }
"""
"""The page's style sheet (inlined into ``<style>``)."""


def slug(text: str) -> str:
    """Anchor id of a heading from its plain text (``"1. Setup & more"`` → ``"1-setup-more"``).

    Characters other than word characters, spaces and ``-`` are dropped, the rest is
    lower-cased and every run of whitespace becomes one ``-``. Equal headings get equal ids.
    """
    kept = re.sub(r"[^\w\s-]", "", text).strip().lower()
    return re.sub(r"\s+", "-", kept)


def image_src(src: str, base: Path | None) -> str:
    """The ``src`` of an image: the link itself, or the file embedded as a ``data:`` URI.

    Args:
        src: The image's link in the Markdown (percent-encoding allowed).
        base: Directory the link is relative to; ``None`` keeps every link as it is.

    Returns:
        ``src`` when ``base`` is ``None``, ``src`` has a scheme (``https:``, ``data:``)
        or the file cannot be read; else ``data:<type>;base64,…``.
    """
    if base is None or re.match(r"^[a-z]+:", src):
        return src
    path = base / unquote(src)
    try:
        data = base64.b64encode(path.read_bytes()).decode("ascii")
    except OSError:
        return src
    kind = mimetypes.guess_type(path.name)[0] or "image/png"
    return f"data:{kind};base64,{data}"


def markdown_to_html(text: str, base: Path | None = None) -> str:
    r"""Render the report's Markdown to an HTML fragment (no ``<html>``/``<body>``).

    CommonMark with pipe tables (``\|`` escapes a pipe in a cell); see the module
    docstring for the heading ids, figures and table wrappers added.

    Args:
        text: The Markdown.
        base: When given, images are read relative to it and embedded as base64.

    Returns:
        The HTML fragment.
    """
    env: EnvType = {"base": base}
    return _MD.renderer.render(_MD.parse(text, env), _MD.options, env)


def html_page(text: str, base: Path | None = None) -> str:
    """A complete, self-contained HTML page of the Markdown ``text``.

    Args:
        text: The Markdown; its first level-1 heading becomes the page title.
        base: When given, images are read relative to it and embedded as base64.

    Returns:
        The page, starting with ``<!DOCTYPE html>``.
    """
    env: EnvType = {"base": base}
    tokens = _MD.parse(text, env)
    body = _MD.renderer.render(tokens, _MD.options, env)
    title = html.escape(_title(tokens))
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n{body}</body>\n</html>\n"
    )


# ----------------------------------------------------------------------------- markdown-it rules


def _plain(tokens: Sequence[Token] | None) -> str:
    """The text of inline ``tokens`` without their markup (code spans keep their text)."""
    out = []
    for token in tokens or ():
        if token.type in ("text", "code_inline"):
            out.append(token.content)
        elif token.type == "image":
            out.append(_plain(token.children))
        elif token.type in ("softbreak", "hardbreak"):
            out.append(" ")
    return "".join(out)


def _title(tokens: Sequence[Token]) -> str:
    """Plain text of the first level-1 heading, ``""`` when there is none."""
    for i, token in enumerate(tokens[:-1]):
        if token.type == "heading_open" and token.tag == "h1":
            return _plain(tokens[i + 1].children)
    return ""


def _report_rule(state: StateCore) -> None:
    """Core rule: heading ids, images alone in a paragraph become figures, image sources.

    Runs after inline parsing; ``state.env["base"]`` (a directory or ``None``) decides
    whether images are embedded (see :func:`image_src`).
    """
    tokens = state.tokens
    for i, token in enumerate(tokens):
        if token.type == "heading_open":
            token.attrSet("id", slug(_plain(tokens[i + 1].children)))
        if token.type != "inline" or not token.children:
            continue
        for child in token.children:
            if child.type == "image":
                child.attrSet("src", image_src(str(child.attrGet("src")), state.env.get("base")))
        alone = len(token.children) == 1 and token.children[0].type == "image"
        if alone and i > 0 and tokens[i - 1].type == "paragraph_open" and not tokens[i - 1].hidden:
            tokens[i - 1].tag = tokens[i + 1].tag = "figure"
            token.children[0].meta["figure"] = True


def _render_image(
    self: RendererHTML, tokens: Sequence[Token], idx: int, options: OptionsDict, env: EnvType
) -> str:
    """``<img>``, followed in a figure by its alt text (with its inline markup) as caption."""
    out = RendererHTML.image(self, tokens, idx, options, env)
    token = tokens[idx]
    if token.meta.get("figure"):
        out += f"<figcaption>{self.renderInline(token.children or [], options, env)}</figcaption>"
    return out


def _render_table_open(
    self: RendererHTML, tokens: Sequence[Token], idx: int, options: OptionsDict, env: EnvType
) -> str:
    """``<table>`` inside a ``<div class="table">`` that scrolls sideways."""
    return '<div class="table">' + self.renderToken(tokens, idx, options, env)


def _render_table_close(
    self: RendererHTML, tokens: Sequence[Token], idx: int, options: OptionsDict, env: EnvType
) -> str:
    """``</table>`` and the wrapper's ``</div>``."""
    return self.renderToken(tokens, idx, options, env).rstrip("\n") + "</div>\n"


def _parser() -> MarkdownIt:
    """CommonMark + tables, raw HTML escaped, HTML5 void tags, and the report's rules."""
    md = MarkdownIt("commonmark", {"html": False, "xhtmlOut": False}).enable("table")
    md.core.ruler.push("fcc_report", _report_rule)
    md.add_render_rule("image", _render_image)
    md.add_render_rule("table_open", _render_table_open)
    md.add_render_rule("table_close", _render_table_close)
    return md


_MD = _parser()
