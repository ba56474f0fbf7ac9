"""Navigation: driving the robot to a pose, behind one small :class:`Navigator` interface.

A navigator takes a goal and drives there on its own; the caller polls its status. Every
navigator here shares that interface, so the robot backend does not care which one it has:

- :class:`SimulatedBase` stands in for a wheel motor driver, which does not exist on a
  computer without a driven base. It integrates motion in a thread at a fixed control tick and
  stops within one tick, so the code above it (pausing, stopping, time-outs) runs as it would
  on a robot. A real base (Nav2 over ROS 2, a serial motor controller) replaces it behind the
  same interface.
- :class:`ConfirmedNavigator` is for a robot with no driven base at all, where the computer is
  the robot: it asks staff to move it and waits for them to confirm.
- :class:`ImmediateNavigator` arrives at once (``--no-drive``).

:func:`drive` is how a backend uses any of them: start the goal, wait for arrival, honour
staff's stop and pause, and give up after a time-out.
"""

import math
import threading
import time
from collections.abc import Callable
from typing import Final, Literal, Protocol, runtime_checkable

from pydantic import Field

from facilitator.models import FrozenModel

#: ``lost``: a goal is under way but the base has not been heard from for a while (its
#: navigation stack stopped or restarted); it may come back on its own.
NavigationStatus = Literal["idle", "moving", "arrived", "stopped", "failed", "lost"]
DriveResult = Literal["arrived", "stopped", "timeout", "failed", "lost"]

#: Seconds between two control steps of :class:`SimulatedBase` and two polls of :func:`drive`.
TICK: Final = 0.01


class Pose(FrozenModel):
    """A robot pose on the room's map: position in metres, heading ``yaw`` in radians.

    ``yaw`` 0 faces along +x (from the front of the room towards the players); it grows
    anticlockwise. Only finite values are accepted.
    """

    x: float = Field(allow_inf_nan=False)
    y: float = Field(allow_inf_nan=False)
    yaw: float = Field(default=0.0, allow_inf_nan=False)

    def distance(self, other: "Pose") -> float:
        """Straight-line distance to ``other`` in metres."""
        return math.hypot(other.x - self.x, other.y - self.y)

    def __str__(self) -> str:
        return f"x={self.x:.2f} m, y={self.y:.2f} m, facing {math.degrees(self.yaw):.0f}°"


def angle_between(start: float, end: float) -> float:
    """The signed shortest turn from heading ``start`` to ``end``, in (-π, π]."""
    turn = math.remainder(end - start, math.tau)
    return math.pi if turn == -math.pi else turn


@runtime_checkable
class Navigator(Protocol):
    """Drives the robot to a pose on the room's map."""

    def go(self, pose: Pose) -> None:
        """Start driving to ``pose`` and return at once; a new goal replaces the old one."""
        ...

    def status(self) -> NavigationStatus:
        """Where the current goal stands: ``idle`` before the first goal."""
        ...

    def pose(self) -> Pose:
        """Where the robot is now."""
        ...

    def stop(self) -> None:
        """Halt all motion at once; safe to call from any thread, at any time."""
        ...


def drive(
    navigator: Navigator,
    pose: Pose,
    *,
    timeout: float,
    stop_event: threading.Event,
    pause_event: threading.Event | None = None,
) -> DriveResult:
    """Drive ``navigator`` to ``pose`` and wait for the outcome, polling every 10 ms.

    ``stop_event`` set: the robot halts and ``stopped`` is returned. ``pause_event`` set: the
    robot halts and waits; when it is cleared the goal is sent again. ``timeout`` counts the
    seconds spent driving, not paused; when it runs out the robot halts and ``timeout`` is
    returned. A goal that the navigator aborts, or that staff decline, gives ``failed`` or
    ``stopped``; a base that falls silent gives ``lost`` (it is not halted: it cannot hear).
    """
    if not math.isfinite(timeout) or timeout < 0:
        raise ValueError(f"timeout must be a finite number of seconds >= 0, got {timeout}")
    navigator.go(pose)
    deadline = time.monotonic() + timeout
    while True:
        if stop_event.is_set():
            navigator.stop()
            return "stopped"
        if pause_event is not None and pause_event.is_set():
            paused = _wait_paused(navigator, stop_event, pause_event)
            if stop_event.is_set():
                continue
            deadline += paused
            navigator.go(pose)
        status = navigator.status()
        if status == "arrived" or status == "stopped" or status == "failed" or status == "lost":
            return status
        if time.monotonic() >= deadline:
            navigator.stop()
            return "timeout"
        stop_event.wait(TICK)


