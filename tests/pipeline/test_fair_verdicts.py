"""reproduce's three verdicts: read from the cache by default, refused for another setup."""

import re

import pytest

from fcc_pin.cli import build_parser
from fcc_pin.config import replace
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.verdicts import VerdictData
from fcc_pin.pipeline import _fair_verdicts


def test_the_default_reads_the_shipped_cache_and_another_setup_gets_a_reason():
    said = []
    data = _fair_verdicts(default_base_config(), None, False, said.append)  # type: ignore[arg-type]
    assert isinstance(data, VerdictData) and said == []
    assert list(data.runs) == ["paper", "tuned-ideal", "tuned-realistic"]
    other = replace(default_base_config(), sim__substeps=20)
    why = _fair_verdicts(other, None, False, said.append)  # type: ignore[arg-type]
    assert isinstance(why, str) and "config_hash" in why and "\n" not in why


def test_reproduce_takes_retune():
    args = build_parser().parse_args(["reproduce", "--retune"])
    assert args.retune is True
    assert build_parser().parse_args(["reproduce"]).retune is False


def _rows(section: str, width: int) -> dict[str, list[str]]:
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        if len(cells) == width and re.fullmatch(r"\**\d+[a-z]?\**", cells[0]):
            rows.setdefault(cells[0].strip("*"), cells)
    return rows


@pytest.mark.slow
def test_section_6_4_numbers_and_paper_verdicts_are_section_6_2s(tmp_path):
    import fcc_pin

    fcc_pin.reproduce(None, tmp_path / "out", workers=1)
    md = (tmp_path / "out" / "report.md").read_text(encoding="utf-8")
    claims = md.split("### 6.2")[1].split("### 6.3")[0]
    verdicts = md.split("### 6.4")[1].split("\n## ")[0]
    table = _rows(claims, 6)  # number, claim, section, quote, measured, holds
    three = _rows(verdicts.split("**The protocol**")[0], 7)
    assert len(three) >= 15
    for number, cells in three.items():
        # the same claim under the same number, and with the paper's parameters the same
        # verdict: the paper's condition is the default reproduction, judged by one code
        assert table[number][1] == cells[2], number
        assert table[number][5] == cells[3], number
    assert "Three verdicts per controller-comparison claim: not available" not in md
