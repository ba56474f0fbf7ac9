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

Each situation says in words when it holds, and the table lists what the rules count — the
time left to answer, the questions asked, the teams still to praise or console — so staff
see it while they teach.
"""

from collections.abc import Callable
from typing import Final

from facilitator.activity import StateLabel, TableRow
from facilitator.models import OCCLUDED, Command
from facilitator.situations import (
    AR,
    BESIDE,
    LONGEST_WAITING,
    Quantity,
    Situation,
    SituationTable,
    always,
    first_user,
    label,
)
from facilitator_trivia import behaviors as b
from facilitator_trivia import rules
from facilitator_trivia.rules import ANSWER_TURNS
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


def _time_left(o: Obs) -> str:
    if not o.question_open:
        return "no question open"
    return f"{o.time_left} of {ANSWER_TURNS} turns"


def _still_to_tell(o: Obs) -> str:
    if o.correct is None:
        return "answer not revealed yet"
    waiting = sum(awaits_feedback(o, u.id) for u in o.users)
    return f"{waiting} of {len(o.users)} teams"


#: Trivia's situations in the order they are decided: the first that holds wins.
TABLE: Final = SituationTable[Obs](
    (
        Situation(
            "start",
            lambda o: not o.greeted,
            label(START),
            b.GREETING,
            description="the robot has not welcomed the teams yet",
        ),
        Situation(
            "rules",
            lambda o: not o.rules_explained,
            label(INSTRUCT),
            b.EXPLAIN_RULES,
            description="the rules have not been explained yet",
        ),
        # Help the robot gives from wherever it stands comes first, so that a team holding up
        # its card is not left waiting behind a hint: when time is up, the teams without an
        # answer are told so first (the card they then hold up may be unreadable too).
        Situation(
            "remind",
            lambda o: o.time_left == 0 and _any(o, unanswered),
            label(HELP, user_state=THINKING),
            b.REMIND_TEAM,
            first_user("the first team without an answer", unanswered),
            description="time is up and a team has no answer yet (and was not told)",
        ),
        # Then an unreadable card.
        Situation(
            "show_card",
            lambda o: _any(o, occluded),
            label(HELP, user_state=OCCLUDED),
            b.ASK_SHOW_CARD,
            first_user("the first team whose card cannot be read", occluded),
            description="a question is open and the robot cannot read a team's card",
        ),
        Situation(
            "navigate_front",
            lambda o: o.beside is not None and not o.beside.assistance_request,
            label(NAVIGATE),
            b.NAVIGATE_TO_FRONT,
            description="the robot is beside a team that no longer asks for help",
        ),
        Situation(
            "hint",
            _beside_requests,
            label(HELP, AR, THINKING),
            b.GIVE_HINT,
            BESIDE,
            description="the robot is beside a team that pressed its button",
        ),
        Situation(
            "navigate_team",
            lambda o: bool(o.requests),
            label(NAVIGATE, AR),
            b.NAVIGATE_TO_TEAM,
            LONGEST_WAITING,
            description="a team pressed its button (the one that waited longest first)",
        ),
        # Time is not up yet (the row above has it) and a team is still thinking.
        Situation(
            "give_time",
            lambda o: _any(o, unanswered),
            label(WAIT),
            b.GIVE_TIME,
            description="time is not up yet and a team is still thinking",
        ),
        Situation(
            "reveal",
            lambda o: o.question_open,
            label(REVEAL),
            b.REVEAL_ANSWER,
            description="every team has answered, or was told time is up",
        ),
        # Praise comes before consoling, so the round ends on the teams that need cheering.
        Situation(
            "praise",
            lambda o: _any(o, awaits_praise),
            label(FEEDBACK, user_state=rules.RIGHT),
            b.PRAISE_TEAM,
            first_user("the first team that answered right", awaits_praise),
            description="the answer is out and a team that got it right awaits praise",
        ),
        Situation(
            "console",
            lambda o: _any(o, awaits_feedback),
            label(FEEDBACK, user_state=rules.WRONG),
            b.CONSOLE_TEAM,
            first_user("the first team that answered wrong or not at all", awaits_feedback),
            description="the answer is out and a team that got it wrong awaits a kind word",
        ),
        Situation(
            "score",
            lambda o: o.correct is not None and not o.score_announced,
            label(SCORE),
            b.ANNOUNCE_SCORE,
            description="every team has heard how it did, and the score is still to tell",
        ),
        Situation(
            "end",
            _game_over,
            label(END),
            b.CLOSE_GAME,
            description="the last question is over and its score announced",
        ),
        Situation(
            "fact",
            lambda o: o.fact_pending,
            label(SOCIALIZE),
            b.FUN_FACT,
            description="the round is over and its fun fact is still to tell",
        ),
        Situation(
            "ask",
            always,
            label(ASK),
            b.ASK_QUESTION,
            description="nothing else: the next question is due",
        ),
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
    quantities=(
        Quantity(
            "time left to answer",
            _time_left,
            lambda o: o.question_open and o.time_left == 0,
        ),
        Quantity("questions asked", lambda o: f"{o.asked} of {o.rounds}"),
        Quantity("teams still to praise or console", _still_to_tell),
    ),
)


def instructed(observation: TriviaObservation) -> Command:
    """The command an instructed quiz host gives in this situation."""
    return TABLE.instructed(observation)


def situation_label(observation: TriviaObservation) -> StateLabel:
    """The Table I situation: activity state, assistance request, observed team state."""
    return TABLE.label(observation)


TABLE_ROWS: Final[tuple[TableRow, ...]] = TABLE.table_rows()
