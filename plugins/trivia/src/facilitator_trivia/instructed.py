"""Trivia's Table I: how an instructed quiz host runs the game, and how situations are named.

One :class:`facilitator.situations.SituationTable`, so the rules the scripted demonstrators
follow, the situation labels and the table's rows cannot disagree. The situations are listed
in the order they are decided — a team waiting for help comes before the next question —
and the rows print in the order a game meets them.

Help rows: a team that pressed its button gets a hint once the robot is beside it (Help, AR,
thinking); a team that has not answered when time is up is told so (Help, ANR, thinking); a
team whose card the robot cannot read is asked to hold it up (Help, ANR, occluded). The
feedback rows' user state is the team's answer judged against the revealed one: ``right``,
or ``wrong`` (no answer counts as wrong).
"""

from collections.abc import Callable
from typing import Final

from facilitator.activity import StateLabel, TableRow
from facilitator.models import OCCLUDED, Command
from facilitator.situations import (
    AR,
    BESIDE,
    LONGEST_WAITING,
    Situation,
    SituationTable,
    always,
    first_user,
    label,
)
from facilitator_trivia import behaviors as b
from facilitator_trivia import rules
from facilitator_trivia.world import THINKING, TriviaObservation

START, INSTRUCT, ASK, WAIT, HELP, NAVIGATE, REVEAL, FEEDBACK, SCORE, SOCIALIZE, END = (
    "Start", "Instruct", "Ask", "Wait", "Help", "Navigate", "Reveal", "Feedback", "Score",
    "Socialize", "End",
)  # fmt: skip

Obs = TriviaObservation


# --- what the robot observes, in the words of the table ------------------------------------


def occluded(o: Obs, team: str) -> bool:
    """The team holds up a card the robot cannot read, while the question is open."""
    return o.question_open and o.user(team).activity_state == OCCLUDED


def unanswered(o: Obs, team: str) -> bool:
    """The team holds up no card while the question is open, and was not told time is up."""
    return o.question_open and o.user(team).activity_state == THINKING and team not in o.reminded


def awaits_praise(o: Obs, team: str) -> bool:
    """The answer is out, the team's card shows it and the team has not been praised yet."""
    return (
        o.correct is not None
        and team not in o.feedback
        and rules.judge(o.answer_of(team), o.correct) == rules.RIGHT
    )


def awaits_feedback(o: Obs, team: str) -> bool:
    """The answer is out and the team has been neither praised nor consoled."""
    return o.correct is not None and team not in o.feedback


def _any(o: Obs, test: Callable[[Obs, str], bool]) -> bool:
    return any(test(o, u.id) for u in o.users)


def _beside_requests(o: Obs) -> bool:
    beside = o.beside
    return beside is not None and beside.assistance_request


def _game_over(o: Obs) -> bool:
    # The last question's answer is out and its score announced.
    return not o.question_open and o.asked >= o.rounds and o.score_announced


#: Trivia's situations in the order they are decided: the first that holds wins.
TABLE: Final = SituationTable[Obs](
    (
        Situation("start", lambda o: not o.greeted, label(START), b.GREETING),
        Situation("rules", lambda o: not o.rules_explained, label(INSTRUCT), b.EXPLAIN_RULES),
        # Help the robot gives from wherever it stands comes first, so that a team holding up
        # its card is not left waiting behind a hint: when time is up, the teams without an
        # answer are told so first (the card they then hold up may be unreadable too).
        Situation(
            "remind",
            lambda o: o.time_left == 0 and _any(o, unanswered),
            label(HELP, user_state=THINKING),
            b.REMIND_TEAM,
            first_user("the first team without an answer", unanswered),
        ),
        # Then an unreadable card.
        Situation(
            "show_card",
            lambda o: _any(o, occluded),
            label(HELP, user_state=OCCLUDED),
            b.ASK_SHOW_CARD,
            first_user("the first team whose card cannot be read", occluded),
        ),
        Situation(
            "navigate_front",
            lambda o: o.beside is not None and not o.beside.assistance_request,
            label(NAVIGATE),
            b.NAVIGATE_TO_FRONT,
        ),
        Situation("hint", _beside_requests, label(HELP, AR, THINKING), b.GIVE_HINT, BESIDE),
        Situation(
            "navigate_team",
            lambda o: bool(o.requests),
            label(NAVIGATE, AR),
            b.NAVIGATE_TO_TEAM,
            LONGEST_WAITING,
        ),
        # Time is not up yet (the row above has it) and a team is still thinking.
        Situation("give_time", lambda o: _any(o, unanswered), label(WAIT), b.GIVE_TIME),
        Situation("reveal", lambda o: o.question_open, label(REVEAL), b.REVEAL_ANSWER),
        # Praise comes before consoling, so the round ends on the teams that need cheering.
        Situation(
            "praise",
            lambda o: _any(o, awaits_praise),
            label(FEEDBACK, user_state=rules.RIGHT),
            b.PRAISE_TEAM,
            first_user("the first team that answered right", awaits_praise),
        ),
        Situation(
            "console",
            lambda o: _any(o, awaits_feedback),
            label(FEEDBACK, user_state=rules.WRONG),
            b.CONSOLE_TEAM,
            first_user("the first team that answered wrong or not at all", awaits_feedback),
        ),
        Situation(
            "score",
            lambda o: o.correct is not None and not o.score_announced,
            label(SCORE),
            b.ANNOUNCE_SCORE,
        ),
        Situation("end", _game_over, label(END), b.CLOSE_GAME),
        Situation("fact", lambda o: o.fact_pending, label(SOCIALIZE), b.FUN_FACT),
        Situation("ask", always, label(ASK), b.ASK_QUESTION),
    ),
    # The order a round meets them.
    display_order=(
        "start",
        "rules",
        "ask",
        "give_time",
        "navigate_team",
        "hint",
        "navigate_front",
        "show_card",
        "remind",
        "reveal",
        "praise",
        "console",
        "score",
        "fact",
        "end",
    ),
)


def instructed(observation: TriviaObservation) -> Command:
    """The command an instructed quiz host gives in this situation."""
    return TABLE.instructed(observation)


def situation_label(observation: TriviaObservation) -> StateLabel:
    """The Table I situation: activity state, assistance request, observed team state."""
    return TABLE.label(observation)


TABLE_ROWS: Final[tuple[TableRow, ...]] = TABLE.table_rows()
