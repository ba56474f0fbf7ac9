"""A robot that runs an activity from its own sensors, through its drivers.

Each command goes through the activity's :class:`~facilitator.memory.RobotMemory` (the speech
filled in, where to drive, the robot's own part of the next observation), then the drivers:
the chest display and a gesture while the voice speaks, then navigation to the goal's pose
from the room file. Afterwards the robot reads its IR camera and its camera, and the memory
folds the readings in, giving the activity's observation type exactly as the simulator does.

Staff keep control through the :class:`~facilitator.supervision.Supervisor`: a stop halts the
base and the voice at once; a pause holds the next behavior and halts a drive; a camera that
sends nothing pauses the robot until its frames come back. The robot never drives to a seat
that is not in its room file.
"""

import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from facilitator.activity import Activity
from facilitator.errors import FacilitatorError
from facilitator.interaction import Performed
from facilitator.memory import NavigationGoal, Performance, RobotMemory
from facilitator.models import OCCLUDED, Behavior, Command, Event, Observation
from facilitator.perception import (
    AssistanceRequest,
    Frame,
    Perception,
    RequestReading,
    perception_of,
)
from facilitator.supervision import Supervisor
from facilitator_hardware.cameras import Camera
from facilitator_hardware.display import Display
from facilitator_hardware.gestures import Gestures
from facilitator_hardware.navigation import Navigator, drive
from facilitator_hardware.room import RoomFile
from facilitator_hardware.voice import Voice


class Room(Protocol):
    """The simulated room a robot is tested in: it sees what the robot does, and knows truth."""

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> None:
        """Seat the players for a new game."""
        ...

    def witness(self, command: Command) -> None:
        """The players react to what the robot just did."""
        ...

    def truth(self) -> Observation:
        """What perfect sensors would show now (for scoring only)."""
        ...


class HelpButtons(Protocol):
    """Help buttons at the seats, for a robot that has them besides its IR camera."""

    def pressed(self) -> frozenset[int]:
        """The seats whose button was pressed and not yet attended to."""
        ...

    def attended(self, seat: int) -> None:
        """The robot has come to ``seat``."""
        ...


@dataclass
class Drivers:
    """The robot's devices, each behind its small interface."""

    voice: Voice
    display: Display
    gestures: Gestures
    navigator: Navigator
    camera: Camera
    ir_camera: Camera
    help_buttons: HelpButtons | None = None


@dataclass(frozen=True)
class Timing:
    """How long the robot waits on its devices, in seconds."""

    #: A camera that sends no frame for this long has gone silent: the robot pauses.
    sensor: float = 2.0
    #: A drive that has not arrived after this long has failed: the robot pauses.
    navigation: float = 60.0
    #: How long a silent sensor may keep an unattended robot paused before it stops.
    silence: float = 30.0
    #: Camera frames the robot may take, beside a player, to read their state: it takes the
    #: state two frames agree on, and counts the material out of view if none do.
    looks: int = 4
    #: IR frames per step; a seat asks for help when any of them shows its signal.
    ir_frames: int = 2


@dataclass
class Measures:
    """What the robot measured of itself: from a frame's arrival to the command it led to."""

    frame_to_command: list[float] = field(default_factory=list)
    #: Per step, the work of reading the step's frames, folding them in and deciding, in
    #: seconds: from the first frame's arrival to the command, less the waits for frames.
    step_work: list[float] = field(default_factory=list)
    #: Camera frames taken beyond the first, to confirm or find a player's state.
    looks_again: int = 0


def require_seats(room: RoomFile, players: int, source: str) -> None:
    """One clear error unless ``room`` has a pose for the seat of each of ``players``."""
    missing = sorted(set(range(players)) - set(room.seat_numbers))
    if missing:
        seats = ", ".join(str(s + 1) for s in missing)
        raise FacilitatorError(
            f"{source} has no pose for seat {seats} of {players} players; "
            "calibrate it with 'facilitator room'"
        )


