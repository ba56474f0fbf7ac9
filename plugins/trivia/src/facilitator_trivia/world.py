"""Trivia's world state and observation: the core models plus what a Trivia game adds.

The per-team observed ``activity_state`` vocabulary — what the robot reads of each team's
printed answer card (A–D) from the front of the room:

- ``waiting``: no card is held up and no question is open (before the first question, and
  after the answer is revealed for a team that gave none);
- ``thinking``: a question is open and the team holds up no card yet;
- ``answered``: the team holds up a card the robot can read; the letter is kept in
  :attr:`TriviaObservation.answers`, in seat order, for the praise or consoling after the
  reveal;
- ``occluded`` (the core's :data:`facilitator.models.OCCLUDED`): a card is held up but the
  robot cannot read it (turned, covered, too far).

An answer-card reader that reports, per team card found, the letter shown or that it could
not be read fits directly: a letter is ``answered`` (and goes into ``answers``), an unreadable
card is ``occluded``, no card is ``thinking`` while a question is open and ``waiting``
otherwise. Help requests come from the same IR request device as Bingo's
(``assistance_request``).
"""

from typing import Annotated, Final, Self

from pydantic import Field, model_validator

from facilitator.limits import MAX_COUNT
from facilitator.models import OCCLUDED, Observation, WorldState
from facilitator_trivia.questions import LETTERS, Letter, Question
from facilitator_trivia.rules import ANSWER_TURNS

WAITING: Final = "waiting"
THINKING: Final = "thinking"
ANSWERED: Final = "answered"
#: Every observed team state, ``occluded`` last as the core lists it apart.
TEAM_STATES: Final = (WAITING, THINKING, ANSWERED, OCCLUDED)

#: A count of questions or points, within what any game reaches.
Count = Annotated[int, Field(ge=0, le=MAX_COUNT)]


class TriviaObservation(Observation):
    """What the robot knows of a Trivia game: its own questions and what its sensors show.

    ``asked`` counts the questions asked so far out of ``rounds``; ``question`` and
    ``options`` are the current one. While ``question_open``, ``time_left`` counts the
    "more time" turns left before time is up. ``answers[i]`` is the letter the robot read on
    the card of ``users[i]`` (None: no card, or one it cannot read). After the reveal,
    ``correct`` is the right letter and ``feedback`` lists the teams already praised or
    consoled; ``reminded`` lists the teams told that time is up this round. ``scores[i]`` is
    the score of ``users[i]``. ``fact_pending`` says the round's fun fact is still to tell.

    An observation read from a file is checked against the game's rules: a team state Trivia
    knows for every team, at most ``rounds`` questions asked, the turns left within a
    question's, letters A–D, and teams that are among the users.
    """

    greeted: bool = False
    rules_explained: bool = False
    asked: Count = 0
    rounds: Count = 0
    question: str = ""
    options: tuple[str, ...] = Field(default=(), max_length=len(LETTERS))
    question_open: bool = False
    time_left: int = Field(default=0, ge=0, le=ANSWER_TURNS)
    answers: tuple[Letter | None, ...] = ()
    reminded: tuple[str, ...] = ()
    correct: Letter | None = None
    feedback: tuple[str, ...] = ()
    scores: tuple[Count, ...] = ()
    score_announced: bool = False
    fact_pending: bool = False

    @model_validator(mode="after")
    def _a_possible_game(self) -> Self:
        for index, user in enumerate(self.users):
            if user.activity_state not in TEAM_STATES:
                raise ValueError(
                    f"users[{index}].activity_state: {user.activity_state!r} is not a Trivia "
                    f"team state ({', '.join(TEAM_STATES)})"
                )
        if self.asked > self.rounds:
            raise ValueError(f"asked: {self.asked} questions asked of {self.rounds} rounds")
        teams = len(self.users)
        for name in ("answers", "scores"):
            if len(getattr(self, name)) > teams:
                raise ValueError(f"{name}: {len(getattr(self, name))} entries for {teams} teams")
        for name in ("reminded", "feedback"):
            strangers = [team for team in getattr(self, name) if team not in self.user_ids]
            if strangers:
                raise ValueError(f"{name}: {strangers[0]!r} is not one of the teams")
        return self

    def answer_of(self, user_id: str) -> str | None:
        """The letter read on the card of team ``user_id``, or None."""
        index = self.user_ids.index(user_id)
        return self.answers[index] if index < len(self.answers) else None


class TriviaWorld(WorldState):
    """Ground truth of a Trivia game: the robot's side as observed, plus every card as held.

    ``cards[i]`` is the letter ``users[i]`` holds up (None: no card) and ``readable[i]``
    whether the robot could read it; ``questions`` are the game's questions in order.
    """

    questions: tuple[Question, ...]
    cards: tuple[str | None, ...]
    readable: tuple[bool, ...]
    greeted: bool = False
    rules_explained: bool = False
    asked: int = 0
    question_open: bool = False
    time_left: int = 0
    correct: str | None = None
    scores: tuple[int, ...] = ()
    hints_given: int = 0
    facts_told: int = 0
    closed: bool = False
