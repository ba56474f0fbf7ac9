"""How simulated teams behave: their habits and the random draws that drive a game.

Every random draw of a game is made at reset, per team and per round, so the same seed gives
the same game whatever the robot does: a policy under test meets exactly the events a
demonstrator met.
"""

from dataclasses import dataclass, field

import numpy as np

from facilitator_trivia.rules import ANSWER_TURNS, ROUNDS

#: Team names in seat order: single words, easy to say and for the recognizer to hear.
DEFAULT_NAMES = ("Roses", "Tulips", "Daisies", "Lilies", "Orchids", "Poppies", "Violets", "Irises")

# Columns of a team's draw table, one row per round.
ANSWER_TURN, RIGHT, PICK, HIDE, PRESS, PRESS_TURN, HEEDS = range(7)
DRAWS = 7
# The share of teams that have answered by each "more time" turn, when not too slow.
_ANSWER_BY_TURN = (0.45, 0.8, 1.0)


@dataclass(frozen=True)
class Habits:
    """How a team plays, per round.

    ``skill``: chance of a right answer (higher after a hint); ``slow``: chance of not
    answering before time is up; ``press``: chance of pressing the button for a hint;
    ``hide``: chance of holding the card so the robot cannot read it; ``heed``: chance of
    answering when told that time is up.
    """

    skill: float
    slow: float
    press: float
    hide: float
    heed: float


def draw_habits(rng: np.random.Generator) -> Habits:
    """Habits of one team: some are quick and sure, some need more help."""
    return Habits(
        skill=float(rng.uniform(0.35, 0.8)),
        slow=float(rng.uniform(0.08, 0.25)),
        press=float(rng.uniform(0.06, 0.18)),
        hide=float(rng.uniform(0.06, 0.18)),
        heed=float(rng.uniform(0.7, 0.95)),
    )


@dataclass
class Team:
    """A simulated team's mutable game state; the world state is a snapshot of it."""

    id: str
    name: str
    seat: int
    habits: Habits
    draws: np.ndarray  # shape (ROUNDS, DRAWS): uniform draws, row = round index
    card: str | None = None
    readable: bool = True
    request_since: int | None = None
    hinted: bool = False
    reminded: bool = False
    # Coverage games schedule situations instead of leaving them to chance: round → situation.
    scheduled: dict[int, str] = field(default_factory=dict)

    def new_round(self) -> None:
        """Put the card down for the next question."""
        self.card, self.readable = None, True
        self.request_since, self.hinted, self.reminded = None, False, False

    def answer_turn(self, round_index: int) -> int:
        """The "more time" turn after which the team answers; past the last one: too slow."""
        draw = self.draws[round_index]
        if self.scheduled.get(round_index) in ("slow", "silent", "slow_hide"):
            return ANSWER_TURNS + 1
        slow = self.habits.slow
        if draw[ANSWER_TURN] < slow:
            return ANSWER_TURNS + 1
        # Most teams agree quickly, so a round often ends before time is up.
        share = (draw[ANSWER_TURN] - slow) / (1.0 - slow)
        return next((t for t, p in enumerate(_ANSWER_BY_TURN, 1) if share < p), ANSWER_TURNS)

    def press_turn(self, round_index: int) -> int | None:
        """The turn the team presses its button for a hint, or None if it does not."""
        draw = self.draws[round_index]
        if self.scheduled.get(round_index) == "hint":
            return 1
        if draw[PRESS] >= self.habits.press:
            return None
        # Only before the last turn: a hint is no use once time is up.
        return 1 + int(draw[PRESS_TURN] * (ANSWER_TURNS - 1))


def new_team(seed: int, seat: int, name: str) -> Team:
    """Team in ``seat`` with habits and draws from the game's seed."""
    rng = np.random.default_rng([seed, 0x7E4A, seat])
    return Team(
        id=f"t{seat + 1}",
        name=name,
        seat=seat,
        habits=draw_habits(rng),
        draws=rng.random((ROUNDS, DRAWS)),
    )
