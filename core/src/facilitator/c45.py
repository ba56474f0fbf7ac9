"""A C4.5 decision-tree inducer in numpy, as in the paper (Quinlan's C4.5).

What it keeps of C4.5:
- splits chosen by information gain, or, with ``criterion="gain_ratio"``, by C4.5's gain
  ratio among the candidates whose gain is at least the average (see docs/learning.md for why
  plain gain is the default here);
- thresholds on counts and numbers pay the MDL penalty log2(V − 1)/N of C4.5 release 8
  (V distinct values), so a fact (a flag) is preferred to an interval that explains the same;
- a count or number threshold needs at least ``min_count_support`` steps on each side (C4.5's
  minimum number of objects, applied to thresholds only, so a single demonstrated game can
  still teach a situation that occurs once in it);
- unknown values: a split sends them to the side where they fit best, or splits known from
  unknown when that is itself informative;
- error-based (pessimistic) pruning with confidence factor 0.25 by subtree replacement.

Rows are lists of floats (NaN for unknown); labels are strings. The result is the node arrays
that :func:`facilitator.tree.summarise_leaves` turns into a :class:`~facilitator.tree.Tree`.
"""

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

LEAF = -1
#: The threshold of a split that sends every known value left and unknown values right. It is
#: finite so that policies stay standard JSON.
KNOWN = sys.float_info.max
_EPS = 1e-9
# C4.5 replaces a subtree by a leaf unless the subtree's estimate is lower by this much.
_PRUNE_MARGIN = 0.1


#: The node arrays of a grown tree: feature, threshold, left, right, missing_left.
NodeArrays = tuple[list[int], list[float], list[int], list[int], list[bool]]


@dataclass(frozen=True)
class _Split:
    feature: int
    threshold: float
    missing_left: bool
    gain: float
    ratio: float


