"""A fake ROS 2 robot: a real rclpy node, in a process of its own, for tests and demos.

It stands in for a robot running Nav2 and its camera drivers, over the same topics:

- it accepts goals on ``/goal_pose``, drives to them over simulated time (``--speedup`` times
  faster than real), and publishes its pose on ``/amcl_pose`` and each goal's state on
  ``/navigate_to_pose/_action/status``; the cancel service halts it;
- it logs what it is told to say, which gesture to play and the display's caption;
- it runs the activity's simulated room (the hardware-in-the-loop room) and publishes what its
  camera and IR camera see of it, at ``--fps`` frames a second.

The room's players learn what the robot did from its announcements on ``/facilitator/room``
(see :mod:`facilitator_hardware.ros2.protocol`). With ``--journal`` every announcement is
written down before it is applied, and a fake robot restarted on the same journal plays them
again: the room is as it was, as a real room would be when the robot's computer restarts.

Run it on its own with ``facilitator ros2 fake bingo --players 4``, or let
``facilitator run bingo --robot ros2 --room sim`` start one.
"""

import argparse
import math
import os
import signal
import sys
import threading
import time
import uuid
from pathlib import Path
from typing import Any

from facilitator.activity import Activity
from facilitator.errors import FacilitatorError
from facilitator.jsonio import read_bytes
from facilitator_hardware.navigation import Pose, angle_between
from facilitator_hardware.ros2 import qos
from facilitator_hardware.ros2.link import RosLink
from facilitator_hardware.ros2.messages import (
    compressed_message,
    image_message,
    pose_of,
    pose_with_covariance,
)
from facilitator_hardware.ros2.protocol import CONTROL, ROOM, TRUTH, RoomEvent, RoomTruth
from facilitator_hardware.ros2.robotfile import RobotFile
from facilitator_hardware.simroom import SimulatedRoom

#: The base's speed in real time: metres and radians a second.
SPEED = 0.5
TURN = 1.5
#: Control ticks a second, and pose messages a second while idle.
RATE = 50.0
IDLE_RATE = 2.0

ACCEPTED, EXECUTING, SUCCEEDED, CANCELED, ABORTED = 1, 2, 4, 5, 6
ACTIVE = (ACCEPTED, EXECUTING)


