"""Pure Bingo rules: cards, calls, lines and what a card's markers say about its player.

Cards follow the common US 75-ball convention: five columns B, I, N, G, O holding numbers
1–15, 16–30, 31–45, 46–60 and 61–75, five distinct numbers per column. The paper asks for a
5×5 grid of unique numbers from 1–75; the column ranges keep that and let the robot call
"B 12" the way players expect. Unlike many halls there is no free centre square: the paper's
cards have 25 numbers, and a free square would make the "missing numbers" state rarer.

Nothing here knows about the robot or randomness beyond a ``numpy`` generator passed in.
"""

from collections.abc import Iterable, Sequence
from functools import cached_property
from typing import Final

import numpy as np

from facilitator.models import FrozenModel

SIZE: Final = 5
LETTERS: Final = "BINGO"
HIGHEST: Final = 75
COLUMN_SPAN: Final = HIGHEST // SIZE

# The user activity states a card can show, in the order the robot attends to them: a marker
# on a number that was not called must go before a claimed line can be checked.
INCORRECTLY_MARKED: Final = "incorrectly_marked"
BINGO: Final = "bingo"
MISSING_NUMBERS: Final = "missing_numbers"
CORRECTLY_MARKED: Final = "correctly_marked"
CARD_STATES: Final = (BINGO, INCORRECTLY_MARKED, MISSING_NUMBERS, CORRECTLY_MARKED)


class Card(FrozenModel):
    """A Bingo card: ``rows[r][c]`` is the number in row ``r``, column ``c``."""

    card_id: str
    rows: tuple[tuple[int, ...], ...]

    @cached_property
    def numbers(self) -> frozenset[int]:
        """All 25 numbers on the card."""
        return frozenset(n for row in self.rows for n in row)

    @cached_property
    def lines(self) -> tuple[frozenset[int], ...]:
        """The twelve winning lines: five rows, five columns and the two diagonals."""
        rows = [frozenset(row) for row in self.rows]
        cols = [frozenset(self.rows[r][c] for r in range(SIZE)) for c in range(SIZE)]
        diagonals = [
            frozenset(self.rows[i][i] for i in range(SIZE)),
            frozenset(self.rows[i][SIZE - 1 - i] for i in range(SIZE)),
        ]
        return (*rows, *cols, *diagonals)

    def position(self, number: int) -> tuple[int, int] | None:
        """(row, column) of ``number``, or None if it is not on the card."""
        for r, row in enumerate(self.rows):
            if number in row:
                return r, row.index(number)
        return None


def letter(number: int) -> str:
    """The column letter a number is called with: 12 → "B"."""
    if not 1 <= number <= HIGHEST:
        raise ValueError(f"Bingo numbers run from 1 to {HIGHEST}, got {number}")
    return LETTERS[(number - 1) // COLUMN_SPAN]


def call_name(number: int) -> str:
    """How a number is called aloud: 12 → "B 12"."""
    return f"{letter(number)} {number}"


def new_card(rng: np.random.Generator, card_id: str) -> Card:
    """A random card: five distinct numbers from each column's range."""
    columns = [
        rng.choice(np.arange(c * COLUMN_SPAN + 1, (c + 1) * COLUMN_SPAN + 1), SIZE, replace=False)
        for c in range(SIZE)
    ]
    rows = tuple(tuple(int(columns[c][r]) for c in range(SIZE)) for r in range(SIZE))
    return Card(card_id=card_id, rows=rows)


def deal(rng: np.random.Generator, count: int, prefix: str = "card") -> tuple[Card, ...]:
    """``count`` cards, no two alike, with ids ``{prefix}-1`` … in dealing order."""
    cards: list[Card] = []
    seen: set[tuple[tuple[int, ...], ...]] = set()
    while len(cards) < count:
        card = new_card(rng, f"{prefix}-{len(cards) + 1}")
        if card.rows not in seen:
            seen.add(card.rows)
            cards.append(card)
    return tuple(cards)


def call_order(rng: np.random.Generator) -> tuple[int, ...]:
    """All 75 numbers in the random order they will be called."""
    return tuple(int(n) for n in rng.permutation(np.arange(1, HIGHEST + 1)))


def first_line_call(card: Card, order: Sequence[int]) -> int:
    """How many calls of ``order`` it takes before ``card``, fully marked, has a line."""
    called: set[int] = set()
    for count, number in enumerate(order, start=1):
        called.add(number)
        if number in card.numbers and has_line(card, called):
            return count
    return len(order)


def lines(card: Card) -> tuple[frozenset[int], ...]:
    """The twelve winning lines of ``card``."""
    return card.lines


def has_line(card: Card, marked: Iterable[int]) -> bool:
    """True if five marked numbers form a row, column or diagonal."""
    marks = frozenset(marked)
    return any(line <= marks for line in card.lines)


def wrong_marks(card: Card, marked: Iterable[int], called: Iterable[int]) -> frozenset[int]:
    """Markers on numbers that have not been called."""
    return frozenset(marked) - frozenset(called)


def missed(card: Card, marked: Iterable[int], called: Iterable[int]) -> frozenset[int]:
    """Called numbers on the card that carry no marker."""
    return (card.numbers & frozenset(called)) - frozenset(marked)


def card_state(card: Card, marked: Iterable[int], called: Iterable[int]) -> str:
    """The user activity state a card shows, given its markers and the numbers called.

    A wrong marker comes first: a line cannot be confirmed while an uncalled number carries a
    marker. Then a complete line of correctly marked numbers is Bingo, even if some other called
    number is still unmarked; then unmarked called numbers; otherwise the card is correct.
    """
    marks = frozenset(marked)
    calls = frozenset(called)
    if wrong_marks(card, marks, calls):
        return INCORRECTLY_MARKED
    if has_line(card, marks):
        return BINGO
    if missed(card, marks, calls):
        return MISSING_NUMBERS
    return CORRECTLY_MARKED


def session_cards(seed: int, players: int) -> tuple[Card, ...]:
    """The cards of a session: the same seed always deals the same cards.

    The first cards do not depend on how many are dealt, so player 1's card is the same in a
    four-player and an eight-player session. Printed cards and the simulator both deal here.
    """
    # A stream of its own, so the cards do not change when the game's event draws change.
    return deal(np.random.default_rng([seed, 0xCA2D]), players)
