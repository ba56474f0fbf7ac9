"""The ``ros2`` backend against a real middleware: the robot stack and a fake robot process.

Each test starts the backend with ``--room sim``: a fake robot (a real rclpy node) runs in a
process of its own, on a ROS domain of the test run's own limited to this computer, and the
robot stack reaches it only through ROS 2 topics. Scenario 3 runs through it, then what goes
wrong on a real robot: staff stop a drive, the robot never arrives, a camera falls silent,
and the robot's computer is killed and restarted mid-game.
"""

import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

pytest.importorskip(
    "rclpy", reason="the ros2 extra is not installed: pip install './hardware[ros2]'"
)

from facilitator.experiments import scenario2_policies
from facilitator.plugins import default_host
from facilitator.robot import RobotSettings, run_session
from facilitator.supervision import Supervisor
from facilitator_hardware.ros2.link import RosLink
from facilitator_hardware.ros2.robotfile import RobotFile, save_robot_file

BINGO = default_host().activity("bingo")
#: Bounds on every wait below: a broken link fails a test, never hangs it.
WAIT = 60.0


@pytest.fixture(autouse=True)
def domain(ros_domain: int) -> int:
    """The run's ROS domain, discovery limited to this computer."""
    return ros_domain


@pytest.fixture(scope="module")
def policy():
    """The policy Scenario 3 uses: learned from three demonstrated games."""
    return scenario2_policies(BINGO, seed=0, players=4)[0][3]


class Log(list):
    """What the supervisor announced, in order."""

    def __call__(self, line: str) -> None:
        self.append(line)

    def wait_for(self, text: str, timeout: float = WAIT) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for line in list(self):
                if text in line:
                    return line
            time.sleep(0.02)
        raise AssertionError(f"no announcement with {text!r} within {timeout} s: {list(self)}")


def robot(folder: Path, supervisor: Supervisor, *, mute: bool = False, **options: object):
    """The ros2 backend in the simulated room: a fake robot process and the robot stack."""
    settings = RobotSettings(
        activity=BINGO, players=4, supervisor=supervisor, simulated_room=True, folder=folder,
        mute=mute, options={k: str(v) for k, v in options.items()},
    )  # fmt: skip
    return default_host().robot_backend("ros2").factory(settings)


@pytest.fixture
def session(tmp_path, policy) -> Iterator[Callable[..., tuple]]:
    """Start a session on a fresh fake robot in a thread; the robot is closed afterwards."""
    made = []

    def start(supervisor: Supervisor, *, games=1, seed=0, max_steps=None, mute=False, **options):
        machine = robot(tmp_path, supervisor, mute=mute, **options)
        made.append(machine)
        result: dict[str, object] = {}

        def play() -> None:
            try:
                result["run"] = run_session(
                    BINGO, policy, machine, supervisor, games=games, players=4, seed=seed,
                    max_steps=max_steps,
                )  # fmt: skip
            except BaseException as error:  # the test thread reports it
                result["error"] = error

        thread = threading.Thread(target=play, daemon=True)
        thread.start()
        return machine, thread, result

    yield start
    for machine in made:
        machine.close()


def finished(thread: threading.Thread, result: dict, timeout: float = 240.0) -> tuple:
    thread.join(timeout)
    assert not thread.is_alive(), "the session did not end"
    if "error" in result:
        raise result["error"]  # type: ignore[misc]
    return result["run"]  # type: ignore[return-value]


def control(order: str) -> None:
    """Tell the fake robot ``order`` over its control topic, as a test harness would."""
    from std_msgs.msg import String

    from facilitator_hardware.ros2 import qos
    from facilitator_hardware.ros2.protocol import CONTROL

    link = RosLink("test_control")
    try:
        publisher = link.node.create_publisher(String, CONTROL, qos.commands())
        deadline = time.monotonic() + 15
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert publisher.get_subscription_count(), "the fake robot does not listen"
        publisher.publish(String(data=order))
        time.sleep(0.3)  # delivered before the link goes
    finally:
        link.close()


def fake_log(folder: Path) -> str:
    return (folder / "fake-robot.log").read_text(encoding="utf-8")


def wait_until(condition: Callable[[], bool], timeout: float = WAIT) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


@pytest.mark.slow
def test_scenario3_through_ros2_is_all_correct(tmp_path, session) -> None:
    supervisor = Supervisor(announce=Log(), attended=False)
    machine, thread, result = session(supervisor, games=2, seed=0)
    system, report = finished(thread, result, timeout=400)
    assert report.games == 2 and not report.stopped
    assert system.tally.steps > 100
    assert system.tally.success_rate == 1.0, [line for line in system.tally.lines()]
    # Everything the robot did reached the fake robot as ROS messages.
    log = fake_log(tmp_path)
    assert "say: The next number is" in log
    assert "gesture: " in log and "display: " in log
    assert log.count("arrived: ") >= 4
    assert machine.message_latencies and machine.startup is not None


