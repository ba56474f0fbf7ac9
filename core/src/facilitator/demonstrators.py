"""Demonstrators: who gives the commands while a game is demonstrated.

A :class:`ScriptedDemonstrator` stands in for a person instructed in the activity: it follows
the activity's instructed rules (Table I for Bingo) from what the robot observes and, at an
optional rate, makes a mistake — a different behavior, or the right one aimed at the wrong
player. Demonstrators differ by name and seed, as the paper's five people did.

Given ``rules``, a situation table of its own, it follows those instead: a teacher whose style
differs from the instructed rules (``SituationTable.replacing``, or Bingo's
``facilitator_bingo.instructed.table(joke_every=10)`` for jokes at another rhythm).
"""

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from facilitator.activity import Activity
from facilitator.interaction import Episode
from facilitator.models import Command, Observation, Step, Trajectory, TrajectoryHeader

if TYPE_CHECKING:
    from facilitator.situations import SituationTable


class Demonstrator(Protocol):
    """Anything that decides a command from an observation."""

    name: str

    def decide(self, observation: Observation) -> Command:
        """The command to give in ``observation``."""
        ...


class ScriptedDemonstrator:
    """Follows the activity's instructed rules (or ``rules``), with mistakes at ``mistake_rate``."""

    def __init__(
        self,
        activity: Activity,
        *,
        name: str = "scripted",
        seed: int = 0,
        mistake_rate: float = 0.0,
        rules: "SituationTable[Any] | None" = None,
    ) -> None:
        if not 0.0 <= mistake_rate <= 1.0:
            raise ValueError(f"mistake_rate must lie in [0, 1], got {mistake_rate}")
        self.activity = activity
        #: The teacher's own rules; None: the activity's instructed ones.
        self.rules = rules
        self.name = name
        self.mistake_rate = mistake_rate
        self._rng = np.random.default_rng([seed, 0xDE70])
        self._behaviors = activity.repertoire().behaviors

    def decide(self, observation: Observation) -> Command:
        """The teacher's command, or now and then a plausible wrong one."""
        right = self.right(observation)
        if self.mistake_rate == 0.0 or self._rng.random() >= self.mistake_rate:
            return right
        while True:
            behavior = self._behaviors[int(self._rng.integers(len(self._behaviors)))]
            target = None
            if behavior.target == "user":
                users = observation.users
                target = users[int(self._rng.integers(len(users)))].id
            wrong = Command(behavior=behavior.name, target=target)
            if wrong != right:
                return wrong

    def right(self, observation: Observation) -> Command:
        """What this teacher's rules say in ``observation``, without mistakes."""
        if self.rules is not None:
            return self.rules.instructed(observation)
        return self.activity.instructed(observation)


def demonstrate(
    activity: Activity,
    demonstrator: Demonstrator,
    *,
    seed: int,
    players: int,
    names: Sequence[str] | None = None,
    coverage: bool = False,
) -> Trajectory:
    """Play one whole game in the simulator with ``demonstrator`` giving every command."""
    episode = Episode.simulated(
        activity, seed=seed, players=players, names=names, coverage=coverage
    )
    steps = [
        Step(index=turn.index, observation=turn.observation, command=turn.command)
        for turn in episode.play(demonstrator.decide)
    ]
    header = TrajectoryHeader(
        activity=activity.name,
        plugin_version=activity.version,
        demonstrator=demonstrator.name,
        seed=seed,
        players=players,
        coverage=coverage,
    )
    return Trajectory(header=header, steps=tuple(steps))
