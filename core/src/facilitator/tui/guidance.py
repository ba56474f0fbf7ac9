"""Guided teaching: the app proposes the next command from the policy learned so far.

Staff accept a proposal with one key or give another command; every command given is one
staff input, and a command that differs from the proposal is a correction. The policy is
learned again after each step (in a worker: the learner is fast, its import is not), so each
correction teaches the robot at once and the proposals improve as the game goes on.

In facts the demonstrations showed exactly, the proposal is what staff did there. In a
situation where staff went their own way at least once (a joke after twenty numbers rather
than fifteen), it is what the robot learned from them, even where that differs from the usual
rule (the proposal then names both). Anywhere else — a situation the demonstrations have not
shown yet, or one where staff always did as the activity's usual (instructed) rules say — it
is the usual rule, the joke included when it is due, and is said to be. A proposal is marked
unsure only when that means something: staff did different things in the same situation, or
the situation is new and the activity has no usual rule for it.
"""

import weakref
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from facilitator.activity import Activity, StateLabel
from facilitator.errors import FacilitatorError
from facilitator.models import Command, Observation, Trajectory
from facilitator.policy import Decision, Policy
from facilitator.tally import Demonstrated

#: What a staff command was, measured against the proposal shown when it was given.
Outcome = Literal["accepted", "corrected", "unguided"]
#: Where a proposal comes from: what staff did in these very facts, what the robot learned
#: from their games, or the activity's usual rules.
Source = Literal["shown", "learned", "usual"]
#: Below this share of agreeing steps, staff did different things in one situation.
MIXED = 0.8


@dataclass(frozen=True)
class Origin:
    """What a policy was learned from: its activity and demonstrations, the situations where
    the teacher went their own way (gave another command than the usual rule, at least once),
    and what the teacher did in each fact the robot observed."""

    activity: Activity
    trajectories: tuple[Trajectory, ...]
    own_way: frozenset[StateLabel]
    demonstrated: Demonstrated


# A policy file does not record which games it came from; the app remembers it for the
# policies it learns, so the screens can judge a policy against the games that taught it.
_ORIGINS: "weakref.WeakKeyDictionary[Policy, Origin]" = weakref.WeakKeyDictionary()


def remember(policy: Policy, activity: Activity, trajectories: Sequence[Trajectory]) -> Origin:
    """Note that ``policy`` was learned for ``activity`` from ``trajectories``."""
    usable = tuple(trajectories)
    own_way = frozenset(
        activity.label(s.observation)
        for t in usable
        for s in t.steps
        if _usual(activity, s.observation) not in (None, s.command)
    )
    made = Origin(activity, usable, own_way, Demonstrated(activity.extractor(), usable))
    _ORIGINS[policy] = made
    return made


def origin(policy: Policy) -> Origin | None:
    """What ``policy`` was learned from, if the app learned it (None for a loaded file)."""
    return _ORIGINS.get(policy)


def _usual(activity: Activity | None, observation: Observation) -> Command | None:
    if activity is None:
        return None
    try:
        return activity.instructed(observation)
    except FacilitatorError:  # an activity without instructed rules
        return None


@dataclass(frozen=True, slots=True)
class Proposal(Decision):
    """A proposed command: what staff taught, or the usual rule where nothing learned applies.

    ``usual`` is what the activity's usual rules say here (None without any); ``source`` says
    which of the two the command is. ``unseen`` is True only for a situation the
    demonstrations never showed that has no usual rule either.
    """

    source: Source = "learned"
    usual: Command | None = None

    @property
    def mixed(self) -> bool:
        """True when staff did different things in this situation."""
        return self.source != "usual" and self.support > 0 and self.purity < MIXED

    @property
    def unsure(self) -> bool:
        """True when staff should look twice: mixed teaching, or nothing to go by."""
        return self.mixed or self.unseen

    @property
    def reason(self) -> str:
        """Where the proposal comes from, in a few words for the proposal line."""
        if self.source == "usual":
            return "the usual rule"
        if self.mixed:
            return f"unsure: you did different things here ({self.purity:.0%} alike)"
        if self.unseen:
            return "unsure: new situation"
        said = "as you did here" if self.source == "shown" else "learned from your games"
        if self.usual is not None and self.usual != self.command:
            return f"{said}, not the usual rule"
        return said


