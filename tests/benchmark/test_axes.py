"""Selection of the benchmark's axes: defaults, quick suite, unknown names, registry."""

from __future__ import annotations

import pytest

from fcc_pin.benchmark import select
from fcc_pin.benchmark.axes import ARMS, FRICTIONS, QUICK
from fcc_pin.benchmark.tasks import TASKS
from fcc_pin.controllers import CONTROLLERS
from fcc_pin.errors import ConfigError


def test_default_suite_has_every_axis():
    sel = select()
    assert set(sel.arms) == set(ARMS) and len(sel.arms) >= 5
    assert sel.tasks == tuple(TASKS) and sel.friction == tuple(FRICTIONS)
    assert sel.sensing == ("ideal", "realistic") and sel.seeds == 3
    assert sel.controllers == (*CONTROLLERS, "fcc-paper") and "ctc-oracle" in sel.controllers
    assert "fcc-leak" not in sel.controllers  # a variant on request only
    assert select(controllers="fcc-leak,tdc").controllers == ("fcc-leak", "tdc")


def test_identified_friction_only_on_the_twin():
    rows = select(friction="identified,none", seeds=1).rows()
    arms_with_identified = {a for a, _, f, _, _ in rows if f == "identified"}
    assert arms_with_identified == {"panda-gaz"}
    # 5 arms × 5 tasks × 2 sensings with "none", plus the twin's 5 × 2 with "identified"
    assert len(rows) == 5 * 5 * 2 + 5 * 2


def test_quick_suite():
    sel = select(quick=True)
    assert sel.arms == QUICK["arms"] and len(sel.arms) == 2 and len(sel.tasks) == 3
    assert sel.sensing == ("ideal", "realistic") and sel.seeds == 1 and sel.quick
    assert len(sel.rows()) == 2 * 3 * len(QUICK["friction"]) * 2 and sel.budget == 3


@pytest.mark.parametrize("flag", ["controllers", "arms", "tasks", "friction", "sensing"])
def test_unknown_name_is_refused_with_the_known_list(flag):
    with pytest.raises(ConfigError) as info:
        select(**{flag: "nope"})
    text = str(info.value)
    assert f"--{flag} nope" in text and "expected some of" in text and "\n" not in text


def test_narrowing_keeps_order_and_drops_duplicates():
    sel = select(controllers="tdc, fcc,tdc", arms=["ur5"], seeds=2)
    assert sel.controllers == ("tdc", "fcc") and sel.arms == ("ur5",) and sel.seeds == 2


@pytest.mark.parametrize("kw", [{"seeds": 0}, {"budget": -1}, {"seeds": True}])
def test_bad_counts(kw):
    with pytest.raises(ConfigError, match="expected an integer"):
        select(**kw)
