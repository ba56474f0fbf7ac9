"""A decision tree as plain data: walked without scikit-learn, saved as JSON.

Each node is an index into parallel tuples. Leaves have ``feature == -1``. A missing (NaN)
value goes to the side ``missing_left`` names. Every leaf keeps, per class, how many
demonstrated steps reached it, and per feature the range of values seen there, so a policy can
say how well supported a decision is and whether an observation is new to it.

A tree read from a file is checked whole before it is walked: every node is reached from the
root exactly once (so a walk ends), leaves have no children, thresholds and ranges are finite
and counts are whole numbers of steps.
"""

import math
from collections.abc import Sequence
from typing import Annotated, Self

from pydantic import Field, model_validator

from facilitator.limits import MAX_COUNT
from facilitator.models import FrozenModel

LEAF = -1

Finite = Annotated[float, Field(allow_inf_nan=False)]
#: How many demonstrated steps of a class reached a node.
StepCount = Annotated[int, Field(ge=0, le=MAX_COUNT)]


class FeatureRange(FrozenModel):
    """Values of one feature seen at a leaf: ``lo``..``hi`` (None if only missing was seen)."""

    lo: Finite | None = None
    hi: Finite | None = None
    missing: bool = False

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if self.lo is not None and self.hi is not None and self.lo > self.hi:
            raise ValueError(f"range {self.lo}..{self.hi} runs backwards")
        return self

    def covers(self, value: float) -> bool:
        """True if ``value`` lies within what was seen here."""
        if value != value:  # NaN: unobserved
            return self.missing
        return self.lo is not None and self.hi is not None and self.lo <= value <= self.hi


class Tree(FrozenModel):
    """A fitted decision tree over ``classes``; node 0 is the root.

    Which features exist is the policy's to say: :meth:`check_features` checks the tree
    against their number.
    """

    classes: tuple[str, ...]
    feature: tuple[int, ...]
    threshold: tuple[Finite, ...]
    left: tuple[int, ...]
    right: tuple[int, ...]
    missing_left: tuple[bool, ...]
    counts: tuple[tuple[StepCount, ...], ...]
    ranges: tuple[tuple[FeatureRange, ...] | None, ...]

    @model_validator(mode="after")
    def _shape(self) -> Self:
        n = len(self.feature)
        if not n:
            raise ValueError("the tree has no nodes")
        if not self.classes:
            raise ValueError("the tree has no classes to decide between")
        for name in ("threshold", "left", "right", "missing_left", "counts", "ranges"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"tree has {n} nodes but {len(getattr(self, name))} {name}")
        if "" in self.classes:
            raise ValueError("classes: a class has an empty name")
        twice = sorted({c for c in self.classes if self.classes.count(c) > 1})
        if twice:
            raise ValueError(f"classes: {twice[0]!r} is listed more than once")
        for node, cls_counts in enumerate(self.counts):
            if len(cls_counts) != len(self.classes):
                raise ValueError(
                    f"node {node} has {len(cls_counts)} class counts "
                    f"for {len(self.classes)} classes"
                )
        self._check_links()
        return self

    def _check_links(self) -> None:
        """Every node reached from the root exactly once: no loop, no shared or stray node."""
        n = len(self.feature)
        reached = {0}
        stack = [0]
        while stack:
            node = stack.pop()
            f, children = self.feature[node], (self.left[node], self.right[node])
            if f == LEAF:
                if children != (LEAF, LEAF):
                    raise ValueError(f"node {node} is a leaf but has children {list(children)}")
                continue
            if f < 0:
                raise ValueError(f"node {node} splits on feature {f}; features count from 0")
            for child in children:
                if not 0 <= child < n:
                    raise ValueError(f"node {node} links to node {child}; the tree has {n} nodes")
                if child in reached:
                    raise ValueError(
                        f"node {node} links to node {child}, which is already in the tree "
                        "(a loop, or a node with two parents)"
                    )
                reached.add(child)
                stack.append(child)
        if len(reached) != n:
            stray = min(set(range(n)) - reached)
            raise ValueError(f"node {stray} is not reached from the root (node 0)")

    def check_features(self, count: int) -> None:
        """``ValueError`` unless the tree splits on, and keeps ranges for, ``count`` features."""
        for node, f in enumerate(self.feature):
            if f >= count:
                raise ValueError(f"node {node} splits on feature {f}, but there are {count}")
        for node, ranges in enumerate(self.ranges):
            if ranges is not None and len(ranges) != count:
                raise ValueError(
                    f"node {node} keeps ranges of {len(ranges)} features, but there are {count}"
                )

    def leaf(self, x: Sequence[float]) -> int:
        """The leaf ``x`` falls into."""
        node = 0
        feature, threshold = self.feature, self.threshold
        left, right, missing_left = self.left, self.right, self.missing_left
        while feature[node] != LEAF:
            value = x[feature[node]]
            if value != value:
                node = left[node] if missing_left[node] else right[node]
            elif value <= threshold[node]:
                node = left[node]
            else:
                node = right[node]
        return node

    def majority(self, leaf: int) -> tuple[str, int, float]:
        """(class, support, purity) at ``leaf``; support counts the agreeing steps."""
        counts = self.counts[leaf]
        best = max(range(len(counts)), key=counts.__getitem__)
        total = sum(counts)
        return self.classes[best], counts[best], (counts[best] / total if total else 0.0)

    def is_seen(self, leaf: int, x: Sequence[float]) -> bool:
        """True if every feature of ``x`` lies within what the leaf's steps showed."""
        ranges = self.ranges[leaf]
        return ranges is not None and all(r.covers(v) for r, v in zip(ranges, x, strict=True))

    def paths(self) -> list[tuple[int, list[tuple[int, str, float]]]]:
        """Every leaf with the conditions leading to it: (feature, "<=", ">" or "nan", value)."""
        out: list[tuple[int, list[tuple[int, str, float]]]] = []
        stack: list[tuple[int, list[tuple[int, str, float]]]] = [(0, [])]
        while stack:
            node, conditions = stack.pop()
            f = self.feature[node]
            if f == LEAF:
                out.append((node, conditions))
                continue
            t = self.threshold[node]
            low = "<=nan" if self.missing_left[node] else "<="
            high = ">" if self.missing_left[node] else ">nan"
            stack.append((self.right[node], [*conditions, (f, high, t)]))
            stack.append((self.left[node], [*conditions, (f, low, t)]))
        out.sort(key=lambda item: item[0])
        return out


