"""Bingo's state extractor: observable facts the decision tree splits on.

The features describe what the robot perceives — whether it has greeted, where it is, who
presses a button, what the card of the player beside it shows, how many numbers it called
since its last joke — never the Table I stage, which is what the tree has to discover.
Facts about "the player beside the robot" are missing (NaN) while the robot is at the front.
"""

from facilitator.features import MISSING, FeatureSpec, StateExtractor, flag
from facilitator_bingo import rules
from facilitator_bingo.world import BingoObservation

_BESIDE_STATES = (*rules.CARD_STATES, "occluded")


class BingoExtractor(StateExtractor[BingoObservation]):
    """Features of a Bingo observation; user features are the core's defaults."""

    user_states = rules.CARD_STATES
    features = (
        FeatureSpec(name="greeted", description="the robot has greeted the players"),
        FeatureSpec(name="winner_celebrated", description="a winner has been celebrated"),
        FeatureSpec(name="at_front", description="the robot is at the front of the room"),
        FeatureSpec(
            name="others_request",
            description="a player the robot is not beside asks for assistance",
        ),
        FeatureSpec(
            name="beside_requests",
            description="the player beside the robot asks for assistance",
        ),
        *(
            FeatureSpec(
                name=f"beside_{state}",
                description=f"the card beside the robot shows {state.replace('_', ' ')}",
            )
            for state in _BESIDE_STATES
        ),
        FeatureSpec(
            name="calls_since_joke",
            description="numbers called since the last joke",
            kind="count",
        ),
    )

    def describe_state(self, state: str) -> str:
        """A player's state is what their card shows."""
        return f"their card shows {state}"

    def extract(self, observation: BingoObservation) -> list[float]:
        """Feature values of ``observation`` in the order of :attr:`features`."""
        beside = observation.beside
        at = observation.robot.at_user
        others = any(u.assistance_request and u.id != at for u in observation.users)
        if beside is None:
            beside_values = [MISSING] * (1 + len(_BESIDE_STATES))
        else:
            beside_values = [
                flag(beside.assistance_request),
                *(float(beside.activity_state == s) for s in _BESIDE_STATES),
            ]
        return [
            flag(observation.greeted),
            flag(observation.winner is not None),
            flag(beside is None),
            flag(others),
            *beside_values,
            float(observation.calls_since_joke),
        ]
