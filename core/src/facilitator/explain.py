"""Policies in plain words: each leaf of the tree becomes a rule staff can read.

Each leaf is described, in the spirit of C4.5's rule post-processor, by the fewest facts its
demonstrated steps share that set them apart from the steps of other behaviors ("if the card
beside the robot shows bingo"). The tree itself still makes the decisions; the rules explain
them.
"""

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from facilitator.c45 import KNOWN
from facilitator.features import FeatureSpec
from facilitator.models import FrozenModel
from facilitator.tree import LEAF, Tree

if TYPE_CHECKING:
    from facilitator.policy import PolicyDocument


class Condition(FrozenModel):
    """Feature ``feature`` compared with ``value``: op is "<=" or ">", "nan" appended when
    unknown values pass too."""

    feature: int
    op: str
    value: float

    def holds(self, row: Sequence[float]) -> bool:
        """True if ``row`` satisfies the condition."""
        x = row[self.feature]
        if x != x:
            return self.op.endswith("nan")
        return x <= self.value if self.op.startswith("<=") else x > self.value


class Rule(FrozenModel):
    """One rule: its conditions, the class it gives, how many steps back it."""

    label: str
    conditions: tuple[Condition, ...]
    support: int
    purity: float


def _candidates(x: np.ndarray, members: np.ndarray) -> list[Condition]:
    """Single-feature conditions that every step of a leaf satisfies."""
    out = []
    for f in range(x.shape[1]):
        values = x[members, f]
        unknown = np.isnan(values)
        if unknown.all():
            out.append(Condition(feature=f, op=">nan", value=KNOWN))
            continue
        if unknown.any():
            continue
        lo, hi = float(values.min()), float(values.max())
        out.append(Condition(feature=f, op=">", value=lo - 0.5))
        out.append(Condition(feature=f, op="<=", value=hi + 0.5))
    return out


def _holds(condition: Condition, x: np.ndarray) -> np.ndarray:
    column = x[:, condition.feature]
    unknown = np.isnan(column)
    with np.errstate(invalid="ignore"):
        known = (
            column > condition.value if condition.op.startswith(">") else column <= condition.value
        )
    return np.where(unknown, condition.op.endswith("nan"), known)


def _describe(x: np.ndarray, members: np.ndarray, others: np.ndarray) -> list[Condition]:
    """The fewest facts shared by a leaf's steps that set them apart from other behaviors.

    Greedy, as C4.5's rule post-processor: take the fact that rules out the most steps of
    other behaviors, then the next, until none is left. The description depends on what the
    demonstrations showed, not on the order in which the tree happened to split.
    """
    chosen: list[Condition] = []
    remaining = others.copy()
    candidates = _candidates(x, members)
    while remaining.any() and candidates:
        excluded = [int((remaining & ~_holds(c, x)).sum()) for c in candidates]
        best = max(range(len(candidates)), key=lambda i: (excluded[i], -i))
        if excluded[best] == 0:
            break
        chosen.append(candidates.pop(best))
        remaining &= _holds(chosen[-1], x)
    return sorted(chosen, key=lambda c: c.feature)


def tree_rules(tree: Tree, rows: Sequence[Sequence[float]], labels: Sequence[str]) -> list[Rule]:
    """A rule in the fewest words for every leaf that training steps reached."""
    x = np.asarray(rows, dtype=float)
    y = np.asarray(labels)
    leaves = np.asarray([tree.leaf(row) for row in rows])
    out = []
    for leaf, _ in tree.paths():
        if tree.feature[leaf] != LEAF or not sum(tree.counts[leaf]):
            continue
        label, support, purity = tree.majority(leaf)
        members = (leaves == leaf) & (y == label)
        conditions = _describe(x, members, y != label)
        out.append(Rule(label=label, conditions=tuple(conditions), support=support, purity=purity))
    return out


def say(spec: FeatureSpec, condition: Condition) -> str:
    """One condition in words."""
    above = condition.op.startswith(">")
    unknown = " or unknown" if condition.op.endswith("nan") else ""
    if condition.value >= KNOWN:  # a split that only separates unknown values from known ones
        return f"{spec.description}: {'unknown' if above else 'known'}"
    if spec.kind == "flag":
        answer = "yes" if above else "no"
    elif spec.kind == "count":
        answer = f"more than {int(condition.value)}" if above else f"at most {int(condition.value)}"
    else:
        answer = f"more than {condition.value:g}" if above else f"at most {condition.value:g}"
    return f"{spec.description}: {answer}{unknown}"


def describe_rules(document: "PolicyDocument") -> list[str]:
    """Numbered rules for a policy document, with the player each one is aimed at."""
    out = []
    titles = document.behavior_titles
    for number, rule in enumerate(document.rules, start=1):
        lines = [
            f"Rule {number}: {titles.get(rule.label, rule.label)}  "
            f"(seen {rule.support} time{'' if rule.support == 1 else 's'}, "
            f"{rule.purity:.0%} of the steps here agree)"
        ]
        words = [say(document.features[c.feature], c) for c in rule.conditions]
        lines += [f"  {'if' if i == 0 else 'and'} {w}" for i, w in enumerate(words)] or ["  always"]
        picks = [
            " and ".join(say(document.user_features[c.feature], c) for c in r.conditions)
            or "anyone"
            for r in document.target_rules.get(rule.label, ())
            if r.label == "yes"
        ]
        if picks:
            lines.append(f"  aimed at the player if {' — or — '.join(picks)}")
        out.append("\n".join(lines))
    return out
