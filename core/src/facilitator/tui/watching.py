"""A learned policy facilitating simulated games, one step at a time, for the Watch screen."""

from collections.abc import Iterator
from dataclasses import dataclass

from facilitator.activity import Activity
from facilitator.interaction import InteractionSystem, SimulatedRobot, StepRecord, Tally
from facilitator.models import Observation, WorldState


@dataclass(frozen=True)
class Watched:
    """One facilitated step and the game after it."""

    record: StepRecord
    observation: Observation
    world: WorldState


class WatchRun:
    """``games`` simulated games with ``policy`` (game ``g`` uses seed ``seed + g``)."""

    def __init__(self, activity: Activity, policy, *, games: int, players: int, seed: int):
        self.activity = activity
        self.system = InteractionSystem(activity, policy)
        self.games = games
        self.players = players
        self.seed = seed
        self.simulator = activity.simulator()
        self.observation = self.simulator.reset(seed=seed, players=players)
        self.world = self.simulator.world
        self.game = 0
        self.unsure = 0
        self._steps: Iterator[Watched] = self._run()

    @property
    def tally(self) -> Tally:
        """Table I so far."""
        return self.system.tally

    @property
    def finished(self) -> bool:
        """True once every game has been played."""
        return self.game >= self.games

    def _run(self) -> Iterator[Watched]:
        backend = SimulatedRobot(self.simulator)
        for game in range(self.games):
            self.game = game
            if game:
                self.observation = self.simulator.reset(seed=self.seed + game, players=self.players)
            while not self.observation.done:
                record = self.system.step(self.observation, backend, game)
                assert backend.last is not None
                self.observation, self.world = backend.last.observation, backend.last.world
                self.unsure += record.decision.unsure
                yield Watched(record, self.observation, self.world)
        self.game = self.games

    def step(self) -> Watched | None:
        """Play one step; None once every game is over."""
        return next(self._steps, None)
