"""State extraction: an observation turned into the named values the learner splits on.

An activity's extractor supplies *activity features* (one vector per observation, used to pick
the behavior) and *user features* (one vector per user, used to pick a behavior's target).
Unobserved values are NaN, which the decision tree handles natively.
"""

import hashlib
import math
from abc import ABC
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, Literal, TypeVar

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, FrozenModel, Observation, ObsT, UserObservation

MISSING = math.nan


class FeatureSpec(FrozenModel):
    """One named feature and how to say it in words.

    ``description`` completes the sentence "if …": for a flag, "the robot is at the front";
    for a count or number, "numbers called since the last joke".
    """

    name: str
    description: str
    kind: Literal["flag", "count", "number"] = "flag"


def schema_digest(specs: Sequence[FeatureSpec]) -> str:
    """A short fingerprint of a feature schema: names and kinds, in order."""
    text = "\n".join(f"{s.name}:{s.kind}" for s in specs)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def flag(value: bool | None) -> float:
    """A flag as a feature value; None (unobserved) becomes missing."""
    return MISSING if value is None else float(value)


# A feature read from any observation serves every activity's: readers are contravariant.
ObsContra = TypeVar("ObsContra", bound=Observation, contravariant=True)


@dataclass(frozen=True, slots=True)
class Feature(Generic[ObsContra]):
    """An activity feature together with how it is read from an observation.

    ``value`` returns a flag, a number, or None for what is not observed (missing). List them
    as a :class:`StateExtractor`'s :attr:`~StateExtractor.activity_features` and the extractor
    needs no :meth:`~StateExtractor.extract` of its own::

        Feature("greeted", "the robot has welcomed everyone", lambda o: o.greeted)
    """

    name: str
    description: str
    value: Callable[[ObsContra], bool | float | None]
    kind: Literal["flag", "count", "number"] = "flag"

    @property
    def spec(self) -> FeatureSpec:
        """The feature's name, description and kind, as policies record them."""
        return FeatureSpec(name=self.name, description=self.description, kind=self.kind)

    def __call__(self, observation: ObsContra) -> float:
        """The feature's value in ``observation``: missing (NaN) for None."""
        value = self.value(observation)
        return MISSING if value is None else float(value)


class StateExtractor(ABC, Generic[ObsT]):
    """Turns observations of type ``ObsT`` into feature vectors for the learner and the policy.

    Subclasses list their :attr:`activity_features` (each :class:`Feature` says how it is
    read), or list their ``features`` and implement :meth:`extract`. The default user
    features (request, wait rank, robot beside, observed state) suit most activities; override
    :attr:`user_features` and :meth:`extract_user` together to change them. A subclass names
    its activity's observation type, ``class BingoExtractor(StateExtractor[BingoObservation])``,
    and its :meth:`extract` takes that type.
    """

    features: tuple[FeatureSpec, ...]
    #: The activity features with how each is read; ``features`` and :meth:`extract` follow.
    activity_features: tuple[Feature[Any], ...] = ()
    #: The user activity states the activity defines, besides ``occluded``.
    user_states: tuple[str, ...] = ()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "activity_features" in vars(cls):
            cls.features = tuple(feature.spec for feature in cls.activity_features)

    def describe_state(self, state: str) -> str:
        """How a rule says that a user is in ``state``: it completes "if …".

        Activities say it in their own words (Bingo: "their card shows bingo").
        """
        return f"they are {state.replace('_', ' ')}"

    def extract(self, observation: ObsT) -> list[float]:
        """Activity features of ``observation``, in the order of :attr:`features`.

        By default each of :attr:`activity_features` read in turn; an extractor that lists
        ``features`` itself overrides this.
        """
        if not self.activity_features:
            raise FacilitatorError(
                f"{type(self).__name__} lists no activity_features, so it must implement extract()"
            )
        return [feature(observation) for feature in self.activity_features]

    @property
    def user_features(self) -> tuple[FeatureSpec, ...]:
        """Features of one user, in the order :meth:`extract_user` returns them."""
        states = tuple(
            FeatureSpec(name=f"state_{state}", description=self.describe_state(state))
            for state in (*self.user_states, OCCLUDED)
        )
        return (
            FeatureSpec(name="requests_help", description="they ask for assistance"),
            FeatureSpec(
                name="wait_rank",
                description="their place in the queue of requests (1 = waited longest)",
                kind="count",
            ),
            FeatureSpec(name="robot_beside", description="the robot is beside them"),
            *states,
        )

    def extract_user(self, observation: ObsT, user: UserObservation) -> list[float]:
        """User features of ``user`` in ``observation``."""
        queue = [u.id for u in observation.requests]
        rank = queue.index(user.id) + 1 if user.id in queue else MISSING
        states = [float(user.activity_state == s) for s in (*self.user_states, OCCLUDED)]
        return [
            float(user.assistance_request),
            rank,
            float(observation.robot.at_user == user.id),
            *states,
        ]

    @property
    def digest(self) -> str:
        """Fingerprint of both feature schemas; a policy only loads against the same one."""
        return schema_digest((*self.features, *self.user_features))