def propose(
    observation: Observation, policy: Policy | None, activity: Activity | None = None
) -> Proposal | None:
    """What to propose in ``observation``, as a :class:`Proposal`.

    In facts the demonstrations showed, what staff did there; in a situation where staff went
    their own way, the policy's decision; elsewhere (or with no policy yet) the activity's
    usual rule. ``activity`` is needed only before any policy exists: a policy the app learned
    knows its own. None when there is nothing to propose.
    """
    known = origin(policy) if policy is not None else None
    activity = known.activity if known is not None else activity
    usual = _usual(activity, observation)
    if policy is None:
        return None if usual is None else Proposal(usual, 0, 1.0, False, -1, "usual", usual)
    decision = policy.decide(observation)
    if known is not None:
        # The very facts were shown: what staff did there, however the tree generalised it.
        recalled = _recalled(known, observation, decision, usual)
        if recalled is not None:
            return recalled
        # A situation new to the games, or one where staff always did as the usual rule says:
        # the rule is surer than a tree grown from a few steps.
        if usual is not None and known.activity.label(observation) not in known.own_way:
            return Proposal(usual, 0, 1.0, False, -1, "usual", usual)
    elif usual is not None and decision.unseen:  # a policy read from a file: its tree tells
        return Proposal(usual, 0, 1.0, False, -1, "usual", usual)
    return Proposal(
        decision.command,
        decision.support,
        decision.purity,
        decision.unseen and usual is None,
        decision.rule,
        "learned",
        usual,
    )


def _recalled(
    known: Origin, observation: Observation, decision: Decision, usual: Command | None
) -> Proposal | None:
    """What staff did in these very facts, as a proposal; None if they never showed them.

    The player is the one who stands where staff's did; if nobody does, the robot's own or
    the usual rule's choice of player for the same behavior.
    """
    recalled = known.demonstrated.recall(observation)
    if recalled is None:
        return None
    command, share = recalled
    if (
        command.target is None
        and known.activity.repertoire().get(command.behavior).target == "user"
    ):
        same = [
            c for c in (usual, decision.command) if c is not None and c.behavior == command.behavior
        ]
        if not same:
            return None
        command = same[0]
    return Proposal(command, 1, share, False, decision.rule, "shown", usual)


@dataclass
class Guidance:
    """Proposals from the latest policy, and the count of staff inputs and corrections.

    ``outcomes[i]`` belongs to step ``i`` of the demonstration; undoing a step drops its entry.
    ``activity`` lets the usual rules be proposed before anything is learned.
    """

    enabled: bool = True
    policy: Policy | None = None
    outcomes: list[Outcome] = field(default_factory=list)
    #: Steps carried over from an earlier session (resumed), not counted as inputs.
    earlier: int = 0
    activity: Activity | None = None

    def propose(self, observation: Observation) -> Proposal | None:
        """What to propose for ``observation`` (see :func:`propose`), or None: guidance off,
        the game over, or nothing to propose."""
        if not self.enabled or observation.done:
            return None
        return propose(observation, self.policy, self.activity)

    def record(self, command: Command, proposal: Decision | None) -> Outcome:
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


def learn_policy(activity: Activity, trajectories: Sequence[Trajectory]) -> Policy | None:
    """A policy from the steps of ``trajectories``, or None when they hold no step.

    Imports the learner (scikit-learn) on first use: call it from a worker thread.
    """
    from facilitator.learning import learn

    usable = [t for t in trajectories if len(t)]
    if not usable:
        return None
    policy = learn(usable, activity)
    remember(policy, activity, usable)
    return policy