class FakeRobot:
    """The fake robot's node: base, voice log, cameras and the simulated room behind them."""

    def __init__(
        self,
        link: RosLink,
        activity: Activity,
        *,
        players: int,
        robot: RobotFile | None = None,
        frame: str = "map",
        speedup: float = 10.0,
        fps: float = 15.0,
        journal: Path | None = None,
        log: Any = None,
        distractors: int = 0,
        compressed: bool = False,
    ) -> None:
        from action_msgs.msg import GoalStatusArray
        from action_msgs.srv import CancelGoal
        from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
        from sensor_msgs.msg import CompressedImage, Image
        from std_msgs.msg import String

        self.link = link
        self.frame = frame
        self.speedup = speedup
        self.compressed = compressed
        self.journal = journal
        self.log = log if log is not None else sys.stdout
        self.room = SimulatedRoom(activity, players=players)
        self.room.renderer.distractors = distractors  # type: ignore[attr-defined]
        self.lock = threading.Lock()
        self.pose = Pose(x=0.0, y=0.0, yaw=0.0)
        self.goal: Pose | None = None
        self.goals: list[Any] = []  # GoalStatus messages, newest last
        self.stuck = False
        self.silent = {"camera": False, "ir": False}
        self.session = ""
        self.seq = 0
        self.opened = False  # whether a game event has set the room up
        self.truth: Any = None
        self._idle_since = 0.0
        self._ticked = time.monotonic()
        self._status_class = GoalStatusArray
        self._string = String
        node = link.node
        topics = (robot or RobotFile()).topics
        self.pose_pub = node.create_publisher(PoseWithCovarianceStamped, topics.pose, qos.latched())
        self.status_pub = node.create_publisher(GoalStatusArray, topics.status, qos.latched())
        self.truth_pub = node.create_publisher(String, TRUTH, qos.latched())
        image = CompressedImage if compressed else Image
        self.camera_pub = node.create_publisher(image, topics.camera, qos.images())
        self.ir_pub = node.create_publisher(image, topics.ir_camera, qos.images())
        node.create_subscription(PoseStamped, topics.goal, self._on_goal, qos.commands())
        node.create_service(CancelGoal, topics.cancel, self._on_cancel)
        for what, topic in (("say", topics.speech), ("gesture", topics.gesture),
                            ("display", topics.display)):  # fmt: skip
            node.create_subscription(String, topic, self._logger(what), qos.commands())
        node.create_subscription(String, ROOM, self._on_room, qos.commands(100))
        node.create_subscription(String, CONTROL, self._on_control, qos.commands())
        self._replay()
        node.create_timer(1.0 / RATE, self._tick)
        self._publish_pose()
        self._publish_status()
        # The cameras stream from threads of their own: drawing a card takes longer than a
        # frame's time, and must not hold up the base or the room's answers.
        self._closing = threading.Event()
        self._streams = [
            threading.Thread(target=self._stream, args=(which, 1.0 / fps), daemon=True,
                             name=f"fake-{which}")
            for which in ("camera", "ir")
        ]  # fmt: skip
        for stream in self._streams:
            stream.start()

    def close(self) -> None:
        """Stop the cameras' streams."""
        self._closing.set()
        for stream in self._streams:
            stream.join(timeout=5.0)

    # --- the base -----------------------------------------------------------------------

    def _on_goal(self, message: Any) -> None:
        from action_msgs.msg import GoalStatus

        with self.lock:
            for status in self.goals:
                if status.status in ACTIVE:
                    status.status = CANCELED  # a new goal preempts the old one, as in Nav2
            status = GoalStatus()
            status.goal_info.goal_id.uuid = list(uuid.uuid4().bytes)
            status.goal_info.stamp = self.link.now()
            status.status = EXECUTING
            self.goals = [*self.goals[-9:], status]
            self.goal = pose_of(message)
        self._write(f"goal: {self.goal}")
        self._publish_status()

    def _on_cancel(self, request: Any, response: Any) -> Any:
        wanted = bytes(request.goal_info.goal_id.uuid)
        with self.lock:
            # A zero goal id cancels every goal, as an action server does; else just that one.
            cancelled = [
                s for s in self.goals
                if s.status in ACTIVE
                and (not any(wanted) or bytes(s.goal_info.goal_id.uuid) == wanted)
            ]  # fmt: skip
            for status in cancelled:
                status.status = CANCELED
                response.goals_canceling.append(status.goal_info)
            if cancelled:
                self.goal = None
        if cancelled:
            self._write("cancelled")
            self._publish_status()
        response.return_code = 0 if cancelled else 2  # ERROR_NONE, ERROR_UNKNOWN_GOAL_ID
        return response

    def _tick(self) -> None:
        now = time.monotonic()
        # Rendering frames delays ticks: move by the time that really passed.
        elapsed, self._ticked = min(now - self._ticked, 0.5), now
        with self.lock:
            goal = self.goal
            if goal is None or self.stuck:
                moved = False
            else:
                moved = True
                self.pose, arrived = _step(self.pose, goal, self.speedup * elapsed)
                if arrived:
                    self.goal = None
                    for status in self.goals:
                        if status.status in ACTIVE:
                            status.status = SUCCEEDED
        if moved or now - self._idle_since >= 1.0 / IDLE_RATE:
            self._idle_since = now
            self._publish_pose()
        if moved and self.goal is None:
            self._write(f"arrived: {self.pose}")
            self._publish_status()

    def _publish_pose(self) -> None:
        with self.lock:
            pose = self.pose
        self.pose_pub.publish(pose_with_covariance(pose, frame=self.frame, stamp=self.link.now()))

    def _publish_status(self) -> None:
        message = self._status_class()
        with self.lock:
            message.status_list = list(self.goals)
        self.status_pub.publish(message)

    # --- what the robot says and shows --------------------------------------------------

    def _logger(self, what: str) -> Any:
        def log(message: Any) -> None:
            self._write(f"{what}: {message.data}")

        return log

    def _write(self, line: str) -> None:
        print(line, file=self.log, flush=True)

    # --- the room -----------------------------------------------------------------------

    def _on_room(self, message: Any) -> None:
        try:
            event = RoomEvent.model_validate_json(message.data)
        except ValueError as error:
            self._write(f"ignored a room event that is not one: {str(error).splitlines()[0]}")
            return
        fresh = event.session != self.session
        if not fresh and event.seq <= self.seq:
            self._publish_truth()  # sent again before our answer arrived: answer again
            return
        if (fresh and event.seq != 1) or (not fresh and event.seq != self.seq + 1):
            self._write(f"ignored room event {event.seq}: expected {self.seq + 1}")
            return
        if self.journal is not None:
            _append(self.journal, message.data, fresh=fresh)
        problem = self._apply(event)
        if problem is not None:
            self._write(f"ignored room event {event.seq}: {problem}")
            return
        self._publish_truth()

    def _apply(self, event: RoomEvent) -> str | None:
        """Apply ``event`` to the room; what is wrong with it, if it cannot be applied (a game
        the activity cannot set up, a behavior it does not have), the room left as it was."""
        with self.lock:  # frames are drawn under the lock: none shows half a change
            try:
                if event.kind == "game" and event.game is not None:
                    game = event.game
                    self.room.reset(
                        seed=game.seed, players=game.players, names=game.names,
                        coverage=game.coverage,
                    )  # fmt: skip
                    self.opened = True
                elif event.command is not None and self.opened:
                    self.room.witness(event.command)
            except (FacilitatorError, ValueError, LookupError) as error:
                return str(error).strip().split("\n")[0] or type(error).__name__
            if not self.opened:  # the room has no players yet to witness anything
                return "no game has opened yet; a game event comes first"
            self.session, self.seq = event.session, event.seq
            observation = self.room.truth().model_dump(mode="json")
            truth = RoomTruth(session=self.session, seq=self.seq, observation=observation)
            self.truth = self._string(data=truth.model_dump_json())
        return None

    def _publish_truth(self) -> None:
        if self.truth is not None:
            self.truth_pub.publish(self.truth)

    def _replay(self) -> None:
        if self.journal is None or not self.journal.exists():
            return
        count = 0
        # Read as every data file is (a FIFO is refused, never waited on); a line of bytes
        # that are not text is no event, as a line cut short is not.
        data = read_bytes(self.journal, "a room journal")
        for number, line in enumerate(data.split(b"\n"), start=1):
            if not line.strip():
                continue
            try:
                event = RoomEvent.model_validate_json(line)
            except ValueError:
                continue  # a line cut short when the robot was killed: it was never answered
            problem = self._apply(event)
            if problem is not None:  # as it was ignored when it came
                self._write(f"skipped room event on line {number} of {self.journal}: {problem}")
                continue
            count += 1
        if count:
            self._write(f"replayed {count} room events from {self.journal}")
            self._publish_truth()

    def _stream(self, which: str, period: float) -> None:
        due = time.monotonic()
        while not self._closing.is_set():
            self._publish_frame(which)
            due = max(due + period, time.monotonic())
            self._closing.wait(max(0.0, due - time.monotonic()))

    def _publish_frame(self, which: str) -> None:
        with self.lock:
            if self.silent[which] or self.truth is None:
                return
            stamp = self.link.now()  # taken under the lock: the frame shows the room as of now
            frame = self.room.camera_frame() if which == "camera" else self.room.ir_frame()
        name = "camera" if which == "camera" else "ir_camera"
        if self.compressed:
            message = compressed_message(frame, frame_id=name, stamp=stamp)
        else:
            message = image_message(frame, frame_id=name, stamp=stamp)
        (self.camera_pub if which == "camera" else self.ir_pub).publish(message)

    # --- test controls ------------------------------------------------------------------

    def _on_control(self, message: Any) -> None:
        order = message.data.strip()
        with self.lock:
            if order in ("camera off", "camera on", "ir off", "ir on"):
                which, state = order.split()
                self.silent[which] = state == "off"
            elif order in ("stuck", "free"):
                self.stuck = order == "stuck"
            else:
                order = f"unknown control {order!r} ignored"
        self._write(f"control: {order}")


