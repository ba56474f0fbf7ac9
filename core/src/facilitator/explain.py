"""Policies in plain words: each path of the tree becomes a rule staff can read."""

import math

from facilitator.features import FeatureSpec
from facilitator.tree import LEAF, Tree


def _condition(spec: FeatureSpec, op: str, value: float) -> str:
    """One condition in words; ``op`` is "<=" or ">", with "nan" appended when unknown passes."""
    above = op.startswith(">")
    unknown = " or unknown" if op.endswith("nan") else ""
    if math.isinf(value):  # a split that only separates unknown values from known ones
        return f"{spec.description}: {'unknown' if above else 'known'}"
    if spec.kind == "flag":
        answer = "yes" if above else "no"
    elif spec.kind == "count":
        answer = f"more than {int(value)}" if above else f"at most {int(value)}"
    else:
        answer = f"more than {value:g}" if above else f"at most {value:g}"
    return f"{spec.description}: {answer}{unknown}"


def _merge(conditions: list[tuple[int, str, float]]) -> list[tuple[int, str, float]]:
    """Keep the tightest bound per feature and direction, in first-seen order.

    Unknown values pass a merged condition only if they passed every condition merged into it.
    """
    kept: dict[tuple[int, bool], tuple[int, str, float]] = {}
    for f, op, value in conditions:
        key = (f, op.startswith(">"))
        old = kept.get(key)
        if old is None:
            kept[key] = (f, op, value)
            continue
        bound = max(old[2], value) if key[1] else min(old[2], value)
        nan = old[1].endswith("nan") and op.endswith("nan")
        kept[key] = (f, (">" if key[1] else "<=") + ("nan" if nan else ""), bound)
    return list(kept.values())


def tree_rules(
    tree: Tree, specs: tuple[FeatureSpec, ...]
) -> list[tuple[str, list[str], int, float]]:
    """(class, conditions in words, support, purity) for every leaf that saw any step."""
    out = []
    for leaf, conditions in tree.paths():
        if tree.feature[leaf] != LEAF or not sum(tree.counts[leaf]):
            continue
        label, support, purity = tree.majority(leaf)
        words = [_condition(specs[f], op, value) for f, op, value in _merge(conditions)]
        out.append((label, words, support, purity))
    return out


def describe_rules(document) -> list[str]:
    """Numbered rules for a policy document, with their targets."""
    rules = []
    titles = document.behavior_titles
    for number, (behavior, words, support, purity) in enumerate(
        tree_rules(document.behavior_tree, document.features), start=1
    ):
        lines = [
            f"Rule {number}: {titles.get(behavior, behavior)}  "
            f"(seen {support} times, {purity:.0%} of the steps here agree)"
        ]
        lines += [f"  {'if' if i == 0 else 'and'} {w}" for i, w in enumerate(words)] or ["  always"]
        target = document.target_trees.get(behavior)
        if target is not None:
            picks = [
                w for label, w, _, _ in tree_rules(target, document.user_features) if label == "yes"
            ]
            if picks:
                choice = " or ".join("(" + "; ".join(w) + ")" if w else "anyone" for w in picks)
                lines.append(f"  aimed at the player for whom {choice}")
        rules.append("\n".join(lines))
    return rules
