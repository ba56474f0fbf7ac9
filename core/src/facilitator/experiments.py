"""The paper's three experiments, reproduced with scripted demonstrators in the simulator.

- Scenario 1: how many demonstrated games until the policy is fully correct — random games
  and coverage games (every help situation in one game), over several demonstrator seeds.
- Scenario 2: five demonstrators give three games each; their policies are compared decision
  by decision on held-out games.
- Scenario 3: the policy of one Scenario 2 demonstrator facilitates N games with P players,
  reported as the paper's Table I, with the number of games stopped at the simulator's step
  cap (a policy that loops would otherwise show only as a low score).

"Fully correct" means: on every observation of the held-out games, played by the instructed
demonstrator, the policy decides exactly the instructed command, target included.
"""

import statistics
from collections.abc import Callable, Sequence
from typing import Literal

from facilitator.activity import Activity
from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.interaction import InteractionSystem
from facilitator.models import Command, FrozenModel, Observation, Trajectory
from facilitator.policy import Policy
from facilitator.simulation import TIMEOUT
from facilitator.tally import TableLine

#: Names of the five Scenario 2 demonstrators.
DEMONSTRATORS = ("Alice", "Bilal", "Chen", "Dana", "Emeka")
#: How many games of the instructed demonstrator every policy is checked against.
HELD_OUT_GAMES = 100
# Seed blocks keep training, held-out and facilitated games apart.
_HELD_OUT_SEED, _TRAIN_SEED, _FACILITATE_SEED = 1_000_000, 2_000_000, 3_000_000

Progress = Callable[[int, int], None]


class HeldOut:
    """Observations of held-out games and the instructed command for each."""

    def __init__(self, activity: Activity, *, games: int, players: int, seed: int) -> None:
        demonstrator = ScriptedDemonstrator(activity, name="instructed")
        self.pairs: list[tuple[Observation, Command]] = []
        for g in range(games):
            game = demonstrate(
                activity, demonstrator, seed=_HELD_OUT_SEED + seed * 1000 + g, players=players
            )
            self.pairs += [(s.observation, s.command) for s in game.steps]

    def correctness(self, policy: Policy) -> float:
        """Share of held-out observations on which ``policy`` decides the instructed command."""
        right = sum(policy.decide(obs).command == cmd for obs, cmd in self.pairs)
        return right / len(self.pairs)

    def __len__(self) -> int:
        return len(self.pairs)


def _games(
    activity: Activity,
    demonstrator: ScriptedDemonstrator,
    *,
    seed: int,
    count: int,
    players: int,
    coverage: bool = False,
) -> list[Trajectory]:
    return [
        demonstrate(activity, demonstrator, seed=seed + g, players=players, coverage=coverage)
        for g in range(count)
    ]


def _learn(trajectories: Sequence[Trajectory], activity: Activity) -> Policy:
    from facilitator.learning import learn  # scikit-learn loads only when learning

    return learn(trajectories, activity)


# --- Scenario 1 -------------------------------------------------------------------------------


class CurvePoint(FrozenModel):
    """Correctness after ``games`` demonstrations: median and minimum over the seeds."""

    games: int
    random_median: float
    random_min: float
    coverage_median: float
    coverage_min: float


class DemosToCorrect(FrozenModel):
    """Median number of games after which the policy is fully correct (None: not within range)."""

    random: float | None
    coverage: float | None


class Scenario1(FrozenModel):
    """Learning curve: policy correctness against the number of demonstrated games."""

    scenario: Literal[1] = 1
    activity: str
    players: int
    seeds: int
    max_games: int
    mistake_rate: float
    held_out_games: int
    held_out_observations: int
    demos_to_correct: DemosToCorrect
    per_seed: dict[str, list[int | None]]
    curve: list[CurvePoint]


