"""The ``ros2`` backend: facilitate on any ROS 2 robot that runs Nav2.

The robot stack is :class:`~facilitator_hardware.robot.SensedRobot`, as for ``local``, over
ROS 2 drivers: goals to Nav2, pose and goal status back, speech, gestures and captions as
topics, camera and IR camera from image topics. The robot file (``robot.json`` next to the
room file, or ``--option robot_file=FILE``) names the topics.

With ``--room sim`` the backend starts a fake robot (:mod:`facilitator_hardware.ros2.fake`) in
a process of its own, on a ROS domain of the session's own limited to this computer, and the
robot stack talks to it only through ROS topics.
"""

import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Final

from facilitator.errors import FacilitatorError
from facilitator.models import Observation
from facilitator.robot import RobotSettings
from facilitator_hardware import options
from facilitator_hardware.local import room_of
from facilitator_hardware.options import TIMING, check_known
from facilitator_hardware.robot import Drivers, SensedRobot, require_seats
from facilitator_hardware.ros2 import require_rclpy
from facilitator_hardware.ros2.drivers import (
    Freshness,
    HelpButtons,
    RosCamera,
    RosNavigator,
    TopicDisplay,
    TopicGestures,
    TopicVoice,
)
from facilitator_hardware.ros2.link import RosLink, isolate
from facilitator_hardware.ros2.process import FakeRobotProcess
from facilitator_hardware.ros2.robotfile import RobotFile, beside, load_robot_file
from facilitator_hardware.ros2.roomlink import RosRoom
from facilitator_hardware.voice import SilentVoice, SoundCardVoice, Voice, WavVoice

#: The ``--option KEY=VALUE`` settings this backend takes.
OPTIONS: Final = (*TIMING, "robot_file", "connect_timeout", "speedup", "fps", "distractors")
#: How much faster than real time the fake robot drives, by default.
SIMULATED_SPEEDUP: Final = 50.0


class RosRobot(SensedRobot):
    """The robot stack over a ROS 2 link; with a fake robot process in a simulated room."""

    def __init__(
        self,
        *args: Any,
        link: RosLink,
        fake: FakeRobotProcess | None,
        started: float,
        freshness: Freshness,
        **kwargs: Any,
    ) -> None:
        super().__init__(*args, **kwargs)
        self.freshness = freshness
        self.link = link
        self.fake = fake
        self._started = started
        #: Seconds from the backend's start to its first command message.
        self.startup: float | None = None
        #: Per step, seconds from the last frame message in to the speech message out.
        self.message_latencies: list[float] = []

    def _sense(self, observation: Observation) -> Observation:
        self.freshness.mark()  # the robot has acted: what the cameras saw before is stale
        return super()._sense(observation)

    def spoke(self) -> None:
        """A speech message went out: measure it against the last frame that came in."""
        now = time.perf_counter()
        if self.startup is None:
            self.startup = now - self._started
        arrived = max(
            getattr(self.drivers.camera, "arrived_at", 0.0),
            getattr(self.drivers.ir_camera, "arrived_at", 0.0),
        )
        if arrived:
            self.message_latencies.append(now - arrived)

    def close(self) -> None:
        """Halt, then close the ROS link and end the fake robot."""
        try:
            super().close()
        finally:
            self.link.close()
            if self.fake is not None:
                self.fake.stop()