def _wait_paused(
    navigator: Navigator, stop_event: threading.Event, pause_event: threading.Event
) -> float:
    """Halt and wait while ``pause_event`` is set; returns the seconds spent paused."""
    navigator.stop()
    start = time.monotonic()
    while pause_event.is_set() and not stop_event.is_set():
        stop_event.wait(TICK)
    return time.monotonic() - start


class _Tracked:
    """What every navigator here keeps under one lock: where it is and how its goal stands."""

    def __init__(self, start: Pose | None) -> None:
        self._lock = threading.Lock()
        self._pose = start if start is not None else Pose(x=0.0, y=0.0)
        self._status: NavigationStatus = "idle"

    def status(self) -> NavigationStatus:
        """The current goal's status."""
        with self._lock:
            return self._status

    def pose(self) -> Pose:
        """Where the robot is now, as far as this navigator knows."""
        with self._lock:
            return self._pose


class SimulatedBase(_Tracked):
    """A driven base simulated in a thread: the stand-in for a wheel motor driver.

    Motors cannot exist on a computer without a base, so this class plays one behind the same
    :class:`Navigator` interface a real driver implements. On a goal it drives in a straight
    line at ``speed`` m/s, then turns on the spot at ``turn_speed`` rad/s to the goal's
    heading. A control step runs every :data:`TICK` seconds; :meth:`stop` halts it at once
    (the pose does not change after ``stop`` returns). ``time_scale`` runs simulated time that
    many times faster than the clock, so tests and benchmarks need not wait for real
    journeys. :meth:`stall` makes it keep "moving" without getting anywhere (a blocked wheel),
    and :meth:`fail` makes the current goal abort, as a planner aborts an unreachable goal.
    """

    def __init__(
        self,
        *,
        speed: float = 0.5,
        turn_speed: float = 1.0,
        time_scale: float = 1.0,
        start: Pose | None = None,
    ) -> None:
        for name, value in (
            ("speed", speed),
            ("turn_speed", turn_speed),
            ("time_scale", time_scale),
        ):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value}")
        self.speed = speed
        self.turn_speed = turn_speed
        self.time_scale = time_scale
        super().__init__(start)
        self._goal: Pose | None = None
        self._stalled = False
        self._thread: threading.Thread | None = None

    def go(self, pose: Pose) -> None:
        """Start driving to ``pose``; returns at once."""
        with self._lock:
            self._goal = pose
            self._status = "moving"
            if self._thread is None:
                self._thread = threading.Thread(
                    target=self._run, name="simulated-base", daemon=True
                )
                self._thread.start()

    def stop(self) -> None:
        """Halt at once: the pose stays where it is when this returns."""
        with self._lock:
            if self._status == "moving":
                self._status = "stopped"
            self._goal = None

    def stall(self, stalled: bool = True) -> None:
        """Make the base keep moving without getting anywhere (or move again)."""
        with self._lock:
            self._stalled = stalled

    def fail(self) -> None:
        """Abort the current goal, as a planner aborts one it cannot reach."""
        with self._lock:
            if self._status == "moving":
                self._status = "failed"
            self._goal = None

    def wait_idle(self, timeout: float) -> bool:
        """Wait until the control thread has ended; True if it did within ``timeout``."""
        with self._lock:
            thread = self._thread
        if thread is not None:
            thread.join(timeout)
            return not thread.is_alive()
        return True

    def _run(self) -> None:
        last = time.monotonic()
        while True:
            time.sleep(TICK)
            now = time.monotonic()
            elapsed, last = (now - last) * self.time_scale, now
            with self._lock:
                if self._status != "moving" or self._goal is None:
                    self._thread = None
                    return
                if not self._stalled:
                    self._pose = self._step(self._pose, self._goal, elapsed)
                    if self._pose == self._goal:
                        self._status = "arrived"

    def _step(self, pose: Pose, goal: Pose, seconds: float) -> Pose:
        """Where ``seconds`` of driving from ``pose`` towards ``goal`` lead."""
        left = pose.distance(goal)
        if left > 0:
            travel = self.speed * seconds
            if travel >= left:
                return Pose(x=goal.x, y=goal.y, yaw=pose.yaw)
            share = travel / left
            return Pose(
                x=pose.x + (goal.x - pose.x) * share,
                y=pose.y + (goal.y - pose.y) * share,
                yaw=pose.yaw,
            )
        turn = angle_between(pose.yaw, goal.yaw)
        step = self.turn_speed * seconds
        if abs(turn) <= step:
            return goal
        return Pose(x=goal.x, y=goal.y, yaw=pose.yaw + math.copysign(step, turn))


