"""Which situations of the activity's Table I the chosen demonstrations showed, and how often."""

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from facilitator.activity import Activity, StateLabel
from facilitator.models import Trajectory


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
