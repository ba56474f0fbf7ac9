"""Policies in plain words: each leaf of the tree becomes a rule staff can read.

Each leaf is described, in the spirit of C4.5's rule post-processor, by the fewest facts its
demonstrated steps share that set them apart from the steps of other behaviors ("when the card
beside the robot shows bingo"). The tree itself still makes the decisions; the rules explain
them.

Rules are said as sentences, in the order the activity lists its behaviors (which follows a
game: the greeting first, the goodbye last). Two rules whose words could both fit one
situation are tried on it: a step of one rule, changed only as far as the other rule needs,
is given to the tree, and where every such case goes to the same behavior, the other rule is
said to go first there. A bound on a count must set apart at least two demonstrated steps, as
the learner's thresholds must, so one odd step (a single joke) never becomes a number in a
rule's words; a behavior shown too rarely to be learned is named where it was shown.
"""

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Final

import numpy as np

from facilitator import sentences
from facilitator.c45 import KNOWN
from facilitator.features import FeatureSpec
from facilitator.models import FrozenModel
from facilitator.precedence import who_goes_first
from facilitator.tree import LEAF, Tree

if TYPE_CHECKING:
    from facilitator.policy import PolicyDocument


class Condition(FrozenModel):
    """Feature ``feature`` compared with ``value``: op is "<=" or ">", "nan" appended when
    unknown values pass too."""

    feature: int
    op: str
    value: float

    def holds(self, row: "Sequence[float] | np.ndarray") -> bool:
        """True if ``row`` satisfies the condition."""
        x = row[self.feature]
        if x != x:
            return self.op.endswith("nan")
        return x <= self.value if self.op.startswith("<=") else x > self.value


class Rule(FrozenModel):
    """One rule: its conditions, the class it gives, how many steps back it.

    ``gives_way_to`` lists the rules (by their place in the policy's list) that go first
    where their words and this rule's both fit.
    """

    label: str
    conditions: tuple[Condition, ...]
    support: int
    purity: float
    gives_way_to: tuple[int, ...] = ()


#: A bound on a count must rule out at least this many steps of other behaviors to be said,
#: as the learner's thresholds on counts need two steps on each side.
MIN_SET_APART: Final = 2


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


def _describe(
    x: np.ndarray, members: np.ndarray, others: np.ndarray, binary: Sequence[bool]
) -> list[Condition]:
    """The fewest facts shared by a leaf's steps that set them apart from other behaviors.

    Greedy, as C4.5's rule post-processor: take the fact that rules out the most steps of
    other behaviors, then the next, until none is left. The description depends on what the
    demonstrations showed, not on the order in which the tree happened to split. A bound on a
    feature of more than two values counts only where it rules out :data:`MIN_SET_APART`
    steps: one odd step is not worth a number.
    """
    chosen: list[Condition] = []
    remaining = others.copy()
    candidates = _candidates(x, members)
    while remaining.any() and candidates:
        excluded = [int((remaining & ~_holds(c, x)).sum()) for c in candidates]
        for i, c in enumerate(candidates):
            if not binary[c.feature] and c.value < KNOWN and excluded[i] < MIN_SET_APART:
                excluded[i] = 0
        best = max(range(len(candidates)), key=lambda i: (excluded[i], -i))
        if excluded[best] == 0:
            break
        chosen.append(candidates.pop(best))
        remaining &= _holds(chosen[-1], x)
    return sorted(chosen, key=lambda c: c.feature)


def _binary(x: np.ndarray) -> list[bool]:
    """Per feature: do its known values take at most the two values of a flag (0 and 1)?"""
    out = []
    for f in range(x.shape[1]):
        column = x[:, f]
        known = column[~np.isnan(column)]
        out.append(bool(np.isin(known, (0.0, 1.0)).all()))
    return out


