"""Activity learning: a decision tree learns the state → behavior mapping from trajectories.

Two tree inducers sit behind one learner, both with scikit-learn estimator conventions
(``get_params``/``set_params``, ``fit`` returning the learner, the result in ``policy_``):

- ``algorithm="c45"`` (default): the paper's C4.5, in :mod:`facilitator.c45` — entropy-based
  splits, the MDL penalty and minimum support for thresholds on counts, unknown values, and
  pessimistic pruning.
- ``algorithm="cart"``: scikit-learn's ``DecisionTreeClassifier`` with the entropy criterion,
  native missing-value support and cost-complexity pruning scaled to the training set, plus
  the same minimum support for count thresholds.

docs/learning.md compares them on the paper's experiments and says why C4.5 is the default.
"""

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np

# scikit-learn ships no type information.
from sklearn.base import BaseEstimator  # type: ignore[import-untyped]
from sklearn.tree import DecisionTreeClassifier  # type: ignore[import-untyped]

from facilitator.activity import Activity
from facilitator.c45 import C45, KNOWN
from facilitator.errors import FacilitatorError
from facilitator.explain import Rule, tree_rules
from facilitator.features import FeatureSpec, StateExtractor
from facilitator.models import Step, Trajectory
from facilitator.policy import Policy, PolicyDocument, TrainingSummary
from facilitator.tree import LEAF, Tree, raise_thin_splits, summarise_leaves

YES, NO = "yes", "no"


class DecisionTreeLearner(BaseEstimator):
    """Learns a :class:`Policy` from demonstration trajectories.

    ``min_count_support``: a threshold on a count needs this many demonstrated steps on each
    side, so one wrong step cannot carve out an interval for itself. ``confidence``: C4.5's
    pruning confidence factor (None: no pruning). ``pruning``: CART's cost-complexity penalty,
    in steps of the training set.
    """

    def __init__(
        self,
        *,
        algorithm: Literal["c45", "cart"] = "c45",
        criterion: Literal["gain", "gain_ratio"] = "gain",
        confidence: float | None = 0.25,
        min_count_support: int = 2,
        pruning: float = 1.0,
        max_depth: int | None = None,
        random_state: int = 0,
    ):
        self.algorithm = algorithm
        self.criterion = criterion
        self.confidence = confidence
        self.min_count_support = min_count_support
        self.pruning = pruning
        self.max_depth = max_depth
        self.random_state = random_state

    def fit(self, trajectories: Sequence[Trajectory], activity: Activity) -> "DecisionTreeLearner":
        """Learn from ``trajectories`` of ``activity``; the result is :attr:`policy_`."""
        steps = _checked_steps(trajectories, activity)
        extractor = activity.extractor()
        repertoire = activity.repertoire()
        rows = _feature_rows(trajectories, extractor)
        labels = [s.command.behavior for s in steps]
        behavior_tree = self._fit_tree(rows, labels, extractor.features)
        target_trees: dict[str, Tree] = {}
        target_rules: dict[str, tuple[Rule, ...]] = {}
        for behavior in repertoire.behaviors:
            if behavior.target != "user":
                continue
            user_rows, user_labels = [], []
            for step in steps:
                if step.command.behavior == behavior.name and step.command.target is not None:
                    for user in step.observation.users:
                        user_rows.append(extractor.extract_user(step.observation, user))
                        user_labels.append(YES if user.id == step.command.target else NO)
            if user_rows:
                tree = self._fit_tree(user_rows, user_labels, extractor.user_features)
                target_trees[behavior.name] = tree
                target_rules[behavior.name] = tuple(tree_rules(tree, user_rows, user_labels))
        document = PolicyDocument(
            activity=activity.name,
            plugin_version=activity.version,
            schema_digest=extractor.digest,
            features=extractor.features,
            user_features=extractor.user_features,
            behavior_titles={b.name: b.title for b in repertoire.behaviors},
            behavior_tree=behavior_tree,
            target_trees=target_trees,
            rules=tuple(tree_rules(behavior_tree, rows, labels)),
            target_rules=target_rules,
            training=TrainingSummary(
                trajectories=len(trajectories),
                steps=len(steps),
                demonstrators=tuple(sorted({t.header.demonstrator for t in trajectories})),
                learner=dict(self.get_params()),
            ),
        )
        self.policy_ = Policy(document, extractor)
        return self

    def _fit_tree(
        self, rows: list[list[float]], labels: list[str], specs: tuple[FeatureSpec, ...]
    ) -> Tree:
        thin = [spec.kind != "flag" for spec in specs]
        classes = sorted(set(labels))
        if len(classes) == 1:
            return summarise_leaves([LEAF], [0.0], [LEAF], [LEAF], [False], classes, rows, labels)
        if self.algorithm == "c45":
            nodes, classes = C45(
                thin=thin,
                min_count_support=self.min_count_support,
                criterion=self.criterion,
                confidence=self.confidence,
                max_depth=self.max_depth,
            ).fit(rows, labels)
            return summarise_leaves(*nodes, classes, rows, labels)
        if self.algorithm != "cart":
            raise FacilitatorError(f"unknown learner algorithm {self.algorithm!r}; use c45 or cart")
        fitted = DecisionTreeClassifier(
            criterion="entropy",
            ccp_alpha=self.pruning / len(rows),
            max_depth=self.max_depth,
            random_state=self.random_state,
        ).fit(np.asarray(rows, dtype=float), labels)
        t = fitted.tree_
        nodes = raise_thin_splits(
            [
                int(f) if c != LEAF else LEAF
                for f, c in zip(t.feature, t.children_left, strict=True)
            ],
            [min(float(v), KNOWN) for v in t.threshold],  # scikit-learn marks such splits inf
            [int(v) for v in t.children_left],
            [int(v) for v in t.children_right],
            [bool(v) for v in t.missing_go_to_left],
            rows,
            thin,
            self.min_count_support,
        )
        return summarise_leaves(*nodes, [str(c) for c in fitted.classes_], rows, labels)


