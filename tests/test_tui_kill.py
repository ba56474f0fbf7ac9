"""A real ``facilitator teach`` process, killed mid-demonstration, loses no recorded step.

The app runs under a pseudo-terminal exactly as in a staff member's terminal; the test types
its keys into the terminal, kills the process with SIGKILL after some steps (no chance to
clean up), then opens the app again: it offers to resume, and the resumed game holds every
step and the same world the killed one had reached.
"""

import asyncio
import fcntl
import os
import pty
import re
import signal
import struct
import subprocess
import sys
import termios
import threading
import time
from pathlib import Path

from facilitator.plugins import default_host
from facilitator.recording import load_trajectory
from facilitator.tui.app import TeachingApp
from facilitator.tui.commands import assign_keys
from facilitator.tui.screens.demonstrate import DemonstrateScreen
from facilitator.tui.screens.dialogs import ConfirmDialog
from facilitator.tui.session import StartOptions

ANSI = re.compile(rb"\x1b\[[0-9;?]*[ -/]*[@-~]|\x1b[()][0-9A-Za-z]|\x1b[=>PX^_\\]")
SEED, STEPS = 4, 12


class Terminal:
    """A pseudo-terminal running a command; collects what it shows, types keys into it."""

    def __init__(self, argv: list[str], width: int = 80, height: int = 24) -> None:
        self.master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", height, width, 0, 0))
        env = {**os.environ, "TERM": "xterm-256color", "COLUMNS": str(width), "LINES": str(height)}
        self.process = subprocess.Popen(
            argv, stdin=slave, stdout=slave, stderr=slave, env=env, start_new_session=True
        )
        os.close(slave)
        self.output = bytearray()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        while True:
            try:
                data = os.read(self.master, 65536)
            except OSError:
                return
            if not data:
                return
            self.output += data

    def text(self) -> str:
        return ANSI.sub(b"", bytes(self.output)).decode("utf-8", "replace")

    def wait_for(self, words: str, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while words not in self.text():
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise AssertionError(
                    f"{words!r} never appeared; the terminal shows:\n{self.text()[-2000:]}"
                )
            time.sleep(0.05)

    def type(self, keys: str) -> None:
        os.write(self.master, keys.encode())

    def kill(self) -> None:
        os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=10)
        os.close(self.master)


def recorded_steps(folder: Path) -> int:
    files = list(folder.glob("*.jsonl"))
    return len(load_trajectory(files[0])) if files else 0


def wait_for_steps(folder: Path, count: int, terminal: Terminal, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while recorded_steps(folder) < count:
        if time.monotonic() > deadline:
            raise AssertionError(f"step {count} never reached the file:\n{terminal.text()[-1500:]}")
        time.sleep(0.02)


def test_a_killed_app_resumes_without_losing_steps(tmp_path):
    bingo = default_host().activity("bingo")
    keys = assign_keys(bingo.repertoire())
    terminal = Terminal(
        [
            sys.executable,
            "-m",
            "facilitator.cli.main",
            "teach",
            "bingo",
            "--data",
            str(tmp_path),
            "--seed",
            str(SEED),
            "--coverage",
            "--no-guidance",
        ]
    )
    folder = tmp_path / "bingo"
    # The same game, played alongside, tells which command an instructed person gives next.
    mirror = bingo.simulator()
    observation = mirror.reset(seed=SEED, players=bingo.default_players, coverage=True)
    targeted = 0
    try:
        terminal.wait_for("set up a game")
        terminal.type("\r")
        terminal.wait_for("Steps · 0")
        for step in range(STEPS):
            command = bingo.instructed(observation)
            typed = keys[command.behavior]
            if command.target is not None:
                typed += str(observation.user(command.target).seat + 1)
                targeted += 1
            terminal.type(typed)
            wait_for_steps(folder, step + 1, terminal)
            observation = mirror.apply(command).observation
    finally:
        terminal.kill()
    assert targeted >= 2  # the game went to players and helped them, not only calls
    (path,) = folder.glob("*.jsonl")
    killed = load_trajectory(path)
    assert len(killed) == STEPS and not killed.complete

    async def resume():
        app = TeachingApp("bingo", data_root=tmp_path, options=StartOptions(guided=False))
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            assert isinstance(app.screen, ConfirmDialog)
            assert f"stopped after {STEPS} steps" in app.screen.question
            await pilot.press("y")
            assert isinstance(app.screen, DemonstrateScreen)
            demo = app.session.demonstration
            assert len(demo.steps) == STEPS
            assert demo.observation == observation and demo.world == mirror.world
            following = bingo.instructed(observation)
            await pilot.press(keys[following.behavior])
            if following.target is not None:
                await pilot.press(str(observation.user(following.target).seat + 1))
        assert len(load_trajectory(path)) == STEPS + 1

    asyncio.run(resume())