def ros2_robot(settings: RobotSettings) -> RosRobot:
    """The robot stack on a ROS 2 robot, or on a fake one with ``--room sim``."""
    started = time.perf_counter()
    require_rclpy()
    given = settings.options
    check_known(given, OPTIONS, "ros2")
    timing = options.timing(given)
    room = room_of(settings)
    source = str(settings.room or "the layout")
    require_seats(room, settings.players, source)
    robot_path = Path(given["robot_file"]) if "robot_file" in given else None
    if robot_path is None and settings.room is not None and beside(settings.room).exists():
        robot_path = beside(settings.room)
    robot_file = RobotFile() if robot_path is None else load_robot_file(robot_path)
    sim = settings.simulated_room
    speedup = options.number(given, "speedup", SIMULATED_SPEEDUP) if sim else 1.0
    connect = options.number(given, "connect_timeout", 30.0 if sim else 10.0)
    fake = None
    if sim:
        isolate()
        folder = settings.folder or Path(tempfile.mkdtemp(prefix="facilitator-ros2-"))
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise FacilitatorError(f"{folder}: cannot create the folder ({exc.strerror})") from None
        arguments = [
            settings.activity.name, "--players", str(settings.players),
            "--speedup", f"{speedup:g}", "--fps", f"{options.number(given, 'fps', 15.0):g}",
            "--journal", str(folder / "fake-robot-room.jsonl"),
        ]  # fmt: skip
        arguments += ["--distractors", str(options.count(given, "distractors", 0))]
        if robot_path is not None:
            arguments += ["--robot-file", str(robot_path)]
        fake = FakeRobotProcess(arguments, log=folder / "fake-robot.log")
        fake.start()
    link = RosLink("facilitator_robot")
    try:
        topics = robot_file.topics
        freshness = Freshness()
        camera = RosCamera(
            link, topics.camera, compressed=robot_file.camera_type == "compressed", ir=False,
            freshness=freshness, reliability=robot_file.camera_reliability,
        )  # fmt: skip
        ir_camera = RosCamera(
            link, topics.ir_camera, compressed=robot_file.ir_camera_type == "compressed",
            ir=True, freshness=freshness, reliability=robot_file.camera_reliability,
        )  # fmt: skip
        navigator = RosNavigator(link, robot_file, frame=room.frame)
        drivers = Drivers(
            voice=SilentVoice(),
            display=TopicDisplay(link, topics.display),
            gestures=TopicGestures(link, topics.gesture),
            navigator=navigator,
            camera=camera,
            ir_camera=ir_camera,
            help_buttons=None
            if topics.help_button is None
            else HelpButtons(link, topics.help_button),
        )
        world = None
        if sim:
            world = RosRoom(
                link, settings.supervisor, silence=timing.silence,
                observation_type=settings.activity.observation_type,
            )  # fmt: skip
        robot = RosRobot(
            "ros2", settings.activity, drivers, room, settings.supervisor,
            players=settings.players, timing=timing, world=world, room_source=source,
            seats=settings.seats, link=link, fake=fake, started=started, freshness=freshness,
        )  # fmt: skip
        drivers.voice = _voice(settings, robot_file, link, speedup=speedup, spoke=robot.spoke)
        _connect(navigator, camera, ir_camera, timeout=connect, sim=sim, topics=robot_file)
        return robot
    except BaseException:
        link.close()
        if fake is not None:
            fake.stop()
        raise


def _voice(
    settings: RobotSettings,
    robot_file: RobotFile,
    link: RosLink,
    *,
    speedup: float,
    spoke: Callable[[], None],
) -> Voice:
    if settings.mute:
        return SilentVoice()
    if robot_file.speech == "topic":
        return TopicVoice(
            link, robot_file.topics.speech, words_per_minute=robot_file.words_per_minute,
            speedup=speedup, on_publish=spoke,
        )  # fmt: skip
    if settings.simulated_room:
        return WavVoice((settings.folder or Path("robot-voice")) / "voice")
    return SoundCardVoice()


def _connect(
    navigator: RosNavigator,
    camera: RosCamera,
    ir_camera: RosCamera,
    *,
    timeout: float,
    sim: bool,
    topics: RobotFile,
) -> None:
    """Wait for the robot to be heard (its pose; its cameras too on a real robot)."""
    deadline = time.monotonic() + timeout
    while navigator.known_pose() is None:
        if time.monotonic() >= deadline:
            domain = os.environ.get("ROS_DOMAIN_ID", "0")
            raise FacilitatorError(
                f"no robot answered: nothing on {topics.topics.pose} within {timeout:g} s on "
                f"ROS domain {domain}; start the robot's ROS 2 stack (or give --room sim), "
                "or set ROS_DOMAIN_ID to the robot's domain"
            )
        time.sleep(0.05)
    if sim:
        return  # the fake robot's cameras start with the first game
    for device in (camera, ir_camera):
        if device.read(max(0.0, deadline - time.monotonic())) is None:
            raise FacilitatorError(
                f"the robot's {'IR ' if device.ir else ''}camera sent nothing on "
                f"{device.topic} within {timeout:g} s; check the topic in the robot file"
            )
