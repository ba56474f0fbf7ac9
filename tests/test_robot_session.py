"""The robot side: the learned policy runs the robot stack in the simulated room.

The robot stack (memory, perception, drivers) receives only the room's rendered camera and IR
frames; each step is scored against the room's ground truth. Real OpenCV reads real rendered
frames, real espeak-ng speaks into WAV files; only the wheel motors are simulated.
"""

import threading
import time
import wave
from pathlib import Path

import pytest

from facilitator.experiments import scenario2_policies
from facilitator.interaction import Episode, InteractionSystem, SimulatedRobot
from facilitator.models import Command
from facilitator.plugins import default_host
from facilitator.recording import TrajectoryWriter, load_trajectory
from facilitator.robot import RobotSettings, run_session, session_header
from facilitator.supervision import Supervisor
from facilitator_hardware.local import local_robot
from facilitator_hardware.robot import SensedRobot

BINGO = default_host().activity("bingo")


@pytest.fixture(scope="module")
def policy():
    """The policy Scenario 3 uses: learned from three demonstrated games."""
    return scenario2_policies(BINGO, seed=0, players=4)[0][3]


class Log:
    """What the robot announces, kept for the test to read."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, line: str) -> None:
        self.lines.append(line)

    def saw(self, text: str) -> bool:
        return any(text in line for line in self.lines)


def robot_in_room(tmp_path: Path, supervisor: Supervisor, *, players: int = 4, **options):
    settings = RobotSettings(
        activity=BINGO, players=players, supervisor=supervisor, simulated_room=True,
        folder=tmp_path / "robot", mute=options.pop("mute", True),
        options={k: str(v) for k, v in options.items()},
    )  # fmt: skip
    robot = local_robot(settings)
    assert isinstance(robot, SensedRobot)
    return robot


def test_the_simulator_and_the_sensed_room_go_through_the_same_runner(tmp_path, policy) -> None:
    """One game in the simulator and the same game on the robot stack give the same steps."""
    simulated = Episode.simulated(BINGO, seed=5, players=4)
    sim_commands = [turn.command for turn in simulated.play(policy.decide)]
    log = Log()
    robot = robot_in_room(tmp_path, Supervisor(announce=log, attended=False))
    sensed = Episode(BINGO, robot, robot, seed=5, players=4)
    robot_commands = [turn.command for turn in sensed.play(policy.decide)]
    robot.close()
    assert robot_commands == sim_commands
    assert sensed.done and not hasattr(SimulatedRobot(BINGO.simulator()), "last")


def test_scenario3_in_the_sensed_room_is_all_correct(tmp_path, policy) -> None:
    log = Log()
    supervisor = Supervisor(announce=log, attended=False)
    robot = robot_in_room(tmp_path, supervisor)
    system, report = run_session(BINGO, policy, robot, supervisor, games=3, players=4, seed=11)
    robot.close()
    assert report.games == 3 and not report.stopped
    assert system.tally.steps > 100
    assert system.tally.success_rate == 1.0, [
        (line.expected_behavior, line.success_rate) for line in system.tally.lines()
    ]
    assert robot.measures.frame_to_command, "the robot timed its decisions"


def test_six_players_in_the_sensed_room(tmp_path, policy) -> None:
    supervisor = Supervisor(announce=Log(), attended=False)
    robot = robot_in_room(tmp_path, supervisor, players=6)
    system, report = run_session(BINGO, policy, robot, supervisor, games=1, players=6, seed=3)
    robot.close()
    assert report.games == 1 and system.tally.success_rate == 1.0


def test_the_voice_speaks_each_behavior_into_wav_files(tmp_path, policy) -> None:
    supervisor = Supervisor(announce=Log(), attended=False)
    robot = robot_in_room(tmp_path, supervisor, mute=False)
    episode = Episode(BINGO, robot, robot, seed=2, players=4)
    turns = [next(iter(episode.play(policy.decide))) for _ in range(3)]
    robot.close()
    wavs = sorted((tmp_path / "robot" / "voice").glob("*.wav"))
    assert [w.name.split("-", 1)[1] for w in wavs] == [f"{t.command.behavior}.wav" for t in turns]
    with wave.open(str(wavs[0])) as wav:
        assert wav.getnframes() / wav.getframerate() > 1.0  # "Hello everyone, welcome …"
    assert turns[1].outcome.events[0].text.startswith("The next number is")


def test_a_recorded_session_marks_overrides_and_loads_for_learning(tmp_path, policy) -> None:
    supervisor = Supervisor(announce=Log(), attended=False)
    robot = robot_in_room(tmp_path, supervisor)
    supervisor.override(Command(behavior="joke"))  # staff want a joke first
    path = tmp_path / "run.jsonl"

    def writer(game: int) -> TrajectoryWriter:
        return TrajectoryWriter.create(
            path, session_header(BINGO, robot="local", seed=4, players=4)
        )

    _, report = run_session(
        BINGO, policy, robot, supervisor, games=1, players=4, seed=4, record=writer
    )
    robot.close()
    trajectory = load_trajectory(path)
    assert trajectory.complete and trajectory.header.demonstrator == "robot:local"
    assert trajectory.steps[0].override and trajectory.steps[0].command.behavior == "joke"
    assert sum(s.override for s in trajectory.steps) == report.overrides == 1
    assert len(trajectory.steps) == len(report.records)


def test_unsure_decisions_wait_for_staff(tmp_path) -> None:
    """A policy learned from one short game is unsure of much; staff's answer is performed."""
    thin = scenario2_policies(BINGO, seed=0, players=4, games=1)[0][3]
    asked: list[str] = []

    def confirm(observation, decision):
        asked.append(decision.command.behavior)
        return Command(behavior="valediction")  # staff end the game at the first doubt

    supervisor = Supervisor(announce=Log(), attended=False)
    robot = robot_in_room(tmp_path, supervisor)
    _, report = run_session(
        BINGO, thin, robot, supervisor, games=1, players=4, seed=8, confirm=confirm
    )
    robot.close()
    assert asked, "the thin policy was never unsure"
    assert report.records[-1].command.behavior == "valediction"
    assert report.overrides == 1 and report.records[-1].turn.choice.override


