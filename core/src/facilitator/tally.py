"""Table I, filled in step by step: how often the robot did what the instructed rules expect."""

from collections import Counter
from dataclasses import dataclass, field

from facilitator.activity import StateLabel, TableRow
from facilitator.models import Command, FrozenModel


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