def _median(values: list[int | None]) -> float | None:
    # A seed that never reached full correctness counts as more games than any that did.
    ranked = sorted(values, key=lambda v: float("inf") if v is None else v)
    middle = statistics.median_low(range(len(ranked))), statistics.median_high(range(len(ranked)))
    low, high = ranked[middle[0]], ranked[middle[1]]
    return None if low is None or high is None else (low + high) / 2


def scenario1(
    activity: Activity,
    *,
    seed: int = 0,
    seeds: int = 10,
    max_games: int = 6,
    players: int | None = None,
    mistake_rate: float = 0.0,
    progress: Progress | None = None,
) -> Scenario1:
    """Policy correctness after 1..``max_games`` random and coverage games, for each seed.

    With ``mistake_rate`` the demonstrators give a wrong command at that rate.
    """
    players = players or activity.default_players
    held = HeldOut(activity, games=HELD_OUT_GAMES, players=players, seed=seed)
    scores: dict[str, list[list[float]]] = {"random": [], "coverage": []}
    total, done = 2 * seeds * max_games, 0
    for kind in scores:
        for s in range(seeds):
            demonstrator = ScriptedDemonstrator(
                activity, name=f"demonstrator-{s}", seed=seed + s, mistake_rate=mistake_rate
            )
            games = _games(
                activity,
                demonstrator,
                seed=_TRAIN_SEED + (seed + s) * 1000,
                count=max_games,
                players=players,
                coverage=kind == "coverage",
            )
            row = []
            for n in range(1, max_games + 1):
                row.append(held.correctness(_learn(games[:n], activity)))
                done += 1
                if progress:
                    progress(done, total)
            scores[kind].append(row)
    per_seed = {
        kind: [next((n + 1 for n, c in enumerate(row) if c == 1.0), None) for row in rows]
        for kind, rows in scores.items()
    }
    curve = [
        CurvePoint(
            games=n + 1,
            random_median=statistics.median(row[n] for row in scores["random"]),
            random_min=min(row[n] for row in scores["random"]),
            coverage_median=statistics.median(row[n] for row in scores["coverage"]),
            coverage_min=min(row[n] for row in scores["coverage"]),
        )
        for n in range(max_games)
    ]
    return Scenario1(
        activity=activity.name,
        players=players,
        seeds=seeds,
        max_games=max_games,
        mistake_rate=mistake_rate,
        held_out_games=HELD_OUT_GAMES,
        held_out_observations=len(held),
        demos_to_correct=DemosToCorrect(
            random=_median(per_seed["random"]), coverage=_median(per_seed["coverage"])
        ),
        per_seed=per_seed,
        curve=curve,
    )


# --- Scenario 2 -------------------------------------------------------------------------------


class DemonstratorResult(FrozenModel):
    """One Scenario 2 demonstrator's policy."""

    name: str
    seed: int
    games: int
    steps: int
    rules: int
    correctness: float


class Scenario2(FrozenModel):
    """Five demonstrators, three games each: do their policies decide alike?"""

    scenario: Literal[2] = 2
    activity: str
    players: int
    held_out_games: int
    held_out_observations: int
    agreement: float
    identical_rules: bool
    demonstrators: list[DemonstratorResult]


def scenario2_policies(
    activity: Activity, *, seed: int = 0, games: int = 3, players: int | None = None
) -> list[tuple[str, int, list[Trajectory], Policy]]:
    """Each demonstrator's name, seed, demonstrated games and learned policy."""
    players = players or activity.default_players
    out = []
    for i, name in enumerate(DEMONSTRATORS):
        demo_seed = seed * 100 + i
        demonstrator = ScriptedDemonstrator(activity, name=name, seed=demo_seed)
        trajectories = _games(
            activity,
            demonstrator,
            seed=_TRAIN_SEED + 500_000 + demo_seed * 1000,
            count=games,
            players=players,
        )
        out.append((name, demo_seed, trajectories, _learn(trajectories, activity)))
    return out


