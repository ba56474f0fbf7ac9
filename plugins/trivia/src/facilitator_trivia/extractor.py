"""Trivia's state extractor: observable facts the decision tree splits on.

The features say what the robot perceives and remembers of its own quiz — whether it greeted
and explained, where it is, who presses a button, whether a question is open and time is up,
what the cards show, whether the answer is out and who still awaits praise or consoling —
never the Table I stage, which is what the tree has to discover. Facts about "the team beside
the robot" are missing (NaN) while the robot is at the front.

Besides the core's user features (asks for help, place in the queue, robot beside, observed
state) a team says whether it is next in four queues of Trivia's own, so that a target tree
can pick the team to remind, ask for its card, praise or console.
"""

from collections.abc import Callable

from facilitator.features import MISSING, FeatureSpec, StateExtractor, flag
from facilitator.models import UserObservation
from facilitator_trivia import instructed as rules_of
from facilitator_trivia.world import TEAM_STATES, TriviaObservation

_STATES = tuple(s for s in TEAM_STATES if s != "occluded")

#: The queues of teams the robot turns to one by one, first seat first.
_QUEUES: dict[str, Callable[[TriviaObservation, str], bool]] = {
    "remind": rules_of.unanswered,
    "card": rules_of.occluded,
    "praise": rules_of.awaits_praise,
    "feedback": rules_of.awaits_feedback,
}
_QUEUE_TEXT = {
    "remind": "they are the first team without an answer",
    "card": "they are the first team whose card cannot be read",
    "praise": "they are the first team to praise",
    "feedback": "they are the first team to praise or console",
}


def _is_next(
    o: TriviaObservation, team: str, test: Callable[[TriviaObservation, str], bool]
) -> float:
    """1.0 when ``team`` is the first team, in seat order, for which ``test`` holds."""
    first = next((u.id for u in o.users if test(o, u.id)), None)
    return flag(first == team)


class TriviaExtractor(StateExtractor[TriviaObservation]):
    """Features of a Trivia observation, and of each team in it."""

    user_states = _STATES
    features = (
        FeatureSpec(name="greeted", description="the robot has welcomed the teams"),
        FeatureSpec(name="rules_explained", description="the robot has explained the rules"),
        FeatureSpec(name="at_front", description="the robot is at the front of the room"),
        FeatureSpec(
            name="beside_requests", description="the team beside the robot asks for assistance"
        ),
        FeatureSpec(
            name="others_request", description="a team the robot is not beside asks for assistance"
        ),
        FeatureSpec(name="question_open", description="a question is open"),
        FeatureSpec(name="time_up", description="the time to answer is up"),
        FeatureSpec(
            name="unreadable_card", description="a team holds up a card the robot cannot read"
        ),
        FeatureSpec(
            name="awaiting_answer",
            description="a team has not answered and was not told time is up",
        ),
        FeatureSpec(name="answer_revealed", description="the answer has been revealed"),
        FeatureSpec(name="awaiting_praise", description="a team that answered right awaits praise"),
        FeatureSpec(name="awaiting_feedback", description="a team awaits praise or consoling"),
        FeatureSpec(name="score_announced", description="the round's score has been announced"),
        FeatureSpec(name="fact_ready", description="the round's fun fact is still to tell"),
        # A flag, not a count of questions left: the game's end is seen once per game, and a
        # count's threshold needs two steps on each side.
        FeatureSpec(name="all_asked", description="every question of the game has been asked"),
    )

    def describe_state(self, state: str) -> str:
        """A team's state is what its answer card shows."""
        return f"their card shows they are {state}"

    @property
    def user_features(self) -> tuple[FeatureSpec, ...]:
        """Whether the team is next in each of Trivia's four queues, then the core's features.

        The robot turns to the teams it must remind, ask to show their card, praise or
        console one by one, first seat first; "next" marks the one team it turns to now, so
        the tree learns the target from any game (a yes/no that holds for several teams would
        leave the choice to a tie, and a place with "missing" for the others would group them
        with the first).
        """
        return (
            *(
                FeatureSpec(name=f"next_{queue}", description=text)
                for queue, text in _QUEUE_TEXT.items()
            ),
            *super().user_features,
        )

    def extract_user(self, observation: TriviaObservation, user: UserObservation) -> list[float]:
        """Whether ``user`` is next in Trivia's four queues, then the core's user features."""
        return [
            *(_is_next(observation, user.id, test) for test in _QUEUES.values()),
            *super().extract_user(observation, user),
        ]

    def extract(self, observation: TriviaObservation) -> list[float]:
        """Feature values of ``observation`` in the order of :attr:`features`."""
        o = observation
        beside = o.beside
        others = any(u.assistance_request and u.id != o.robot.at_user for u in o.users)
        teams = [u.id for u in o.users]
        return [
            flag(o.greeted),
            flag(o.rules_explained),
            flag(beside is None),
            MISSING if beside is None else flag(beside.assistance_request),
            flag(others),
            flag(o.question_open),
            flag(o.question_open and o.time_left == 0),
            flag(any(rules_of.occluded(o, t) for t in teams)),
            flag(any(rules_of.unanswered(o, t) for t in teams)),
            flag(o.correct is not None),
            flag(any(rules_of.awaits_praise(o, t) for t in teams)),
            flag(any(rules_of.awaits_feedback(o, t) for t in teams)),
            flag(o.score_announced),
            flag(o.fact_pending),
            flag(o.asked >= o.rounds),
        ]
