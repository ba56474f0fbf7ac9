"""Which of two rules goes first where the words of both fit one situation.

A policy's rules are described one leaf at a time, each by the facts that set its steps apart
from the steps of other behaviors; two rules' words can then both fit a situation the
demonstrations never showed ("a joke is due" and "a player asks for help"). The tree decides
there, and this module finds out how: a demonstrated step of one rule is changed just as far
as the other rule needs, and given to the tree. Where every plausible such case goes to the
same rule, that rule goes first. A changed step is plausible only if the demonstrations
showed its changed values beside the others it keeps, so no rule is said to go first in a
situation the robot cannot meet (the robot at the front with a card beside it).
"""

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Final

import numpy as np

from facilitator.c45 import KNOWN
from facilitator.tree import Tree

if TYPE_CHECKING:
    from facilitator.explain import Condition

#: Steps of a rule tried against each other rule when looking for which goes first.
WITNESSES: Final = 8


class _Together:
    """What the demonstrations showed together, to judge whether a changed step is plausible.

    A step changed so that two rules fit is plausible only if each changed flag was seen
    with every other flag as it is there, and with every other feature known or unknown as it
    is there: a card "beside the robot" is unknown while the robot is at the front, and a
    card shows one state at a time, so a step that needs otherwise is no situation the robot
    meets. Counts are compared only as known or unknown: their values vary from game to game.
    """

    def __init__(self, x: np.ndarray, binary: Sequence[bool]) -> None:
        self.x = x
        self.binary = binary
        self._rows: dict[tuple[int, float], np.ndarray] = {}

    def _where(self, f: int, value: float) -> np.ndarray:
        """The demonstrated steps whose feature ``f`` is as ``value`` is (NaN: unknown)."""
        unknown = value != value
        key = (f, -1.0 if unknown else value if self.binary[f] else 0.0)
        if key not in self._rows:
            column = self.x[:, f]
            if unknown:
                self._rows[key] = np.isnan(column)
            elif self.binary[f]:
                self._rows[key] = column == value
            else:
                self._rows[key] = ~np.isnan(column)
        return self._rows[key]

    def plausible(self, row: np.ndarray, changed: Sequence[int]) -> bool:
        """True if each changed value was seen beside every other feature's value in ``row``."""
        for f in changed:
            rows = self._where(f, row[f])
            for g in range(len(row)):
                if g != f and not self._where(g, row[g])[rows].any():
                    return False
        return True


def _fitted(
    row: np.ndarray, conditions: Sequence["Condition"], binary: Sequence[bool]
) -> tuple[np.ndarray, list[int]] | None:
    """``row`` changed as little as needed for ``conditions`` to hold, and what changed.

    None when that would make a known value unknown or an unknown one known: such a change
    is no longer the same kind of situation.
    """
    out = row.copy()
    changed = []
    for c in conditions:
        if c.holds(out):
            continue
        if c.value >= KNOWN:
            return None
        above = c.op.startswith(">")
        if binary[c.feature]:
            value = 1.0 if above else 0.0
        else:
            value = float(math.floor(c.value) + 1 if above else math.floor(c.value))
        if out[c.feature] != out[c.feature]:
            return None
        out[c.feature] = value
        changed.append(c.feature)
    if not all(c.holds(out) for c in conditions):
        return None
    return out, changed


def who_goes_first(
    tree: Tree,
    x: np.ndarray,
    binary: Sequence[bool],
    rules: Sequence[tuple[str, Sequence["Condition"], np.ndarray]],
) -> list[tuple[int, ...]]:
    """For each rule, the rules that go first where both could fit.

    Steps of each rule are changed just enough for the other rule to fit too; where every
    plausible such case goes to the other rule's behavior, the other rule goes first, and
    where every one stays with this rule's, this one does.
    """
    together = _Together(x, binary)
    gives_way: list[set[int]] = [set() for _ in rules]
    for a, (label_a, conditions_a, members_a) in enumerate(rules):
        for b in range(a + 1, len(rules)):
            label_b, conditions_b, members_b = rules[b]
            if label_a == label_b:
                continue
            outcomes = set()
            for members, keep, fit in (
                (members_a, conditions_a, conditions_b),
                (members_b, conditions_b, conditions_a),
            ):
                for index in np.flatnonzero(members)[:WITNESSES]:
                    fitted = _fitted(x[index], fit, binary)
                    if fitted is None or not all(c.holds(fitted[0]) for c in keep):
                        continue
                    if together.plausible(*fitted):
                        outcomes.add(tree.majority(tree.leaf(fitted[0].tolist()))[0])
            if outcomes == {label_b}:
                gives_way[a].add(b)
            elif outcomes == {label_a}:
                gives_way[b].add(a)
    return [tuple(sorted(g)) for g in gives_way]
