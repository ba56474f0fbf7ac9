"""Guided teaching: the app proposes the next command from the policy learned so far.

Staff accept a proposal with one key or give another command; every command given is one
staff input, and a command that differs from the proposal is a correction. The policy is
learned again after each step (in a worker: the learner is fast, its import is not), so each
correction teaches the robot at once and the proposals improve as the game goes on.
"""

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

from facilitator.activity import Activity
from facilitator.models import Command, Observation, Trajectory

if TYPE_CHECKING:  # the policy module stays unloaded until something is learned
    from facilitator.policy import Decision, Policy

#: What a staff command was, measured against the proposal shown when it was given.
Outcome = Literal["accepted", "corrected", "unguided"]


@dataclass
class Guidance:
    """Proposals from the latest policy, and the count of staff inputs and corrections.

    ``outcomes[i]`` belongs to step ``i`` of the demonstration; undoing a step drops its entry.
    """

    enabled: bool = True
    policy: "Policy | None" = None
    outcomes: list[Outcome] = field(default_factory=list)
    #: Steps carried over from an earlier session (resumed), not counted as inputs.
    earlier: int = 0

    def propose(self, observation: Observation) -> "Decision | None":
        """The policy's decision for ``observation``, or None without a policy (or guidance)."""
        if not self.enabled or self.policy is None or observation.done:
            return None
        return self.policy.decide(observation)

    def record(self, command: Command, proposal: "Decision | None") -> Outcome:
        """Count one staff command given while ``proposal`` (a Decision or None) was shown."""
        if proposal is None:
            outcome: Outcome = "unguided"
        elif proposal.command == command:
            outcome = "accepted"
        else:
            outcome = "corrected"
        self.outcomes.append(outcome)
        return outcome

    def undo(self) -> None:
        """Forget the outcome of the step taken back."""
        if self.outcomes:
            self.outcomes.pop()
        elif self.earlier:
            self.earlier -= 1

    @property
    def counts(self) -> Counter[str]:
        """How many commands were accepted, corrected or given without a proposal."""
        return Counter(self.outcomes)

    @property
    def inputs(self) -> int:
        """Staff commands given in this session."""
        return len(self.outcomes)

    def summary(self) -> str:
        """One short line: inputs, accepted proposals, corrections."""
        c = self.counts
        inputs, corrections = plural(self.inputs, "input"), plural(c["corrected"], "correction")
        return f"{inputs} · {c['accepted']} accepted · {corrections}"


def plural(count: int, word: str) -> str:
    """``3 inputs``, ``1 input``."""
    return f"{count} {word}{'' if count == 1 else 's'}"


def learn_policy(activity: Activity, trajectories: Sequence[Trajectory]) -> "Policy | None":
    """A policy from the steps of ``trajectories``, or None when they hold no step.

    Imports the learner (scikit-learn) on first use: call it from a worker thread.
    """
    from facilitator.learning import learn

    usable = [t for t in trajectories if len(t)]
    if not usable:
        return None
    return learn(usable, activity)
