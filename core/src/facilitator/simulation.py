"""A base for activity simulators: the part of ``apply`` every activity would write alike.

:class:`BaseSimulator` checks each command against the activity's repertoire and the players
in the game, refuses commands once the game has ended, counts steps and stops a game that runs
past its step cap (a looping policy) with a ``timeout`` event, and says the behavior's speech
template filled in. A subclass writes only how the world changes (:meth:`BaseSimulator.perform`),
what fills its speech templates, and the usual ``reset`` and ``world``; the observation is
built from the world by name (:meth:`facilitator.models.Observation.from_world`).

:func:`command_target` is the same check on its own, for code that performs commands without
a simulator (a robot's memory of its own game).
"""

from abc import abstractmethod
from collections.abc import Callable, Sequence
from typing import ClassVar, Generic, Protocol, cast

# typing's own TypeVar takes a default only from Python 3.13; pydantic depends on this module.
from typing_extensions import TypeVar

from facilitator.activity import Simulator, StepResult
from facilitator.errors import FacilitatorError
from facilitator.models import Command, Event, Observation, Repertoire, UserState, WorldState

#: The ``kind`` of the event that says a game was stopped at the step cap.
TIMEOUT = "timeout"


class Participant(Protocol):
    """What the base needs of a simulated user: an id commands aim at and a name to say."""

    @property
    def id(self) -> str:
        """The id a command's target names."""
        ...

    @property
    def name(self) -> str:
        """The name the robot says."""
        ...


UserT = TypeVar("UserT", bound=Participant)
#: The simulator's observation type; ``BaseSimulator[User]`` alone means plain observations.
SimObsT = TypeVar("SimObsT", bound=Observation, default=Observation)


def command_target(command: Command, repertoire: Repertoire, user_ids: Sequence[str]) -> str | None:
    """The id of the user ``command`` is aimed at, or None for a behavior without a target.

    Raises one clear :class:`FacilitatorError` for an unknown behavior, a target given to a
    behavior that takes none, or a missing or unknown target.
    """
    if command.behavior not in repertoire.names:
        raise FacilitatorError(
            f"unknown behavior {command.behavior!r}; known: {', '.join(repertoire.names)}"
        )
    if repertoire.get(command.behavior).target != "user":
        if command.target is not None:
            raise FacilitatorError(f"{command.behavior} takes no target, got {command.target!r}")
        return None
    if command.target in user_ids:
        return command.target
    raise FacilitatorError(
        f"{command.behavior} needs a target player, one of {', '.join(user_ids)}; "
        f"got {command.target!r}"
    )


class BaseSimulator(Simulator[SimObsT], Generic[UserT, SimObsT]):
    """A simulator whose ``apply`` checks, counts, speaks and caps; subclasses say the rest.

    A subclass gives :attr:`repertoire` and :attr:`observation_type`, implements
    :meth:`users`, :meth:`perform`, ``reset`` (calling :meth:`start` first) and ``world``, and
    may override :meth:`sees`, :meth:`observe`, :meth:`speech_fields` and :meth:`snapshot`. It
    reads :attr:`k` for the step count and sets :attr:`done` when its game ends. It is generic
    over its users' type and its observation type:
    ``class BingoSimulator(BaseSimulator[Player, BingoObservation])``.
    """

    #: The behaviors commands are checked against.
    repertoire: ClassVar[Repertoire]
    #: The observation type the default :meth:`observe` builds from :attr:`world`.
    observation_type: ClassVar[type[Observation]] = Observation
    #: A game that has not ended after this many steps is stopped: a policy is looping.
    max_steps: ClassVar[int] = 1000

    #: Steps applied since the game started.
    k: int = 0
    #: True once the game has ended; a subclass sets it when its game ends.
    done: bool = False

    def start(self) -> None:
        """Zero the step count and open a new game; ``reset`` calls it before dealing."""
        self.k = 0
        self.done = False

    @abstractmethod
    def users(self) -> Sequence[UserT]:
        """The users in the current game, in seat order."""

    @abstractmethod
    def perform(self, command: Command, target: UserT | None) -> list[Event]:
        """Change the world for ``command`` (already checked, aimed at ``target``).

        Runs after the step is counted and the speech is said; returns what happened.
        """

    def speech_fields(self, command: Command, target: UserT | None) -> dict[str, str]:
        """The values the behavior's speech template is filled in with, before it is performed.

        By default only ``target``: the target user's name, or empty.
        """
        return {"target": target.name if target is not None else ""}

    def sees(self, world: WorldState, user: UserState) -> bool:
        """Whether the robot can see ``user``'s activity state in ``world``.

        By default it sees every user whose ``visible`` is true; Bingo sees a card only beside
        a player who asked for help.
        """
        return user.visible

    def observe(self) -> SimObsT:
        """What the robot perceives of :attr:`world`: :meth:`Observation.from_world` of
        :attr:`observation_type`, each user's state hidden where :meth:`sees` says so."""
        world = self.world
        observation = self.observation_type.from_world(
            world, seen=lambda user: self.sees(world, user)
        )
        return cast(SimObsT, observation)

    def snapshot(self) -> WorldState | Callable[[], WorldState]:
        """The world state after a step, or a function that builds it (see StepResult)."""
        return self.world

    def apply(self, command: Command) -> StepResult[SimObsT]:
        """Check ``command``, say it, perform it and return the new world, observation, events."""
        if self.done:
            raise FacilitatorError("the game has ended; reset the simulator for a new one")
        users = self.users()
        target_id = command_target(command, self.repertoire, [u.id for u in users])
        target = next((u for u in users if u.id == target_id), None)
        self.k += 1
        events = [self._speech(command, target)]
        events += self.perform(command, target)
        if self.k >= self.max_steps and not self.done:
            self.done = True
            events.append(Event(kind=TIMEOUT, text=f"the game was stopped after {self.k} steps"))
        return StepResult(world=self.snapshot(), observation=self.observe(), events=events)

    def _speech(self, command: Command, target: UserT | None) -> Event:
        template = self.repertoire.get(command.behavior).speech
        return Event(kind="speech", text=template.format(**self.speech_fields(command, target)))
