"""The interaction system: one episode runner drives every game.

A game is an observation source and a robot backend around a decider::

    source.reset() ─▶ observation ─▶ decider (staff, demonstrator or policy) ─▶ command
          ▲                                                                    │
          └──── backend.perform(command) → outcome (events, next observation) ◀┘

The simulator is one source and backend pair (:class:`SimulatedRobot`); a robot with sensors
is another, whose observation is its own memory of what it did plus what perception reads.
Demonstrating, facilitating, watching in the teaching app, checking a plugin and running on a
robot all go through :class:`Episode`; the loop stops on ``observation.done`` and never
reaches past the backend for the simulator's ground truth.

:class:`InteractionSystem` runs a learned policy this way and scores every step against the
activity's instructed rules, tallied by Table I situation.
"""

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

from facilitator.activity import Activity, Simulator, StateLabel, StepResult
from facilitator.errors import FacilitatorError
from facilitator.models import Behavior, Command, Event, Observation
from facilitator.policy import Decision, Policy
from facilitator.tally import Tally


class Outcome(Protocol):
    """What performing one command did: what happened, and what the robot now observes."""

    @property
    def observation(self) -> Observation:
        """The observation after the command."""
        ...

    @property
    def events(self) -> tuple[Event, ...]:
        """What happened, in words a person can read."""
        ...


@dataclass(frozen=True, slots=True)
class Performed:
    """The outcome of a command performed on a robot."""

    observation: Observation
    events: tuple[Event, ...] = ()


class ObservationSource(Protocol):
    """Opens a game and gives its first observation."""

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> Observation:
        """Start a game; the same arguments give the same game."""
        ...


class RobotBackend(Protocol):
    """Performs commands: the simulated robot, or drivers for a real one."""

    name: str

    def perform(self, command: Command, behavior: Behavior) -> Outcome:
        """Carry out ``command`` (an instance of ``behavior``); returns what happened."""
        ...


class SimulatedRobot:
    """The default source and backend: the robot acts in the activity simulator."""

    name = "simulator"

    def __init__(self, simulator: Simulator) -> None:
        self.simulator = simulator

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> Observation:
        """Start a simulated game."""
        return self.simulator.reset(seed=seed, players=players, names=names, coverage=coverage)

    def perform(self, command: Command, behavior: Behavior) -> StepResult:
        """Apply ``command`` to the simulator; the result also carries the ground truth."""
        return self.simulator.apply(command)


#: Who chose a command: a demonstrator (staff or scripted), the policy, or staff overriding it.
Chooser = Literal["demonstrator", "policy", "staff"]


@dataclass(frozen=True, slots=True)
class Choice:
    """A command and who chose it; ``decision`` is the policy's, when a policy chose."""

    command: Command
    decision: Decision | None = None
    by: Chooser = "demonstrator"

    @property
    def override(self) -> bool:
        """True when staff replaced what the policy would have done."""
        return self.by == "staff"


#: What a decider returns: a plain command, a policy's decision, or a choice already made.
Decided = Command | Decision | Choice
Decider = Callable[[Observation], Decided]


def as_choice(decided: Decided) -> Choice:
    """``decided`` as a :class:`Choice`."""
    if isinstance(decided, Choice):
        return decided
    if isinstance(decided, Decision):
        return Choice(decided.command, decided, "policy")
    return Choice(decided)


@dataclass(frozen=True, slots=True)
class Turn:
    """One step of a game: what was observed, what was chosen, and what it did."""

    index: int
    observation: Observation
    choice: Choice
    outcome: Outcome

    @property
    def command(self) -> Command:
        """The command performed."""
        return self.choice.command