def tree_rules(tree: Tree, rows: Sequence[Sequence[float]], labels: Sequence[str]) -> list[Rule]:
    """A rule in the fewest words for every leaf that training steps reached, each with the
    rules that go first where both fit."""
    x = np.asarray(rows, dtype=float)
    y = np.asarray(labels)
    binary = _binary(x)
    leaves = np.asarray([tree.leaf(row) for row in rows])
    found: list[tuple[str, list[Condition], int, float, np.ndarray]] = []
    for leaf, _ in tree.paths():
        if tree.feature[leaf] != LEAF or not sum(tree.counts[leaf]):
            continue
        label, support, purity = tree.majority(leaf)
        members = (leaves == leaf) & (y == label)
        found.append((label, _describe(x, members, y != label, binary), support, purity, members))
    first = who_goes_first(tree, x, binary, [(f[0], f[1], f[4]) for f in found])
    return [
        Rule(
            label=label,
            conditions=tuple(conditions),
            support=support,
            purity=purity,
            gives_way_to=first[i],
        )
        for i, (label, conditions, support, purity, _) in enumerate(found)
    ]


def say(spec: FeatureSpec, condition: Condition) -> str:
    """One condition in words, as part of a sentence ("the robot has not greeted the players")."""
    return _clause(spec, [condition])


def _clause(spec: FeatureSpec, conditions: Sequence[Condition]) -> str:
    """The conditions on one feature, said together: bounds on a count become one amount."""
    or_unknown = all(c.op.endswith("nan") for c in conditions) and any(
        c.value < KNOWN for c in conditions
    )
    spec = spec.model_copy(update={"description": spec.description.replace("_", " ")})
    checks = [c for c in conditions if c.value < KNOWN]
    if not checks:  # a split that only separates unknown values from known ones
        return sentences.unknown_clause(spec, conditions[0].op.startswith(">"))
    lows = [c.value for c in checks if c.op.startswith(">")]
    highs = [c.value for c in checks if c.op.startswith("<=")]
    low, high = (max(lows) if lows else None), (min(highs) if highs else None)
    if spec.kind == "flag":
        said = sentences.flag_clause(spec, holds=low is not None)
    elif spec.kind == "count":
        said = sentences.count_clause(spec, low, high)
    else:
        said = sentences.number_clause(spec, low, high)
    return f"{said}, or the robot cannot tell" if or_unknown else said


def _when(specs: Sequence[FeatureSpec], conditions: Sequence[Condition]) -> str:
    """Every condition of a rule, one clause per feature, in the order of the features."""
    by_feature: dict[int, list[Condition]] = {}
    for c in conditions:
        by_feature.setdefault(c.feature, []).append(c)
    return sentences.listed([_clause(specs[f], cs) for f, cs in sorted(by_feature.items())])


def _game_order(document: "PolicyDocument") -> list[int]:
    """The rules' places in the order the activity lists its behaviors (greeting first)."""
    order = {name: i for i, name in enumerate(document.behavior_titles)}
    return sorted(
        range(len(document.rules)),
        key=lambda i: (order.get(document.rules[i].label, len(order)), -document.rules[i].support),
    )


def _leaves_of(document: "PolicyDocument") -> list[int | None]:
    """The leaf each rule describes: rules are made one per reached leaf, in leaf order."""
    tree = document.behavior_tree
    leaves = [n for n, _ in tree.paths() if tree.feature[n] == LEAF and sum(tree.counts[n]) > 0]
    if len(leaves) != len(document.rules):
        return [None] * len(document.rules)
    return [
        leaf if tree.majority(leaf)[0] == rule.label else None
        for leaf, rule in zip(leaves, document.rules, strict=True)
    ]


def _times(n: int) -> str:
    return "once" if n == 1 else "twice" if n == 2 else f"{n} times"


