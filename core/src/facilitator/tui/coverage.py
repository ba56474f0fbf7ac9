"""The chosen demonstrations, situation by situation: shown how often, and done as expected?

A policy is judged first against the teacher who taught it: every recorded observation is
given to the policy again and its command compared with the one recorded there, so staff see,
for each situation of the activity's table, in how many of their steps the robot does what
*they* did, and the steps where it does not. Apart from that, and labelled as the activity's
usual rules, how many of those steps the teacher gave the command the instructed rules expect.

:func:`coverage` (how many steps show each situation) stays for callers that need only counts.
"""

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from facilitator.activity import Activity, StateLabel
from facilitator.errors import FacilitatorError
from facilitator.models import Command, Observation, Trajectory
from facilitator.situations import NO_TARGET

if TYPE_CHECKING:
    from facilitator.policy import Policy


@dataclass(frozen=True)
class CoverageLine:
    """A situation, the behavior Table I expects in it, and the demonstrated steps showing it."""

    label: StateLabel
    expected: str
    steps: int
    listed: bool = True


def coverage(activity: Activity, trajectories: Sequence[Trajectory]) -> list[CoverageLine]:
    """Table I's rows with their demonstrated step counts, then situations Table I lacks."""
    counts = Counter(activity.label(s.observation) for t in trajectories for s in t.steps)
    rows = activity.table_rows()
    out = [CoverageLine(r.label, r.expected_behavior, counts.pop(r.label, 0)) for r in rows]
    for label, n in sorted(counts.items(), key=lambda item: item[0].activity_state):
        out.append(CoverageLine(label, "", n, listed=False))
    return out


@dataclass(frozen=True)
class Miss:
    """A demonstrated step where the robot would not do what the teacher did."""

    game: int
    step: int
    taught: Command
    robot: Command


@dataclass(frozen=True)
class Judged:
    """One situation of the chosen demonstrations, judged.

    ``steps`` demonstrated steps showed it; ``as_usual`` of them the teacher gave what the
    activity's usual (instructed) rules expect, ``usual``; ``as_taught`` of them the policy
    does what the teacher did (None without a policy), the others listed in ``misses``.
    ``when`` says the situation in words.
    """

    label: StateLabel
    usual: str
    when: str
    steps: int
    as_usual: int
    as_taught: int | None
    misses: tuple[Miss, ...] = field(default=())
    listed: bool = True


def _usual(activity: Activity, observation: Observation) -> Command | None:
    try:
        return activity.instructed(observation)
    except FacilitatorError:  # an activity without instructed rules: nothing usual to say
        return None


def judge(
    activity: Activity, trajectories: Sequence[Trajectory], policy: "Policy | None"
) -> list["Judged"]:
    """Each situation of the activity's table, in the order a game meets them, judged on the
    chosen demonstrations; then any situation the table does not list.

    ``game`` in a :class:`Miss` is the place of its demonstration in ``trajectories``.
    """
    steps: Counter[StateLabel] = Counter()
    as_usual: Counter[StateLabel] = Counter()
    as_taught: Counter[StateLabel] = Counter()
    misses: dict[StateLabel, list[Miss]] = {}
    for game, trajectory in enumerate(trajectories):
        for step in trajectory.steps:
            label = activity.label(step.observation)
            steps[label] += 1
            as_usual[label] += _usual(activity, step.observation) == step.command
            if policy is not None:
                robot = policy.decide(step.observation).command
                if robot == step.command:
                    as_taught[label] += 1
                else:
                    misses.setdefault(label, []).append(Miss(game, step.index, step.command, robot))
    said = _descriptions(activity)

    def line(label: StateLabel, usual: str, listed: bool = True) -> Judged:
        return Judged(
            label=label,
            usual=usual,
            when=said.get(label, ""),
            steps=steps[label],
            as_usual=as_usual[label],
            as_taught=None if policy is None else as_taught[label],
            misses=tuple(misses.get(label, ())),
            listed=listed,
        )

    rows = activity.table_rows()
    out = [line(row.label, row.expected_behavior) for row in rows]
    known = {row.label for row in rows}
    extra = sorted((la for la in steps if la not in known), key=lambda la: la.activity_state)
    return out + [line(label, "", listed=False) for label in extra]


def _descriptions(activity: Activity) -> dict[StateLabel, str]:
    """Each situation's words, by its Table I label (none for an activity without a table)."""
    table = activity.situations
    if table is None:
        return {}
    return {s.label: s.said for s in table.situations}


@dataclass(frozen=True)
class Agreement:
    """The chosen demonstrations as a whole: how many steps the robot does as the teacher did."""

    steps: int
    as_taught: int
    as_usual: int

    @property
    def all_as_taught(self) -> bool:
        """True when the robot does what the teacher did on every demonstrated step."""
        return self.steps > 0 and self.as_taught == self.steps


def agreement(lines: Sequence[Judged]) -> Agreement:
    """The totals of :func:`judge`'s lines."""
    return Agreement(
        steps=sum(line.steps for line in lines),
        as_taught=sum(line.as_taught or 0 for line in lines),
        as_usual=sum(line.as_usual for line in lines),
    )


def expected_behaviors(activity: Activity) -> list[tuple[str, str, str]]:
    """(when, behavior, whom) for each situation of the activity's usual rules, in the order
    they are checked — the first that fits decides — for the help and the staff guide.

    An activity without a situation table has none to list.
    """
    table = activity.situations
    if table is None:
        return []
    # In staff words ("Say goodbye"), as the keys and the Demonstrate screen say them.
    titles = {b.name: b.label for b in activity.repertoire().behaviors}
    return [
        (s.said, titles.get(s.behavior, s.behavior), "" if s.target is NO_TARGET else s.target.name)
        for s in table.situations
    ]


def help_rows(activity: Activity) -> list[tuple[str, str]]:
    """The usual rules as the help lists them: (number, "when …: behavior"), checked in order."""
    return [
        (f"{n}.", f"when {when}: {behavior}" + (f" ({whom})" if whom else ""))
        for n, (when, behavior, whom) in enumerate(expected_behaviors(activity), start=1)
    ]