class Episode:
    """One game, driven step by step or played to its end by a decider."""

    def __init__(
        self,
        activity: Activity,
        source: ObservationSource,
        backend: RobotBackend,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> None:
        self.activity = activity
        self.backend = backend
        self.repertoire = activity.repertoire()
        self.observation = source.reset(seed=seed, players=players, names=names, coverage=coverage)
        self.index = 0
        #: True when :meth:`play` stopped the game at its step cap (a looping policy).
        self.capped = False

    @classmethod
    def simulated(
        cls,
        activity: Activity,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
        simulator: Simulator | None = None,
    ) -> "Episode":
        """A game in the activity simulator (a fresh one unless ``simulator`` is given)."""
        robot = SimulatedRobot(simulator or activity.simulator())
        return cls(
            activity, robot, robot, seed=seed, players=players, names=names, coverage=coverage
        )

    @property
    def done(self) -> bool:
        """True once the activity has ended."""
        return self.observation.done

    def step(self, decided: Decided) -> Turn:
        """Perform one command chosen for the current observation."""
        if self.done:
            raise FacilitatorError("the game has ended; start a new one")
        choice = as_choice(decided)
        try:
            behavior = self.repertoire.get(choice.command.behavior)
        except KeyError as exc:
            raise FacilitatorError(exc.args[0]) from None
        outcome = self.backend.perform(choice.command, behavior)
        turn = Turn(self.index, self.observation, choice, outcome)
        self.observation = outcome.observation
        self.index += 1
        return turn

    def play(
        self,
        decide: Decider,
        *,
        before: Callable[[Observation, Choice], object] | None = None,
        max_steps: int | None = None,
    ) -> Iterator[Turn]:
        """Play to the end, ``decide`` choosing every command; yields each turn.

        ``before`` sees each choice before it is performed (a recorder writes it to disk
        first, so a crash loses at most the step in progress). After ``max_steps`` steps the
        game stops and :attr:`capped` is set.
        """
        while not self.done:
            if max_steps is not None and self.index >= max_steps:
                self.capped = True
                return
            choice = as_choice(decide(self.observation))
            if before is not None:
                before(self.observation, choice)
            yield self.step(choice)


@dataclass(frozen=True, slots=True)
class StepRecord:
    """One facilitated step, scored: what the robot did and what the instructed rules expect."""

    game: int
    turn: Turn
    expected: Command
    label: StateLabel
    success: bool

    @property
    def observation(self) -> Observation:
        """What the robot decided from."""
        return self.turn.observation

    @property
    def decision(self) -> Decision | None:
        """The policy's decision; None when staff chose the command instead."""
        return self.turn.choice.decision

    @property
    def command(self) -> Command:
        """The command performed."""
        return self.turn.command

    @property
    def events(self) -> tuple[Event, ...]:
        """What the command made happen."""
        return self.turn.outcome.events


class InteractionSystem:
    """Runs a policy with a robot backend and scores it against the instructed rules."""

    def __init__(self, activity: Activity, policy: Policy) -> None:
        if policy.activity != activity.name:
            raise ValueError(f"a {policy.activity} policy cannot run {activity.name}")
        self.activity = activity
        self.policy = policy
        self.tally = Tally(activity.table_rows())

    def score(self, turn: Turn, game: int = 0, truth: Observation | None = None) -> StepRecord:
        """Score ``turn`` against what the instructed rules expect in ``truth``.

        ``truth`` is what perfect sensors would have shown (a test room knows it); without it
        the robot's own observation is the reference, as in simulation.
        """
        reference = turn.observation if truth is None else truth
        expected = self.activity.instructed(reference)
        label = self.activity.label(reference)
        success = self.tally.add(label, expected, turn.command)
        return StepRecord(game, turn, expected, label, success)

    def simulate(
        self,
        *,
        games: int,
        players: int,
        seed: int = 0,
        on_step: Callable[[StepRecord], None] | None = None,
        on_game: Callable[[int], None] | None = None,
    ) -> Tally:
        """Facilitate ``games`` simulated games; game ``g`` uses seed ``seed + g``."""
        for record in self.iter_simulate(games=games, players=players, seed=seed, on_game=on_game):
            if on_step is not None:
                on_step(record)
        return self.tally

    def iter_simulate(
        self,
        *,
        games: int,
        players: int,
        seed: int = 0,
        on_game: Callable[[int], None] | None = None,
    ) -> Iterator[StepRecord]:
        """The steps of :meth:`simulate`, one at a time, for a view that plays them live."""
        simulator = self.activity.simulator()
        for game in range(games):
            episode = Episode.simulated(
                self.activity, seed=seed + game, players=players, simulator=simulator
            )
            for turn in episode.play(self.policy.decide):
                yield self.score(turn, game)
            if on_game is not None:
                on_game(game + 1)
