"""Gestures: a behavior's keyframes sent in time to the robot's joints.

A :class:`~facilitator.models.Gesture` lists joint positions θ (radians) with the time each is
reached. :class:`GesturePlayer` turns it into timed moves for any :class:`JointDriver`: the
move toward a keyframe starts when the one before it is due and lasts until its own time, so
every keyframe is reached at its ``t``. A stop request ends the gesture at once and freezes the
joints where they are.

:class:`SimulatedJoints` is the driver for a machine without an arm: joints move linearly
from where they are to where they are sent, checked against the limits a real arm has.
"""

import math
import threading
import time
from collections.abc import Callable, Mapping
from typing import NamedTuple, Protocol, runtime_checkable

from facilitator.errors import FacilitatorError
from facilitator.models import Gesture

#: How far (radians) a joint may turn either way from its rest position.
JOINT_LIMIT = math.pi
#: How often a playing gesture checks for a stop request, in seconds.
TICK_S = 0.02


def check_joints(joints: Mapping[str, float], *, where: str = "") -> dict[str, float]:
    """``joints`` as plain floats, or one error naming the first joint out of its limits.

    ``where`` says where the joints come from ("gesture 'wave' keyframe 2"), for the error.
    """
    prefix = f"{where}: " if where else ""
    checked: dict[str, float] = {}
    for name, value in joints.items():
        if not isinstance(name, str) or not name.strip():
            raise FacilitatorError(f"{prefix}joint name {name!r}: give the joint's name")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise FacilitatorError(f"{prefix}joint {name!r}: {value!r} is not a number of radians")
        if not math.isfinite(value) or abs(value) > JOINT_LIMIT:
            raise FacilitatorError(
                f"{prefix}joint {name!r}: {value} rad is outside the limits "
                f"±{JOINT_LIMIT:.4f} rad (±180°)"
            )
        checked[name] = float(value)
    return checked


def check_seconds(seconds: float) -> float:
    """``seconds`` if it is a duration a move can take, else one clear error."""
    if isinstance(seconds, bool) or not isinstance(seconds, int | float):
        raise FacilitatorError(f"move duration {seconds!r}: give a number of seconds")
    if not math.isfinite(seconds) or seconds < 0:
        raise FacilitatorError(f"move duration {seconds} s: give zero or more seconds")
    return float(seconds)


def check_gesture(gesture: Gesture) -> None:
    """Every keyframe of ``gesture`` within the joint limits, or one error naming the first."""
    for number, frame in enumerate(gesture.keyframes, start=1):
        where = f"gesture {gesture.name!r} keyframe {number} (t={frame.t:g} s)"
        check_joints(frame.joints, where=where)


@runtime_checkable
class JointDriver(Protocol):
    """The robot's joints (head, shoulders, elbows), positions in radians."""

    def move_to(self, joints: dict[str, float], seconds: float) -> None:
        """Start moving the named joints to these positions, arriving ``seconds`` from now
        (0: as fast as the driver safely can); returns at once, while they move. Joints not
        named keep what they were doing."""
        ...

    def stop(self) -> None:
        """Freeze every joint where it is now (safe to call from any thread)."""
        ...

    def positions(self) -> dict[str, float]:
        """Where each joint is now."""
        ...


class Gestures(Protocol):
    """Plays a behavior's gesture: keyframes to joints here, or a name to a robot that knows it."""

    def play(self, gesture: Gesture, stop_event: threading.Event | None = None) -> bool:
        """Play ``gesture`` to its end; False if stopped first."""
        ...


