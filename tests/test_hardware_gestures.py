"""Gestures: Bingo's keyframes played on simulated joints, stopped mid-way, bad values refused.

Most tests run on a simulated clock (each sleep moves it on), so the joints are read exactly
at every keyframe's time; two run on the real clock to check that playing and stopping work
as they will on a robot, from another thread.
"""

import math
import threading
import time

import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import Gesture, Keyframe
from facilitator_bingo.behaviors import REPERTOIRE
from facilitator_hardware.gestures import (
    JOINT_LIMIT,
    GesturePlayer,
    JointDriver,
    SimulatedJoints,
)

GESTURES = {b.gesture.name: b.gesture for b in REPERTOIRE.behaviors}


class Clock:
    """Simulated time: ``sleep`` moves it on at once."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


class Recorder:
    """A driver passing moves on to simulated joints, noting where the joints were before
    each move (when the keyframe before it was due)."""

    def __init__(self, joints: SimulatedJoints, clock: Clock) -> None:
        self.joints, self.clock = joints, clock
        self.moves: list[tuple[float, dict[str, float], float]] = []
        self.before: list[dict[str, float]] = []
        self.stops = 0

    def move_to(self, joints: dict[str, float], seconds: float) -> None:
        self.before.append(self.joints.positions())
        self.moves.append((self.clock(), dict(joints), seconds))
        self.joints.move_to(joints, seconds)

    def stop(self) -> None:
        self.stops += 1
        self.joints.stop()

    def positions(self) -> dict[str, float]:
        return self.joints.positions()


def simulated() -> tuple[Clock, Recorder, GesturePlayer]:
    clock = Clock()
    driver = Recorder(SimulatedJoints(clock=clock), clock)
    return clock, driver, GesturePlayer(driver, clock=clock, sleep=clock.sleep)


def assert_reached(positions: dict[str, float], joints: dict[str, float], where: str) -> None:
    for name, value in joints.items():
        assert positions[name] == pytest.approx(value, abs=1e-6), f"{where}: {name}"


@pytest.mark.parametrize("name", sorted(GESTURES))
def test_every_bingo_gesture_reaches_each_keyframe_at_its_time(name):
    gesture = GESTURES[name]
    clock, driver, player = simulated()
    start = clock()
    assert player.play(gesture) is True
    frames = gesture.keyframes
    assert len(driver.moves) == len(frames)
    for (sent_at, joints, seconds), frame in zip(driver.moves, frames, strict=True):
        assert joints == frame.joints
        assert sent_at + seconds - start == pytest.approx(frame.t)  # arrives at its t
    for k, frame in enumerate(frames[:-1]):  # reached when the next move is sent
        assert_reached(driver.before[k + 1], frame.joints, f"{name} keyframe {k + 1}")
    assert_reached(driver.positions(), frames[-1].joints, f"{name} last keyframe")
    assert clock() - start == pytest.approx(frames[-1].t)
    assert driver.stops == 0


def test_joints_move_linearly_between_keyframes():
    clock, driver, _ = simulated()
    wave = GESTURES["wave"]  # rest, arm up with elbow out, elbow in, rest: 0.6 s apart
    samples: list[tuple[float, dict[str, float]]] = []

    def sleep(seconds: float) -> None:
        clock.sleep(seconds)
        samples.append((clock(), driver.positions()))

    start = clock()
    GesturePlayer(driver, clock=clock, sleep=sleep).play(wave)
    halfway = [p for t, p in samples if t - start == pytest.approx(0.3, abs=1e-9)]
    assert halfway and halfway[0]["r_shoulder"] == pytest.approx(1.2)  # half of 2.4
    assert halfway[0]["r_elbow"] == pytest.approx(0.25)  # half of 0.5, from rest
    shoulder = [p["r_shoulder"] for t, p in samples if t - start <= 0.6 + 1e-9]
    assert shoulder == sorted(shoulder)  # rising all the way, never overshooting
    assert max(shoulder) == pytest.approx(2.4)


def test_the_real_clock_plays_a_whole_gesture():
    joints = SimulatedJoints()
    gesture = GESTURES["look"]
    started = time.monotonic()
    assert GesturePlayer(joints).play(gesture) is True
    assert time.monotonic() - started >= gesture.keyframes[-1].t - 0.01
    assert_reached(joints.positions(), gesture.keyframes[-1].joints, "look")
    assert not joints.moving()


def test_stop_mid_gesture_freezes_the_joints_within_200_ms():
    joints = SimulatedJoints()
    player = GesturePlayer(joints)
    stop = threading.Event()
    outcome: list[bool] = []
    playing = threading.Thread(target=lambda: outcome.append(player.play(GESTURES["cheer"], stop)))
    playing.start()
    time.sleep(0.3)  # half way to both arms up (2.8 rad at 0.6 s)
    stopped = time.monotonic()
    stop.set()
    playing.join(timeout=2)
    assert not playing.is_alive() and time.monotonic() - stopped < 0.2
    assert outcome == [False]
    frozen = joints.positions()
    assert 0.5 < frozen["r_shoulder"] < 2.8  # stopped between rest and the first pose
    time.sleep(0.15)
    assert joints.positions() == frozen and not joints.moving()


def test_a_stopped_gesture_does_not_start():
    _, driver, player = simulated()
    stop = threading.Event()
    stop.set()
    assert player.play(GESTURES["wave"], stop) is False
    assert driver.moves == [] and driver.stops == 1


def test_stop_freezes_simulated_joints_where_they_are():
    clock = Clock()
    joints = SimulatedJoints({"head_pan": 0.0}, clock=clock)
    joints.move_to({"head_pan": 1.0}, 2.0)
    clock.sleep(0.5)
    assert joints.moving()
    joints.stop()
    clock.sleep(5.0)
    assert joints.positions() == {"head_pan": pytest.approx(0.25)}
    assert not joints.moving()


def test_a_new_move_starts_from_where_the_joint_is():
    clock = Clock()
    joints = SimulatedJoints(clock=clock)
    joints.move_to({"r_elbow": 1.0}, 1.0)
    clock.sleep(0.5)
    joints.move_to({"r_elbow": -1.0}, 1.0)  # from 0.5, half way to -1 after 0.5 s more
    clock.sleep(0.5)
    assert joints.positions()["r_elbow"] == pytest.approx(-0.25)
    joints.move_to({"head_tilt": 0.2}, 0)  # at once; r_elbow keeps on going
    clock.sleep(0.5)
    assert joints.positions() == {"r_elbow": pytest.approx(-1.0), "head_tilt": pytest.approx(0.2)}


@pytest.mark.parametrize(
    ("joints", "seconds", "expected"),
    [
        ({"r_shoulder": 4.0}, 1.0, "joint 'r_shoulder': 4.0 rad is outside the limits ±3.1416"),
        ({"r_shoulder": -3.5}, 1.0, "outside the limits"),
        ({"head_pan": math.nan}, 1.0, "joint 'head_pan': nan rad is outside"),
        ({"head_pan": math.inf}, 1.0, "joint 'head_pan': inf rad is outside"),
        ({"head_pan": "up"}, 1.0, "joint 'head_pan': 'up' is not a number of radians"),
        ({"head_pan": True}, 1.0, "not a number of radians"),
        ({"": 0.1}, 1.0, "joint name '': give the joint's name"),
        ({"head_pan": 0.1}, -1.0, "move duration -1.0 s: give zero or more seconds"),
        ({"head_pan": 0.1}, math.nan, "move duration nan s"),
    ],
)
def test_bad_joint_values_are_refused_with_one_line(joints, seconds, expected):
    clock = Clock()
    driver = SimulatedJoints({"head_pan": 0.3}, clock=clock)
    with pytest.raises(FacilitatorError) as caught:
        driver.move_to(joints, seconds)
    assert expected in str(caught.value) and "\n" not in str(caught.value)
    assert driver.positions() == {"head_pan": 0.3}  # nothing moved


def test_limits_are_inclusive():
    joints = SimulatedJoints(clock=Clock())
    joints.move_to({"r_shoulder": JOINT_LIMIT, "l_shoulder": -JOINT_LIMIT}, 0)
    assert joints.positions() == {"r_shoulder": JOINT_LIMIT, "l_shoulder": -JOINT_LIMIT}


def test_a_gesture_out_of_the_limits_moves_nothing():
    bad = Gesture(
        name="too_far",
        keyframes=(
            Keyframe(t=0.0, joints={"r_shoulder": 0.0}),
            Keyframe(t=0.5, joints={"r_shoulder": 1.0}),
            Keyframe(t=1.0, joints={"r_shoulder": 7.0}),
        ),
    )
    _, driver, player = simulated()
    with pytest.raises(FacilitatorError) as caught:
        player.play(bad)
    assert str(caught.value).startswith("gesture 'too_far' keyframe 3 (t=1 s): joint 'r_shoulder'")
    assert driver.moves == []


def test_a_bad_start_position_is_refused():
    with pytest.raises(FacilitatorError, match=r"^start position: joint 'head_tilt'"):
        SimulatedJoints({"head_tilt": 10.0})


def test_simulated_joints_are_a_joint_driver():
    assert isinstance(SimulatedJoints(), JointDriver)


def test_a_clock_that_stands_still_cannot_hang_the_player():
    frozen = 5.0
    driver = SimulatedJoints(clock=lambda: frozen)
    player = GesturePlayer(driver, clock=lambda: frozen, sleep=lambda seconds: None)
    assert player.play(GESTURES["wave"]) is True  # ends after a bounded number of waits
