"""Table I: how an instructed activity coordinator runs Bingo, and how situations are named.

These are the rules the scripted demonstrators follow and the expected behaviors the
interaction system is scored against. They decide only from what the robot observes.
"""

from typing import Final

from facilitator.activity import StateLabel, TableRow
from facilitator.models import OCCLUDED, Command
from facilitator_bingo import behaviors as b
from facilitator_bingo import rules
from facilitator_bingo.world import BingoObservation

#: A joke after this many numbers called since the last one (or since the greeting).
JOKE_EVERY: Final = 15

START, SOCIALIZE, FACILITATE, HELP, NAVIGATE, END = (
    "Start", "Socialize", "Facilitate", "Help", "Navigate", "End",
)  # fmt: skip
AR, ANR = "AR", "ANR"

#: The behavior for each card state the robot reads while helping a player.
HELP_FOR_STATE: Final = {
    rules.BINGO: b.CELEBRATE,
    rules.INCORRECTLY_MARKED: b.REMOVE_MARKERS,
    rules.MISSING_NUMBERS: b.MARK_NUMBERS,
    rules.CORRECTLY_MARKED: b.ENCOURAGE,
    OCCLUDED: b.MOVE_CARD_CLOSER,
}


def instructed(observation: BingoObservation) -> Command:
    """The command an instructed person gives in this situation."""
    if not observation.greeted:
        return Command(behavior=b.GREETING)
    beside = observation.beside
    if observation.winner is not None:
        return Command(behavior=b.VALEDICTION)
    if beside is not None:
        if beside.assistance_request:
            return Command(behavior=HELP_FOR_STATE[beside.activity_state], target=beside.id)
        return Command(behavior=b.NAVIGATE_TO_FRONT)
    if observation.requests:
        return Command(behavior=b.NAVIGATE_TO_USER, target=observation.requests[0].id)
    # A joke is due after every JOKE_EVERY numbers, once nobody is waiting for help.
    if observation.calls_since_joke >= JOKE_EVERY:
        return Command(behavior=b.JOKE)
    return Command(behavior=b.CALL_NUMBER)


def label(observation: BingoObservation) -> StateLabel:
    """The Table I situation: activity state, assistance request, observed user state."""
    beside = observation.beside
    if not observation.greeted:
        return _label(START, ANR)
    if observation.winner is not None:
        return _label(END, ANR)
    if beside is not None:
        if beside.assistance_request:
            return _label(HELP, AR, beside.activity_state)
        return _label(NAVIGATE, ANR)
    if observation.requests:
        return _label(NAVIGATE, AR)
    return _label(SOCIALIZE if observation.calls_since_joke >= JOKE_EVERY else FACILITATE, ANR)


def _label(stage: str, request: str, user_state: str = OCCLUDED) -> StateLabel:
    return StateLabel(
        activity_state=stage, assistance_request=request, user_activity_state=user_state
    )


TABLE_ROWS: Final = tuple(
    TableRow(label=_label(stage, request, state), expected_behavior=behavior)
    for stage, request, state, behavior in (
        (START, ANR, OCCLUDED, b.GREETING),
        (SOCIALIZE, ANR, OCCLUDED, b.JOKE),
        (FACILITATE, ANR, OCCLUDED, b.CALL_NUMBER),
        (HELP, AR, rules.BINGO, b.CELEBRATE),
        (HELP, AR, rules.INCORRECTLY_MARKED, b.REMOVE_MARKERS),
        (HELP, AR, rules.MISSING_NUMBERS, b.MARK_NUMBERS),
        (HELP, AR, rules.CORRECTLY_MARKED, b.ENCOURAGE),
        (HELP, AR, OCCLUDED, b.MOVE_CARD_CLOSER),
        (NAVIGATE, AR, OCCLUDED, b.NAVIGATE_TO_USER),
        (NAVIGATE, ANR, OCCLUDED, b.NAVIGATE_TO_FRONT),
        (END, ANR, OCCLUDED, b.VALEDICTION),
    )
)
