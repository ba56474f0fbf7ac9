"""The robot's devices over ROS 2, each behind the interface its local driver has.

- :class:`RosNavigator` sends a ``PoseStamped`` to Nav2's ``/goal_pose`` and judges arrival
  from Nav2's goal status or from the robot's pose. A goal the server never acknowledges (sent
  before discovery matched, or to a navigation stack that restarted) is sent again; stop
  cancels every goal through Nav2's cancel service.
- :class:`RosCamera` keeps the newest image of a camera topic; a read returns the first frame
  taken after it was asked for (by the image's stamp), so what the robot sees follows what it
  did.
- :class:`TopicVoice`, :class:`TopicGestures` and :class:`TopicDisplay` publish what to say,
  which gesture to play and the caption, for a robot that does these itself.
- :class:`HelpButtons` latches the seats whose help button was pressed until the robot has
  attended to them.
"""

import threading
import time
from collections.abc import Callable
from typing import Any, Final, Literal

from facilitator.models import Gesture
from facilitator.perception import Frame
from facilitator_hardware.cameras import as_frame
from facilitator_hardware.navigation import NavigationStatus, Pose
from facilitator_hardware.ros2 import qos
from facilitator_hardware.ros2.link import RosLink, stamp_seconds
from facilitator_hardware.ros2.messages import GOAL_STATUS, frame_of, pose_of, pose_stamped
from facilitator_hardware.ros2.robotfile import RobotFile

#: Seconds a goal may go unacknowledged by the navigation server before it is sent again.
RESEND: Final = 1.0


