"""A learned policy facilitating simulated games, one step at a time, for the Watch screen."""

from collections.abc import Iterator
from dataclasses import dataclass

from facilitator.activity import Activity, StepResult
from facilitator.interaction import Episode, InteractionSystem, StepRecord
from facilitator.models import Observation, WorldState
from facilitator.tally import Tally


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
        self.episode = self._episode(0)
        self.observation = self.episode.observation
        self.world = self.simulator.world
        self.game = 0
        self.unsure = 0
        self._steps: Iterator[Watched] = self._run()

    def _episode(self, game: int) -> Episode:
        return Episode.simulated(
            self.activity, seed=self.seed + game, players=self.players, simulator=self.simulator
        )

    @property
    def tally(self) -> Tally:
        """Table I so far."""
        return self.system.tally

    @property
    def finished(self) -> bool:
        """True once every game has been played."""
        return self.game >= self.games

    def _run(self) -> Iterator[Watched]:
        for game in range(self.games):
            self.game = game
            if game:
                self.episode = self._episode(game)
                self.observation = self.episode.observation
            for turn in self.episode.play(self.system.policy.decide):
                record = self.system.score(turn, game)
                assert isinstance(turn.outcome, StepResult)  # a simulated game's outcome
                self.observation, self.world = turn.outcome.observation, turn.outcome.world
                self.unsure += record.decision is not None and record.decision.unsure
                yield Watched(record, self.observation, self.world)
        self.game = self.games

    def step(self) -> Watched | None:
        """Play one step; None once every game is over."""
        return next(self._steps, None)