def _seen(
    document: "PolicyDocument", rule: Rule, leaf: int | None, names: Mapping[str, str]
) -> str:
    """How well the rule is backed: how often it was shown, and what else was done there."""
    if rule.purity >= 1.0:
        if rule.support == 1:
            return "Seen once: show it in another game to be sure."
        return f"Seen {_times(rule.support)}, always so."
    others = []
    if leaf is not None:
        tree = document.behavior_tree
        learned = {r.label for r in document.rules}
        for cls, n in zip(tree.classes, tree.counts[leaf], strict=True):
            if n and cls != rule.label:
                thin = "" if cls in learned else ", too few to learn it from"
                others.append(f"{names.get(cls, cls)} {_times(n)}{thin}")
    also = f"; here you also did {sentences.listed(others)}" if others else ""
    return f"Seen {_times(rule.support)}{also} ({rule.purity:.0%} agree)."


def unlearned(document: "PolicyDocument", words: Mapping[str, str] | None = None) -> list[str]:
    """The behaviors the demonstrations showed that no rule gives, with how often shown."""
    names = {**document.behavior_titles, **(words or {})}
    tree = document.behavior_tree
    learned = {r.label for r in document.rules}
    return [
        f"{names.get(cls, cls)} (shown {_times(n)})"
        for cls, n in zip(tree.classes, tree.counts[0], strict=True)
        if n and cls not in learned
    ]


def _merged(rules: Sequence[Rule]) -> Rule:
    """Rules of one behavior with the same words as one: their steps added up."""
    if len(rules) == 1:
        return rules[0]
    support = sum(r.support for r in rules)
    total = sum(r.support / r.purity if r.purity else r.support for r in rules)
    return rules[0].model_copy(
        update={
            "support": support,
            "purity": support / total if total else 1.0,
            "gives_way_to": tuple(sorted({i for r in rules for i in r.gives_way_to})),
        }
    )


def _goes_first(numbers: Sequence[int]) -> str:
    """ "Rule 9 goes first where it also fits." / "Rules 4 and 9 go first where they …"."""
    if len(numbers) == 1:
        return f"Rule {numbers[0]} goes first where it also fits."
    return f"Rules {sentences.listed([str(n) for n in numbers])} go first where they also fit."


def describe_rules(document: "PolicyDocument", words: Mapping[str, str] | None = None) -> list[str]:
    """The rules in sentences, in game order, with the player each is aimed at and which
    rules go first where two fit.

    ``words`` names behaviors in place of the titles the policy recorded (staff's words).
    """
    names = {**document.behavior_titles, **(words or {})}
    leaves = _leaves_of(document)
    # Two leaves the same words describe are one rule to staff (their steps are added up).
    shown: list[list[int]] = []
    for index in _game_order(document):
        rule = document.rules[index]
        same = next(
            (
                group
                for group in shown
                if document.rules[group[0]].label == rule.label
                and document.rules[group[0]].conditions == rule.conditions
            ),
            None,
        )
        if same is None:
            shown.append([index])
        else:
            same.append(index)
    number = {index: n for n, group in enumerate(shown, start=1) for index in group}
    out = []
    for group in shown:
        rule = _merged([document.rules[i] for i in group])
        leaf = leaves[group[0]] if len(group) == 1 else None
        lines = [f"Rule {number[group[0]]}: {names.get(rule.label, rule.label)}"]
        when = _when(document.features, rule.conditions)
        lines.append("  " + (sentences.sentence(f"when {when}") if when else "In every situation."))
        picks = [
            _when(document.user_features, r.conditions) or "anyone"
            for r in document.target_rules.get(rule.label, ())
            if r.label == "yes"
        ]
        if picks:
            aimed = f"aimed at the player if {' or if '.join(picks)}"
            lines.append("  " + sentences.sentence(aimed))
        lines.append("  " + _seen(document, rule, leaf, names))
        first = sorted({number[i] for i in rule.gives_way_to if i in number} - {number[group[0]]})
        if first:
            lines.append("  " + _goes_first(first))
        out.append("\n".join(lines))
    return out
