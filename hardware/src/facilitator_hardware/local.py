"""The ``local`` backend: this computer is the robot.

Its speakers are the voice, its screen the chest display, its webcam (or any camera OpenCV
opens) the camera; navigation is announced and completes when staff confirm they moved the
robot, or at once with ``--no-drive``. With ``--room sim`` the same robot stack runs in the
hardware-in-the-loop room instead: the voice goes to WAV files, the cameras see the simulated
room, and a simulated base stands in for the wheel motors.
"""

import time
from collections.abc import Callable
from pathlib import Path

from facilitator.errors import FacilitatorError
from facilitator.robot import Robot, RobotSettings
from facilitator_hardware import options
from facilitator_hardware.cameras import open_camera
from facilitator_hardware.display import TextDisplay
from facilitator_hardware.gestures import GesturePlayer, SimulatedJoints
from facilitator_hardware.navigation import (
    ConfirmedNavigator,
    ImmediateNavigator,
    Navigator,
    SimulatedBase,
)
from facilitator_hardware.options import TIMING, check_known
from facilitator_hardware.robot import Drivers, SensedRobot, require_seats
from facilitator_hardware.room import RoomFile, load_room, room_from_layout
from facilitator_hardware.simroom import RoomCamera, SimulatedRoom
from facilitator_hardware.voice import SilentVoice, SoundCardVoice, Voice, WavVoice

#: How much faster than real time the simulated base drives in the simulated room.
SIMULATED_SPEEDUP = 50.0


def local_robot(settings: RobotSettings) -> Robot:
    """The robot stack on this computer's devices, or in the simulated room."""
    check_known(settings.options, OPTIONS, "local")
    timing = options.timing(settings.options)
    room = room_of(settings)
    source = str(settings.room or "the layout")
    require_seats(room, settings.players, source)
    if settings.simulated_room:
        world = SimulatedRoom(settings.activity, players=settings.players)
        speedup = options.number(settings.options, "speedup", SIMULATED_SPEEDUP)
        clock, sleep = _scaled_time(speedup)
        drivers = Drivers(
            voice=_voice(settings, simulated=True),
            display=TextDisplay(write=lambda line: None),
            gestures=GesturePlayer(SimulatedJoints(clock=clock), clock=clock, sleep=sleep),
            navigator=SimulatedBase(time_scale=speedup),
            camera=RoomCamera(world),
            ir_camera=RoomCamera(world, ir=True),
        )
        return SensedRobot(
            "local", settings.activity, drivers, room, settings.supervisor,
            players=settings.players, timing=timing, world=world,
        )  # fmt: skip
    if settings.ir_camera is None:
        raise FacilitatorError(
            "the robot needs an IR camera to see assistance requests: give --ir-camera "
            "(a device number, a video file or a folder of frames), or use --room sim"
        )
    camera = open_camera(settings.camera or "0")
    try:
        ir_camera = open_camera(settings.ir_camera, ir=True)
    except BaseException:
        camera.close()
        raise
    drivers = Drivers(
        voice=_voice(settings, simulated=False),
        display=TextDisplay(write=settings.supervisor.announce),
        gestures=GesturePlayer(SimulatedJoints()),
        navigator=_navigator(settings, room),
        camera=camera,
        ir_camera=ir_camera,
    )
    return SensedRobot(
        "local", settings.activity, drivers, room, settings.supervisor,
        players=settings.players, timing=timing, room_source=source,
        seats=settings.seats,
    )  # fmt: skip


def _scaled_time(speedup: float) -> tuple[Callable[[], float], Callable[[float], None]]:
    """A clock and a sleep running ``speedup`` times faster than real time."""
    start = time.monotonic()

    def clock() -> float:
        return start + (time.monotonic() - start) * speedup

    def sleep(seconds: float) -> None:
        time.sleep(seconds / speedup)

    return clock, sleep


def room_of(settings: RobotSettings) -> RoomFile:
    """The session's room file, or the activity's simulated layout when none is given."""
    if settings.room is not None:
        return load_room(settings.room)
    users = settings.activity.simulator().reset(seed=0, players=settings.players).users
    return room_from_layout(
        [u.location for u in users], seats=[u.seat for u in users], note="the activity's layout"
    )


def _voice(settings: RobotSettings, *, simulated: bool) -> Voice:
    if settings.mute:
        return SilentVoice()
    if simulated:
        folder = settings.folder or Path("robot-voice")
        return WavVoice(folder / "voice")
    return SoundCardVoice()


def _navigator(settings: RobotSettings, room: RoomFile) -> Navigator:
    if not settings.drive:
        return ImmediateNavigator()
    if settings.ask is None:
        raise FacilitatorError(
            "the local robot is moved by staff, who confirm each move at the terminal: run "
            "it in a terminal, or add --no-drive"
        )
    return ConfirmedNavigator(
        ask=settings.ask, announce=settings.supervisor.announce, where=room.where
    )


#: The ``--option KEY=VALUE`` settings this backend takes.
OPTIONS = (*TIMING, "speedup")
