"""The card reader on rendered photos of every kind: marked cells, states, and occlusion.

Each photo is drawn by the synthetic photo maker from a fixed seed (a printed card in a room,
seen through a lens and a sensor), then read by the real reader; its truth says which numbers
carry markers and whether the card can be read at all. ``benchmarks/perception.py`` runs the
same on 500 photos.
"""

import numpy as np
import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED
from facilitator.perception import FrameError, StateReader
from facilitator_bingo.perception.photos import READABLE_KINDS, UNREADABLE_KINDS, random_photo
from facilitator_bingo.perception.reader import BingoCardReading, CardReader
from facilitator_bingo.perception.session import CardSession
from facilitator_bingo.rules import (
    BINGO,
    CARD_STATES,
    CORRECTLY_MARKED,
    INCORRECTLY_MARKED,
    MISSING_NUMBERS,
    card_state,
    session_cards,
)


@pytest.fixture(scope="module")
def reader() -> CardReader:
    return CardReader(CardSession(0))


def read_photo(reader: CardReader, kind: str, seed: int, states=None):
    photo = random_photo(np.random.default_rng(seed), kind, states=states)
    reading = reader.read(photo.image, called=photo.called)
    return photo, {card.card_id: card for card in reading.cards}


def test_the_reader_fulfils_the_perception_contract(reader: CardReader) -> None:
    assert isinstance(reader, StateReader)


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("kind", READABLE_KINDS)
def test_readable_photos_give_the_marked_numbers_and_the_state(
    reader: CardReader, kind: str, seed: int
) -> None:
    photo, seen = read_photo(reader, kind, seed)
    assert set(seen) == {t.card_id for t in photo.cards}
    for truth in photo.cards:
        assert truth.readable
        card = seen[truth.card_id]
        assert isinstance(card, BingoCardReading)
        assert card.marked == truth.marked, f"{kind}: {card.reason}"
        assert card.user_activity_state == truth.state
        assert card.reason is None


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("kind", UNREADABLE_KINDS)
def test_unreadable_cards_are_occluded_never_guessed(
    reader: CardReader, kind: str, seed: int
) -> None:
    photo, seen = read_photo(reader, kind, seed)
    (truth,) = photo.cards
    assert not truth.readable and truth.expected == OCCLUDED
    card = seen.get(truth.card_id)
    if card is not None:  # found by its fiducials, but not read
        assert card.user_activity_state == OCCLUDED
        assert card.marked is None and card.reason


@pytest.mark.parametrize("state", CARD_STATES)
def test_each_user_activity_state_of_table_one_is_read(reader: CardReader, state: str) -> None:
    for seed in (11, 12):
        photo, seen = read_photo(reader, "plain", seed, states=[state])
        (truth,) = photo.cards
        assert truth.state == state
        assert seen[truth.card_id].user_activity_state == state
        assert seen[truth.card_id].marked == truth.marked


def test_a_hand_over_the_card_makes_it_occluded_whatever_its_markers(reader: CardReader) -> None:
    for seed, state in enumerate(CARD_STATES):
        photo, seen = read_photo(reader, "hand", 20 + seed, states=[state])
        (truth,) = photo.cards
        assert truth.reason == "covered"
        got = seen.get(truth.card_id)
        assert got is None or got.user_activity_state == OCCLUDED


def test_several_cards_in_one_frame_are_each_read(reader: CardReader) -> None:
    states = [BINGO, INCORRECTLY_MARKED, MISSING_NUMBERS, CORRECTLY_MARKED]
    photo = random_photo(np.random.default_rng(5), "several", states=states)
    photo_cards = {t.card_id: t for t in photo.cards}
    reading = reader.read(photo.image, called=photo.called)
    assert [c.card_id for c in reading.cards] == sorted(photo_cards)
    for card in reading.cards:
        assert card.marked == photo_cards[card.card_id].marked
        assert card.user_activity_state == photo_cards[card.card_id].state
    assert reading.card("card-99") is None


def test_one_covered_card_does_not_stop_the_others(reader: CardReader) -> None:
    photo = random_photo(np.random.default_rng(8), "several_covered")
    seen = {c.card_id: c for c in reader.read(photo.image, called=photo.called).cards}
    covered, *others = photo.cards
    assert covered.reason == "covered" and others
    assert covered.card_id not in seen or seen[covered.card_id].user_activity_state == OCCLUDED
    for truth in others:
        assert seen[truth.card_id].user_activity_state == truth.state


def test_the_called_numbers_decide_the_state_of_the_same_markers(reader: CardReader) -> None:
    photo, _ = read_photo(reader, "plain", 3, states=[CORRECTLY_MARKED])
    (truth,) = photo.cards
    card = session_cards(0, truth.slot + 1)[truth.slot]
    again = reader.read(photo.image, called=()).cards[0]
    expected = card_state(card, truth.marked, ())
    assert again.marked == truth.marked and again.user_activity_state == expected
    if truth.marked:
        assert expected == INCORRECTLY_MARKED  # nothing called, yet markers down


def test_a_card_of_another_session_is_never_read_as_this_sessions(reader: CardReader) -> None:
    photo = random_photo(np.random.default_rng(4), "plain", seed=1)  # dealt from seed 1
    (truth,) = photo.cards
    found = {c.card_id: c for c in reader.read(photo.image, called=photo.called).cards}
    got = found.get(truth.card_id)
    # Same fiducial ids, different numbers: the print does not match, so no state is claimed.
    assert got is None or got.user_activity_state == OCCLUDED
    own = CardReader(CardSession(1)).read(photo.image, called=photo.called).cards[0]
    assert own.marked == truth.marked


def test_a_frame_without_cards_reads_as_nothing(reader: CardReader) -> None:
    frame = np.full((720, 1280, 3), 128, np.uint8)
    assert reader.read(frame).cards == ()


@pytest.mark.parametrize(
    ("frame", "message"),
    [
        (np.zeros((720, 1280), np.uint8), r"shape \(height, width, 3\)"),
        (np.zeros((720, 1280, 4), np.uint8), r"got \(720, 1280, 4\)"),
        (np.zeros((720, 1280, 3), np.float32), "uint8"),
        (np.zeros((0, 0, 3), np.uint8), "too small"),
        ([[0, 0, 0]], "numpy array"),
    ],
)
def test_frames_that_are_not_images_are_one_clear_error(
    reader: CardReader, frame, message: str
) -> None:
    with pytest.raises(FrameError, match=message):
        reader.read(frame)


def test_called_numbers_outside_bingo_are_refused(reader: CardReader) -> None:
    with pytest.raises(FacilitatorError, match="from 1 to 75, got 80"):
        reader.read(np.zeros((64, 64, 3), np.uint8), called=[5, 80])
