"""Table I: how an instructed activity coordinator runs Bingo, and how situations are named.

These are the rules the scripted demonstrators follow and the expected behaviors the
interaction system is scored against. They decide only from what the robot observes, and are
written once, as a :class:`facilitator.situations.SituationTable`: ``instructed``, ``label``
and ``TABLE_ROWS`` all follow from it. Each situation says in words when it holds, and the
table lists the one quantity the rules count (numbers called since the last joke), so staff
see it while they teach. :func:`table` builds the same rules with jokes at another rhythm, as
a care home's own coordinator may tell them.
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

#: What the card of a player who asked for help shows, in the words of the staff guide.
_CARD_WORDS: Final = {
    rules.BINGO: "shows bingo",
    rules.INCORRECTLY_MARKED: "has markers on numbers not called yet",
    rules.MISSING_NUMBERS: "has called numbers left unmarked",
    rules.CORRECTLY_MARKED: "is marked correctly, without bingo yet",
    OCCLUDED: "cannot be seen by the robot",
}


def _helping_with(state: str) -> "Situation[Obs]":
    """Beside a player who asked for help, whose card shows ``state``."""

    def holds(o: Obs) -> bool:
        beside = o.beside
        return beside is not None and beside.assistance_request and beside.activity_state == state

    return Situation(
        f"help_{state}",
        holds,
        _label(HELP, AR, state),
        HELP_FOR_STATE[state],
        BESIDE,
        description=f"the robot is beside a player who asked for help, and their card "
        f"{_CARD_WORDS[state]}",
    )


def _joke_due(every: int) -> Callable[[Obs], bool]:
    def due(o: Obs) -> bool:
        return o.calls_since_joke >= every

    return due


def table(joke_every: int = JOKE_EVERY) -> SituationTable[Obs]:
    """Bingo's situations with a joke after every ``joke_every`` numbers called.

    The instructed rules are ``table()``; a coordinator who jokes every ten numbers teaches
    ``table(10)``, the same in every other situation.
    """
    if joke_every < 1:
        raise ValueError(f"joke_every must be 1 or more, got {joke_every}")
    due = _joke_due(joke_every)
    return SituationTable[Obs](
        (
            Situation(
                "start",
                lambda o: not o.greeted,
                _label(START),
                b.GREETING,
                description="the robot has not greeted the players yet",
            ),
            Situation(
                "end",
                lambda o: o.winner is not None,
                _label(END),
                b.VALEDICTION,
                description="a winner has been celebrated",
            ),
            *(_helping_with(state) for state in HELP_FOR_STATE),
            Situation(
                "navigate_front",
                lambda o: o.beside is not None,
                _label(NAVIGATE),
                b.NAVIGATE_TO_FRONT,
                description="the robot is beside a player and has nothing left to do there",
            ),
            Situation(
                "navigate_user",
                lambda o: bool(o.requests),
                _label(NAVIGATE, AR),
                b.NAVIGATE_TO_USER,
                LONGEST_WAITING,
                description="a player asks for help (the one who has waited longest first)",
            ),
            # A joke is due after every joke_every numbers, once nobody is waiting for help.
            Situation(
                "socialize",
                due,
                _label(SOCIALIZE),
                b.JOKE,
                description=f"{joke_every} numbers or more have been called since the last "
                "joke (or since the greeting), and nobody waits for help",
            ),
            Situation(
                "facilitate",
                always,
                _label(FACILITATE),
                b.CALL_NUMBER,
                description="nothing else: nobody waits for help and no joke is due",
            ),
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
        quantities=(
            Quantity(
                "numbers called since the last joke",
                lambda o: f"{o.calls_since_joke} of {joke_every}",
                due,
            ),
        ),
    )


#: Bingo's situations in the order they are decided: the first that holds wins.
TABLE: Final = table()


def instructed(observation: BingoObservation) -> Command:
    """The command an instructed person gives in this situation."""
    return TABLE.instructed(observation)


def label(observation: BingoObservation) -> StateLabel:
    """The Table I situation: activity state, assistance request, observed user state."""
    return TABLE.label(observation)


TABLE_ROWS: Final[tuple[TableRow, ...]] = TABLE.table_rows()
