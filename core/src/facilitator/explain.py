"""Policies in plain words: each leaf of the tree becomes a rule staff can read.

Rules are simplified the way C4.5's rule post-processor does it: a condition is dropped when
the demonstrations that satisfy the rest of the rule all agree with the rule anyway, so a rule
keeps only the facts that matter ("if the card beside the robot shows bingo"). The tree itself
still makes the decisions; the rules explain them.
"""

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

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


def _merge(conditions: list[Condition]) -> list[Condition]:
    """Keep the tightest bound per feature and direction, in first-seen order."""
    kept: dict[tuple[int, bool], Condition] = {}
    for c in conditions:
        key = (c.feature, c.op.startswith(">"))
        old = kept.get(key)
        if old is None:
            kept[key] = c
            continue
        bound = max(old.value, c.value) if key[1] else min(old.value, c.value)
        nan = old.op.endswith("nan") and c.op.endswith("nan")
        op = (">" if key[1] else "<=") + ("nan" if nan else "")
        kept[key] = Condition(feature=c.feature, op=op, value=bound)
    return list(kept.values())


def _simplify(
    conditions: list[Condition], label: str, rows: Sequence[Sequence[float]], labels: Sequence[str]
) -> list[Condition]:
    def disagreeing(conds: list[Condition]) -> int:
        return sum(
            1
            for row, y in zip(rows, labels, strict=True)
            if y != label and all(c.holds(row) for c in conds)
        )

    wrong = disagreeing(conditions)
    kept = list(conditions)
    for condition in list(conditions):
        trial = [c for c in kept if c is not condition]
        if disagreeing(trial) <= wrong:
            kept = trial
    # "or unknown" only where unknown values really reach the rule.
    matching = [row for row in rows if all(c.holds(row) for c in kept)]
    out = []
    for c in kept:
        if c.op.endswith("nan") and not any(row[c.feature] != row[c.feature] for row in matching):
            c = Condition(feature=c.feature, op=c.op[:-3], value=c.value)
        out.append(c)
    return out


def tree_rules(tree: Tree, rows: Sequence[Sequence[float]], labels: Sequence[str]) -> list[Rule]:
    """A simplified rule for every leaf that training steps reached."""
    out = []
    for leaf, path in tree.paths():
        if tree.feature[leaf] != LEAF or not sum(tree.counts[leaf]):
            continue
        label, support, purity = tree.majority(leaf)
        conditions = _merge([Condition(feature=f, op=op, value=v) for f, op, v in path])
        out.append(
            Rule(
                label=label,
                conditions=tuple(_simplify(conditions, label, rows, labels)),
                support=support,
                purity=purity,
            )
        )
    return out


def say(spec: FeatureSpec, condition: Condition) -> str:
    """One condition in words."""
    above = condition.op.startswith(">")
    unknown = " or unknown" if condition.op.endswith("nan") else ""
    if math.isinf(condition.value):  # a split that only separates unknown values from known ones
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
            f"(seen {rule.support} times, {rule.purity:.0%} of the steps here agree)"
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
            lines.append(f"  aimed at the player for whom {' — or — '.join(picks)}")
        out.append("\n".join(lines))
    return out
