"""Bingo's pure rules: cards, lines, and what a card's markers say."""

import numpy as np
import pytest

from facilitator_bingo import rules


@pytest.fixture
def card() -> rules.Card:
    return rules.session_cards(7, 1)[0]


def test_cards_follow_the_column_ranges_with_25_distinct_numbers(card: rules.Card) -> None:
    assert len(card.numbers) == 25
    for column in range(5):
        values = [card.rows[r][column] for r in range(5)]
        assert all(15 * column < v <= 15 * (column + 1) for v in values)


def test_session_cards_are_reproducible_unique_and_stable_in_count() -> None:
    four = rules.session_cards(3, 4)
    assert four == rules.session_cards(3, 4)
    assert len({c.rows for c in rules.session_cards(3, 40)}) == 40
    assert rules.session_cards(3, 8)[:4] == four
    assert rules.session_cards(4, 4) != four


def test_call_order_is_a_permutation_of_1_to_75() -> None:
    order = rules.call_order(np.random.default_rng(0))
    assert sorted(order) == list(range(1, 76))


def test_letters_and_call_names() -> None:
    assert [rules.letter(n) for n in (1, 15, 16, 45, 46, 75)] == list("BBINGO")
    assert rules.call_name(12) == "B 12"
    with pytest.raises(ValueError, match="1 to 75"):
        rules.letter(76)


def test_twelve_lines_win_and_near_lines_do_not(card: rules.Card) -> None:
    assert len(rules.lines(card)) == 12
    diagonal = [card.rows[i][i] for i in range(5)]
    assert rules.has_line(card, diagonal)
    assert not rules.has_line(card, diagonal[:4])
    column = [card.rows[r][2] for r in range(5)]
    assert rules.has_line(card, column)


def test_card_state_priorities(card: rules.Card) -> None:
    row = list(card.rows[0])
    called = [*row, card.rows[1][0]]
    uncalled = card.rows[4][4]
    assert rules.card_state(card, row, called) == rules.BINGO
    assert rules.card_state(card, row[:4], called) == rules.MISSING_NUMBERS
    assert rules.card_state(card, called, called) == rules.BINGO
    assert rules.card_state(card, [*row, uncalled], called) == rules.INCORRECTLY_MARKED
    assert rules.card_state(card, called, called) != rules.CORRECTLY_MARKED
    assert rules.card_state(card, [], []) == rules.CORRECTLY_MARKED


def test_first_line_call_counts_calls_until_a_full_card_wins(card: rules.Card) -> None:
    order = [*card.rows[2], *[n for n in range(1, 76) if n not in card.rows[2]]]
    assert rules.first_line_call(card, order) == 5