def scenario2(
    activity: Activity,
    *,
    seed: int = 0,
    games: int = 3,
    players: int | None = None,
    progress: Progress | None = None,
) -> Scenario2:
    """Learn one policy per demonstrator and compare them on held-out games."""
    players = players or activity.default_players
    learned = scenario2_policies(activity, seed=seed, games=games, players=players)
    held = HeldOut(activity, games=HELD_OUT_GAMES, players=players, seed=seed + 1)
    same = 0
    for i, (obs, _) in enumerate(held.pairs):
        decisions = {policy.decide(obs).command for *_, policy in learned}
        same += len(decisions) == 1
        if progress and i % 200 == 0:
            progress(i, len(held))
    # The same rules: the same conditions and behaviors, whatever the counts behind them.
    rule_sets = {
        tuple((r.label, r.conditions) for r in policy.document.rules) for *_, policy in learned
    }
    return Scenario2(
        activity=activity.name,
        players=players,
        held_out_games=HELD_OUT_GAMES,
        held_out_observations=len(held),
        agreement=same / len(held),
        identical_rules=len(rule_sets) == 1,
        demonstrators=[
            DemonstratorResult(
                name=name,
                seed=demo_seed,
                games=len(trajectories),
                steps=sum(len(t) for t in trajectories),
                rules=len(policy.rules()),
                correctness=held.correctness(policy),
            )
            for name, demo_seed, trajectories, policy in learned
        ],
    )


# --- Scenario 3 -------------------------------------------------------------------------------


class Scenario3(FrozenModel):
    """A learned policy facilitating simulated games, as Table I."""

    scenario: Literal[3] = 3
    activity: str
    games: int
    players: int
    trained_players: int
    demonstrator: str
    steps: int
    success_rate: float
    capped_games: int = 0
    rows: list[TableLine]


class Facilitation(FrozenModel):
    """What a policy did in facilitated games: Table I and how many games it never ended."""

    steps: int
    success_rate: float
    #: Games the simulator stopped at its step cap: the policy loops instead of ending them.
    capped_games: int
    rows: list[TableLine]


def facilitation(
    activity: Activity,
    policy: Policy,
    *,
    games: int,
    players: int,
    seed: int = 0,
    progress: Progress | None = None,
) -> Facilitation:
    """Run ``policy`` for ``games`` simulated games, scored as Table I."""
    system = InteractionSystem(activity, policy)
    records = system.iter_simulate(
        games=games,
        players=players,
        seed=_FACILITATE_SEED + seed * 10_000,
        on_game=(lambda g: progress(g, games)) if progress else None,
    )
    # The simulator ends a capped game with a timeout event on its last step.
    capped = sum(any(e.kind == TIMEOUT for e in record.events) for record in records)
    tally = system.tally
    return Facilitation(
        steps=tally.steps, success_rate=tally.success_rate, capped_games=capped, rows=tally.lines()
    )


def facilitate(
    activity: Activity,
    policy: Policy,
    *,
    games: int,
    players: int,
    seed: int = 0,
    progress: Progress | None = None,
) -> tuple[int, float, list[TableLine]]:
    """Run ``policy`` for ``games`` simulated games; (steps, success rate, Table I rows).

    :func:`facilitation` gives the same and the number of games stopped at the step cap.
    """
    done = facilitation(
        activity, policy, games=games, players=players, seed=seed, progress=progress
    )
    return done.steps, done.success_rate, done.rows


def scenario3(
    activity: Activity,
    *,
    seed: int = 0,
    games: int = 20,
    players: int | None = None,
    progress: Progress | None = None,
) -> Scenario3:
    """Learn from the first Scenario 2 demonstrator, then facilitate ``games`` games."""
    trained = activity.default_players
    name, _, _, policy = scenario2_policies(activity, seed=seed, players=trained)[0]
    done = facilitation(
        activity, policy, games=games, players=players or trained, seed=seed, progress=progress
    )
    return Scenario3(
        activity=activity.name,
        games=games,
        players=players or trained,
        trained_players=trained,
        demonstrator=name,
        steps=done.steps,
        success_rate=done.success_rate,
        capped_games=done.capped_games,
        rows=done.rows,
    )