class SensedRobot:
    """The robot stack: an activity's memory and perception over a set of drivers."""

    def __init__(
        self,
        name: str,
        activity: Activity,
        drivers: Drivers,
        room: RoomFile,
        supervisor: Supervisor,
        *,
        players: int,
        timing: Timing = Timing(),
        world: Room | None = None,
        room_source: str = "the room file",
        seats: Path | None = None,
    ) -> None:
        memory = activity.robot_memory()
        if memory is None:
            raise FacilitatorError(
                f"activity {activity.name!r} cannot run on a robot: its plugin supplies no "
                "robot memory (Activity.robot_memory)"
            )
        require_seats(room, players, room_source)
        self.name = name
        self.activity = activity
        self.memory: RobotMemory = memory
        self.perception: Perception = perception_of(activity)
        self.drivers = drivers
        self.room = room
        self.room_source = room_source
        self.supervisor = supervisor
        self.timing = timing
        self.world = world
        self.measures = Measures()
        self.reader = self.perception.state_reader(seed=0)
        self.detector = self.perception.request_detector(seats=seats, players=players)
        self._observation: Observation | None = None
        self._frame_at: float | None = None
        self._first_frame_at: float | None = None
        self._waiting = 0.0
        supervisor.on_stop(self._halt)

    # --- the episode runner's side ----------------------------------------------------------

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> Observation:
        """Open a game: the session's materials, the players seated, the room sensed."""
        self.reader = self.perception.state_reader(seed=seed)
        if self.world is not None:
            self.world.reset(seed=seed, players=players, names=names, coverage=coverage)
        first = self.memory.start(seed=seed, players=players, names=names, coverage=coverage)
        self._observation = self._sense(first)
        return self._observation

    def perform(self, command: Command, behavior: Behavior) -> Performed:
        """Carry out ``command``, wait for it to finish, and sense the room afterwards."""
        now = time.perf_counter()
        if self._frame_at is not None and self._first_frame_at is not None:
            self.measures.frame_to_command.append(now - self._frame_at)
            self.measures.step_work.append(now - self._first_frame_at - self._waiting)
        self._first_frame_at, self._waiting = None, 0.0
        assert self._observation is not None, "reset the robot before the first command"
        self.supervisor.check()
        plan = self.memory.perform(self._observation, command)
        events = [Event(kind="speech", text=plan.speech)]
        self._act(behavior, plan, command.behavior)
        if plan.goal is not None:
            events.append(self._navigate(plan.goal))
        if self.world is not None:
            self.world.witness(command)
        self._observation = self._sense(plan.observation)
        return Performed(self._observation, tuple(events))

    def truth(self) -> Observation | None:
        """The simulated room's ground truth, for scoring; None on a real robot."""
        return None if self.world is None else self.world.truth()

    def close(self) -> None:
        """Halt and release the devices."""
        self._halt()
        self.drivers.camera.close()
        self.drivers.ir_camera.close()

    # --- acting -----------------------------------------------------------------------------

    def _act(self, behavior: Behavior, plan: Performance, name: str) -> None:
        """Display and gesture while the voice speaks; all three end before the next step."""
        drivers = self.drivers
        drivers.display.show(_filled(behavior.display.text, plan.fields), behavior.display.image)
        moving = threading.Thread(
            target=drivers.gestures.play,
            args=(behavior.gesture,),
            kwargs={"stop_event": self.supervisor.stop_event},
            name="gesture",
            daemon=True,
        )
        moving.start()
        drivers.voice.say(plan.speech, name=name)
        moving.join()
        self.supervisor.check()

    def _navigate(self, goal: NavigationGoal) -> Event:
        pose = self.room.goal_pose(goal, source=self.room_source)
        where = self.room.where(pose)
        while True:
            result = drive(
                self.drivers.navigator,
                pose,
                timeout=self.timing.navigation,
                stop_event=self.supervisor.stop_event,
                pause_event=self.supervisor.pause_event,
            )
            if result == "arrived":
                if goal.seat is not None and self.drivers.help_buttons is not None:
                    self.drivers.help_buttons.attended(goal.seat)
                return Event(kind="robot", text=f"arrived at {where}")
            self.supervisor.check()
            if result == "lost":
                self.supervisor.pause(
                    f"the robot's base stopped answering on its way to {where}; waiting for it"
                )
                self.supervisor.hold(until=self._base_answers, limit=self.timing.silence)
                self.supervisor.announce("the robot's base answers again")
                continue
            if result == "timeout":
                reason = f"the robot did not reach {where} within {self.timing.navigation:g} s"
            else:
                reason = f"the robot could not drive to {where} ({result})"
            self.supervisor.pause(f"{reason}; move it there or clear the way, then resume")
            self.supervisor.hold()

    def _base_answers(self) -> bool:
        return self.drivers.navigator.status() != "lost"

    def _halt(self) -> None:
        self.drivers.navigator.stop()
        self.drivers.voice.stop()

    # --- sensing ----------------------------------------------------------------------------

    def _sense(self, observation: Observation) -> Observation:
        requests = self._requests()
        sensed = self._look(observation, requests)
        beside = sensed.beside
        if beside is None or not beside.assistance_request:
            return sensed
        # One frame can mislead: a card at a bad angle unread, or one half under a hand read
        # wrongly. Helping a player, the robot takes the state two frames agree on, as a person
        # would look twice, and counts the card out of view if no two of its looks agree.
        seen = [beside.activity_state]
        for _ in range(self.timing.looks - 1):
            self.measures.looks_again += 1
            sensed = self._look(observation, requests)
            assert sensed.beside is not None
            state = sensed.beside.activity_state
            if state != OCCLUDED and state in seen:
                return sensed
            seen.append(state)
        return self._look_away(sensed)

    def _look_away(self, sensed: Observation) -> Observation:
        """``sensed`` with the state of the player beside the robot unread (no two looks agree)."""
        beside = sensed.beside
        assert beside is not None
        users = tuple(
            u.model_copy(update={"activity_state": OCCLUDED}) if u.id == beside.id else u
            for u in sensed.users
        )
        return sensed.model_copy(update={"users": users})

    def _requests(self) -> RequestReading:
        """The seats asking for help in any of the step's IR frames (a frame can miss one)."""
        seats: dict[int, AssistanceRequest] = {}
        for _ in range(self.timing.ir_frames):
            frame = self._frame(self.drivers.ir_camera, "IR camera")
            for request in self.detector.detect(frame).requests:
                seats.setdefault(request.seat, request)
        if self.drivers.help_buttons is not None:
            # A button has no place in the IR frame: its request is at the frame's origin.
            for seat in self.drivers.help_buttons.pressed():
                seats.setdefault(seat, AssistanceRequest(seat=seat, x=0.0, y=0.0))
        return RequestReading(requests=tuple(seats[s] for s in sorted(seats)))

    def _look(self, observation: Observation, requests: RequestReading) -> Observation:
        frame = self._frame(self.drivers.camera, "camera")
        # The reader judges what it sees against what the robot knows (the calls it made, say).
        states = self.reader.read(frame, observation)
        return self.memory.sense(observation, self.perception, states=states, requests=requests)

    def _frame(self, camera: Camera, what: str) -> Frame:
        asked = time.perf_counter()
        frame = self._read(camera, what)
        self._frame_at = time.perf_counter()
        if self._first_frame_at is None:
            self._first_frame_at = self._frame_at
        else:  # the wait for a later frame is the camera's time, not the robot's work
            self._waiting += self._frame_at - asked
        return frame

    def _read(self, camera: Camera, what: str) -> Frame:
        frame = camera.read(self.timing.sensor)
        if frame is None:
            got: list[Frame] = []

            def back() -> bool:
                again = camera.read(0.2)
                if again is not None:
                    got.append(again)
                return again is not None

            self.supervisor.pause(
                f"the {what} ({camera.describe()}) sent no frame for {self.timing.sensor:g} s"
            )
            self.supervisor.hold(until=back, limit=self.timing.silence)
            if not got:  # staff resumed while the sensor is still silent: wait for it again
                return self._read(camera, what)
            self.supervisor.announce(f"the {what} is back")
            frame = got[0]
        return frame


def _filled(template: str, fields: dict[str, str]) -> str:
    """A caption template filled in; one that names a field the activity did not supply is
    shown as written rather than failing the behavior."""
    try:
        return template.format(**fields)
    except (KeyError, IndexError, ValueError):
        return template