def test_stop_mid_drive_cancels_the_goal(tmp_path, session) -> None:
    supervisor = Supervisor(announce=Log(), attended=True)
    # Driving at half a metre a second, the first drive takes seconds: time to stop it.
    machine, thread, result = session(supervisor, speedup=1, mute=True)
    base = machine.drivers.navigator
    wait_until(lambda: base.status() == "moving", timeout=120)
    time.sleep(0.3)
    supervisor.stop()
    _, report = finished(thread, result)
    assert report.stopped
    wait_until(lambda: bool(base.cancel_latencies), timeout=10)
    # The fake robot cancelled the goal before reaching it, and stands where it halted.
    after_goal = fake_log(tmp_path).rsplit("goal: ", 1)[1]
    assert "cancelled" in after_goal and "arrived" not in after_goal
    time.sleep(0.3)
    halted = base.pose()
    time.sleep(0.5)
    assert base.pose() == halted


def test_a_robot_that_never_arrives_pauses_the_session_with_a_message(tmp_path, session) -> None:
    log = Log()
    supervisor = Supervisor(announce=log, attended=True)
    machine, thread, result = session(supervisor, max_steps=40, nav_timeout=3)
    wait_until(lambda: machine.fake.running and (tmp_path / "fake-robot.log").exists())
    control("stuck")
    line = log.wait_for("did not reach", timeout=150)
    assert "within 3 s" in line and "resume" in line
    assert supervisor.paused
    control("free")
    supervisor.resume()
    _, report = finished(thread, result)
    assert not report.stopped
    assert len(report.records) == 40


def test_a_camera_that_falls_silent_pauses_then_the_session_goes_on(tmp_path, session) -> None:
    log = Log()
    supervisor = Supervisor(announce=log, attended=False)
    machine, thread, result = session(supervisor, max_steps=30, sensor_timeout=0.5)
    wait_until(lambda: len(log) > 0 or bool(machine.message_latencies), timeout=120)
    control("camera off")
    line = log.wait_for("sent no frame")
    assert "/camera/image_raw" in line
    control("camera on")
    log.wait_for("the camera is back")
    system, report = finished(thread, result)
    assert not report.stopped and len(report.records) == 30
    assert system.tally.success_rate == 1.0


@pytest.mark.slow
def test_a_fake_robot_killed_and_restarted_mid_game_pauses_then_goes_on(tmp_path, session) -> None:
    log = Log()
    supervisor = Supervisor(announce=log, attended=False)
    robot_file = tmp_path / "robot.json"
    save_robot_file(robot_file, RobotFile(lost_after=3))
    machine, thread, result = session(supervisor, seed=1, sensor_timeout=1, robot_file=robot_file)
    wait_until(lambda: len(machine.message_latencies) >= 20, timeout=150)
    # Down for longer than the cameras may be silent (1 s), the base may not report (3 s) or
    # the room may take to answer (5 s): whatever the robot waits on, it pauses.
    machine.fake.kill()
    time.sleep(6.0)
    machine.fake.start()
    system, report = finished(thread, result, timeout=300)
    assert not report.stopped and report.games == 1
    paused = [line for line in log if line.startswith("paused: ")]
    assert paused and all("sent no" in line or "stopped answering" in line for line in paused)
    assert any("back" in line or "answers again" in line for line in log), list(log)
    assert "replayed" in fake_log(tmp_path)
    assert system.tally.success_rate == 1.0, [line for line in system.tally.lines()]


def test_the_backend_says_when_no_robot_answers(tmp_path) -> None:
    from facilitator.errors import FacilitatorError

    supervisor = Supervisor(announce=Log(), attended=False)
    settings = RobotSettings(
        activity=BINGO, players=4, supervisor=supervisor, folder=tmp_path,
        options={"connect_timeout": "1"},
    )  # fmt: skip
    with pytest.raises(FacilitatorError, match=r"no robot answered: nothing on /amcl_pose"):
        default_host().robot_backend("ros2").factory(settings)


def test_unknown_options_are_refused_in_one_line(tmp_path) -> None:
    from facilitator.errors import FacilitatorError

    supervisor = Supervisor(announce=Log(), attended=False)
    with pytest.raises(FacilitatorError, match="the ros2 robot knows no such setting"):
        robot(tmp_path, supervisor, speed="3")