def _run_in_thread(robot, supervisor, policy, **kwargs):
    result = {}

    def work():
        result["out"] = run_session(BINGO, policy, robot, supervisor, players=4, **kwargs)

    thread = threading.Thread(target=work, daemon=True)
    thread.start()
    return thread, result


def _wait(condition, timeout=20.0):
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.005)


def test_stop_mid_drive_halts_the_base_at_once(tmp_path, policy) -> None:
    supervisor = Supervisor(announce=Log(), attended=False)
    robot = robot_in_room(tmp_path, supervisor)
    base = robot.drivers.navigator
    base.time_scale = 0.5  # drives slower than real time, so the stop lands mid-way
    thread, result = _run_in_thread(robot, supervisor, policy, games=1, seed=1)
    _wait(lambda: base.status() == "moving")
    time.sleep(0.05)
    asked = time.monotonic()
    supervisor.stop()
    halted = base.pose()
    time.sleep(0.2)
    assert base.pose() == halted and base.status() != "moving"
    assert time.monotonic() - asked < 0.5
    thread.join(5)
    assert not thread.is_alive() and result["out"][1].stopped
    robot.close()


def test_pause_mid_drive_holds_and_resume_arrives(tmp_path, policy) -> None:
    log = Log()
    supervisor = Supervisor(announce=log, attended=True)
    robot = robot_in_room(tmp_path, supervisor)
    base = robot.drivers.navigator
    base.time_scale = 0.5
    thread, result = _run_in_thread(robot, supervisor, policy, games=1, seed=1)
    _wait(lambda: base.status() == "moving")
    supervisor.pause()
    time.sleep(0.1)
    held = base.pose()
    time.sleep(0.2)
    assert base.pose() == held, "the base kept driving while paused"
    robot.drivers.navigator.time_scale = 50.0  # the rest of the game at speed
    supervisor.resume()
    thread.join(120)
    assert not thread.is_alive()
    _, report = result["out"]
    assert report.games == 1 and not report.stopped
    assert log.saw("paused") and log.saw("resumed")
    robot.close()


def test_a_silent_camera_pauses_the_robot_until_it_is_back(tmp_path, policy) -> None:
    log = Log()
    supervisor = Supervisor(announce=log, attended=False)
    robot = robot_in_room(tmp_path, supervisor, sensor_timeout=0.2)
    camera = robot.drivers.camera
    steps = []

    def on_step(record):
        steps.append(record)
        if len(steps) == 5:
            camera.silent = True
            threading.Timer(0.8, lambda: setattr(camera, "silent", False)).start()

    system, report = run_session(
        BINGO, policy, robot, supervisor, games=1, players=4, seed=6, on_step=on_step
    )
    robot.close()
    assert log.saw("sent no frame") and log.saw("is back")
    assert report.games == 1 and system.tally.success_rate == 1.0


def test_a_robot_that_never_arrives_pauses_with_a_message(tmp_path, policy) -> None:
    log = Log()
    supervisor = Supervisor(announce=log, attended=True)
    robot = robot_in_room(tmp_path, supervisor, nav_timeout=0.3)
    robot.drivers.navigator.stall()
    thread, result = _run_in_thread(robot, supervisor, policy, games=1, seed=1)
    _wait(lambda: supervisor.paused)
    assert log.saw("did not reach seat")
    robot.drivers.navigator.stall(False)
    supervisor.resume()
    thread.join(120)
    assert result["out"][1].games == 1
    robot.close()


def test_the_simulator_backend_matches_facilitate(policy) -> None:
    """``--robot simulator`` is the same loop as ``facilitate``: the same Table I."""
    supervisor = Supervisor(announce=Log(), attended=False)
    entry = default_host().robot_backend("simulator")
    robot = entry.factory(RobotSettings(activity=BINGO, players=4, supervisor=supervisor))
    system, _ = run_session(BINGO, policy, robot, supervisor, games=2, players=4, seed=0)
    expected = InteractionSystem(BINGO, policy).simulate(games=2, players=4, seed=0)
    assert system.tally.lines() == expected.lines()
