"""Navigation: the simulated base, the staff-confirmed and immediate navigators, and drive()."""

import math
import threading
import time

import pytest
from pydantic import ValidationError

from facilitator_hardware.navigation import (
    ConfirmedNavigator,
    ImmediateNavigator,
    Navigator,
    Pose,
    SimulatedBase,
    angle_between,
    drive,
)


def wait_for(condition, *, seconds: float) -> bool:
    """Poll ``condition`` every 5 ms for at most ``seconds``."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.005)
    return condition()


@pytest.fixture
def never() -> threading.Event:
    return threading.Event()


def test_poses_take_finite_numbers_only() -> None:
    assert Pose(x=1, y=2).yaw == 0.0
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValidationError, match="finite"):
            Pose(x=bad, y=0)
        with pytest.raises(ValidationError, match="finite"):
            Pose(x=0, y=0, yaw=bad)
    with pytest.raises(ValidationError):
        Pose(x=0, y=0, z=1)  # type: ignore[call-arg]


def test_angle_between_takes_the_short_way_round() -> None:
    assert angle_between(0, math.pi / 2) == pytest.approx(math.pi / 2)
    assert angle_between(0, 3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert angle_between(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(0.2)
    assert angle_between(0, math.pi) == pytest.approx(math.pi)


def test_every_navigator_has_the_one_interface() -> None:
    for navigator in (
        SimulatedBase(),
        ConfirmedNavigator(lambda q: True, lambda s: None),
        ImmediateNavigator(),
    ):
        assert isinstance(navigator, Navigator)
        assert navigator.status() == "idle"
        assert navigator.pose() == Pose(x=0, y=0)


def test_the_simulated_base_arrives_at_the_goal(never: threading.Event) -> None:
    base = SimulatedBase(time_scale=20)
    goal = Pose(x=1.2, y=-0.5, yaw=math.pi / 2)
    assert drive(base, goal, timeout=5, stop_event=never) == "arrived"
    assert base.pose() == goal and base.status() == "arrived"
    assert base.wait_idle(1.0)  # the control thread ends once there


def test_arrival_time_follows_distance_speed_and_time_scale(never: threading.Event) -> None:
    base = SimulatedBase(speed=0.5, turn_speed=1.0, time_scale=10)
    goal = Pose(x=3.0, y=4.0, yaw=-math.pi / 2)  # 5 m, then a quarter turn
    expected = (5 / 0.5 + (math.pi / 2) / 1.0) / 10
    start = time.monotonic()
    assert drive(base, goal, timeout=10, stop_event=never) == "arrived"
    elapsed = time.monotonic() - start
    assert expected * 0.9 <= elapsed <= expected + 1.0, (elapsed, expected)


def test_the_base_drives_straight_then_turns(never: threading.Event) -> None:
    base = SimulatedBase(speed=0.5, time_scale=10)
    base.go(Pose(x=1.0, y=1.0, yaw=math.pi))
    seen = []
    for _ in range(400):
        seen.append(base.pose())
        if base.status() == "arrived":
            break
        time.sleep(0.005)
    assert base.status() == "arrived"
    on_the_way = [p for p in seen if 0 < p.x < 1.0]
    assert on_the_way and all(p.yaw == 0 and p.x == pytest.approx(p.y) for p in on_the_way)


def test_stop_mid_way_halts_at_once_and_the_pose_stays(never: threading.Event) -> None:
    base = SimulatedBase(speed=0.5)
    base.go(Pose(x=10, y=0))
    assert wait_for(lambda: base.pose().x > 0.02, seconds=2.0)
    stopper = threading.Thread(target=base.stop)
    start = time.monotonic()
    stopper.start()
    stopper.join()
    assert wait_for(lambda: base.status() == "stopped", seconds=0.2)
    assert time.monotonic() - start < 0.2
    halted = base.pose()
    time.sleep(0.1)
    assert base.pose() == halted and 0 < halted.x < 10
    assert base.wait_idle(1.0)


def test_a_stalled_base_times_out_within_the_bound(never: threading.Event) -> None:
    base = SimulatedBase(time_scale=10)
    base.stall()
    start = time.monotonic()
    assert drive(base, Pose(x=1, y=0), timeout=0.3, stop_event=never) == "timeout"
    elapsed = time.monotonic() - start
    assert 0.3 <= elapsed < 0.6
    assert base.status() == "stopped" and base.pose() == Pose(x=0, y=0)


def test_an_aborted_goal_fails(never: threading.Event) -> None:
    base = SimulatedBase()
    threading.Timer(0.05, base.fail).start()
    assert drive(base, Pose(x=5, y=0), timeout=5, stop_event=never) == "failed"


def test_the_stop_event_halts_drive_from_another_thread() -> None:
    base = SimulatedBase()
    stop = threading.Event()
    threading.Timer(0.1, stop.set).start()
    start = time.monotonic()
    assert drive(base, Pose(x=5, y=0), timeout=5, stop_event=stop) == "stopped"
    assert time.monotonic() - start < 0.5
    assert base.status() == "stopped"


def test_a_pause_halts_the_base_and_resuming_sends_the_goal_again(
    never: threading.Event,
) -> None:
    base = SimulatedBase(time_scale=10)  # 0.4 s of driving
    pause = threading.Event()
    result: list[str] = []
    worker = threading.Thread(
        target=lambda: result.append(
            drive(base, Pose(x=2, y=0), timeout=0.8, stop_event=never, pause_event=pause)
        )
    )
    worker.start()
    assert wait_for(lambda: base.pose().x > 0.05, seconds=2.0)
    pause.set()
    assert wait_for(lambda: base.status() == "stopped", seconds=0.5)
    held = base.pose()
    time.sleep(0.6)  # longer than what is left of the timeout: paused time does not count
    assert base.pose() == held and worker.is_alive()
    pause.clear()
    worker.join(timeout=3.0)
    assert result == ["arrived"]


def test_drive_refuses_a_timeout_that_is_no_number(never: threading.Event) -> None:
    with pytest.raises(ValueError, match="timeout"):
        drive(ImmediateNavigator(), Pose(x=0, y=0), timeout=math.nan, stop_event=never)


def test_the_immediate_navigator_arrives_at_once(never: threading.Event) -> None:
    navigator = ImmediateNavigator()
    goal = Pose(x=2, y=1)
    assert drive(navigator, goal, timeout=0, stop_event=never) == "arrived"
    assert navigator.pose() == goal


def test_staff_confirm_the_move(never: threading.Event) -> None:
    said: list[str] = []
    asked: list[str] = []

    def ask(question: str) -> bool:
        asked.append(question)
        return True

    navigator = ConfirmedNavigator(
        ask=ask,
        announce=said.append,
        where=lambda pose: "seat 2",
    )
    goal = Pose(x=2.4, y=0.5)
    assert drive(navigator, goal, timeout=2, stop_event=never) == "arrived"
    assert said == ["please move the robot to seat 2"]
    assert asked == ["Is the robot at seat 2?"]
    assert navigator.pose() == goal


def test_staff_decline_the_move(never: threading.Event) -> None:
    said: list[str] = []
    navigator = ConfirmedNavigator(ask=lambda question: False, announce=said.append)
    assert drive(navigator, Pose(x=1, y=0), timeout=2, stop_event=never) == "stopped"
    assert said == ["please move the robot to x=1.00 m, y=0.00 m, facing 0°"]
    assert navigator.pose() == Pose(x=0, y=0)


def test_an_answer_after_stop_is_ignored() -> None:
    answer = threading.Event()
    navigator = ConfirmedNavigator(ask=lambda q: answer.wait(2.0), announce=lambda s: None)
    navigator.go(Pose(x=1, y=0))
    assert navigator.status() == "moving"
    navigator.stop()
    answer.set()
    time.sleep(0.05)
    assert navigator.status() == "stopped" and navigator.pose() == Pose(x=0, y=0)


def test_a_question_that_cannot_be_asked_fails_the_goal(never: threading.Event) -> None:
    def ask(question: str) -> bool:
        raise EOFError

    navigator = ConfirmedNavigator(ask=ask, announce=lambda s: None)
    assert drive(navigator, Pose(x=1, y=0), timeout=2, stop_event=never) == "failed"
    assert isinstance(navigator.error, EOFError)