def _step(pose: Pose, goal: Pose, seconds: float) -> tuple[Pose, bool]:
    """``pose`` moved towards ``goal`` for ``seconds``: drive straight, then turn to face."""
    distance = pose.distance(goal)
    reach = SPEED * seconds
    if distance > 1e-3:
        if distance <= reach:
            return Pose(x=goal.x, y=goal.y, yaw=pose.yaw), False
        share = reach / distance
        heading = math.atan2(goal.y - pose.y, goal.x - pose.x)
        return Pose(
            x=pose.x + (goal.x - pose.x) * share, y=pose.y + (goal.y - pose.y) * share,
            yaw=heading,
        ), False  # fmt: skip
    turn = angle_between(pose.yaw, goal.yaw)
    if abs(turn) <= TURN * seconds:
        return Pose(x=goal.x, y=goal.y, yaw=goal.yaw), True
    return Pose(x=goal.x, y=goal.y, yaw=pose.yaw + math.copysign(TURN * seconds, turn)), False


def _append(journal: Path, line: str, *, fresh: bool) -> None:
    """Write one announcement to the journal before it is applied.

    Flushed to the operating system, which keeps it when the fake robot is killed; not synced
    to disk, which would hold every frame of the room up for tens of milliseconds.
    """
    with open(journal, "w" if fresh else "a", encoding="utf-8") as out:
        out.write(line + "\n")


