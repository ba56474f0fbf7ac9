"""The learned policy π(s) = b: decides a command from an observation and explains itself.

A policy is a behavior tree over the activity features and, for each behavior that takes a
target, a target tree over user features that scores every user. It saves to versioned JSON
(never pickle), carries the activity name, plugin version and feature schema it was learned
with, and refuses to load against another schema.

A policy file is checked whole before it decides anything: its trees (see
:class:`~facilitator.tree.Tree`), that they and the rules split on features the schema has,
and that every class is a behavior of the activity, so a hand-edited file is refused with one
line rather than looping or failing half-way through a game.
"""

import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Final, Literal, Self

from pydantic import Field, ValidationError, model_validator

from facilitator.activity import Activity
from facilitator.errors import DataFileError, UnknownActivityError
from facilitator.explain import Rule, describe_rules, unlearned
from facilitator.features import FeatureSpec, StateExtractor, schema_digest
from facilitator.jsonio import describe_validation_error, read_json_value
from facilitator.models import Command, FrozenModel, Observation
from facilitator.models.trajectory import utc_now
from facilitator.tree import Tree

#: What to do about a policy file that cannot be used as it is.
_RELEARN: Final = "learn the policy again from its trajectories"
#: The classes of a target tree: is this user the one to aim at?
TARGET_CLASSES: Final = frozenset({"yes", "no"})

POLICY_FORMAT: Final = "facilitator.policy"
POLICY_VERSION: Final = 1


class TrainingSummary(FrozenModel):
    """What a policy was learned from."""

    trajectories: int
    steps: int
    demonstrators: tuple[str, ...]
    learner: dict[str, float | int | str | None]


class PolicyDocument(FrozenModel):
    """The saved form of a policy."""

    format: Literal["facilitator.policy"] = POLICY_FORMAT
    version: Literal[1] = POLICY_VERSION
    activity: str
    plugin_version: str
    schema_digest: str
    features: tuple[FeatureSpec, ...]
    user_features: tuple[FeatureSpec, ...]
    behavior_titles: dict[str, str]
    behavior_tree: Tree
    target_trees: dict[str, Tree] = Field(default_factory=dict)
    rules: tuple[Rule, ...] = ()
    target_rules: dict[str, tuple[Rule, ...]] = Field(default_factory=dict)
    training: TrainingSummary
    created: datetime = Field(default_factory=utc_now)

    @model_validator(mode="after")
    def _fits_its_features(self) -> Self:
        _check_tree("behavior_tree", self.behavior_tree, len(self.features))
        _check_rules("rules", self.rules, len(self.features), set(self.behavior_tree.classes))
        for behavior, tree in self.target_trees.items():
            where = f"target_trees.{behavior}"
            _check_tree(where, tree, len(self.user_features))
            if not set(tree.classes) <= TARGET_CLASSES:
                raise ValueError(f"{where}.classes: must be yes or no, got {list(tree.classes)}")
        for behavior, rules in self.target_rules.items():
            where = f"target_rules.{behavior}"
            _check_rules(where, rules, len(self.user_features), TARGET_CLASSES)
        return self

    def check_activity(self, activity: Activity) -> None:
        """``DataFileError`` unless every behavior the policy can choose is one of ``activity``'s
        and every target tree belongs to a behavior that takes a target."""
        repertoire = activity.repertoire()
        unknown = sorted(set(self.behavior_tree.classes) - set(repertoire.names))
        if unknown:
            raise DataFileError(
                f"behavior_tree.classes: {', '.join(unknown)} "
                f"{'is not a behavior' if len(unknown) == 1 else 'are not behaviors'} of "
                f"{activity.name}; {_RELEARN} with the installed plugin"
            )
        targeted = {b.name for b in repertoire.behaviors if b.target == "user"}
        for behavior in sorted(self.target_trees):
            if behavior not in targeted:
                raise DataFileError(
                    f"target_trees.{behavior}: {behavior} is not a behavior of {activity.name} "
                    f"that takes a target; {_RELEARN}"
                )


def _check_tree(where: str, tree: Tree, features: int) -> None:
    try:
        tree.check_features(features)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def _check_rules(where: str, rules: Sequence[Rule], features: int, labels: Collection[str]) -> None:
    """Rules speak of features that exist, with finite values, and give a class of the tree."""
    for number, rule in enumerate(rules):
        if rule.label not in labels:
            raise ValueError(f"{where}[{number}].label: {rule.label!r} is not a class of its tree")
        for condition in rule.conditions:
            if not 0 <= condition.feature < features:
                raise ValueError(
                    f"{where}[{number}]: a condition on feature {condition.feature}, "
                    f"but there are {features}"
                )
            if not math.isfinite(condition.value):
                raise ValueError(
                    f"{where}[{number}]: a condition compares with {condition.value}; "
                    "conditions compare with finite numbers"
                )


