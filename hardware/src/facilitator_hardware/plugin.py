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


def _ros2(settings: "RobotSettings") -> "Robot":
    """A ROS 2 robot running Nav2, through its topics; a fake one with --room sim."""
    from facilitator_hardware.ros2 import require_rclpy

    require_rclpy()
    from facilitator_hardware.ros2.backend import ros2_robot

    return ros2_robot(settings)


@hookimpl
def facilitator_register_robot_backends(register: "Callable[[str, RobotFactory], None]") -> None:
    """Supply the ``local`` and ``ros2`` backends."""
    register("local", _local)
    register("ros2", _ros2)


@hookimpl
def facilitator_register_commands(register: "Callable[[CommandModule], None]") -> None:
    """Supply ``facilitator room`` (seat positions) and ``facilitator ros2`` (a ROS 2 robot)."""
    from facilitator_hardware import cli_room
    from facilitator_hardware.ros2 import cli

    register(cli_room)
    register(cli)