# --- the command --------------------------------------------------------------------------


def run(args: argparse.Namespace) -> int:
    """Run the fake robot until interrupted (or until the process that started it ends)."""
    from facilitator.cli.common import activity, players
    from facilitator_hardware.ros2 import require_rclpy
    from facilitator_hardware.ros2.robotfile import load_robot_file

    require_rclpy()
    for name, value in (("--speedup", args.speedup), ("--fps", args.fps)):
        if not (0 < value <= 1000):
            raise FacilitatorError(f"{name} must be more than 0 and at most 1000, got {value}")
    if not (0 <= args.distractors <= 50):
        raise FacilitatorError(f"--distractors must be 0 to 50, got {args.distractors}")
    chosen = activity(args.activity)
    count = players(args.players, chosen)
    if args.journal is not None:
        from facilitator.jsonio import check_output

        # The journal is replayed and added to, so it may exist; a link or device may not.
        check_output(args.journal, overwrite=True)
    robot = RobotFile() if args.robot_file is None else load_robot_file(args.robot_file)
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    link = RosLink("fake_robot")
    fake: FakeRobot | None = None
    try:
        fake = FakeRobot(
            link, chosen, players=count, robot=robot, speedup=args.speedup, fps=args.fps,
            journal=args.journal, distractors=args.distractors, compressed=args.compressed,
        )  # fmt: skip
        print(
            f"fake robot ready: {chosen.name}, {count} players, domain "
            f"{os.environ.get('ROS_DOMAIN_ID', '0')}",
            flush=True,
        )
        try:
            while not done.wait(0.5):
                if args.parent is not None and not _alive(args.parent):
                    break
        except KeyboardInterrupt:
            pass
    finally:
        if fake is not None:
            fake.close()
        link.close()
    return 0


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
