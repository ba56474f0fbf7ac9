"""The fake robot as a child process: started, killed and started again, as tests need."""

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import IO


class FakeRobotProcess:
    """``facilitator ros2 fake`` in a process of its own, logging to ``log``.

    It ends with the process that started it. ``arguments`` are the fake's command-line
    arguments (activity first). The environment, with its ROS domain, is inherited.
    """

    def __init__(self, arguments: list[str], *, log: Path) -> None:
        self.arguments = arguments
        self.log = log
        self.process: subprocess.Popen[bytes] | None = None
        self._out: IO[bytes] | None = None

    def start(self) -> None:
        """Start the fake robot (again, after :meth:`kill`)."""
        if self.running:
            return
        self._out = open(self.log, "ab")  # noqa: SIM115 - closed by stop()/kill()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "facilitator.cli.main", "ros2", "fake", *self.arguments,
             "--parent", str(os.getpid())],
            stdin=subprocess.DEVNULL, stdout=self._out, stderr=subprocess.STDOUT,
        )  # fmt: skip

    @property
    def running(self) -> bool:
        """Whether the process is alive."""
        return self.process is not None and self.process.poll() is None

    def kill(self) -> None:
        """Kill it at once (SIGKILL), as a crash or a pulled plug would."""
        if self.process is not None and self.running:
            self.process.kill()
            self.process.wait(timeout=10)
        self._close_log()

    def stop(self, timeout: float = 5.0) -> None:
        """Ask it to end (SIGTERM), then kill it if it has not within ``timeout`` seconds."""
        if self.process is not None and self.running:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=10)
        self._close_log()

    def _close_log(self) -> None:
        if self._out is not None:
            self._out.close()
            self._out = None