@dataclass(frozen=True, slots=True)
class Decision:
    """A policy's decision and how sure it is.

    ``support`` is the number of demonstrated steps that agree with the decision at the leaf
    reached; ``purity`` the share of that leaf's steps that agree; ``unseen`` is True when the
    observation lies outside what the demonstrations showed there.
    """

    command: Command
    support: int
    purity: float
    unseen: bool
    rule: int

    @property
    def unsure(self) -> bool:
        """True when staff should look at this decision: new situation, thin or mixed support."""
        return self.unseen or self.support < 2 or self.purity < 0.8


class Policy:
    """A learned policy bound to its activity's state extractor."""

    def __init__(self, document: PolicyDocument, extractor: StateExtractor) -> None:
        if document.schema_digest != extractor.digest:
            raise DataFileError(
                f"this policy was learned with feature schema {document.schema_digest}, but the "
                f"installed {document.activity} plugin uses {extractor.digest}; "
                "learn the policy again from its trajectories"
            )
        # The trees were checked against the file's feature lists; those must be the schema's.
        if schema_digest((*document.features, *document.user_features)) != extractor.digest:
            raise DataFileError(
                f"features: the feature lists are not those of schema {extractor.digest}; "
                f"{_RELEARN}"
            )
        self.document = document
        self.extractor = extractor

    @property
    def activity(self) -> str:
        """Name of the activity the policy runs."""
        return self.document.activity

    def decide(self, observation: Observation) -> Decision:
        """The command for ``observation``, with its support."""
        x = self.extractor.extract(observation)
        tree = self.document.behavior_tree
        leaf = tree.leaf(x)
        behavior, support, purity = tree.majority(leaf)
        unseen = not tree.is_seen(leaf, x)
        target = None
        target_tree = self.document.target_trees.get(behavior)
        if target_tree is not None:
            target, target_seen = self._target(target_tree, observation)
            unseen = unseen or not target_seen
        return Decision(Command(behavior=behavior, target=target), support, purity, unseen, leaf)

    def _target(self, tree: Tree, observation: Observation) -> tuple[str, bool]:
        """The user the target tree scores highest; ties go to whoever waited longest."""
        positive = tree.classes.index("yes") if "yes" in tree.classes else None
        scored = []
        for user in observation.users:
            x = self.extractor.extract_user(observation, user)
            leaf = tree.leaf(x)
            counts = tree.counts[leaf]
            total = sum(counts)
            score = counts[positive] / total if positive is not None and total else 0.0
            waited = user.request_since if user.request_since is not None else observation.k + 1
            scored.append((-score, waited, user.seat, user.id, tree.is_seen(leaf, x)))
        _, _, _, best, seen = min(scored)
        return best, seen

    # --- files ------------------------------------------------------------------------------

    def save(self, path: Path) -> None:
        """Write the policy as JSON, atomically."""
        from facilitator.jsonio import atomic_write_text

        atomic_write_text(path, self.document.model_dump_json(indent=1) + "\n")

    @classmethod
    def load(cls, path: Path, activity: Activity | None = None) -> "Policy":
        """Read a policy for ``activity``; one clear error line if it does not fit.

        Without ``activity``, the installed activity the policy names.
        """
        path = Path(path)
        if not path.exists():
            raise DataFileError(
                f"{path}: no such policy file; give the policy 'facilitator learn' wrote"
            )
        raw = read_json_value(path, "a policy file")
        if not isinstance(raw, dict) or raw.get("format") != POLICY_FORMAT:
            raise DataFileError(
                f"{path}: not a facilitator policy file; give the policy 'facilitator learn' wrote"
            )
        version = raw.get("version")
        if isinstance(version, int) and version > POLICY_VERSION:
            raise DataFileError(
                f"{path}: written by a newer facilitator (policy format {version}; this one "
                f"reads {POLICY_VERSION}); upgrade facilitator to use it"
            )
        if activity is None:
            activity = _named_activity(path, raw.get("activity"))
        if raw.get("activity") != activity.name:
            raise DataFileError(
                f"{path}: this policy is for activity {raw.get('activity')!r}, "
                f"not {activity.name!r}"
            )
        try:
            document = PolicyDocument.model_validate(raw)
        except ValidationError as exc:
            raise DataFileError(f"{path}: {describe_validation_error(exc)}; {_RELEARN}") from None
        try:
            document.check_activity(activity)
            return cls(document, activity.extractor())
        except DataFileError as exc:
            raise DataFileError(f"{path}: {exc}") from None

    # --- explanation ------------------------------------------------------------------------

    def rules(self, words: Mapping[str, str] | None = None) -> list[str]:
        """The policy as numbered rules in sentences, one multi-line string per rule, in the
        order a game meets them; ``words`` names behaviors in place of their titles."""
        return describe_rules(self.document, words)

    def unlearned(self, words: Mapping[str, str] | None = None) -> list[str]:
        """The behaviors the demonstrations showed too rarely for any rule to give them."""
        return unlearned(self.document, words)


def _named_activity(path: Path, name: object) -> Activity:
    """The installed activity a policy file names, or one line saying why there is none."""
    from facilitator.plugins import default_host

    if not isinstance(name, str):
        raise DataFileError(f"{path}: not a facilitator policy file (no activity named)")
    try:
        return default_host().activity(name)
    except UnknownActivityError as exc:
        raise UnknownActivityError(f"{path}: {exc}") from None
