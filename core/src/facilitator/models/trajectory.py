"""Demonstration trajectories T = {b¹, s_a¹} → {b², s_a²} → … with their metadata.

A trajectory records the raw observation of every step, not only extracted features, so an
improved state extractor can still learn from old demonstrations.
"""

from datetime import UTC, datetime
from typing import Final, Literal, Self

from pydantic import Field, SerializeAsAny, model_validator

from facilitator.limits import MAX_COUNT, MAX_PLAYERS
from facilitator.models.base import FrozenModel
from facilitator.models.commands import Command
from facilitator.models.state import Observation

TRAJECTORY_FORMAT: Final = "facilitator.trajectory"
TRAJECTORY_VERSION: Final = 1


def utc_now() -> datetime:
    """The current time in UTC, to the second."""
    return datetime.now(UTC).replace(microsecond=0)


class TrajectoryHeader(FrozenModel):
    """Who demonstrated which activity, how the game was set up, and when."""

    kind: Literal["header"] = "header"
    format: Literal["facilitator.trajectory"] = TRAJECTORY_FORMAT
    version: Literal[1] = TRAJECTORY_VERSION
    activity: str
    plugin_version: str
    demonstrator: str
    # A seed numpy accepts as it is, whatever its sign; no game needs a larger one.
    seed: int = Field(ge=-(2**63), lt=2**63)
    players: int = Field(ge=1, le=MAX_PLAYERS)
    coverage: bool = False
    created: datetime = Field(default_factory=utc_now)


class Step(FrozenModel):
    """One demonstrated step: the observation the demonstrator saw and the command given.

    ``override`` marks a step of a robot session where staff replaced the policy's command:
    a correction made on the robot, which ``facilitator learn`` learns from like any step.
    A command's target is one of the observed users.
    """

    kind: Literal["step"] = "step"
    index: int = Field(ge=0, le=MAX_COUNT)
    # An activity's observation subclass must keep its own fields when the step is written.
    observation: SerializeAsAny[Observation]
    command: Command
    override: bool = False

    @model_validator(mode="after")
    def _target_is_a_user(self) -> Self:
        target = self.command.target
        if target is not None and target not in self.observation.user_ids:
            raise ValueError(
                f"command.target: {target!r} is not one of the observed users "
                f"({', '.join(self.observation.user_ids)})"
            )
        return self


class Undo(FrozenModel):
    """A line saying step ``index`` was taken back; the next step reuses its index."""

    kind: Literal["undo"] = "undo"
    index: int = Field(ge=0, le=MAX_COUNT)


class TrajectoryEnd(FrozenModel):
    """The closing line of a finished demonstration."""

    kind: Literal["end"] = "end"
    steps: int = Field(ge=0, le=MAX_COUNT)
    finished: datetime = Field(default_factory=utc_now)


class Trajectory(FrozenModel):
    """A whole demonstration: its header and its steps in order.

    ``complete`` is False for a demonstration that stopped before the activity ended (a crash,
    or a file cut short); its steps are still valid training data.
    """

    header: TrajectoryHeader
    steps: tuple[Step, ...] = ()
    complete: bool = True

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        for position, step in enumerate(self.steps):
            if step.index != position:
                raise ValueError(f"step at position {position} has index {step.index}")
            seen = len(step.observation.users)
            if seen != self.header.players:
                raise ValueError(
                    f"step {position} observes {seen} users, the header says "
                    f"{self.header.players} players"
                )
        return self

    def __len__(self) -> int:
        return len(self.steps)
