"""The robot's side of the fake robot's simulated room: games and commands announced over ROS.

:class:`RosRoom` is the :class:`~facilitator_hardware.robot.Room` a
:class:`~facilitator_hardware.robot.SensedRobot` is tested in, when the room runs in another
process. Each announcement is sent until the room answers it with its truth; a room that does
not answer (the fake robot restarting) pauses the session until it does.
"""

import threading
import time
import uuid
from collections.abc import Sequence
from typing import Any, Final

from facilitator.models import Command, Observation
from facilitator.supervision import Supervisor
from facilitator_hardware.ros2 import qos
from facilitator_hardware.ros2.link import RosLink
from facilitator_hardware.ros2.protocol import ROOM, TRUTH, GameSetup, RoomEvent, RoomTruth

#: Seconds between two sendings of an announcement the room has not answered.
RESEND: Final = 0.5


class RosRoom:
    """The simulated room of a fake robot, reached over ROS 2 topics."""

    def __init__(
        self,
        link: RosLink,
        supervisor: Supervisor,
        *,
        observation_type: type[Observation] = Observation,
        answer_timeout: float = 5.0,
        silence: float = 30.0,
    ) -> None:
        from std_msgs.msg import String

        self.supervisor = supervisor
        self.observation_type = observation_type
        self.answer_timeout = answer_timeout
        self.silence = silence
        self.session = uuid.uuid4().hex
        self._seq = 0
        self._string = String
        self._answered = threading.Condition()
        self._truth: RoomTruth | None = None
        self._sent: Any = None
        self._sent_at = 0.0
        self._publisher = link.node.create_publisher(String, ROOM, qos.commands(100))
        link.node.create_subscription(String, TRUTH, self._on_truth, qos.latched())

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> None:
        """Open game ``seed`` in the room."""
        setup = GameSetup(
            seed=seed, players=players, names=None if names is None else tuple(names),
            coverage=coverage,
        )  # fmt: skip
        self._announce("game", game=setup)

    def witness(self, command: Command) -> None:
        """Tell the room what the robot did; return once the players have reacted."""
        self._announce("command", command=command)

    def truth(self) -> Observation:
        """The room's truth after the last announcement."""
        assert self._truth is not None, "open a game first"
        # The room sends the activity's own observation; read it back as that type.
        return self.observation_type.model_validate(self._truth.observation)

    def _announce(self, kind: str, **content: Any) -> None:
        self._seq += 1
        event = RoomEvent(session=self.session, seq=self._seq, kind=kind, **content)  # type: ignore[arg-type]
        message = self._string(data=event.model_dump_json())
        paused = False
        while not self._wait(message, self.answer_timeout):
            # Staff may resume while the room is still silent: then it is waited for again.
            paused = True
            self.supervisor.pause(
                f"the simulated room sent no answer for {self.answer_timeout:g} s (has the "
                "fake robot stopped?); waiting for it"
            )
            self.supervisor.hold(until=lambda: self._wait(message, 0.0), limit=self.silence)
        if paused:
            self.supervisor.announce("the simulated room answers again")

    def _wait(self, message: Any, seconds: float) -> bool:
        """Send ``message`` (again each half second) and wait up to ``seconds`` for its answer."""
        deadline = time.monotonic() + seconds
        while True:
            now = time.monotonic()
            if self._sent is not message or now - self._sent_at >= RESEND:
                self._publisher.publish(message)
                self._sent, self._sent_at = message, now
            due = min(deadline, self._sent_at + RESEND)
            with self._answered:
                if self._answered.wait_for(self._answered_now, timeout=max(0.0, due - now)):
                    return True
            if time.monotonic() >= deadline:
                return False

    def _answered_now(self) -> bool:
        truth = self._truth
        return truth is not None and truth.session == self.session and truth.seq >= self._seq

    def _on_truth(self, message: Any) -> None:
        try:
            truth = RoomTruth.model_validate_json(message.data)
        except ValueError:
            return  # not the room's: ignored
        with self._answered:
            self._truth = truth
            self._answered.notify_all()