class GesturePlayer:
    """Plays gestures on a :class:`JointDriver`, one keyframe after another in time.

    ``clock`` and ``sleep`` give the time and wait (``time.monotonic``, ``time.sleep``);
    tests may pass a simulated pair. A stop request is noticed within :data:`TICK_S`.
    """

    def __init__(
        self,
        driver: JointDriver,
        *,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], object] = time.sleep,
    ) -> None:
        self.driver = driver
        self._clock = clock
        self._sleep = sleep

    def play(self, gesture: Gesture, stop_event: threading.Event | None = None) -> bool:
        """Play ``gesture``; True once its last keyframe is reached, False if ``stop_event``
        was set first (the joints are then stopped where they are).

        Keyframe times count from the call. A first keyframe at ``t = 0`` is where the gesture
        starts: the driver goes there as fast as it safely can. Nothing moves if any keyframe
        is out of the joint limits.
        """
        check_gesture(gesture)
        start = self._clock()
        previous = 0.0
        done_by = start
        for frame in gesture.keyframes:
            if self._wait_until(start + previous, stop_event):
                return self._stopped()
            # Timed from now, not from when the move was due: a late start must not make
            # every later keyframe late too.
            arrive_in = max(0.0, start + frame.t - self._clock())
            self.driver.move_to(dict(frame.joints), arrive_in)
            # The driver counts from its own reading of the clock, a moment later than ours:
            # the move is surely over by this reading plus its time.
            done_by = max(done_by, self._clock() + arrive_in)
            previous = frame.t
        if self._wait_until(max(start + previous, done_by), stop_event):
            return self._stopped()
        return True

    def _stopped(self) -> bool:
        self.driver.stop()
        return False

    def _wait_until(self, due: float, stop_event: threading.Event | None) -> bool:
        """Wait until ``due`` on the clock; True if stopped first."""
        # Bounded even if the clock does not advance as the sleeps say it should.
        ticks = math.ceil(max(0.0, due - self._clock()) / TICK_S) + 10
        for _ in range(ticks):
            if stop_event is not None and stop_event.is_set():
                return True
            remaining = due - self._clock()
            if remaining <= 0:
                return False
            self._sleep(min(remaining, TICK_S))
        return stop_event is not None and stop_event.is_set()


class _Segment(NamedTuple):
    """One joint moving linearly from ``start`` to ``target`` between two clock readings."""

    start: float
    target: float
    begin: float
    end: float

    def at(self, now: float) -> float:
        if now >= self.end:
            return self.target
        if now <= self.begin:
            return self.start
        share = (now - self.begin) / (self.end - self.begin)
        return self.start + (self.target - self.start) * share


class SimulatedJoints:
    """Joints that move linearly in time to where they are sent, as a stand-in for an arm.

    Joints named in ``positions`` start there; any other joint starts at 0 (rest) when it is
    first moved. Positions and durations are checked as a real arm's driver would check them
    (:data:`JOINT_LIMIT`), each problem one clear error. Safe to use from several threads.
    """

    def __init__(
        self,
        positions: Mapping[str, float] | None = None,
        *,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        now = clock()
        start = check_joints(positions or {}, where="start position")
        self._segments = {name: _Segment(v, v, now, now) for name, v in start.items()}

    def move_to(self, joints: dict[str, float], seconds: float) -> None:
        """Start the named joints moving to ``joints``, arriving ``seconds`` from now."""
        targets = check_joints(joints)
        duration = check_seconds(seconds)
        with self._lock:
            now = self._clock()
            for name, target in targets.items():
                here = self._segments[name].at(now) if name in self._segments else 0.0
                self._segments[name] = _Segment(here, target, now, now + duration)

    def stop(self) -> None:
        """Freeze every joint where it is now."""
        with self._lock:
            now = self._clock()
            for name, segment in self._segments.items():
                here = segment.at(now)
                self._segments[name] = _Segment(here, here, now, now)

    def positions(self) -> dict[str, float]:
        """Where each joint is now."""
        with self._lock:
            now = self._clock()
            return {name: segment.at(now) for name, segment in self._segments.items()}

    def moving(self) -> bool:
        """Whether any joint is still on its way."""
        with self._lock:
            now = self._clock()
            return any(s.end > now and s.target != s.start for s in self._segments.values())