def summarise_leaves(
    tree_feature: Sequence[int],
    tree_threshold: Sequence[float],
    left: Sequence[int],
    right: Sequence[int],
    missing_left: Sequence[bool],
    classes: Sequence[str],
    rows: Sequence[Sequence[float]],
    labels: Sequence[str],
) -> Tree:
    """Build a :class:`Tree` from node arrays, counting the training rows at every node."""
    n_nodes = len(tree_feature)
    index = {c: i for i, c in enumerate(classes)}
    counts = [[0] * len(classes) for _ in range(n_nodes)]
    lo: list[list[float]] = [[math.inf] * len(rows[0]) if rows else [] for _ in range(n_nodes)]
    hi: list[list[float]] = [[-math.inf] * len(rows[0]) if rows else [] for _ in range(n_nodes)]
    missing: list[list[bool]] = [[False] * len(rows[0]) if rows else [] for _ in range(n_nodes)]
    bare = Tree(
        classes=tuple(classes),
        feature=tuple(tree_feature),
        threshold=tuple(float(t) for t in tree_threshold),
        left=tuple(left),
        right=tuple(right),
        missing_left=tuple(bool(m) for m in missing_left),
        counts=tuple((0,) * len(classes) for _ in range(n_nodes)),
        ranges=(None,) * n_nodes,
    )
    for row, label in zip(rows, labels, strict=True):
        node = bare.leaf(row)
        counts[node][index[label]] += 1
        for f, value in enumerate(row):
            if value != value:
                missing[node][f] = True
            else:
                lo[node][f] = min(lo[node][f], value)
                hi[node][f] = max(hi[node][f], value)
    ranges = tuple(
        None
        if tree_feature[node] != LEAF or not sum(counts[node])
        else tuple(
            FeatureRange(
                lo=None if math.isinf(lo[node][f]) else lo[node][f],
                hi=None if math.isinf(hi[node][f]) else hi[node][f],
                missing=missing[node][f],
            )
            for f in range(len(lo[node]))
        )
        for node in range(n_nodes)
    )
    # Internal nodes count everything below them, so rules can quote their support too.
    for node in reversed(range(n_nodes)):
        if tree_feature[node] != LEAF:
            counts[node] = [
                a + b for a, b in zip(counts[left[node]], counts[right[node]], strict=True)
            ]
    return bare.model_copy(update={"counts": tuple(tuple(c) for c in counts), "ranges": ranges})


def raise_thin_splits(
    feature: Sequence[int],
    threshold: Sequence[float],
    left: Sequence[int],
    right: Sequence[int],
    missing_left: Sequence[bool],
    rows: Sequence[Sequence[float]],
    thin: Sequence[bool],
    min_support: int,
) -> tuple[list[int], list[float], list[int], list[int], list[bool]]:
    """Drop splits on ``thin`` features that set apart fewer than ``min_support`` steps.

    Such a split is replaced by its larger child, as C4.5's subtree raising does, so one odd
    demonstrated step cannot carve out an interval of a count for itself while the splits
    below the larger side are kept. Returns new node arrays, numbered parent before child.
    """
    support = [0] * len(feature)
    for row in rows:
        node = 0
        while True:
            support[node] += 1
            f = feature[node]
            if f == LEAF:
                break
            value = row[f]
            if value != value:
                node = left[node] if missing_left[node] else right[node]
            else:
                node = left[node] if value <= threshold[node] else right[node]
    out: tuple[list[int], list[float], list[int], list[int], list[bool]] = ([], [], [], [], [])

    def build(node: int) -> int:
        f = feature[node]
        while (
            f != LEAF and thin[f] and min(support[left[node]], support[right[node]]) < min_support
        ):
            node = left[node] if support[left[node]] >= support[right[node]] else right[node]
            f = feature[node]
        index = len(out[0])
        out[0].append(f)
        out[1].append(threshold[node])
        out[2].append(LEAF)
        out[3].append(LEAF)
        out[4].append(missing_left[node])
        if f != LEAF:
            out[2][index] = build(left[node])
            out[3][index] = build(right[node])
        return index

    build(0)
    return out
