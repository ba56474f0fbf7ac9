"""The entry point: registers the robot backends and the ``room`` command with facilitator.

This module is imported when facilitator starts, so it imports no driver: OpenCV, espeak-ng
and sounddevice load inside the factories, when a session begins.
"""

from collections.abc import Callable
from typing import TYPE_CHECKING

from facilitator.hookspecs import hookimpl

if TYPE_CHECKING:
    from facilitator.cli.commands import CommandModule
    from facilitator.robot import Robot, RobotFactory, RobotSettings


def _local(settings: "RobotSettings") -> "Robot":
    """This computer is the robot: its speakers, webcam and screen; staff move it."""
    from facilitator_hardware.local import local_robot

    return local_robot(settings)


@hookimpl
def facilitator_register_robot_backends(register: "Callable[[str, RobotFactory], None]") -> None:
    """Supply the ``local`` backend."""
    register("local", _local)


@hookimpl
def facilitator_register_commands(register: "Callable[[CommandModule], None]") -> None:
    """Supply ``facilitator room``, which writes a room file of seat positions."""
    from facilitator_hardware import cli_room

    register(cli_room)
