"""The interaction system: observation → policy → robot backend, step after step.

In simulation the observation comes from the activity simulator and the simulated robot
performs commands back into it; on hardware, perception hooks supply the same observation
type and drivers perform the behaviors. Every step is scored against the activity's
instructed rules and tallied by Table I situation.
"""

from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Protocol

from facilitator.activity import Activity, Simulator, StateLabel, StepResult, TableRow
from facilitator.models import Behavior, Command, Event, FrozenModel, Observation
from facilitator.policy import Decision, Policy


class RobotBackend(Protocol):
    """Performs commands: the simulated robot, or drivers for a real one."""

    name: str

    def perform(self, command: Command, behavior: Behavior) -> tuple[Event, ...]:
        """Carry out ``command`` (an instance of ``behavior``); returns what happened."""
        ...


class SimulatedRobot:
    """The default backend: performs commands in the activity simulator."""

    name = "simulator"

    def __init__(self, simulator: Simulator) -> None:
        self.simulator = simulator
        self.last: StepResult | None = None

    def perform(self, command: Command, behavior: Behavior) -> tuple[Event, ...]:
        """Apply ``command`` to the simulator."""
        self.last = self.simulator.apply(command)
        return self.last.events


class TableLine(FrozenModel):
    """One row of a Table I report."""

    activity_state: str
    assistance_request: str
    user_activity_state: str
    expected_behavior: str
    executed_behavior: str
    success_rate: float
    instances: int
    listed: bool = True


_Key = tuple[str, str, str, str]  # activity state, assistance, user state, expected behavior


def _key(label: StateLabel, expected: str) -> _Key:
    # Plain tuples: hashing pydantic models on every step costs more than the policy's decision.
    return (label.activity_state, label.assistance_request, label.user_activity_state, expected)


@dataclass
class Tally:
    """Table I, filled in step by step."""

    rows: tuple[TableRow, ...]
    instances: Counter[_Key] = field(default_factory=Counter)
    successes: Counter[_Key] = field(default_factory=Counter)
    executed: dict[_Key, Counter[str]] = field(default_factory=dict)

    def add(self, label: StateLabel, expected: Command, executed: Command) -> bool:
        """Count one step; returns whether the executed command was the expected one."""
        key = _key(label, expected.behavior)
        ok = expected == executed
        self.instances[key] += 1
        self.successes[key] += ok
        self.executed.setdefault(key, Counter())[executed.behavior] += 1
        return ok

    @property
    def steps(self) -> int:
        """Steps counted so far."""
        return sum(self.instances.values())

    @property
    def success_rate(self) -> float:
        """Share of all steps on which the expected command was executed."""
        return sum(self.successes.values()) / self.steps if self.steps else 0.0

    def lines(self) -> list[TableLine]:
        """The table: Table I's rows in order, then any situation Table I does not list."""
        keys = [_key(row.label, row.expected_behavior) for row in self.rows]
        extra = sorted(set(self.instances) - set(keys))
        out = []
        for key in [*keys, *extra]:
            n = self.instances.get(key, 0)
            executed = self.executed.get(key)
            out.append(
                TableLine(
                    activity_state=key[0],
                    assistance_request=key[1],
                    user_activity_state=key[2],
                    expected_behavior=key[3],
                    executed_behavior=executed.most_common(1)[0][0] if executed else "",
                    success_rate=self.successes.get(key, 0) / n if n else 0.0,
                    instances=n,
                    listed=key in keys,
                )
            )
        return out


@dataclass(frozen=True)
class StepRecord:
    """One facilitated step, for live views."""

    game: int
    observation: Observation
    decision: Decision
    expected: Command
    label: StateLabel
    success: bool
    events: tuple[Event, ...]


class InteractionSystem:
    """Runs a policy with a robot backend and scores it against the instructed rules."""

    def __init__(self, activity: Activity, policy: Policy) -> None:
        if policy.activity != activity.name:
            raise ValueError(f"a {policy.activity} policy cannot run {activity.name}")
        self.activity = activity
        self.policy = policy
        self.repertoire = activity.repertoire()
        self.tally = Tally(activity.table_rows())

    def step(self, observation: Observation, backend: RobotBackend, game: int = 0) -> StepRecord:
        """Decide and perform one command from ``observation``."""
        decision = self.policy.decide(observation)
        expected = self.activity.instructed(observation)
        label = self.activity.label(observation)
        success = self.tally.add(label, expected, decision.command)
        behavior = self.repertoire.get(decision.command.behavior)
        events = backend.perform(decision.command, behavior)
        return StepRecord(game, observation, decision, expected, label, success, events)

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
    ) -> Iterable[StepRecord]:
        """The steps of :meth:`simulate`, one at a time, for a view that plays them live."""
        simulator = self.activity.simulator()
        backend = SimulatedRobot(simulator)
        for game in range(games):
            observation = simulator.reset(seed=seed + game, players=players)
            while not observation.done:
                record = self.step(observation, backend, game)
                yield record
                assert backend.last is not None
                observation = backend.last.observation
            if on_game is not None:
                on_game(game + 1)
