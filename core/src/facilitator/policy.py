"""The learned policy π(s) = b: decides a command from an observation and explains itself.

A policy is a behavior tree over the activity features and, for each behavior that takes a
target, a target tree over user features that scores every user. It saves to versioned JSON
(never pickle), carries the activity name, plugin version and feature schema it was learned
with, and refuses to load against another schema.
"""

import json
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Final, Literal

from pydantic import Field, ValidationError

from facilitator.activity import Activity
from facilitator.errors import DataFileError
from facilitator.explain import Rule, describe_rules
from facilitator.features import FeatureSpec, StateExtractor
from facilitator.models import Command, FrozenModel, Observation
from facilitator.models.trajectory import utc_now
from facilitator.tree import Tree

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
    def load(cls, path: Path, activity: Activity) -> "Policy":
        """Read a policy for ``activity``; one clear error line if it does not fit."""
        try:
            raw = json.loads(Path(path).read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise DataFileError(f"{path}: no such policy file") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise DataFileError(f"{path}: not a policy file ({exc})") from None
        if not isinstance(raw, dict) or raw.get("format") != POLICY_FORMAT:
            raise DataFileError(f"{path}: not a facilitator policy file")
        version = raw.get("version")
        if isinstance(version, int) and version > POLICY_VERSION:
            raise DataFileError(
                f"{path}: written by a newer facilitator (policy format {version}; this one "
                f"reads {POLICY_VERSION}); upgrade facilitator to use it"
            )
        if raw.get("activity") != activity.name:
            raise DataFileError(
                f"{path}: this policy is for activity {raw.get('activity')!r}, "
                f"not {activity.name!r}"
            )
        try:
            document = PolicyDocument.model_validate(raw)
        except ValidationError as exc:
            error = exc.errors()[0]
            where = ".".join(str(p) for p in error["loc"])
            raise DataFileError(f"{path}: {where}: {error['msg']}") from None
        try:
            return cls(document, activity.extractor())
        except DataFileError as exc:
            raise DataFileError(f"{path}: {exc}") from None

    # --- explanation ------------------------------------------------------------------------

    def rules(self) -> list[str]:
        """The policy as numbered rules in plain words, one multi-line string per rule."""
        return describe_rules(self.document)
