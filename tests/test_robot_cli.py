"""``facilitator run`` and ``facilitator robots`` as a robot operator uses them."""

import json
import queue
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from facilitator.recording import load_trajectory


def facilitator(*args: str, stdin: str = "", timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "facilitator.cli.main", *args],
        capture_output=True, text=True, input=stdin, timeout=timeout,
    )  # fmt: skip


@pytest.fixture(scope="module")
def policy(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("policy")
    games = []
    for seed in (1, 2, 3):
        path = folder / f"game{seed}.jsonl"
        assert (
            facilitator(
                "demo", "bingo", "--scripted", "--seed", str(seed), "-o", str(path)
            ).returncode
            == 0
        )
        games.append(str(path))
    out = folder / "policy.json"
    assert facilitator("learn", *games, "-o", str(out)).returncode == 0
    return out


def test_robots_lists_the_backends_and_their_plugins() -> None:
    out = facilitator("robots")
    assert out.returncode == 0, out.stderr
    lines = {line.split()[0]: line for line in out.stdout.splitlines()}
    assert "(plugin builtin)" in lines["simulator"]
    assert "(plugin hardware)" in lines["local"]


def test_help_loads_no_driver() -> None:
    code = (
        "import sys, runpy\n"
        "sys.argv = ['facilitator', '--help']\n"
        "try:\n    runpy.run_module('facilitator.cli.main', run_name='__main__')\n"
        "except SystemExit:\n    pass\n"
        "heavy = ('cv2', 'sounddevice', 'espeakng_loader', 'facilitator_hardware.voice',\n"
        "         'facilitator_hardware.cameras', 'facilitator_hardware.robot')\n"
        "print('HEAVY', [m for m in heavy if m in sys.modules])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout
    assert " run " in out.stdout and " robots " in out.stdout and " room " in out.stdout


def test_run_in_the_simulated_room_records_and_scores(tmp_path, policy) -> None:
    record, table = tmp_path / "session.jsonl", tmp_path / "table.json"
    out = facilitator(
        "run", "bingo", "--policy", str(policy), "--robot", "local", "--room", "sim",
        "--games", "2", "--seed", "4", "--record", str(record), "--json", str(table),
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    rows = json.loads(table.read_text())
    assert rows["games"] == 2 and rows["success_rate"] == 1.0
    assert {"expected_behavior", "success_rate", "instances"} <= set(rows["rows"][0])
    assert "scored against the room's ground truth" in out.stdout
    first, second = load_trajectory(record), load_trajectory(tmp_path / "session-2.jsonl")
    assert first.complete and second.complete and first.header.seed + 1 == second.header.seed
    voice = sorted((tmp_path / "session-robot" / "voice").glob("*.wav"))
    assert voice and voice[0].name == "0001-greeting.wav"
    learned = tmp_path / "again.json"
    out = facilitator("learn", str(record), str(tmp_path / "session-2.jsonl"), "-o", str(learned))
    assert out.returncode == 0, out.stderr

    again = facilitator(
        "run", "bingo", "--policy", str(policy), "--robot", "local", "--room", "sim",
        "--mute", "--record", str(record),
    )  # fmt: skip
    assert again.returncode == 2 and "already exists; add --force" in again.stderr


def test_staff_confirm_unsure_decisions_from_the_terminal(tmp_path) -> None:
    demo, thin = tmp_path / "one.jsonl", tmp_path / "thin.json"
    facilitator("demo", "bingo", "--scripted", "--seed", "9", "-o", str(demo))
    facilitator("learn", str(demo), "-o", str(thin))
    record = tmp_path / "run.jsonl"
    session = subprocess.Popen(
        [sys.executable, "-m", "facilitator.cli.main", "run", "bingo", "--policy", str(thin),
         "--robot", "local", "--room", "sim", "--mute", "--confirm-unsure",
         "--record", str(record)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in session.stderr], daemon=True).start()
    # Staff accept the first unsure decision, then end the game at the next one.
    answers = iter(["y", "say goodbye"])
    heard = []
    deadline = time.monotonic() + 120
    try:
        while session.poll() is None and time.monotonic() < deadline:
            try:
                line = lines.get(timeout=0.5)
            except queue.Empty:
                continue
            heard.append(line)
            answer = next(answers, None) if "Enter or y: do it" in line else None
            if answer is not None:
                session.stdin.write(answer + "\n")
                session.stdin.flush()
        assert session.wait(60) == 0, "".join(heard)
    finally:
        session.kill()
    heard += list(lines.queue)
    assert any("unsure:" in line for line in heard)
    steps = load_trajectory(record).steps
    assert steps[-1].command.behavior == "valediction" and steps[-1].override


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--robot", "rover"], "unknown robot 'rover' (installed: local, ros2, simulator)"),
        (["--robot", "local", "--room", "{room}"], "has no pose for seat 4 of 4 players"),
        (
            ["--robot", "local", "--camera", "{missing}", "--ir-camera", "{missing}"],
            "missing.avi",
        ),
        (["--robot", "local", "--room", "sim", "--option", "warp=9"], "--option warp"),
        (["--robot", "local", "--room", "sim", "--games", "0"], "--games must be at least 1"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, policy, args, message) -> None:
    room = tmp_path / "room.json"
    assert facilitator("room", "bingo", "--players", "3", "-o", str(room)).returncode == 0
    filled = [a.format(room=room, missing=tmp_path / "missing.avi") for a in args]
    out = facilitator("run", "bingo", "--policy", str(policy), "--no-drive", *filled)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and message in out.stderr, out.stderr


def test_a_policy_for_another_activity_is_refused(tmp_path, policy) -> None:
    other = json.loads(policy.read_text())
    other["activity"] = "trivia"
    wrong = tmp_path / "trivia.json"
    wrong.write_text(json.dumps(other))
    out = facilitator("run", "bingo", "--policy", str(wrong), "--robot", "local", "--room", "sim")
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr


def test_the_simulator_backend_runs_as_facilitate_does(tmp_path, policy) -> None:
    table = tmp_path / "table.json"
    out = facilitator(
        "run", "bingo", "--policy", str(policy), "--robot", "simulator", "--games", "2",
        "--record", str(tmp_path / "sim.jsonl"), "--json", str(table),
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert json.loads(table.read_text())["success_rate"] == 1.0
    assert load_trajectory(tmp_path / "sim-2.jsonl").header.demonstrator == "robot:simulator"