class ConfirmedNavigator(_Tracked):
    """For a robot with no driven base: staff move it, then confirm it is there.

    :meth:`go` announces "please move the robot to <where>" and asks staff in a thread;
    the goal is ``arrived`` when ``ask`` returns True and ``stopped`` when it returns False.
    ``where`` names a pose for staff (a room file's seat names, say). ``ask`` may block (a
    question on the terminal); if :meth:`stop` or a new goal comes first, its answer is
    ignored when it comes. If ``ask`` raises, the goal ``failed`` and :attr:`error` keeps
    what it raised.
    """

    def __init__(
        self,
        ask: Callable[[str], bool],
        announce: Callable[[str], None],
        *,
        where: Callable[[Pose], str] = str,
        start: Pose | None = None,
    ) -> None:
        self._ask = ask
        self._announce = announce
        self._where = where
        super().__init__(start)
        self._goal_number = 0
        self.error: Exception | None = None

    def go(self, pose: Pose) -> None:
        """Ask staff to move the robot to ``pose``; returns at once."""
        with self._lock:
            self._goal_number += 1
            number = self._goal_number
            self._status = "moving"
        threading.Thread(
            target=self._confirm, args=(number, pose), name="confirm-move", daemon=True
        ).start()

    def stop(self) -> None:
        """Give up the current goal; staff's answer to it no longer counts."""
        with self._lock:
            self._goal_number += 1
            if self._status == "moving":
                self._status = "stopped"

    def _confirm(self, number: int, pose: Pose) -> None:
        where = self._where(pose)
        self._announce(f"please move the robot to {where}")
        there: bool | None = None
        try:
            there = bool(self._ask(f"Is the robot at {where}?"))
        except Exception as exc:  # a thread cannot raise to the caller; drive() sees "failed"
            self.error = exc
        with self._lock:
            if number != self._goal_number:
                return
            if there is None:
                self._status = "failed"
            elif there:
                self._pose = pose
                self._status = "arrived"
            else:
                self._status = "stopped"


class ImmediateNavigator(_Tracked):
    """A navigator that is wherever it is sent at once: the robot does not drive."""

    def __init__(self, *, start: Pose | None = None) -> None:
        super().__init__(start)

    def go(self, pose: Pose) -> None:
        """Arrive at ``pose`` at once."""
        with self._lock:
            self._pose = pose
            self._status = "arrived"

    def stop(self) -> None:
        """Nothing moves, so nothing to halt."""
