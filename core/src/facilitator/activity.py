"""The activity contract every plugin fulfils.

An activity supplies its behavior repertoire, a simulator factory, a state extractor, the
instructed rules a scripted demonstrator follows, the labels of the paper's Table I, and the
perception it offers on real sensors. :func:`facilitator.testing.check_activity` checks an
implementation against this contract.

The contract is generic over the activity's observation type, as Gymnasium's
``Env[ObsType, ActType]``: a plugin writes ``class BingoActivity(Activity[BingoObservation])``
with a ``Simulator[BingoObservation]`` and a ``StateExtractor[BingoObservation]``, and its
``instructed(self, observation: BingoObservation)`` overrides the base's exactly.
"""

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Generic

from facilitator.errors import FacilitatorError
from facilitator.features import StateExtractor
from facilitator.limits import MAX_PLAYERS
from facilitator.models import (
    Command,
    Event,
    FrozenModel,
    Observation,
    ObsT,
    Repertoire,
    WorldState,
)

if TYPE_CHECKING:
    from facilitator.memory import RobotMemory
    from facilitator.options import ActivityOption
    from facilitator.perception import Perception
    from facilitator.situations import SituationTable


class StepResult(Generic[ObsT]):
    """What one command did: the new world state, what the robot now observes, what happened.

    ``world`` may be given as a function that builds the world state: it then runs the first
    time ``world`` is read, so a loop that needs only observations (a policy facilitating a
    thousand games) never pays for ground-truth snapshots. A result cannot be changed.
    """

    __slots__ = ("_world", "events", "observation")
    _world: "WorldState | Callable[[], WorldState]"
    observation: ObsT
    events: tuple[Event, ...]

    def __init__(
        self,
        *,
        world: WorldState | Callable[[], WorldState],
        observation: ObsT,
        events: Iterable[Event] = (),
    ) -> None:
        object.__setattr__(self, "_world", world)
        object.__setattr__(self, "observation", observation)
        object.__setattr__(self, "events", tuple(events))

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"a StepResult cannot be changed (tried to set {name!r})")

    @property
    def world(self) -> WorldState:
        """The world state after the command."""
        world = self._world
        if not isinstance(world, WorldState):
            world = world()
            object.__setattr__(self, "_world", world)
        return world

    @property
    def done(self) -> bool:
        """True once the activity has ended."""
        return self.observation.done

    def __repr__(self) -> str:
        return f"StepResult(observation={self.observation!r}, events={self.events!r})"


class StateLabel(FrozenModel):
    """The columns of the paper's Table I that describe a situation (not the behavior)."""

    activity_state: str
    assistance_request: str
    user_activity_state: str


class TableRow(FrozenModel):
    """A row of Table I: a situation and the behavior expected in it."""

    label: StateLabel
    expected_behavior: str


class Simulator(ABC, Generic[ObsT]):
    """The activity simulator: models of the robot, the users and the activity.

    ``reset`` is deterministic for a seed: the same seed, players and options give the same
    game, event for event, whatever commands are applied.
    """

    @abstractmethod
    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> ObsT:
        """Start a new game and return the first observation.

        ``coverage`` asks for a game in which every situation the activity knows occurs.
        """

    @abstractmethod
    def apply(self, command: Command) -> StepResult[ObsT]:
        """Perform ``command`` and advance the world by one discrete step."""

    @property
    @abstractmethod
    def world(self) -> WorldState:
        """The current ground truth."""

    @abstractmethod
    def observe(self) -> ObsT:
        """What the robot's sensors perceive of the current world state."""


class Activity(ABC, Generic[ObsT]):
    """A group activity a robot can learn from demonstration and then facilitate.

    ``ObsT`` is the activity's observation type, which :attr:`observation_type` names at run
    time; every hook that takes or gives an observation uses it.
    """

    #: Short id used on the command line and in files, e.g. ``"bingo"``.
    name: ClassVar[str]
    #: Human title, e.g. ``"Bingo"``.
    title: ClassVar[str]
    #: One sentence for staff choosing an activity.
    summary: ClassVar[str] = ""
    #: The observation class the simulator and the perception hooks both produce.
    observation_type: ClassVar[type[Observation]] = Observation
    #: The number of players the activity is designed for.
    default_players: ClassVar[int] = 4
    #: The most players a game may have: every command and the teaching app refuse more. At
    #: most :data:`facilitator.limits.MAX_PLAYERS` (12), which is also the default.
    max_players: ClassVar[int] = MAX_PLAYERS
    #: The activity's Table I as data, from which :meth:`instructed`, :meth:`label` and
    #: :meth:`table_rows` follow; an activity may override those three instead.
    situations: ClassVar["SituationTable[Any] | None"] = None

    @property
    @abstractmethod
    def version(self) -> str:
        """Version of the plugin distribution that supplies the activity."""

    @abstractmethod
    def repertoire(self) -> Repertoire:
        """The robot behaviors this activity uses."""

    @abstractmethod
    def simulator(self) -> Simulator[ObsT]:
        """A fresh simulator; call ``reset`` on it before use."""

    @abstractmethod
    def extractor(self) -> StateExtractor[ObsT]:
        """The state extractor whose features the learner splits on."""

    def instructed(self, observation: ObsT) -> Command:
        """What a person instructed in the activity would do here (the paper's Table I).

        Decides only from what the robot can observe, so a policy can match it exactly. By
        default the first situation of :attr:`situations` that holds decides.
        """
        return self._situations().instructed(observation)

    def label(self, observation: ObsT) -> StateLabel:
        """The Table I situation of ``observation``; by default from :attr:`situations`."""
        return self._situations().label(observation)

    def table_rows(self) -> tuple[TableRow, ...]:
        """Every row of Table I, in the paper's order; by default from :attr:`situations`."""
        return self._situations().table_rows()

    def _situations(self) -> "SituationTable[ObsT]":
        if self.situations is None:
            raise FacilitatorError(
                f"activity {self.name!r} has no situation table: set its 'situations' to a "
                "facilitator.situations.SituationTable, or override instructed, label and "
                "table_rows"
            )
        return self.situations

    def options(self) -> tuple["ActivityOption", ...]:
        """The options staff may give the activity on the command line (none by default).

        Every command that sets up games (``demo``, ``facilitate``, ``experiment``, ``teach``,
        ``run``) offers them as ``--NAME VALUE`` and hands the values to
        :meth:`with_options`: Trivia's ``--questions FILE`` names staff's own question bank.
        """
        return ()

    def with_options(self, values: Mapping[str, str]) -> "Activity[ObsT]":
        """The activity set up with the values of :meth:`options` given, by option name.

        Values come as typed; a bad one is one :class:`FacilitatorError` naming the option.
        An empty mapping leaves the activity as it is; the default, for an activity without
        options, refuses any.
        """
        if values:
            raise FacilitatorError(
                f"activity {self.name!r} takes no options, got {', '.join(sorted(values))}"
            )
        return self

    def perception(self) -> "Perception[ObsT] | None":
        """The activity's perception hooks for real sensors (see :mod:`facilitator.perception`),
        or None if it has none yet."""
        return None

    def robot_memory(self) -> "RobotMemory[ObsT] | None":
        """What the robot remembers of its own actions when it runs the activity on sensors
        (see :mod:`facilitator.memory`), or None if the activity cannot run on a robot yet."""
        return None
