"""What the app knows about the activity being taught: folder, keys, policy and current game.

No Textual here: the app, its screens and the benchmarks share this state.
"""

import secrets
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from facilitator.activity import Activity
from facilitator.models import Trajectory
from facilitator.tui.commands import assign_keys
from facilitator.tui.datafolder import ActivityFolder
from facilitator.tui.demonstration import Demonstration, SessionSettings
from facilitator.tui.guidance import Guidance

if TYPE_CHECKING:
    from facilitator.policy import Policy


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

    def __post_init__(self) -> None:
        self.repertoire = self.activity.repertoire()
        self.keys = assign_keys(self.repertoire)
        self.guidance.enabled = self.options.guided

    def settings(self) -> SessionSettings:
        """The set-up to show first: the command line's values, or the activity's defaults."""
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
        self.guidance = Guidance(enabled=guided, policy=self.policy)
        return self.demonstration

    def resume(self, path: Path) -> Demonstration:
        """Carry on the unfinished game recorded in ``path``."""
        self.close()
        self.demonstration = Demonstration.resume(self.activity, self.folder, path)
        self.guidance = Guidance(
            enabled=self.options.guided,
            policy=self.policy,
            earlier=len(self.demonstration.steps),
        )
        return self.demonstration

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
