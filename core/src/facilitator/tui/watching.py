"""A learned policy facilitating simulated games, one step at a time, for the Watch screen.

Each step is judged twice: first against the teacher — in the facts the robot observed, did
it do what the teacher did in their games (:class:`facilitator.tally.Demonstrated`)? — and
then against the activity's usual rules, tallied as the paper's Table I.
"""

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from facilitator.activity import Activity, StepResult
from facilitator.interaction import Episode, InteractionSystem, StepRecord
from facilitator.models import Observation, Trajectory, WorldState
from facilitator.tally import Demonstrated, Tally, TaughtTally, Verdict
from facilitator.tui.guidance import MIXED, origin

if TYPE_CHECKING:
    from facilitator.policy import Policy


@dataclass(frozen=True)
class Watched:
    """One facilitated step and the game after it, judged against the teacher (``verdict``:
    None when there is no teacher to judge by)."""

    record: StepRecord
    observation: Observation
    world: WorldState
    verdict: Verdict | None = None

    @property
    def unsure(self) -> bool:
        """True when staff should look at this decision: new to the teacher's games, or
        taught both ways there."""
        decision = self.record.decision
        mixed = decision is not None and decision.purity < MIXED
        new = self.verdict is not None and not self.verdict.seen
        if self.verdict is None and decision is not None:
            return decision.unsure
        return new or mixed


def teacher_of(
    activity: Activity, policy: "Policy", fallback: Sequence[Trajectory] = ()
) -> Demonstrated | None:
    """What the teacher did, to judge ``policy`` by: the games the app learned it from, or
    ``fallback`` (the folder's games) for a policy read from a file; None without either."""
    known = origin(policy)
    if known is not None:
        return known.demonstrated
    if not fallback:
        return None
    return Demonstrated(activity.extractor(), fallback)


class WatchRun:
    """``games`` simulated games with ``policy`` (game ``g`` uses seed ``seed + g``).

    ``teacher`` judges each step against the teacher's own commands; left out, the games the
    app learned ``policy`` from, if it learned it.
    """

    def __init__(
        self,
        activity: Activity,
        policy: "Policy",
        *,
        games: int,
        players: int,
        seed: int,
        teacher: Demonstrated | None = None,
    ) -> None:
        self.activity = activity
        self.system = InteractionSystem(activity, policy)
        self.teacher = teacher if teacher is not None else teacher_of(activity, policy)
        #: The same steps judged against the teacher.
        self.taught = TaughtTally()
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
                verdict = None
                if self.teacher is not None:
                    verdict = self.teacher.judge(turn.observation, turn.command)
                    self.taught.add(record.label, record.expected, verdict)
                assert isinstance(turn.outcome, StepResult)  # a simulated game's outcome
                self.observation, self.world = turn.outcome.observation, turn.outcome.world
                watched = Watched(record, self.observation, self.world, verdict)
                self.unsure += watched.unsure
                yield watched
        self.game = self.games

    def step(self) -> Watched | None:
        """Play one step; None once every game is over."""
        return next(self._steps, None)
