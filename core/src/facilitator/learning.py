"""Activity learning: a decision tree learns the state → behavior mapping from trajectories.

The paper used C4.5. This learner uses scikit-learn's CART tree with the entropy criterion
(C4.5's information measure), native missing-value support for unobserved features (C4.5's
treatment of unknown values), and minimal cost-complexity pruning scaled to the size of the
training set in place of C4.5's pessimistic pruning. The differences are small for this
problem and documented in docs/learning.md: CART splits are binary (C4.5 splits a categorical
attribute many ways, which the one-hot flags here make unnecessary), and information gain is
not divided by split information (gain ratio guards against many-valued attributes, which
these features are not).
"""

from collections.abc import Sequence

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.tree import DecisionTreeClassifier

from facilitator.activity import Activity
from facilitator.errors import FacilitatorError
from facilitator.features import FeatureSpec
from facilitator.models import Trajectory
from facilitator.policy import Policy, PolicyDocument, TrainingSummary
from facilitator.tree import LEAF, Tree, raise_thin_splits, summarise_leaves

YES, NO = "yes", "no"


class DecisionTreeLearner(BaseEstimator):
    """Learns a :class:`Policy` from demonstration trajectories.

    ``pruning`` is the cost-complexity penalty per leaf, in steps: a subtree survives only if
    it explains at least that many bits more, per extra leaf, than a single leaf would, counted
    over the whole training set. 0 keeps every split.
    """

    def __init__(
        self,
        *,
        pruning: float = 1.0,
        min_count_support: int = 2,
        max_depth: int | None = None,
        random_state: int = 0,
    ):
        self.pruning = pruning
        self.min_count_support = min_count_support
        self.max_depth = max_depth
        self.random_state = random_state

    def fit(self, trajectories: Sequence[Trajectory], activity: Activity) -> "DecisionTreeLearner":
        """Learn from ``trajectories`` of ``activity``; the result is :attr:`policy_`."""
        steps = [step for t in trajectories for step in t.steps]
        if not steps:
            raise FacilitatorError("no demonstrated steps to learn from")
        others = sorted({t.header.activity for t in trajectories} - {activity.name})
        if others:
            raise FacilitatorError(
                f"trajectories of {', '.join(others)} cannot teach {activity.name}"
            )
        repertoire = activity.repertoire()
        extractor = activity.extractor()
        unknown = sorted({s.command.behavior for s in steps} - set(repertoire.names))
        if unknown:
            raise FacilitatorError(
                f"the trajectories use behaviors the {activity.name} plugin does not know: "
                f"{', '.join(unknown)}"
            )
        rows = [extractor.extract(s.observation) for s in steps]
        labels = [s.command.behavior for s in steps]
        behavior_tree = self._fit_tree(rows, labels, extractor.features)
        target_trees: dict[str, Tree] = {}
        for behavior in repertoire.behaviors:
            if behavior.target != "user":
                continue
            user_rows, user_labels = [], []
            for step in steps:
                if step.command.behavior != behavior.name or step.command.target is None:
                    continue
                for user in step.observation.users:
                    user_rows.append(extractor.extract_user(step.observation, user))
                    user_labels.append(YES if user.id == step.command.target else NO)
            if user_rows:
                target_trees[behavior.name] = self._fit_tree(
                    user_rows, user_labels, extractor.user_features
                )
        document = PolicyDocument(
            activity=activity.name,
            plugin_version=activity.version,
            schema_digest=extractor.digest,
            features=extractor.features,
            user_features=extractor.user_features,
            behavior_titles={b.name: b.title for b in repertoire.behaviors},
            behavior_tree=behavior_tree,
            target_trees=target_trees,
            training=TrainingSummary(
                trajectories=len(trajectories),
                steps=len(steps),
                demonstrators=tuple(sorted({t.header.demonstrator for t in trajectories})),
                learner={k: v for k, v in self.get_params().items()},
            ),
        )
        self.policy_ = Policy(document, extractor)
        return self

    def _fit_tree(
        self, rows: list[list[float]], labels: list[str], specs: tuple[FeatureSpec, ...]
    ) -> Tree:
        classes = sorted(set(labels))
        if len(classes) == 1:
            # One behavior only: a single leaf, which scikit-learn would also give.
            return summarise_leaves([LEAF], [0.0], [LEAF], [LEAF], [False], classes, rows, labels)
        fitted = DecisionTreeClassifier(
            criterion="entropy",
            ccp_alpha=self.pruning / len(rows),
            max_depth=self.max_depth,
            random_state=self.random_state,
        ).fit(np.asarray(rows, dtype=float), labels)
        t = fitted.tree_
        nodes = raise_thin_splits(
            [int(f) if c != LEAF else LEAF for f, c in zip(t.feature, t.children_left, strict=True)],
            [float(v) for v in t.threshold],
            [int(v) for v in t.children_left],
            [int(v) for v in t.children_right],
            [bool(v) for v in t.missing_go_to_left],
            rows,
            [spec.kind != "flag" for spec in specs],
            self.min_count_support,
        )
        return summarise_leaves(*nodes, [str(c) for c in fitted.classes_], rows, labels)


def learn(trajectories: Sequence[Trajectory], activity: Activity, **params: float) -> Policy:
    """Learn a policy for ``activity`` from ``trajectories`` with the default learner."""
    return DecisionTreeLearner(**params).fit(trajectories, activity).policy_