def _entropy(counts: np.ndarray) -> np.ndarray:
    """Entropy in bits of class-count vectors along the last axis."""
    total = counts.sum(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(total > 0, counts / np.maximum(total, 1), 0.0)
        logs = np.where(p > 0, np.log2(np.where(p > 0, p, 1.0)), 0.0)
    return -(p * logs).sum(axis=-1)


def _split_info(sizes: np.ndarray, n: float) -> np.ndarray:
    p = sizes / n
    with np.errstate(divide="ignore", invalid="ignore"):
        return -(np.where(p > 0, p * np.log2(np.where(p > 0, p, 1.0)), 0.0)).sum(axis=-1)


class C45:
    """Grows and prunes one tree; call :meth:`fit` once."""

    def __init__(
        self,
        *,
        thin: Sequence[bool],
        min_count_support: int = 2,
        criterion: str = "gain",
        confidence: float | None = 0.25,
        max_depth: int | None = None,
    ) -> None:
        if criterion not in ("gain", "gain_ratio"):
            raise ValueError(f"criterion must be 'gain' or 'gain_ratio', got {criterion!r}")
        self.thin = list(thin)
        self.min_count_support = min_count_support
        self.confidence = confidence
        self.max_depth = max_depth
        self.criterion = criterion

    def fit(
        self, rows: Sequence[Sequence[float]], labels: Sequence[str]
    ) -> tuple[NodeArrays, list[str]]:
        """Node arrays (feature, threshold, left, right, missing_left) and the class names."""
        self.classes = sorted(set(labels))
        index = {c: i for i, c in enumerate(self.classes)}
        self.x = np.asarray(rows, dtype=float)
        self.y = np.asarray([index[label] for label in labels], dtype=np.int64)
        self.onehot = np.eye(len(self.classes))[self.y]
        self.nodes: list[list] = []  # [feature, threshold, left, right, missing_left]
        self._grow(np.arange(len(self.y)), depth=0)
        if self.confidence is not None:
            self._prune(0, np.arange(len(self.y)))
        return self._compact(), self.classes

    # --- growing ----------------------------------------------------------------------------

    def _new(self) -> int:
        self.nodes.append([LEAF, 0.0, LEAF, LEAF, False])
        return len(self.nodes) - 1

    def _grow(self, idx: np.ndarray, depth: int) -> int:
        node = self._new()
        counts = self.onehot[idx].sum(axis=0)
        if (counts > 0).sum() <= 1 or len(idx) < 2:
            return node
        if self.max_depth is not None and depth >= self.max_depth:
            return node
        split = self._best_split(idx, counts)
        if split is None:
            return node
        go_left = self._goes_left(idx, split)
        if go_left.all() or not go_left.any():
            return node
        self.nodes[node][:2] = [split.feature, split.threshold]
        self.nodes[node][4] = split.missing_left
        left = self._grow(idx[go_left], depth + 1)
        right = self._grow(idx[~go_left], depth + 1)
        self.nodes[node][2:4] = [left, right]
        return node

    def _goes_left(self, idx: np.ndarray, split: _Split) -> np.ndarray:
        values = self.x[idx, split.feature]
        missing = np.isnan(values)
        with np.errstate(invalid="ignore"):
            known_left = values <= split.threshold
        return np.where(missing, split.missing_left, known_left)

    def _best_split(self, idx: np.ndarray, counts: np.ndarray) -> _Split | None:
        n = float(len(idx))
        base = float(_entropy(counts))
        candidates: list[_Split] = []
        for f in range(self.x.shape[1]):
            candidates += self._candidates(idx, f, n, base)
        useful = [c for c in candidates if c.gain > _EPS]
        if not useful:
            return None
        average = sum(c.gain for c in useful) / len(useful)
        pool = [c for c in useful if c.gain >= average - _EPS]
        # Highest gain ratio; on a tie a flag before a threshold, then the earlier feature.
        if self.criterion == "gain":
            return max(
                useful, key=lambda c: (round(c.gain, 9), not self.thin[c.feature], -c.feature)
            )
        return max(pool, key=lambda c: (round(c.ratio, 9), not self.thin[c.feature], -c.feature))

    def _candidates(self, idx: np.ndarray, f: int, n: float, base: float) -> list[_Split]:
        values = self.x[idx, f]
        missing = np.isnan(values)
        miss_counts = self.onehot[idx[missing]].sum(axis=0)
        known = ~missing
        if not known.any():
            return []
        order = np.argsort(values[known], kind="stable")
        v = values[known][order]
        cum = np.cumsum(self.onehot[idx[known]][order], axis=0)
        cuts = np.nonzero(np.diff(v) > 0)[0]  # split after position i
        out: list[_Split] = []
        distinct = len(cuts) + 1
        penalty = math.log2(distinct - 1) / n if self.thin[f] and distinct > 1 else 0.0
        minimum = self.min_count_support if self.thin[f] else 1
        total_known = cum[-1]
        if len(cuts):
            left_known = cum[cuts]
            right_known = total_known - left_known
            for missing_left in (True, False):
                left = left_known + (miss_counts if missing_left else 0)
                right = right_known + (0 if missing_left else miss_counts)
                sizes = np.stack([left.sum(axis=1), right.sum(axis=1)], axis=1)
                ok = (left_known.sum(axis=1) >= minimum) & (right_known.sum(axis=1) >= minimum)
                gain = base - (sizes[:, 0] * _entropy(left) + sizes[:, 1] * _entropy(right)) / n
                gain = gain - penalty
                info = _split_info(sizes, n)
                for i in np.nonzero(ok & (info > _EPS))[0]:
                    threshold = float((v[cuts[i]] + v[cuts[i] + 1]) / 2)
                    out.append(
                        _Split(f, threshold, missing_left, float(gain[i]), float(gain[i] / info[i]))
                    )
                if not missing.any():
                    break  # both assignments are the same split
        if missing.any():
            # Known versus unknown is itself a split: "the robot is beside a player or not".
            sizes = np.array([total_known.sum(), miss_counts.sum()])
            gain = base - (sizes[0] * _entropy(total_known) + sizes[1] * _entropy(miss_counts)) / n
            known_info = float(_split_info(sizes, n))
            if known_info > _EPS:
                out.append(_Split(f, KNOWN, False, float(gain), float(gain) / known_info))
        return out

    # --- pruning ----------------------------------------------------------------------------

    def _prune(self, node: int, idx: np.ndarray) -> float:
        """Prune below ``node``; returns the subtree's estimated errors on ``idx``."""
        counts = self.onehot[idx].sum(axis=0)
        n = len(idx)
        leaf_errors = n - counts.max() if n else 0.0
        as_leaf = self._estimate(leaf_errors, n)
        feature, threshold, left, right, missing_left = self.nodes[node]
        if feature == LEAF:
            return as_leaf
        go_left = self._goes_left(idx, _Split(feature, threshold, missing_left, 0.0, 0.0))
        below = self._prune(left, idx[go_left]) + self._prune(right, idx[~go_left])
        if as_leaf <= below + _PRUNE_MARGIN:
            self.nodes[node] = [LEAF, 0.0, LEAF, LEAF, False]
            return as_leaf
        return below

    def _estimate(self, errors: float, n: int) -> float:
        """C4.5's pessimistic error count: n times the upper confidence limit of the rate."""
        if n == 0:
            return 0.0
        return n * _upper_limit(round(errors), n, self.confidence or 0.25)

    def _compact(self) -> NodeArrays:
        out: NodeArrays = ([], [], [], [], [])

        def visit(node: int) -> int:
            feature, threshold, left, right, missing_left = self.nodes[node]
            index = len(out[0])
            out[0].append(feature)
            out[1].append(threshold)
            out[2].append(LEAF)
            out[3].append(LEAF)
            out[4].append(missing_left)
            if feature != LEAF:
                out[2][index] = visit(left)
                out[3][index] = visit(right)
            return index

        visit(0)
        return out


def _upper_limit(errors: int, n: int, confidence: float) -> float:
    """The p at which seeing at most ``errors`` errors in ``n`` has probability ``confidence``."""
    if errors >= n:
        return 1.0
    if errors == 0:
        return 1.0 - confidence ** (1.0 / n)
    lo, hi = errors / n, 1.0
    for _ in range(40):
        mid = (lo + hi) / 2
        if _binomial_cdf(errors, n, mid) > confidence:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def _binomial_cdf(k: int, n: int, p: float) -> float:
    log_p, log_q = math.log(p), math.log1p(-p)
    total = 0.0
    for i in range(k + 1):
        total += math.exp(
            math.lgamma(n + 1)
            - math.lgamma(i + 1)
            - math.lgamma(n - i + 1)
            + i * log_p
            + (n - i) * log_q
        )
    return total
