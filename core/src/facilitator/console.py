"""Supervising a robot from the terminal: staff type a line, the robot obeys at once.

``p`` pauses, ``r`` resumes, ``s`` (or Ctrl+C, or the end of input) stops, and any command
staff would type in the teaching app ("call a number", "go to Mary") becomes the robot's next
behavior. When the policy is unsure and the session asks for confirmation, Enter or ``y``
accepts its command and a typed command replaces it. Lines are read in a thread, so a stop
reaches the robot while it is in the middle of a behavior.
"""

import queue
import threading
from collections.abc import Callable
from typing import TextIO

from facilitator.errors import FacilitatorError
from facilitator.models import Command, Observation, Repertoire
from facilitator.policy import Decision
from facilitator.supervision import SessionStopped, Supervisor
from facilitator.tui.commands import parse

HELP = "keys: p pause · r resume · s stop · or type a command for the robot to do next"

#: Seconds between checks for a stop while staff are asked to confirm a decision.
_POLL = 0.05


class Console:
    """Reads staff's lines from ``stream`` and turns them into supervision."""

    def __init__(
        self,
        supervisor: Supervisor,
        repertoire: Repertoire,
        stream: TextIO,
        *,
        announce: Callable[[str], None],
        stop_at_end: bool = True,
    ) -> None:
        self.supervisor = supervisor
        self.repertoire = repertoire
        self.stream = stream
        self.announce = announce
        self.stop_at_end = stop_at_end
        self.users: tuple = ()
        self._answers: queue.Queue[str] = queue.Queue()
        self._asking = threading.Event()
        self._thread = threading.Thread(target=self._read, name="staff console", daemon=True)

    def start(self) -> None:
        """Begin reading staff's lines."""
        self._thread.start()

    def watch(self, observation: Observation) -> None:
        """Keep the players known, so typed commands can name them."""
        self.users = observation.users

    def _read(self) -> None:
        for raw in iter(self.stream.readline, ""):
            self._line(raw.strip())
        if self.stop_at_end and not self.supervisor.stopped:
            self.announce("staff input ended: stopping")
            self.supervisor.stop()

    def _line(self, line: str) -> None:
        if self._asking.is_set():
            self._answers.put(line)
            return
        key = line.lower()
        if key in ("p", "pause"):
            self.supervisor.pause()
        elif key in ("r", "resume"):
            self.supervisor.resume()
        elif key in ("s", "stop", "q"):
            self.supervisor.stop()
        elif key in ("?", "h", "help"):
            self.announce(HELP)
        elif line:
            command = self._command(line)
            if command is not None:
                self.supervisor.override(command)

    def _command(self, line: str) -> Command | None:
        try:
            parsed = parse(line, self.repertoire, self.users)
        except FacilitatorError as exc:
            self.announce(f"not understood: {exc}")
            return None
        if parsed.behavior.target == "user" and parsed.target is None:
            self.announce(f"{parsed.behavior.title} needs a player: add a name or a number")
            return None
        return Command(behavior=parsed.behavior.name, target=parsed.target)

    def ask(self, question: str) -> bool:
        """A yes/no question to staff (has the robot been moved?); True for yes."""
        answer = self._answer(f"{question} [Enter or y: yes · n: no]")
        return answer.lower() in ("", "y", "yes")

    def _answer(self, prompt: str) -> str:
        """Ask ``prompt``; the next line staff type is the answer. A stop ends the wait."""
        # Open the question before it is shown, so a quick answer is not taken for a command.
        self._asking.set()
        self.announce(prompt)
        try:
            while True:
                try:
                    return self._answers.get(timeout=_POLL)
                except queue.Empty:
                    if self.supervisor.stopped:
                        raise SessionStopped from None
        finally:
            self._asking.clear()

    def confirm(self, observation: Observation, decision: Decision) -> Command | None:
        """Ask staff about an unsure decision; their command, or None to accept it."""
        self.watch(observation)
        while True:
            answer = self._answer("Enter or y: do it · or type the right command")
            if answer.lower() in ("", "y", "yes"):
                return None
            if answer.lower() in ("s", "stop"):
                self.supervisor.stop()
                raise SessionStopped
            command = self._command(answer)
            if command is not None:
                return command
