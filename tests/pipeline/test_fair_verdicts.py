"""reproduce's three verdicts: read from the cache by default, refused for another setup."""

from fcc_pin.cli import build_parser
from fcc_pin.config import replace
from fcc_pin.experiments.paper import default_base_config
from fcc_pin.experiments.tuning.verdicts import VerdictData
from fcc_pin.pipeline import _fair_verdicts


def test_the_default_reads_the_shipped_cache_and_another_setup_gets_a_reason():
    said = []
    data = _fair_verdicts(default_base_config(), None, False, said.append)  # type: ignore[arg-type]
    assert isinstance(data, VerdictData) and said == []
    assert [c.number for c in data.claims] == [7, 8, 9, 13, 22]
    other = replace(default_base_config(), sim__substeps=20)
    why = _fair_verdicts(other, None, False, said.append)  # type: ignore[arg-type]
    assert isinstance(why, str) and "config_hash" in why and "\n" not in why


def test_reproduce_takes_retune():
    args = build_parser().parse_args(["reproduce", "--retune"])
    assert args.retune is True
    assert build_parser().parse_args(["reproduce"]).retune is False
