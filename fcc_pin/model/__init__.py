"""The robot model: URDF → Pinocchio, the paper's arm, its closed form and checks, M̄ bounds.

First stage of the data path (see ``docs/architecture.md``): nothing here knows the
plant, the loop or the controllers.
"""

from fcc_pin.model.robot import PAPER_ARM, Robot, load_robot, load_robot_from_config

__all__ = ["PAPER_ARM", "Robot", "load_robot", "load_robot_from_config"]
