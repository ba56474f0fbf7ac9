"""Table I: how an instructed activity coordinator runs Bingo, and how situations are named.

These are the rules the scripted demonstrators follow and the expected behaviors the
interaction system is scored against. They decide only from what the robot observes, and are
written once, as a :class:`facilitator.situations.SituationTable`: ``instructed``, ``label``
and ``TABLE_ROWS`` all follow from it.
"""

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
)
from facilitator.situations import label as _label
from facilitator_bingo import behaviors as b
from facilitator_bingo import rules
from facilitator_bingo.world import BingoObservation

#: A joke after this many numbers called since the last one (or since the greeting).
JOKE_EVERY: Final = 15

START, SOCIALIZE, FACILITATE, HELP, NAVIGATE, END = (
    "Start", "Socialize", "Facilitate", "Help", "Navigate", "End",
)  # fmt: skip

#: The behavior for each card state the robot reads while helping a player.
HELP_FOR_STATE: Final = {
    rules.BINGO: b.CELEBRATE,
    rules.INCORRECTLY_MARKED: b.REMOVE_MARKERS,
    rules.MISSING_NUMBERS: b.MARK_NUMBERS,
    rules.CORRECTLY_MARKED: b.ENCOURAGE,
    OCCLUDED: b.MOVE_CARD_CLOSER,
}

Obs = BingoObservation


def _helping_with(state: str) -> "Situation[Obs]":
    """Beside a player who asked for help, whose card shows ``state``."""

    def holds(o: Obs) -> bool:
        beside = o.beside
        return beside is not None and beside.assistance_request and beside.activity_state == state

    return Situation(f"help_{state}", holds, _label(HELP, AR, state), HELP_FOR_STATE[state], BESIDE)


#: Bingo's situations in the order they are decided: the first that holds wins.
TABLE: Final = SituationTable[Obs](
    (
        Situation("start", lambda o: not o.greeted, _label(START), b.GREETING),
        Situation("end", lambda o: o.winner is not None, _label(END), b.VALEDICTION),
        *(_helping_with(state) for state in HELP_FOR_STATE),
        Situation(
            "navigate_front", lambda o: o.beside is not None, _label(NAVIGATE), b.NAVIGATE_TO_FRONT
        ),
        Situation(
            "navigate_user",
            lambda o: bool(o.requests),
            _label(NAVIGATE, AR),
            b.NAVIGATE_TO_USER,
            LONGEST_WAITING,
        ),
        # A joke is due after every JOKE_EVERY numbers, once nobody is waiting for help.
        Situation(
            "socialize", lambda o: o.calls_since_joke >= JOKE_EVERY, _label(SOCIALIZE), b.JOKE
        ),
        Situation("facilitate", always, _label(FACILITATE), b.CALL_NUMBER),
    ),
    # The paper's order of Table I.
    display_order=(
        "start",
        "socialize",
        "facilitate",
        *(f"help_{state}" for state in HELP_FOR_STATE),
        "navigate_user",
        "navigate_front",
        "end",
    ),
)


def instructed(observation: BingoObservation) -> Command:
    """The command an instructed person gives in this situation."""
    return TABLE.instructed(observation)


def label(observation: BingoObservation) -> StateLabel:
    """The Table I situation: activity state, assistance request, observed user state."""
    return TABLE.label(observation)


TABLE_ROWS: Final[tuple[TableRow, ...]] = TABLE.table_rows()
