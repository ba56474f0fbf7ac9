"""The card reader: every Bingo card in a camera frame, identified, straightened and read.

For each card whose fiducials are found the reader reports its id and either the numbers that
carry markers with the user activity state they give (from
:func:`facilitator_bingo.rules.card_state` and the numbers called), or ``occluded`` with the
reason: not wholly in view, too small, too blurred, or something over the grid. It never
guesses a state for a card it cannot read whole.
"""

import math
from collections.abc import Sequence
from typing import Final

import cv2
import numpy as np

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED
from facilitator.perception import CardReading, StateReading, check_frame
from facilitator_bingo.perception import cells
from facilitator_bingo.perception.fiducials import Sighting, find_cards, make_detector
from facilitator_bingo.perception.session import CardSession
from facilitator_bingo.rules import HIGHEST, SIZE, card_state

#: Cells smaller than this many pixels across (as the camera sees them) are too small to read.
MIN_CELL_PIXELS: Final = 14.0


class BingoCardReading(CardReading):
    """One Bingo card as read: its id, state, and the numbers carrying markers.

    ``marked`` is None when the card is occluded: nothing about its markers is claimed then.
    """

    marked: tuple[int, ...] | None = None


def _cell_pixels(homography: np.ndarray) -> float:
    grid = cv2.perspectiveTransform(
        np.array([[[0, 0]], [[SIZE, 0]], [[SIZE, SIZE]], [[0, SIZE]]], np.float64), homography
    ).reshape(-1, 2)
    return math.sqrt(max(cv2.contourArea(grid.astype(np.float32)), 0.0)) / SIZE


class CardReader:
    """Reads the cards of one session from camera frames; see the module docstring."""

    def __init__(self, session: CardSession) -> None:
        """A reader for the cards of ``session``."""
        self.session = session
        self._detector = make_detector()

    def read(self, frame: np.ndarray, *, called: Sequence[int] = ()) -> StateReading:
        """Every card found in ``frame`` (BGR uint8), given the numbers ``called`` so far."""
        check_frame(frame)
        for number in called:
            if not 1 <= number <= HIGHEST:
                raise FacilitatorError(f"called numbers run from 1 to {HIGHEST}, got {number}")
        grey = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        readings = [
            self._read_card(frame, sighting, called)
            for sighting in find_cards(self._detector, grey, self.session.slots)
        ]
        return StateReading(cards=tuple(r for r in readings if r is not None))

    def _read_card(
        self, frame: np.ndarray, sighting: Sighting, called: Sequence[int]
    ) -> BingoCardReading | None:
        card = self.session.card(sighting.slot)
        if card is None:
            return None

        def occluded(reason: str) -> BingoCardReading:
            return BingoCardReading(
                card_id=card.card_id, user_activity_state=OCCLUDED, reason=reason
            )

        if sighting.homography is None:
            return occluded(sighting.problem or "its fiducials are not all in view")
        size = _cell_pixels(sighting.homography)
        if size < MIN_CELL_PIXELS:
            return occluded(
                f"it is too small ({size:.0f} pixels a cell, {MIN_CELL_PIXELS:.0f} needed)"
            )
        view = cells.straighten(frame, sighting.homography)
        grid = cells.read_grid(view, self.session.template(sighting.slot), size)
        if grid.marked is None:
            return occluded(grid.problem or "its grid cannot be read")
        marked = tuple(sorted(card.rows[row][column] for row, column in grid.marked))
        return BingoCardReading(
            card_id=card.card_id,
            user_activity_state=card_state(card, marked, called),
            marked=marked,
        )