class RosNavigator:
    """A :class:`~facilitator_hardware.navigation.Navigator` for a robot running Nav2."""

    def __init__(self, link: RosLink, robot: RobotFile, *, frame: str) -> None:
        from action_msgs.msg import GoalStatusArray
        from action_msgs.srv import CancelGoal
        from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped

        self.link = link
        self.frame = frame
        self.by_pose = robot.arrival == "pose"
        self.tolerance = robot.arrival_tolerance
        self.lost_after = robot.lost_after
        self._heard = 0.0
        topics = robot.topics
        self.describe = f"{topics.goal} on {frame}"
        self._lock = threading.Lock()
        self._goal: Pose | None = None
        self._state: NavigationStatus = "idle"
        self._known: set[bytes] = set()
        self._ours: bytes | None = None
        self._sent_at = 0.0
        self._sent_matched = False
        self._statuses: dict[bytes, int] = {}
        self._pose: Pose | None = None
        #: The frame of the robot's latest pose: the map its localisation runs on.
        self.pose_frame = ""
        self._stop_asked: float | None = None
        #: Seconds from each stop to the server's report that the goal was cancelled.
        self.cancel_latencies: list[float] = []
        node = link.node
        self._publisher = node.create_publisher(PoseStamped, topics.goal, qos.commands())
        self._cancel: Any = node.create_client(CancelGoal, topics.cancel)
        self._cancel_request = CancelGoal.Request
        node.create_subscription(GoalStatusArray, topics.status, self._on_status, qos.latched())
        node.create_subscription(
            PoseWithCovarianceStamped, topics.pose, self._on_pose, qos.latched()
        )

    # --- the Navigator interface --------------------------------------------------------

    def go(self, pose: Pose) -> None:
        """Send ``pose`` as the goal and return at once."""
        with self._lock:
            self._goal = pose
            self._state = "moving"
            self._stop_asked = None
            self._known = set(self._statuses)  # goals before this one are not ours
            self._ours = None
            self._heard = time.monotonic()
            self._send()

    def status(self) -> NavigationStatus:
        """The goal's state; an unacknowledged or lost goal is sent again."""
        with self._lock:
            if self._state != "moving" or self._goal is None:
                return self._state
            if time.monotonic() - self._heard > self.lost_after:
                return "lost"
            if self.by_pose:
                if self._pose is not None and self._pose.distance(self._goal) <= self.tolerance:
                    self._state = "arrived"
                elif self._publisher.get_subscription_count() and not self._sent_matched:
                    self._send()
                return self._state
            if self._ours is None:
                if time.monotonic() - self._sent_at > RESEND:
                    self._send()
                return self._state
            code = self._statuses.get(self._ours)
            if code is None:  # the server forgot the goal: it restarted
                self._known = set(self._statuses)
                self._ours = None
                self._send()
                return self._state
            self._state = GOAL_STATUS.get(code, "moving")
            return self._state

    def pose(self) -> Pose:
        """The robot's latest pose on the map (the origin before the first arrives)."""
        with self._lock:
            return self._pose if self._pose is not None else Pose(x=0.0, y=0.0)

    def stop(self) -> None:
        """Cancel the goal (every goal, if the server has not acknowledged it yet); the robot
        halts."""
        request = self._cancel_request()
        with self._lock:
            if self._state == "moving":
                self._state = "stopped"
                self._stop_asked = time.perf_counter()
            if self._ours is not None:
                request.goal_info.goal_id.uuid = list(self._ours)
        # Without a goal id (ours not yet acknowledged), a zero stamp cancels every goal.
        self._cancel.call_async(request)

    # --- what else a ROS robot knows ----------------------------------------------------

    def known_pose(self) -> Pose | None:
        """The latest pose, or None if the robot has published none yet."""
        with self._lock:
            return self._pose

    def wait_pose(self, timeout: float) -> Pose | None:
        """The latest pose, waiting up to ``timeout`` for the first (None if none comes).

        Localisation publishes a pose when it updates, not while the robot stands still, so
        the latest one is where the robot stands now.
        """
        deadline = time.monotonic() + timeout
        while True:
            pose = self.known_pose()
            if pose is not None or time.monotonic() >= deadline:
                return pose
            time.sleep(0.02)

    def _send(self) -> None:
        assert self._goal is not None
        self._sent_at = time.monotonic()
        self._sent_matched = self._publisher.get_subscription_count() > 0
        self._publisher.publish(pose_stamped(self._goal, frame=self.frame, stamp=self.link.now()))

    def _on_status(self, message: Any) -> None:
        with self._lock:
            self._heard = time.monotonic()
            statuses = {bytes(s.goal_info.goal_id.uuid): int(s.status) for s in message.status_list}
            if self._state == "moving":
                # Ours is the newest goal sent since go(): a goal sent again because its answer
                # was late replaces the first, which the server then reports cancelled.
                new = [
                    (stamp_seconds(s.goal_info.stamp), bytes(s.goal_info.goal_id.uuid))
                    for s in message.status_list
                    if bytes(s.goal_info.goal_id.uuid) not in self._known
                ]
                if new:
                    self._ours = max(new)[1]
            asked = self._stop_asked
            if asked is not None and self._ours is not None and statuses.get(self._ours) == 5:
                self.cancel_latencies.append(time.perf_counter() - asked)  # CANCELED
                self._stop_asked = None
            self._statuses = statuses

    def _on_pose(self, message: Any) -> None:
        pose = pose_of(message)
        with self._lock:
            self._pose = pose
            self._heard = time.monotonic()
            self.pose_frame = message.header.frame_id


class Freshness:
    """The moment from which camera frames count: the robot's last action ended then.

    The robot marks it when it starts to sense the room after acting; each camera then takes
    only frames taken since (by their stamps), so no frame shows the room before the action,
    while frames that came in during the step's other reads need no waiting for.
    """

    def __init__(self) -> None:
        self.since = 0.0

    def mark(self) -> None:
        """Frames count from now."""
        self.since = time.time()