def _feature_rows(
    trajectories: Sequence[Trajectory], extractor: StateExtractor
) -> list[list[float]]:
    """The activity features of every step, in order; one line for a value no tree can use.

    The models bound what a file may hold, but an extractor may still make a number too
    large for a float, or an infinite one, from what it reads; a threshold beside it would be
    infinite too, and the policy could not be saved.
    """
    rows = []
    for trajectory in trajectories:
        where = (
            f"the demonstration by {trajectory.header.demonstrator} (seed {trajectory.header.seed})"
        )
        for step in trajectory.steps:
            try:
                row = extractor.extract(step.observation)
            except OverflowError:
                raise FacilitatorError(
                    f"{where}, step {step.index}: a number too large to be a feature; "
                    "check the trajectory file"
                ) from None
            for spec, value in zip(extractor.features, row, strict=False):
                if math.isinf(value):
                    raise FacilitatorError(
                        f"{where}, step {step.index}: feature {spec.name} is {value}; a feature "
                        "is a finite number or missing"
                    )
            rows.append(row)
    return rows


def _checked_steps(trajectories: Sequence[Trajectory], activity: Activity) -> list[Step]:
    """All steps of ``trajectories``, after checking they can teach ``activity``."""
    steps = [step for t in trajectories for step in t.steps]
    if not steps:
        raise FacilitatorError("no demonstrated steps to learn from")
    others = sorted({t.header.activity for t in trajectories} - {activity.name})
    if others:
        raise FacilitatorError(f"trajectories of {', '.join(others)} cannot teach {activity.name}")
    unknown = sorted({s.command.behavior for s in steps} - set(activity.repertoire().names))
    if unknown:
        raise FacilitatorError(
            f"the trajectories use behaviors the {activity.name} plugin does not know: "
            f"{', '.join(unknown)}"
        )
    return steps


def learn(trajectories: Sequence[Trajectory], activity: Activity, **params: object) -> Policy:
    """Learn a policy for ``activity`` from ``trajectories`` with the default learner."""
    return DecisionTreeLearner(**params).fit(trajectories, activity).policy_  # type: ignore[arg-type]
