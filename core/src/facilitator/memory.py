"""The robot's own memory of a game: the half of the observation no sensor supplies.

On a real robot the observation the policy decides from has two parts. One is what the robot
itself did — for a game like Bingo the numbers it drew and called, whether it greeted, how
long since its last joke, the winner it celebrated — and where its navigation put it. The
activity supplies that part through a :class:`RobotMemory`, updated from each performed
command. The other part is what perception reads now (the players' materials, their
assistance requests); :meth:`RobotMemory.sense` folds it in. Together they give exactly the
activity's observation type, so a policy learned in simulation runs on the robot unchanged.

A memory is pure bookkeeping: no camera, driver or simulator is touched here.
"""

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Generic, Literal

from pydantic import Field

from facilitator.models import Command, FrozenModel, Observation, ObsT
from facilitator.perception import Perception, RequestReading, StateReading


class NavigationGoal(FrozenModel):
    """Where a command sends the robot: the seat of a user, or the front of the room."""

    kind: Literal["seat", "front"]
    seat: int | None = Field(default=None, ge=0)
    user: str | None = None

    def __str__(self) -> str:
        return "the front of the room" if self.kind == "front" else f"seat {self.seat}"


class Performance(FrozenModel):
    """What the robot does for one command, as its memory works it out before doing it.

    ``speech`` is the behavior's speech template filled in (the number drawn, the target's
    name) from ``fields``, which fill the display's caption too; ``goal`` is where to drive, if
    anywhere; ``observation`` is the robot's own part of the next observation (the players'
    part is carried over until perception updates it).
    """

    speech: str
    fields: dict[str, str] = Field(default_factory=dict)
    goal: NavigationGoal | None = None
    observation: Observation


class RobotMemory(ABC, Generic[ObsT]):
    """What an activity's robot remembers of its own actions, game after game.

    ``start`` opens a game from the session's seed (a robot draws its own calls reproducibly
    from it); ``perform`` works out one command before the drivers carry it out; ``sense``
    folds perception's readings into the observation after the behavior has finished. The
    readings are taken with the observation the memory built (the activity's reader gets it,
    see :class:`facilitator.perception.StateReader`), so what the robot did decides how its
    camera's view is judged. ``ObsT`` is the activity's observation type:
    ``class BingoMemory(RobotMemory[BingoObservation])``.
    """

    @abstractmethod
    def start(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> ObsT:
        """The first observation of a game: players seated, nothing done, nothing sensed yet.

        ``coverage`` opens the game a simulated room stages with every situation, should the
        activity draw its robot's part of it differently.
        """

    @abstractmethod
    def perform(self, observation: ObsT, command: Command) -> Performance:
        """What ``command`` means in ``observation``: the speech, the goal, the robot's update.

        Raises :class:`facilitator.errors.FacilitatorError` for a command the activity does
        not know, or one aimed at nobody or at a player who is not there.
        """

    def sense(
        self,
        observation: ObsT,
        perception: Perception[ObsT],
        *,
        states: StateReading | None = None,
        requests: RequestReading | None = None,
    ) -> ObsT:
        """``observation`` with what the sensors read now.

        By default every reading counts (see :meth:`Perception.observe`); an activity whose
        robot only looks at some materials (the card of the player it is helping) narrows it.
        """
        return perception.observe(observation, states=states, requests=requests)