class RosCamera:
    """A :class:`~facilitator_hardware.cameras.Camera` on an image topic."""

    def __init__(
        self,
        link: RosLink,
        topic: str,
        *,
        compressed: bool,
        ir: bool,
        freshness: Freshness | None = None,
        reliability: Literal["reliable", "best_effort"] = "reliable",
    ) -> None:
        from sensor_msgs.msg import CompressedImage, Image

        self.topic = topic
        self.ir = ir
        self.freshness = freshness
        self._changed = threading.Condition()
        self._message: Any = None
        self._arrived = 0.0
        self._arrived_wall = 0.0
        self._taken: Any = None
        self._closed = False
        #: perf_counter() at which the message of the last frame read arrived.
        self.arrived_at = 0.0
        kind = CompressedImage if compressed else Image
        link.node.create_subscription(kind, topic, self._on_image, qos.images(reliability))

    def read(self, timeout: float) -> Frame | None:
        """A frame not read before and taken since the robot last acted (or since this call,
        without a :class:`Freshness`); None if none comes within ``timeout``."""
        since = time.time() if self.freshness is None else self.freshness.since
        deadline = time.monotonic() + max(0.0, timeout)
        with self._changed:
            while True:
                if self._closed:
                    return None
                message = self._message
                if message is not None and message is not self._taken:
                    # A camera that does not stamp its frames: the arrival time stands in.
                    taken = stamp_seconds(message.header.stamp) or self._arrived_wall
                    if taken >= since:
                        self._taken = message
                        self.arrived_at = self._arrived
                        break
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._changed.wait(left)
        what = f"{'IR ' if self.ir else ''}camera {self.topic}"
        return as_frame(frame_of(message, what=what), ir=self.ir, what=what)

    def close(self) -> None:
        """Stop waiting for frames."""
        with self._changed:
            self._closed = True
            self._changed.notify_all()

    def describe(self) -> str:
        """The topic the camera is read from."""
        return f"topic {self.topic}"

    def _on_image(self, message: Any) -> None:
        with self._changed:
            self._message = message
            self._arrived = time.perf_counter()
            self._arrived_wall = time.time()
            self._changed.notify_all()


class _Topic:
    """A ``std_msgs/String`` publisher."""

    def __init__(self, link: RosLink, topic: str) -> None:
        from std_msgs.msg import String

        self.topic = topic
        self._make = String
        self._publisher = link.node.create_publisher(String, topic, qos.commands())

    def publish(self, text: str) -> None:
        self._publisher.publish(self._make(data=text))


class TopicVoice:
    """A :class:`~facilitator_hardware.voice.Voice` for a robot that speaks what it is sent.

    ``say`` publishes the line, then waits about as long as the robot takes to say it
    (``words_per_minute``, sped up ``speedup`` times in a simulated room), so the next line
    does not cut it off; ``stop`` ends the wait at once.
    """

    def __init__(
        self,
        link: RosLink,
        topic: str,
        *,
        words_per_minute: float,
        speedup: float = 1.0,
        on_publish: Callable[[], None] | None = None,
    ) -> None:
        self._topic = _Topic(link, topic)
        self.seconds_per_word = 60.0 / words_per_minute / speedup
        self.on_publish = on_publish
        self._stopped = threading.Event()

    def say(self, text: str, *, name: str = "") -> None:
        """Publish ``text`` and wait while the robot says it."""
        self._stopped.clear()
        self._topic.publish(text)
        if self.on_publish is not None:
            self.on_publish()
        self._stopped.wait(len(text.split()) * self.seconds_per_word)

    def stop(self) -> None:
        """Stop waiting for the line to end."""
        self._stopped.set()


class TopicGestures:
    """Gestures by name on a topic: the robot plays them itself."""

    def __init__(self, link: RosLink, topic: str) -> None:
        self._topic = _Topic(link, topic)

    def play(self, gesture: Gesture, stop_event: threading.Event | None = None) -> bool:
        """Publish the gesture's name; True unless stopped first."""
        if stop_event is not None and stop_event.is_set():
            return False
        self._topic.publish(gesture.name)
        return True


class TopicDisplay:
    """The chest display's caption on a topic."""

    def __init__(self, link: RosLink, topic: str) -> None:
        self._topic = _Topic(link, topic)

    def show(self, text: str, image: str | None = None) -> None:
        """Publish the caption (the robot's display shows its own images)."""
        self._topic.publish(text)

    def clear(self) -> None:
        """Publish an empty caption."""
        self._topic.publish("")


class HelpButtons:
    """Seats whose help button was pressed (``std_msgs/Int32``, the seat), until attended to."""

    def __init__(self, link: RosLink, topic: str) -> None:
        from std_msgs.msg import Int32

        self._lock = threading.Lock()
        self._pressed: set[int] = set()
        link.node.create_subscription(Int32, topic, self._on_press, qos.commands())

    def pressed(self) -> frozenset[int]:
        """The seats waiting for help."""
        with self._lock:
            return frozenset(self._pressed)

    def attended(self, seat: int) -> None:
        """The robot has come to ``seat``: its button is no longer pressed."""
        with self._lock:
            self._pressed.discard(seat)

    def _on_press(self, message: Any) -> None:
        if message.data >= 0:
            with self._lock:
                self._pressed.add(int(message.data))
