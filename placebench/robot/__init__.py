"""The simulated PR2: model files, names and the robot driver.

Submodules are imported lazily so that ``placebench.sim`` can use the model helpers without
pulling in the driver (which itself builds on ``placebench.sim``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from placebench.robot.driver import RobotDriver
    from placebench.robot.names import ArmNames, Side

__all__ = ["ArmNames", "RobotDriver", "Side"]


def __getattr__(name: str) -> Any:
    if name == "RobotDriver":
        from placebench.robot.driver import RobotDriver

        return RobotDriver
    if name in ("ArmNames", "Side"):
        from placebench.robot import names

        return getattr(names, name)
    raise AttributeError(f"module 'placebench.robot' has no attribute {name!r}")
