"""How simulated players behave: their habits and the random draws that drive a game.

Every random draw of a game is made at reset, per player and per call, so the same seed gives
the same game whatever the robot does: a policy under test meets exactly the events a
demonstrator met.
"""

from dataclasses import dataclass, field

import numpy as np

from facilitator_bingo.rules import HIGHEST

#: Names for simulated players, in seat order; staff may give their own.
DEFAULT_NAMES = (
    "Mary", "John", "Ruth", "George", "Helen", "Frank", "Betty", "Walter",
    "Dorothy", "Harold", "Margaret", "Albert",
)  # fmt: skip

# Columns of a player's draw table, one row per call.
MISS, WRONG, WRONG_PICK, PRESS, HIDE = range(5)
DRAWS = 5


@dataclass(frozen=True)
class Habits:
    """How likely a player is, per call, to slip or to ask for help.

    ``miss``: leave a called number on the card unmarked; ``wrong``: put a marker on a number
    that was not called; ``press``: press the assistance button without a reason the robot can
    see; ``hide``: have the card out of the robot's view when it arrives.
    """

    miss: float
    wrong: float
    press: float
    hide: float


def draw_habits(rng: np.random.Generator) -> Habits:
    """Habits of one player: some are careful, some need more help."""
    return Habits(
        miss=float(rng.uniform(0.05, 0.2)),
        wrong=float(rng.uniform(0.01, 0.04)),
        press=float(rng.uniform(0.015, 0.04)),
        hide=float(rng.uniform(0.15, 0.45)),
    )


@dataclass
class Player:
    """A simulated player's mutable game state; the world state is a snapshot of it."""

    id: str
    name: str
    seat: int
    habits: Habits
    draws: np.ndarray  # shape (HIGHEST, DRAWS): uniform draws, row = call number index
    marked: set[int] = field(default_factory=set)
    request_since: int | None = None
    visible: bool = True
    # Coverage games schedule situations instead of leaving them to chance.
    scheduled: dict[int, str] = field(default_factory=dict)
    pending_miss: bool = False


def new_player(seed: int, seat: int, name: str) -> Player:
    """Player in ``seat`` with habits and draws from the game's seed."""
    rng = np.random.default_rng([seed, 0x9A7E, seat])
    return Player(
        id=f"p{seat + 1}",
        name=name,
        seat=seat,
        habits=draw_habits(rng),
        draws=rng.random((HIGHEST, DRAWS)),
    )
