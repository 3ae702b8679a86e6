"""The manipulators of ``example-robot-data`` and the one setting each needs, if any.

:data:`ERD_ARMS` maps every manipulator name to its ``robot.tip`` (empty when the robot
loads with defaults alone: as is, with its gripper locked, or with its free-flyer
welded). The robots with several chains get the tip of their (left) arm. Robots that
are not manipulators (quadrupeds, hands, drones, legs only) are not listed. It drives the
any-arm test (``tests/model/test_robot.py``) and the table of ``docs/any-arm.md``
(``scripts/any_arm_table.py``); nothing in the package uses it, so it lives here
(tests import it through pytest's ``pythonpath = ["scripts"]``).
"""

from __future__ import annotations

ERD_ARMS: dict[str, str] = {
    "ur3": "",
    "ur3_limited": "",
    "ur3_gripper": "",
    "ur5": "",
    "ur5_limited": "",
    "ur5_gripper": "",
    "ur10": "",
    "ur10_limited": "",
    "xarm7": "",
    "z1": "",
    "talos_arm": "",
    "asr_twodof": "",
    "double_pendulum": "",
    "double_pendulum_simple": "",
    "double_pendulum_continuous": "",
    "finger_edu": "",
    "panda": "",
    "panda_collision": "",
    "kinova": "",
    "bravo7_no_ee": "",
    "bravo7_gripper": "",
    "so100": "",
    "so101": "",
    "baxter": "left_w2",
    "tiago_no_hand": "arm_7_joint",
    "b1_z1": "jointGripper",
    "anymal_kinova": "j2s6s200_joint_6",
    "talos": "arm_left_7_joint",
    "bluevolta_bravo7_gripper": "",
    "bluevolta_bravo7_no_ee": "",
    "falcon_bravo7_gripper": "",
    "falcon_bravo7_no_ee": "",
    "tiago": "arm_7_joint",
    "tiago_dual": "arm_left_7_joint",
    "tiago_pro": "arm_left_7_joint",
    "pr2": "l_wrist_roll_joint",
    "talos_full": "arm_left_7_joint",
    "alex_nub_hands": "LeftGripperYaw",
    "centauro": "j_arm1_6",
    "icub_reduced": "l_wrist_yaw",
}
"""Manipulator name → ``robot.tip`` ("" when defaults alone suffice)."""


def arm_changes(name: str) -> dict[str, str]:
    """The changes (:func:`fcc_pin.config.replace`) that select arm ``name`` of :data:`ERD_ARMS`."""
    tip = ERD_ARMS[name]
    return {"robot__name": name, **({"robot__tip": tip} if tip else {})}
