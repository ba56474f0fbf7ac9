"""Where the teaching app keeps demonstrations and policies: one folder per activity.

The data root is ``--data DIR``, else ``$XDG_DATA_HOME/facilitator``, else
``~/.local/share/facilitator``. Inside it, ``<activity>/`` holds one ``*.jsonl`` trajectory
per demonstrated game and ``policy.json``, the policy last learned in the Teach screen.
"""

import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from facilitator.activity import Activity
from facilitator.errors import DataFileError, FacilitatorError
from facilitator.models import Trajectory, TrajectoryHeader
from facilitator.recording import TRAJECTORY_SUFFIX, load_trajectory

if TYPE_CHECKING:
    from facilitator.policy import Policy

#: The file the Teach screen saves its policy to, inside the activity folder.
POLICY_FILE = "policy.json"
#: The policy the last one learned replaced.
PREVIOUS_POLICY_FILE = "policy.previous.json"


def default_data_root() -> Path:
    """``$XDG_DATA_HOME/facilitator``, or ``~/.local/share/facilitator`` without it."""
    base = os.environ.get("XDG_DATA_HOME", "").strip()
    root = Path(base) if base else Path.home() / ".local" / "share"
    return root / "facilitator"


@dataclass(frozen=True)
class Recording:
    """One trajectory file as the Teach screen lists it.

    ``trajectory`` is None when the file cannot be read; ``problem`` then says why, in one line.
    """

    path: Path
    trajectory: Trajectory | None
    problem: str | None = None

    @property
    def header(self) -> TrajectoryHeader | None:
        """The file's header, when it could be read."""
        return None if self.trajectory is None else self.trajectory.header

    @property
    def steps(self) -> int:
        """Steps recorded (0 for an unreadable file)."""
        return 0 if self.trajectory is None else len(self.trajectory)

    @property
    def complete(self) -> bool:
        """True once the demonstration reached its end line."""
        return self.trajectory is not None and self.trajectory.complete


class ActivityFolder:
    """The data folder of one activity: its demonstrations and its policy."""

    def __init__(self, root: Path, activity: Activity) -> None:
        self.root = Path(root)
        self.activity = activity
        self.path = self.root / activity.name

    @property
    def policy_path(self) -> Path:
        """Where the learned policy is saved."""
        return self.path / POLICY_FILE

    def ensure(self) -> Path:
        """Create the folder if needed; one clear error if that is impossible."""
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise FacilitatorError(
                f"{self.path}: cannot create the data folder ({exc.strerror or exc}); "
                "choose another with --data DIR"
            ) from None
        if not os.access(self.path, os.W_OK):
            raise FacilitatorError(
                f"{self.path}: the data folder is not writable; choose another with --data DIR"
            )
        return self.path

    def trajectory_files(self) -> list[Path]:
        """The activity's trajectory files, oldest name first."""
        if not self.path.is_dir():
            return []
        return sorted(p for p in self.path.glob(f"*{TRAJECTORY_SUFFIX}") if p.is_file())

    def recordings(self) -> list[Recording]:
        """Every trajectory file, read and checked; unreadable ones carry their problem."""
        return [self.read(path) for path in self.trajectory_files()]

    def read(self, path: Path) -> Recording:
        """One trajectory file as a :class:`Recording`."""
        with warnings.catch_warnings():
            # A last line cut short by a crash is expected here; the steps before it count.
            warnings.simplefilter("ignore")
            try:
                trajectory = load_trajectory(path, self.activity.observation_type)
            except FacilitatorError as exc:
                return Recording(path, None, str(exc))
        if trajectory.header.activity != self.activity.name:
            return Recording(
                path,
                None,
                f"{path}: a {trajectory.header.activity} demonstration, not {self.activity.name}",
            )
        return Recording(path, trajectory)

    def unfinished(self) -> list[Recording]:
        """Demonstrations that stopped before the game ended and hold steps to resume from."""
        return [
            r
            for r in self.recordings()
            if r.trajectory is not None and not r.complete and r.steps > 0
        ]

    def new_trajectory_path(self, header: TrajectoryHeader) -> Path:
        """A fresh file name for a demonstration: when, who and which seed, never reused."""
        who = re.sub(r"[^A-Za-z0-9]+", "-", header.demonstrator).strip("-").lower() or "staff"
        stem = f"{header.created:%Y%m%d-%H%M%S}-{who}-seed{header.seed}"
        path = self.path / f"{stem}{TRAJECTORY_SUFFIX}"
        number = 2
        while path.exists():
            path = self.path / f"{stem}-{number}{TRAJECTORY_SUFFIX}"
            number += 1
        return path

    def load_policy(self) -> "Policy | None":
        """The saved policy, or None if none was learned yet. A broken file raises one line."""
        from facilitator.policy import Policy

        if not self.policy_path.exists():
            return None
        return Policy.load(self.policy_path, self.activity)

    @property
    def previous_policy_path(self) -> Path:
        """Where the policy a new one replaced is kept, so that learning again loses nothing."""
        return self.policy_path.with_name(PREVIOUS_POLICY_FILE)

    def save_policy(self, policy: "Policy") -> Path:
        """Save ``policy`` (atomically) as the activity's policy and return the path.

        The policy it replaces, if any, is kept as :attr:`previous_policy_path`.
        """
        from facilitator.jsonio import atomic_write_bytes

        try:
            # Copied, not moved: should the new one fail to save, the old one is still there.
            if self.policy_path.is_file():
                atomic_write_bytes(self.previous_policy_path, self.policy_path.read_bytes())
            policy.save(self.policy_path)
        except OSError as exc:
            raise DataFileError(
                f"{self.policy_path}: cannot write ({exc.strerror or exc})"
            ) from None
        return self.policy_path
