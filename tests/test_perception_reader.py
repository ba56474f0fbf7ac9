"""The card reader on rendered photos of every kind: marked cells, states, and occlusion.

Each photo is drawn by the synthetic photo maker from a fixed seed (a printed card in a room,
seen through a lens and a sensor), then read by the real reader; its truth says which numbers
carry markers and whether the card can be read at all. ``benchmarks/perception.py`` runs the
same on 500 photos.
"""

import math
import re
from dataclasses import replace

import cv2
import numpy as np
import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, Observation
from facilitator.perception import FrameError, StateReader
from facilitator_bingo.perception import scene
from facilitator_bingo.perception.fiducials import cell_pixels, find_cards, line_up, make_detector
from facilitator_bingo.perception.occluders import hand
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
from facilitator_bingo.simulator import BingoSimulator


@pytest.fixture(scope="module")
def reader() -> CardReader:
    return CardReader(CardSession(0))


def read_photo(reader: CardReader, kind: str, seed: int, states=None):
    photo = random_photo(np.random.default_rng(seed), kind, states=states)
    reading = reader.read(photo.image, called=photo.called)
    return photo, {card.material_id: card for card in reading.materials}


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
    assert [c.material_id for c in reading.materials] == sorted(photo_cards)
    for card in reading.materials:
        assert card.marked == photo_cards[card.material_id].marked
        assert card.user_activity_state == photo_cards[card.material_id].state
    assert reading.material("card-99") is None


def test_one_covered_card_does_not_stop_the_others(reader: CardReader) -> None:
    photo = random_photo(np.random.default_rng(8), "several_covered")
    seen = {c.material_id: c for c in reader.read(photo.image, called=photo.called).materials}
    covered, *others = photo.cards
    assert covered.reason == "covered" and others
    assert covered.card_id not in seen or seen[covered.card_id].user_activity_state == OCCLUDED
    for truth in others:
        assert seen[truth.card_id].user_activity_state == truth.state


def test_the_called_numbers_decide_the_state_of_the_same_markers(reader: CardReader) -> None:
    photo, _ = read_photo(reader, "plain", 3, states=[CORRECTLY_MARKED])
    (truth,) = photo.cards
    card = session_cards(0, truth.slot + 1)[truth.slot]
    again = reader.read(photo.image, called=()).materials[0]
    expected = card_state(card, truth.marked, ())
    assert again.marked == truth.marked and again.user_activity_state == expected
    if truth.marked:
        assert expected == INCORRECTLY_MARKED  # nothing called, yet markers down


def test_a_card_of_another_session_is_never_read_as_this_sessions(reader: CardReader) -> None:
    photo = random_photo(np.random.default_rng(4), "plain", seed=1)  # dealt from seed 1
    (truth,) = photo.cards
    found = {c.material_id: c for c in reader.read(photo.image, called=photo.called).materials}
    got = found.get(truth.card_id)
    # Same fiducial ids, different numbers: the print does not match, so no state is claimed.
    assert got is None or got.user_activity_state == OCCLUDED
    own = CardReader(CardSession(1)).read(photo.image, called=photo.called).materials[0]
    assert own.marked == truth.marked


def test_a_frame_without_cards_reads_as_nothing(reader: CardReader) -> None:
    frame = np.full((720, 1280, 3), 128, np.uint8)
    assert reader.read(frame).materials == ()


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


def test_the_reader_judges_markers_against_the_observations_calls(reader: CardReader) -> None:
    photo, _ = read_photo(reader, "plain", 6, states=[MISSING_NUMBERS])
    (truth,) = photo.cards
    start = BingoSimulator().reset(seed=0, players=8)
    after = start.model_copy(update={"called": photo.called})
    read = reader.read(photo.image, after).materials[0]
    assert read.user_activity_state == MISSING_NUMBERS
    assert read == reader.read(photo.image, called=photo.called).materials[0]
    first = reader.read(photo.image, start).materials[0]  # nothing called yet
    assert first.user_activity_state != MISSING_NUMBERS  # nothing is missing yet
    assert first.user_activity_state == card_state(
        session_cards(0, truth.slot + 1)[truth.slot], truth.marked, ()
    )
    assert first == reader.read(photo.image).materials[0]


def test_the_reader_takes_the_observation_or_the_calls_not_both(reader: CardReader) -> None:
    frame = np.full((64, 64, 3), 200, np.uint8)
    start = BingoSimulator().reset(seed=0, players=2)
    with pytest.raises(FacilitatorError, match="the observation or the called numbers, not both"):
        reader.read(frame, start, called=[5])
    users = start.model_dump(include={"k", "robot", "users"})
    with pytest.raises(FacilitatorError, match="needs a BingoObservation, got Observation"):
        reader.read(frame, Observation.model_validate(users))
    with pytest.raises(FacilitatorError, match="from 1 to 75, got 99"):
        reader.read(frame, start.model_copy(update={"called": (99,)}))


def corners_found(photo) -> set[int]:
    """The corners (see ``layout.CORNERS``) of the photo's first card whose fiducials decode."""
    grey = cv2.cvtColor(photo.image, cv2.COLOR_BGR2GRAY)
    slot = photo.cards[0].slot
    return next(
        (set(s.corners) for s in find_cards(make_detector(), grey) if s.slot == slot), set()
    )


