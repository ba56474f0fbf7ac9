"""Called numbers and markers that put cards in chosen user activity states.

The synthetic photo maker uses these to dress cards for each state of the paper's Table I.
Several cards in one photo share one game, so one call history serves them all;
:func:`facilitator_bingo.rules.card_state` is the judge, so no state is assumed.
"""

from collections.abc import Iterable, Sequence

import numpy as np

from facilitator_bingo.rules import (
    BINGO,
    CARD_STATES,
    CORRECTLY_MARKED,
    HIGHEST,
    INCORRECTLY_MARKED,
    MISSING_NUMBERS,
    Card,
    card_state,
    lines,
)


def _pick(rng: np.random.Generator, pool: Iterable[int], low: int, high: int) -> set[int]:
    """Between ``low`` and ``high`` numbers from ``pool`` (fewer if the pool is smaller)."""
    items = sorted(pool)
    count = min(len(items), int(rng.integers(low, high + 1)))
    return {int(n) for n in rng.choice(items, size=count, replace=False)} if count else set()


def _marks(rng: np.random.Generator, card: Card, called: set[int], state: str) -> set[int]:
    """Markers a player in ``state`` might have put on ``card`` after the ``called`` numbers."""
    on_card = card.numbers & called
    if state == CORRECTLY_MARKED:
        return set(on_card)
    if state == MISSING_NUMBERS:
        return set(on_card) - _pick(rng, on_card, 1, 3)
    if state == INCORRECTLY_MARKED:
        return (set(on_card) - _pick(rng, on_card, 0, 1)) | _pick(rng, card.numbers - called, 1, 2)
    complete = [line for line in lines(card) if line <= called]
    line = complete[int(rng.integers(len(complete)))]
    return set(line) | _pick(rng, on_card, 0, 4)


def dress_cards(
    rng: np.random.Generator, cards: Sequence[Card], states: Sequence[str]
) -> tuple[tuple[int, ...], tuple[tuple[int, ...], ...]]:
    """One call history and each card's markers, so that ``cards[i]`` shows ``states[i]``."""
    for state in states:
        if state not in CARD_STATES:
            known = ", ".join(CARD_STATES)
            raise ValueError(f"unknown card state {state!r}; expected one of {known}")
    for _ in range(2000):
        called = _pick(rng, range(1, HIGHEST + 1), 6, 24)
        for card, state in zip(cards, states, strict=True):
            if state == BINGO:
                line = lines(card)[int(rng.integers(len(lines(card))))]
                called |= set(line)
        marks = [
            _marks(rng, card, called, state) for card, state in zip(cards, states, strict=True)
        ]
        if all(
            card_state(card, marked, called) == state
            for card, marked, state in zip(cards, marks, states, strict=True)
        ):
            history = [int(n) for n in rng.permutation(sorted(called))]
            return tuple(history), tuple(tuple(sorted(m)) for m in marks)
    raise RuntimeError("could not dress the cards in the requested states")  # pragma: no cover


def balanced_states(count: int, rng: np.random.Generator) -> list[str]:
    """``count`` card states, the four as equally often as possible, in random order."""
    start = int(rng.integers(len(CARD_STATES)))
    states = [CARD_STATES[(start + i) % len(CARD_STATES)] for i in range(count)]
    rng.shuffle(states)
    return states


__all__ = [
    "BINGO",
    "CORRECTLY_MARKED",
    "INCORRECTLY_MARKED",
    "MISSING_NUMBERS",
    "balanced_states",
    "dress_cards",
]
