"""Which chain of a robot to control: grippers locked, a tip chosen, a floating base welded.

The controllers drive one serial chain of 1-DoF joints. A robot of ``example-robot-data``
often carries more: a gripper's fingers, a second arm, a head, wheels or legs, and a
free-flyer root joint. :func:`plan_chain` decides, from the joint tree alone, which
joints are controlled and which are locked at their home position:

- **Fingers** — a joint whose children all start short side branches (at most
  :data:`FINGER_MAX_JOINTS` joints each, no further branching), such as Panda's hand
  with its two finger joints, is the tip of an arm holding a gripper: the side branches
  are locked.
- **Tip candidates** — the leaves of the tree, a finger-holding joint counting as a leaf.
  One candidate: the chain root → candidate is controlled and everything else locked.
  Several (baxter's two arms and head): the user names one with ``robot.tip``, and
  without it the error lists the candidates, longest chain first.
- **Floating base** — a free-flyer (or planar) root joint is welded at the home pose
  when the rest is one arm (so100, so101: bolted-down arms loaded with a free-flyer) or
  when ``robot.tip`` is given (an arm on a mobile or legged base). A humanoid or
  quadruped without a tip is refused.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass, field

import pinocchio as pin

from fcc_pin.errors import RobotLoadError

FINGER_MAX_JOINTS = 2
"""Longest side branch (joints) that is taken for a gripper finger and locked."""

FLOATING_ROOTS = ("JointModelFreeFlyer", "JointModelPlanar")
"""Root joint types that make a floating (or mobile) base."""

_SHOWN = 8
"""Candidate tips listed in an error message."""


@dataclass(frozen=True)
class ChainPlan:
    """What to lock so that one serial chain remains.

    Attributes:
        controlled: Names of the joints kept, root to tip.
        locked: Names of the joints to lock at home (besides the user's own), in model order.
        base: Name of the floating root joint to weld at home, or ``""``.
        notes: One-line messages for the user (what was locked or welded, and why).
    """

    controlled: tuple[str, ...]
    locked: tuple[str, ...]
    base: str = ""
    notes: tuple[str, ...] = field(default=())


def floating_root(model: pin.Model) -> int:
    """Index of the floating root joint (free-flyer or planar), 0 when the base is fixed."""
    if model.njoints > 1 and model.joints[1].shortname() in FLOATING_ROOTS:
        return 1
    return 0


def _chain(parent: dict[int, int], j: int) -> list[int]:
    """Joints from the root down to ``j`` (inclusive) over the ``parent`` map."""
    out = []
    while j != 0:
        out.append(j)
        j = parent[j]
    return out[::-1]


def _subtree_is_finger(children: dict[int, list[int]], j: int) -> bool:
    """True when the subtree starting at ``j`` is a chain of ≤ FINGER_MAX_JOINTS joints."""
    length = 0
    while True:
        length += 1
        if length > FINGER_MAX_JOINTS:
            return False
        kids = children[j]
        if not kids:
            return True
        if len(kids) > 1:
            return False
        j = kids[0]


def _candidates(parent: dict[int, int], children: dict[int, list[int]]) -> list[int]:
    """Tip candidates: leaves, a finger-holding joint standing for its fingers."""
    tips, stack = [], [j for j in children[0]]
    while stack:
        j = stack.pop(0)
        kids = children[j]
        if not kids:
            tips.append(j)
        elif len(kids) > 1 and all(_subtree_is_finger(children, k) for k in kids):
            tips.append(j)
        else:
            stack.extend(kids)
    tips.sort(key=lambda j: (-len(_chain(parent, j)), j))
    return tips


def _resolve_tip(model: pin.Model, tip: str, movable: set[int], base: int) -> int:
    """The joint index that ``robot.tip`` names (a joint, or a link/frame it moves)."""
    if model.existJointName(tip):
        j = model.getJointId(tip)
    elif model.existFrame(tip):
        j = model.frames[model.getFrameId(tip)].parentJoint
    else:
        names = [model.names[k] for k in sorted(movable)] + [f.name for f in model.frames]
        close = difflib.get_close_matches(tip, names, n=1)
        hint = f"did you mean {close[0]!r}?" if close else "expected a joint, link or frame name"
        raise RobotLoadError(f"robot.tip = {tip!r}: no joint, link or frame of that name; {hint}")
    while j != 0 and j not in movable:  # a locked joint or the base: walk up
        j = model.parents[j]
    if j == 0 or j == base:
        raise RobotLoadError(
            f"robot.tip = {tip!r}: it is not moved by any controllable joint; expected a "
            "joint (or a link/frame) at the end of an arm"
        )
    return j


def _names(model: pin.Model, ids: Sequence[int]) -> list[str]:
    return [model.names[j] for j in ids]


def _listing(model: pin.Model, parent: dict[int, int], tips: Sequence[int]) -> str:
    shown = [f"{model.names[j]!r} ({_count(len(_chain(parent, j)))})" for j in tips[:_SHOWN]]
    more = f", … ({len(tips) - _SHOWN} more)" if len(tips) > _SHOWN else ""
    return ", ".join(shown) + more


def plan_chain(
    model: pin.Model, tip: str, user_locked: Sequence[str], where: str
) -> ChainPlan:
    """Decide which joints to control and which to lock or weld (see the module docstring).

    Args:
        model: The full model as loaded (joint 0 is the universe).
        tip: ``robot.tip``: the last joint of the chain to control, or a link/frame it
            moves; empty means choose automatically.
        user_locked: ``robot.locked_joints``, locked in any case (not planned again).
        where: The config key and value that name the robot, for messages.

    Returns:
        The plan; with a single serial chain, no base and no tip it locks nothing.

    Raises:
        RobotLoadError: For an unknown tip, or several chains (a floating base with legs
            and arms, two arms …) without ``robot.tip``; the message lists the candidates.
    """
    base = floating_root(model)
    locked_by_user = {model.getJointId(n) for n in user_locked if model.existJointName(n)}
    movable = {j for j in range(1, model.njoints) if j != base and j not in locked_by_user}
    parent: dict[int, int] = {}
    children: dict[int, list[int]] = {0: []}
    for j in sorted(movable):
        p = model.parents[j]
        while p != 0 and p not in movable:
            p = model.parents[p]
        parent[j] = p
        children.setdefault(j, [])
        children.setdefault(p, []).append(j)
    base_name = model.names[base] if base else ""
    notes: list[str] = []
    if tip:
        end = _resolve_tip(model, tip, movable, base)
        how = f"robot.tip = {tip!r}"
    else:
        tips = _candidates(parent, children)
        if not tips:
            return ChainPlan(controlled=(), locked=(), base=base_name)
        if len(tips) > 1:
            kind = (
                f"has a floating base ({model.joints[base].shortname()} {base_name!r}) and "
                if base
                else "has "
            )
            raise RobotLoadError(
                f"{where}: {kind}{len(tips)} kinematic chains: expected one arm; set robot.tip "
                f"to the last joint of the chain to control (candidates: "
                f"{_listing(model, parent, tips)})"
            )
        end = tips[0]
        how = ""
    chain = _chain(parent, end)
    locked = sorted(movable - set(chain))
    if base:
        why = "the arm" if not tip else f"the chain to {tip!r}"
        notes.append(
            f"{where}: its floating base {base_name!r} ({model.joints[base].shortname()}) is "
            f"welded at the home pose to control {why} as a fixed-base arm"
        )
    if locked:
        shown = _names(model, locked)
        listed = ", ".join(shown[:_SHOWN])
        if len(shown) > _SHOWN:
            listed += f", … ({len(shown)} in all)"
        reason = (
            f"off the chain to {model.names[end]!r} ({how})" if how else "side branches (a gripper)"
        )
        notes.append(
            f"{where}: locked at home, {reason}: {listed}; controlling {len(chain)} joints "
            f"{model.names[chain[0]]!r} … {model.names[end]!r} (set robot.locked_joints, "
            "robot.tip to choose otherwise)"
        )
    return ChainPlan(
        controlled=tuple(_names(model, chain)),
        locked=tuple(_names(model, locked)),
        base=base_name,
        notes=tuple(notes),
    )


def _count(n: int) -> str:
    return f"{n} joint" if n == 1 else f"{n} joints"