@pytest.mark.parametrize(
    ("kind", "seed", "whole"),
    [
        ("edge", 3, 3),  # one corner fiducial cut off by the frame's edge
        ("hand_corner", 3, 3),  # a hand over a corner fiducial
        ("edge_two", 3, 2),  # two cut off
        ("hand_edge", 4, 2),  # one cut off, one under a hand
        ("turned", 5, None),  # turned so that corners leave the frame
    ],
)
def test_a_card_missing_corner_fiducials_is_read_from_the_rest_and_its_grid(
    reader: CardReader, kind: str, seed: int, whole: int | None
) -> None:
    photo, seen = read_photo(reader, kind, seed)
    (truth,) = photo.cards
    assert truth.readable and truth.fiducials < 4
    assert whole is None or truth.fiducials == whole
    assert 2 <= len(corners_found(photo)) < 4  # the pose cannot come from four fiducials
    card = seen[truth.card_id]
    assert (card.marked, card.user_activity_state, card.reason) == (truth.marked, truth.state, None)


def test_a_covered_cell_beside_a_missing_corner_is_named_never_guessed(reader: CardReader) -> None:
    for seed in (3, 4, 5):
        photo, seen = read_photo(reader, "corner_covered", seed)
        (truth,) = photo.cards
        assert truth.reason == "covered" and truth.fiducials < 4 and truth.hidden_cells
        card = seen[truth.card_id]  # found by the fiducials left
        assert card.user_activity_state == OCCLUDED and card.marked is None
        named = {
            (int(row) - 1, int(column) - 1)
            for row, column in re.findall(r"\((\d), (\d)\)", card.reason or "")
        }
        assert named & set(truth.hidden_cells), card.reason


def test_cells_cut_off_by_the_frame_are_named(reader: CardReader) -> None:
    photo, seen = read_photo(reader, "edge_cells", 3)
    (truth,) = photo.cards
    card = seen[truth.card_id]
    assert card.user_activity_state == OCCLUDED and card.marked is None
    assert card.reason is not None and card.reason.startswith("it is not wholly in view (cell")
    named = {(int(r) - 1, int(c) - 1) for r, c in re.findall(r"\((\d), (\d)\)", card.reason)}
    assert named and named <= set(truth.hidden_cells)


def test_a_pose_a_cell_off_is_not_lined_up(reader: CardReader) -> None:
    photo = random_photo(np.random.default_rng(6), "edge")
    grey = cv2.cvtColor(photo.image, cv2.COLOR_BGR2GRAY)
    (sighting,) = find_cards(make_detector(), grey)
    assert sighting.estimate is not None and sighting.homography is None
    template = reader.session.template(sighting.slot)
    assert line_up(photo.image, sighting, template).homography is not None
    # The same estimate one cell to the right: the grid's lines would fit it, the fiducials not.
    shifted = sighting.estimate @ np.array([[1.0, 0, 1], [0, 1, 0], [0, 0, 1]])
    off = line_up(photo.image, replace(sighting, estimate=shifted), template)
    assert off.homography is None
    assert off.problem is not None and off.problem.startswith("its grid")


def test_another_sessions_card_missing_a_corner_is_not_read(reader: CardReader) -> None:
    photo = random_photo(np.random.default_rng(7), "edge", seed=1)  # dealt from seed 1
    (truth,) = photo.cards
    got = {c.material_id: c for c in reader.read(photo.image, called=photo.called).materials}
    assert truth.card_id not in got or got[truth.card_id].user_activity_state == OCCLUDED
    own = CardReader(CardSession(1)).read(photo.image, called=photo.called).materials[0]
    assert own.marked == truth.marked


def test_fingertips_just_over_the_grids_edge_are_not_missed(reader: CardReader) -> None:
    photo = random_photo(np.random.default_rng(3), "plain")
    (sighting,) = find_cards(make_detector(), cv2.cvtColor(photo.image, cv2.COLOR_BGR2GRAY))
    assert sighting.homography is not None
    left, right = scene.project(sighting.homography, np.array([[0.0, 2.5], [1.0, 2.5]]))
    inwards = math.atan2(right[1] - left[1], right[0] - left[0])
    # The fingertips stop short of the tip: only a sliver of column 1 is covered.
    tip = scene.project(sighting.homography, np.array([[0.5, 2.5]]))[0]
    reasons = []
    for skin in range(4):
        colour, alpha = hand(
            np.random.default_rng(skin), (1280, 720), tip, cell_pixels(sighting.homography),
            direction=inwards,
        )  # fmt: skip
        image = photo.image * (1 - alpha[:, :, None]) + colour * alpha[:, :, None]
        (card,) = reader.read(image.clip(0, 255).astype(np.uint8), called=photo.called).materials
        assert card.user_activity_state == OCCLUDED and card.marked is None
        assert card.reason is not None and re.search(r"left edge of cell \(\d, 1\)", card.reason)
        reasons.append(card.reason)
    # Darker than the paper, a finger over a line does not fade it: the paper beside it tells.
    assert any(reason.startswith("something reaches over") for reason in reasons)
