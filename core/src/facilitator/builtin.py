"""The features built into facilitator, registered through the hooks like any plugin's."""

from collections.abc import Callable
from typing import TYPE_CHECKING

from facilitator.hookspecs import hookimpl

if TYPE_CHECKING:
    from facilitator.robot import Robot, RobotFactory, RobotSettings


def _simulator(settings: "RobotSettings") -> "Robot":
    """The activity simulator, no hardware (as 'facilitator facilitate' runs it)."""
    from facilitator.robot import simulator_backend

    return simulator_backend(settings)


@hookimpl
def facilitator_register_robot_backends(register: "Callable[[str, RobotFactory], None]") -> None:
    """Supply the ``simulator`` backend."""
    register("simulator", _simulator)
