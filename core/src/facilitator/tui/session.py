"""What the app knows about the activity being taught: folder, keys, policy and current game.

No Textual here: the app, its screens and the benchmarks share this state. Besides the game,
the session keeps the guidance counts of an unfinished game beside its file (so a resumed game
carries on counting), the set-up of the last game (offered again for the next one), and the
app's :class:`MessageLog`, the history of every message shown.
"""

import json
import os
import secrets
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Literal, get_args

from facilitator.activity import Activity
from facilitator.models import Command, Trajectory
from facilitator.tui.commands import assign_keys
from facilitator.tui.datafolder import ActivityFolder
from facilitator.tui.demonstration import Demonstration, SessionSettings
from facilitator.tui.guidance import Guidance, Outcome

if TYPE_CHECKING:
    from facilitator.policy import Decision, Policy

#: What a message is: a note (what happened), or an error (what could not be done, and why).
MessageKind = Literal["note", "error"]


@dataclass(frozen=True)
class Message:
    """One message the app showed, with when."""

    text: str
    kind: MessageKind = "note"
    at: datetime = field(default_factory=datetime.now)


@dataclass
class MessageLog:
    """Every message the app showed this session, oldest first (the newest few hundred)."""

    keep: int = 500
    messages: list[Message] = field(default_factory=list)

    def add(self, text: str, kind: MessageKind = "note") -> Message:
        """Keep ``text``; the oldest message goes once there are more than ``keep``."""
        message = Message(text, kind)
        self.messages.append(message)
        del self.messages[: -self.keep]
        return message

    def matching(self, words: str) -> list[Message]:
        """The messages holding every one of ``words`` (any case), oldest first."""
        wanted = words.lower().split()
        return [m for m in self.messages if all(w in m.text.lower() for w in wanted)]


def counts_path(trajectory: Path) -> Path:
    """Where the guidance counts of the unfinished game recorded in ``trajectory`` are kept."""
    return trajectory.with_name(trajectory.name + ".counts.json")


def _read_counts(path: Path, steps: int) -> list[Outcome]:
    """The outcomes saved beside a game, at most ``steps``; none if the file is missing or bad.

    The counts are a convenience: a file that cannot be read costs only the counts.
    """
    try:
        outcomes = json.loads(path.read_text(encoding="utf-8")).get("outcomes")
    except (OSError, ValueError, AttributeError):
        return []
    known = set(get_args(Outcome))
    if not isinstance(outcomes, list) or not all(o in known for o in outcomes):
        return []
    return outcomes[:steps]


def new_seed() -> int:
    """A fresh random seed, small enough to read out and type again."""
    return secrets.randbelow(100_000)


@dataclass
class StartOptions:
    """Set-up values given on the command line; staff can still change them on screen."""

    demonstrator: str = "staff"
    players: int | None = None
    names: tuple[str, ...] | None = None
    coverage: bool = False
    seed: int | None = None
    guided: bool = True


@dataclass
class ActivitySession:
    """The activity being taught and everything the screens share about it."""

    activity: Activity
    folder: ActivityFolder
    options: StartOptions
    panel_factories: Mapping[str, Callable[[], object]] = field(default_factory=dict)
    demonstration: Demonstration | None = None
    guidance: Guidance = field(default_factory=Guidance)
    #: The policy learned last (in the Teach screen, or loaded from the data folder).
    policy: "Policy | None" = None
    #: The set-up of the game started or resumed last, offered again (with a new seed).
    last: SessionSettings | None = None
    #: Whether guidance was on in that game.
    guided: bool | None = None
    #: Every message shown, for the message history (the app shares its own).
    messages: MessageLog = field(default_factory=MessageLog)

    def __post_init__(self) -> None:
        self.repertoire = self.activity.repertoire()
        self.keys = assign_keys(self.repertoire)
        self.guidance.enabled = self.options.guided

    def settings(self) -> SessionSettings:
        """The set-up to show first: the last game's (with a new seed, for a new game), else the
        command line's values, else the activity's defaults."""
        if self.last is not None:
            return self.last.model_copy(update={"seed": new_seed()})
        o = self.options
        return SessionSettings(
            demonstrator=o.demonstrator,
            players=o.players or (len(o.names) if o.names else self.activity.default_players),
            names=o.names,
            coverage=o.coverage,
            seed=new_seed() if o.seed is None else o.seed,
        )

    def start(self, settings: SessionSettings, guided: bool) -> Demonstration:
        """Begin a new game (the previous one, if unfinished, stays resumable)."""
        self.close()
        self.demonstration = Demonstration(self.activity, self.folder, settings)
        self.guidance = Guidance(enabled=guided, policy=self.policy, activity=self.activity)
        self.last, self.guided = settings, guided
        return self.demonstration

    def resume(self, path: Path) -> Demonstration:
        """Carry on the unfinished game recorded in ``path``, counting on from its saved counts."""
        self.close()
        demo = Demonstration.resume(self.activity, self.folder, path)
        self.demonstration = demo
        steps = len(demo.steps)
        outcomes = _read_counts(counts_path(path), steps)
        guided = self.options.guided if self.guided is None else self.guided
        self.guidance = Guidance(
            enabled=guided,
            policy=self.policy,
            outcomes=outcomes,
            earlier=steps - len(outcomes),
            activity=self.activity,
        )
        self.last, self.guided = demo.settings, guided
        return demo

    def record(self, command: Command, proposal: "Decision | None") -> Outcome:
        """Count a command given while ``proposal`` was shown, and keep the counts on disk."""
        outcome = self.guidance.record(command, proposal)
        self._save_counts()
        return outcome

    def undo(self) -> None:
        """Forget the count of the step taken back."""
        self.guidance.undo()
        self._save_counts()

    def _save_counts(self) -> None:
        """Write the counts beside the game's file (atomically), or drop them once it is saved."""
        demo = self.demonstration
        if demo is None or demo.path is None:
            return
        path = counts_path(demo.path)
        try:
            if demo.finished:
                path.unlink(missing_ok=True)
                return
            partial = path.with_name(path.name + ".part")
            partial.write_text(json.dumps({"outcomes": self.guidance.outcomes}), encoding="utf-8")
            os.replace(partial, path)
        except OSError:
            pass  # the counts are a convenience; the game itself is already on disk

    def finished(self) -> None:
        """The game was saved as complete: its counts are no longer needed beside it."""
        self._save_counts()

    def other_demonstrations(self) -> list[Trajectory]:
        """Every readable demonstration in the folder but the one being recorded."""
        current = self.demonstration.path if self.demonstration else None
        return [
            r.trajectory
            for r in self.folder.recordings()
            if r.trajectory is not None and r.path != current
        ]

    def close(self) -> None:
        """Stop recording the current game, leaving it resumable if unfinished."""
        if self.demonstration is not None:
            self.demonstration.close()
