"""Staff's hold on a robot running an activity: pause, resume, stop, override, confirm.

A :class:`Supervisor` is shared between whoever watches the robot (a key reader on the
terminal, a test) and the robot stack. Stopping always works: it calls the robot's stop hooks
at once, from the thread that asked, so motion halts while the loop may still be inside a
behavior. Pausing holds the robot before its next behavior and halts a drive in progress; a
sensor that goes silent pauses it too, with the reason, and its return resumes it.
"""

import threading
import time
from collections.abc import Callable

from facilitator.models import Command


class SessionStopped(Exception):
    """Staff stopped the session; the loop unwinds and the recording keeps every step."""


class Supervisor:
    """Pause, resume, stop and override, safe to call from any thread."""

    def __init__(self, *, announce: Callable[[str], None] = print, attended: bool = True) -> None:
        self.announce = announce
        #: False when nobody watches (a simulated room in CI): a pause nothing can lift ends
        #: the session instead of waiting for ever.
        self.attended = attended
        self._lock = threading.Lock()
        self._running = threading.Event()
        self._running.set()
        #: Set while paused, for drivers that wait on an event.
        self.pause_event = threading.Event()
        #: Set once stopped, for drivers that wait on an event.
        self.stop_event = threading.Event()
        self._stopped = self.stop_event
        self._reason = ""
        self._override: Command | None = None
        self._on_stop: list[Callable[[], None]] = []
        self._on_pause: list[Callable[[], None]] = []

    # --- hooks the robot stack registers ----------------------------------------------------

    def on_stop(self, hook: Callable[[], None]) -> None:
        """Call ``hook`` (halt the motors, silence the voice) the moment staff stop."""
        self._on_stop.append(hook)

    def on_pause(self, hook: Callable[[], None]) -> None:
        """Call ``hook`` (halt a drive in progress) the moment the robot is paused."""
        self._on_pause.append(hook)

    # --- what staff do ----------------------------------------------------------------------

    def stop(self) -> None:
        """End the session now: halt everything and unwind the loop."""
        self._stopped.set()
        self._running.set()  # wake anything waiting for a resume, so it sees the stop
        for hook in self._on_stop:
            hook()

    def pause(self, reason: str = "paused by staff") -> None:
        """Hold the robot before its next behavior; a drive in progress halts."""
        with self._lock:
            if not self._running.is_set():
                return
            self._reason = reason
            self._running.clear()
            self.pause_event.set()
        self.announce(f"paused: {reason}")
        for hook in self._on_pause:
            hook()

    def resume(self) -> None:
        """Carry on after a pause."""
        with self._lock:
            if self._running.is_set() or self._stopped.is_set():
                return
            self._reason = ""
            self.pause_event.clear()
            self._running.set()
        self.announce("resumed")

    def override(self, command: Command) -> None:
        """Have the robot perform ``command`` next instead of what the policy decides."""
        with self._lock:
            self._override = command
        self.announce(f"next: {command} (staff)")

    # --- what the robot stack asks ----------------------------------------------------------

    @property
    def stopped(self) -> bool:
        """True once staff stopped the session."""
        return self._stopped.is_set()

    @property
    def paused(self) -> bool:
        """True while the robot is held."""
        return not self._running.is_set()

    @property
    def reason(self) -> str:
        """Why the robot is paused ('' when it is not)."""
        return self._reason

    def check(self) -> None:
        """Raise :class:`SessionStopped` once staff stopped the session."""
        if self._stopped.is_set():
            raise SessionStopped

    def hold(
        self,
        *,
        poll: float = 0.05,
        until: Callable[[], bool] | None = None,
        limit: float | None = None,
    ) -> None:
        """Wait while paused; ``until`` (a sensor back, say) may resume by itself.

        Raises :class:`SessionStopped` if staff stop meanwhile. Unattended, a pause that no
        ``until`` can lift, or that lasts past ``limit`` seconds, stops the session.
        """
        deadline = None if limit is None else time.monotonic() + limit
        while not self._running.wait(poll):
            if until is not None and until():
                self.resume()
                break
            late = deadline is not None and time.monotonic() >= deadline
            if not self.attended and (until is None or late):
                self.announce(f"nobody can resume ({self._reason}): stopping")
                self.stop()
        self.check()

    def take_override(self) -> Command | None:
        """The command staff asked for next, once; None if they asked for none."""
        with self._lock:
            command, self._override = self._override, None
        return command
