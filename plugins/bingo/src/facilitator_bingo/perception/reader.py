"""The card reader: every Bingo card in a camera frame, identified, straightened and read.

For each card of which two or more fiducials are found the reader reports its id and either
the numbers that carry markers with the user activity state they give (from
:func:`facilitator_bingo.rules.card_state` and the numbers called, which the game's observation
holds), or ``occluded`` with the reason: cells out of view, too small, too blurred, something
over the grid, or a pose it cannot make sure of. A card missing a corner fiducial or two (cut
off by the frame's edge, under a hand or a cup) is read when its printed grid lines up with the
fiducials found (:func:`facilitator_bingo.perception.fiducials.line_up`). A state depends on
every cell, so it is never guessed for a card not read whole.
"""

from collections.abc import Sequence
from typing import Final

import cv2
import numpy as np

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED
from facilitator.perception import MaterialReading, StateReading, check_frame
from facilitator_bingo.perception import cells
from facilitator_bingo.perception.fiducials import (
    Sighting,
    cell_pixels,
    find_cards,
    line_up,
    make_detector,
)
from facilitator_bingo.perception.session import CardSession
from facilitator_bingo.rules import HIGHEST, SIZE, card_state
from facilitator_bingo.world import BingoObservation

#: Cells smaller than this many pixels across (as the camera sees them) are too small to read.
MIN_CELL_PIXELS: Final = 14.0


class BingoCardReading(MaterialReading):
    """One Bingo card as read: its id (``material_id``, ``card-N``), state, and the numbers
    carrying markers.

    ``marked`` is None when the card is occluded: nothing about its markers is claimed then.
    """

    marked: tuple[int, ...] | None = None


def _calls(observation: object, called: Sequence[int] | None) -> tuple[int, ...]:
    """The numbers called: ``called`` if given, else the observation's; checked in range."""
    if called is not None and observation is not None:
        raise FacilitatorError(
            "give the card reader the observation or the called numbers, not both"
        )
    if called is None and observation is not None:
        if not isinstance(observation, BingoObservation):
            raise FacilitatorError(
                f"the Bingo card reader needs a BingoObservation, got {type(observation).__name__}"
            )
        called = observation.called
    calls = tuple(called or ())
    for number in calls:
        if not 1 <= number <= HIGHEST:
            raise FacilitatorError(f"called numbers run from 1 to {HIGHEST}, got {number}")
    return calls


#: The corners of every cell, row by row, in card units: shape (100, 1, 2).
_CELL_CORNERS: Final = np.array(
    [
        [column + dx, row + dy]
        for row in range(SIZE)
        for column in range(SIZE)
        for dx, dy in ((0, 0), (1, 0), (1, 1), (0, 1))
    ],
    np.float64,
).reshape(-1, 1, 2)


def _out_of_view(homography: np.ndarray, frame: np.ndarray) -> list[tuple[int, int]]:
    """The cells (row, column) not wholly inside ``frame`` where ``homography`` puts them."""
    height, width = frame.shape[:2]
    pixels = cv2.perspectiveTransform(_CELL_CORNERS, homography).reshape(-1, 4, 2)
    inside = np.all((pixels >= 0) & (pixels <= [width - 1, height - 1]), axis=(1, 2))
    return [(int(i) // SIZE, int(i) % SIZE) for i in np.flatnonzero(~inside)]


class CardReader:
    """Reads the cards of one session from camera frames; see the module docstring."""

    def __init__(self, session: CardSession) -> None:
        """A reader for the cards of ``session``."""
        self.session = session
        self._detector = make_detector()

    def read(
        self,
        frame: np.ndarray,
        observation: BingoObservation | None = None,
        *,
        called: Sequence[int] | None = None,
    ) -> StateReading:
        """Every card found in ``frame`` (BGR uint8), judged against the numbers called so far.

        The calls are the observation's (``observation.called``), or none at the start of a
        game. ``called`` gives them directly instead, for tests and tools that have no game;
        the robot and ``facilitator perceive`` pass the observation.
        """
        check_frame(frame)
        calls = _calls(observation, called)
        grey = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        readings = [
            self._read_card(frame, sighting, calls)
            for sighting in find_cards(self._detector, grey, self.session.slots)
        ]
        return StateReading(materials=tuple(r for r in readings if r is not None))

    def _read_card(
        self, frame: np.ndarray, sighting: Sighting, called: Sequence[int]
    ) -> BingoCardReading | None:
        card = self.session.card(sighting.slot)
        if card is None:
            return None

        def occluded(reason: str) -> BingoCardReading:
            return BingoCardReading(
                material_id=card.card_id, user_activity_state=OCCLUDED, reason=reason
            )

        homography, problem = self._pose(frame, sighting)
        if homography is None:
            return occluded(problem)
        size = cell_pixels(homography)
        view = cells.straighten(frame, homography)
        grid = cells.read_grid(view, self.session.template(sighting.slot), size)
        if grid.marked is None:
            return occluded(grid.problem or "its grid cannot be read")
        marked = tuple(sorted(card.rows[row][column] for row, column in grid.marked))
        return BingoCardReading(
            material_id=card.card_id,
            user_activity_state=card_state(card, marked, called),
            marked=marked,
        )

    def _pose(self, frame: np.ndarray, sighting: Sighting) -> tuple[np.ndarray | None, str]:
        """The pose of a card large enough and wholly in view, or None and why not.

        Two or three fiducials give only an estimate, which the printed grid must confirm.
        """
        if sighting.homography is None and sighting.estimate is not None:
            size = cell_pixels(sighting.estimate)
            if size < MIN_CELL_PIXELS:
                return None, _too_small(size)
            estimate = sighting.estimate
            sighting = line_up(frame, sighting, self.session.template(sighting.slot))
            # Where the grid cannot be lined up, cells the rough pose puts outside the frame
            # are the likeliest reason, and one a player can act on.
            if sighting.homography is None and (outside := _out_of_view(estimate, frame)):
                return None, f"it is not wholly in view ({cells.name_cells(outside)})"
        if sighting.homography is None:
            return None, sighting.problem or "its fiducials are not all in view"
        if outside := _out_of_view(sighting.homography, frame):
            return None, f"it is not wholly in view ({cells.name_cells(outside)})"
        size = cell_pixels(sighting.homography)
        if size < MIN_CELL_PIXELS:
            return None, _too_small(size)
        return sighting.homography, ""


def _too_small(size: float) -> str:
    """Why a card whose cells are ``size`` pixels across is not read."""
    return f"it is too small ({size:.0f} pixels a cell, {MIN_CELL_PIXELS:.0f} needed)"
