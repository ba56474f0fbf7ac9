"""Table I, filled in step by step, and the same steps judged against the teacher.

:class:`Tally` counts how often the robot did what the activity's instructed rules expect
(the paper's Table I). :class:`Demonstrated` and :class:`TaughtTally` judge the same steps against
the teacher's own demonstrations first: in the facts the robot observed, did it do what the
teacher did there? A teacher whose style differs from the instructed rules (jokes at another
rhythm) is then told that the robot does what they did, apart from how it compares with the
activity's usual rules.
"""

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Final

from facilitator.activity import StateLabel, TableRow
from facilitator.features import StateExtractor
from facilitator.models import Command, FrozenModel, Observation, Trajectory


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


# --- judged against the teacher ------------------------------------------------------------

#: An observation's features as a dictionary key: missing values become None (NaN != NaN).
Facts = tuple[float | None, ...]


def facts(values: Sequence[float]) -> Facts:
    """``values`` as a key; a missing value (NaN) is None, so equal facts hash alike."""
    return tuple(None if v != v else v for v in values)


@dataclass(frozen=True, slots=True)
class Verdict:
    """A command judged against what the teacher did in the same observed facts.

    ``seen`` is False when the teacher's games never showed these facts (nothing to judge
    by); ``agrees`` whether the command is what the teacher did there; ``taught`` what the
    teacher did there, its target the player who now stands where the teacher's did (None
    when nobody does, or when not seen).
    """

    seen: bool
    agrees: bool
    taught: Command | None = None


NEW: Final = Verdict(seen=False, agrees=False)


class Demonstrated:
    """What a teacher did, by the facts the robot observed at each of their demonstrated steps.

    Two observations with the same activity features are the same situation to the policy,
    so a step the robot takes in a new game can be judged against the teacher's own choice
    there: the behavior they gave most often in those facts and, for a behavior aimed at a
    player, a player with the user features of the one they chose. This is the reference a
    teacher whose style differs from the activity's instructed rules is judged by.

    Counts (numbers called since the last joke) seldom repeat exactly from game to game, so a
    judgement may take the teacher's step with the same flags and the nearest counts: the most
    similar step of their games.
    """

    def __init__(self, extractor: StateExtractor, trajectories: Iterable[Trajectory]) -> None:
        self.extractor = extractor
        self._behaviors: dict[Facts, Counter[str]] = {}
        self._targets: dict[tuple[Facts, str], Counter[Facts]] = {}
        #: The features that are counts or numbers, not flags.
        self._counted = [i for i, spec in enumerate(extractor.features) if spec.kind != "flag"]
        #: The demonstrated facts, by their flags alone.
        self._by_flags: dict[Facts, list[Facts]] = {}
        self.steps = 0
        for trajectory in trajectories:
            for step in trajectory.steps:
                self._add(step.observation, step.command)

    def _flags(self, key: Facts) -> Facts:
        return tuple(None if i in self._counted else v for i, v in enumerate(key))

    def _add(self, observation: Observation, command: Command) -> None:
        key = facts(self.extractor.extract(observation))
        if key not in self._behaviors:
            self._behaviors[key] = Counter()
            self._by_flags.setdefault(self._flags(key), []).append(key)
        self._behaviors[key][command.behavior] += 1
        if command.target is not None and command.target in observation.user_ids:
            user = observation.user(command.target)
            chosen = facts(self.extractor.extract_user(observation, user))
            self._targets.setdefault((key, command.behavior), Counter())[chosen] += 1
        self.steps += 1

    def _nearest(self, key: Facts) -> Facts | None:
        """The demonstrated facts with the same flags as ``key`` and the nearest counts."""
        if key in self._behaviors:
            return key
        candidates = self._by_flags.get(self._flags(key))
        if not candidates:
            return None

        def distance(other: Facts) -> float:
            gaps = [(key[i], other[i]) for i in self._counted]
            return sum(
                0.0 if a == b else math.inf if a is None or b is None else abs(a - b)
                for a, b in gaps
            )

        best = min(candidates, key=distance)
        return best if math.isfinite(distance(best)) else None

    def recall(self, observation: Observation) -> tuple[Command, float] | None:
        """What the teacher did in exactly these facts, and the share of their steps there
        that did so; None when their games never showed these facts."""
        return self._recall(observation, facts(self.extractor.extract(observation)), None)

    def _recall(
        self, observation: Observation, key: Facts, prefer: str | None
    ) -> tuple[Command, float] | None:
        behaviors = self._behaviors.get(key)
        if not behaviors:
            return None
        top = max(behaviors.values())
        usual = sorted(b for b, n in behaviors.items() if n == top)
        behavior = prefer if prefer in usual else usual[0]
        share = top / sum(behaviors.values())
        targets = self._targets.get((key, behavior))
        if not targets:
            return Command(behavior=behavior), share
        aimed = self._aimed(key, behavior)
        target = next(
            (
                u.id
                for u in observation.users
                if facts(self.extractor.extract_user(observation, u)) in aimed
            ),
            None,
        )
        return Command(behavior=behavior, target=target), share

    def _aimed(self, key: Facts, behavior: str) -> set[Facts]:
        """The user features of the players the teacher chose most often in these facts."""
        targets = self._targets.get((key, behavior), Counter())
        chosen = max(targets.values(), default=0)
        return {t for t, n in targets.items() if n == chosen}

    def judge(self, observation: Observation, command: Command) -> Verdict:
        """``command`` in ``observation`` against what the teacher did in the most similar
        step of their games (the same flags, the nearest counts)."""
        key = self._nearest(facts(self.extractor.extract(observation)))
        recalled = None if key is None else self._recall(observation, key, command.behavior)
        if key is None or recalled is None:
            return NEW
        taught, _ = recalled
        if command.behavior != taught.behavior:
            return Verdict(True, False, taught)
        if not self._targets.get((key, taught.behavior)):
            return Verdict(True, command.target is None, taught)
        target = command.target
        agrees = (
            target is not None
            and target in observation.user_ids
            and facts(self.extractor.extract_user(observation, observation.user(target)))
            in self._aimed(key, taught.behavior)
        )
        return Verdict(True, agrees, taught)


@dataclass
class TaughtTally:
    """Per Table I situation: of the steps whose facts the teacher's games show, how many the
    robot did as the teacher did; and how many steps were new to those games."""

    judged: Counter[_Key] = field(default_factory=Counter)
    agreed: Counter[_Key] = field(default_factory=Counter)
    new: Counter[_Key] = field(default_factory=Counter)

    def add(self, label: StateLabel, expected: Command, verdict: Verdict) -> None:
        """Count one step of the situation ``label`` whose instructed command is ``expected``."""
        key = _key(label, expected.behavior)
        if verdict.seen:
            self.judged[key] += 1
            self.agreed[key] += verdict.agrees
        else:
            self.new[key] += 1

    def of(self, line: TableLine) -> tuple[int, int, int]:
        """(agreed, judged, new) for one line of Table I."""
        key = (
            line.activity_state,
            line.assistance_request,
            line.user_activity_state,
            line.expected_behavior,
        )
        return self.agreed[key], self.judged[key], self.new[key]

    @property
    def steps(self) -> int:
        """Steps judged against the teacher (their facts occur in the teacher's games)."""
        return sum(self.judged.values())

    @property
    def unseen(self) -> int:
        """Steps whose facts the teacher's games never showed."""
        return sum(self.new.values())

    @property
    def rate(self) -> float:
        """Share of the judged steps on which the robot did what the teacher did."""
        return sum(self.agreed.values()) / self.steps if self.steps else 0.0
