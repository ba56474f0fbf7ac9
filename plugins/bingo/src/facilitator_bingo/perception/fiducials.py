"""Finding cards in a frame by their ArUco fiducials, and where each card lies.

Every card carries four markers whose ids say its session slot and which corner each is. A
card counts as found when at least two of its markers appear where a card's layout puts them;
only with all four, in a geometry a flat card can have, is its pose (a homography from card
units to frame pixels) trusted for reading. A lone marker is ignored: the digits of a grid
cell can now and then decode as a marker, and one such ghost must not conjure up a card.
"""

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Final

import cv2
import numpy as np

from facilitator_bingo.perception import layout

#: Largest corner misfit of the four markers' homography, as a share of a cell, for a pose.
MAX_MISFIT: Final = 0.12
#: A partly seen card's markers may lie this much nearer or farther apart than their sizes say.
_SPACING_SLACK: Final = (0.45, 1.8)


@dataclass(frozen=True)
class Sighting:
    """One card's fiducials as found in a frame.

    ``corners`` maps a corner index (see :data:`layout.CORNERS`) to the marker's four image
    points; ``homography`` (card units → pixels) is set only when the pose can be trusted, and
    ``problem`` says otherwise why not.
    """

    slot: int
    corners: dict[int, np.ndarray]
    homography: np.ndarray | None = None
    problem: str | None = None
    misfit: float = field(default=0.0)


def make_detector() -> cv2.aruco.ArucoDetector:
    """An ArUco detector tuned for cards at 20–80 pixels per cell within 20 ms a frame.

    One adaptive-threshold window instead of three, and a threshold offset that ignores faint
    texture (wood grain, sensor noise), keep detection quick; finer sampling of
    each candidate's bits and a looser polygon fit keep small, tilted markers; sub-pixel corners
    make the homography good enough to find cell borders to a pixel.
    """
    params = cv2.aruco.DetectorParameters()
    params.adaptiveThreshWinSizeMin = 13
    params.adaptiveThreshWinSizeMax = 13
    params.adaptiveThreshConstant = 14
    params.perspectiveRemovePixelPerCell = 10
    params.perspectiveRemoveIgnoredMarginPerCell = 0.2
    params.polygonalApproxAccuracyRate = 0.06
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, layout.ARUCO_DICTIONARY))
    return cv2.aruco.ArucoDetector(dictionary, params)


def _plausible(corners: dict[int, np.ndarray]) -> bool:
    """Whether two or three markers sit as far apart as one card's would, for their size."""
    square = layout.all_marker_squares()
    for a, b in itertools.combinations(sorted(corners), 2):
        side = np.mean([_side(corners[a]), _side(corners[b])]) / layout.MARKER
        seen = float(np.linalg.norm(corners[a].mean(axis=0) - corners[b].mean(axis=0)))
        expected = float(np.linalg.norm(square[a].mean(axis=0) - square[b].mean(axis=0))) * side
        low, high = _SPACING_SLACK
        if not low * expected <= seen <= high * expected:
            return False
    return True


def _side(points: np.ndarray) -> float:
    """Mean side length of a marker's quadrilateral."""
    return float(np.mean(np.linalg.norm(points - np.roll(points, 1, axis=0), axis=1)))


def _pose(slot: int, corners: dict[int, np.ndarray]) -> Sighting:
    """The homography of a card whose four markers were all found, if they agree."""
    squares = layout.all_marker_squares()
    source = np.concatenate([squares[c] for c in range(4)])
    target = np.concatenate([corners[c] for c in range(4)])
    homography, _ = cv2.findHomography(source, target, 0)
    if homography is None:
        return Sighting(slot, corners, problem="its fiducials do not form a card")
    fitted = cv2.perspectiveTransform(source.reshape(-1, 1, 2), homography).reshape(-1, 2)
    grid = cv2.perspectiveTransform(
        np.array([[[0, 0]], [[5, 0]], [[5, 5]], [[0, 5]]], np.float64), homography
    ).reshape(-1, 2)
    cell = math.sqrt(max(cv2.contourArea(grid.astype(np.float32)), 1e-9)) / 5
    misfit = float(np.abs(fitted - target).max()) / cell
    if misfit > MAX_MISFIT:
        return Sighting(slot, corners, problem="its fiducials do not lie flat", misfit=misfit)
    return Sighting(slot, corners, homography=homography, misfit=misfit)


def find_cards(
    detector: cv2.aruco.ArucoDetector, grey: np.ndarray, known: set[int] | None = None
) -> list[Sighting]:
    """Cards whose fiducials appear in ``grey``, by slot; ``known`` limits the slots looked at."""
    corners, ids, rejected = detector.detectMarkers(grey)
    if ids is None:
        return []
    corners, ids = _recover(detector, grey, corners, ids, rejected)
    by_slot: dict[int, dict[int, list[np.ndarray]]] = {}
    for quad, marker in zip(corners, ids.ravel(), strict=True):
        slot, corner = layout.slot_and_corner(int(marker))
        if slot >= layout.MAX_CARDS or (known is not None and slot not in known):
            continue
        by_slot.setdefault(slot, {}).setdefault(corner, []).append(quad.reshape(4, 2))
    sightings = []
    for slot, found in sorted(by_slot.items()):
        if len(found) < 2:
            continue
        if any(len(quads) > 1 for quads in found.values()):
            chosen = _best_choice(slot, found)
            if chosen is None:
                sightings.append(
                    Sighting(
                        slot,
                        {c: q[0] for c, q in found.items()},
                        problem="its fiducials appear twice",
                    )
                )
                continue
            found = {c: [q] for c, q in chosen.items()}
        single = {c: quads[0] for c, quads in found.items()}
        if len(single) == 4:
            sightings.append(_pose(slot, single))
        elif _plausible(single):
            missing = ", ".join(layout.CORNERS[c] for c in range(4) if c not in single)
            problem = f"it is not wholly in view (no {missing} fiducial)"
            sightings.append(Sighting(slot, single, problem=problem))
    return sightings


@functools.cache
def _card_board(slot: int, dictionary_name: str) -> cv2.aruco.Board:
    """The four fiducials of the card in ``slot`` as an ArUco board, in card units."""
    points = [
        np.column_stack([layout.marker_square(c), np.zeros(4)]).astype(np.float32) for c in range(4)
    ]
    ids = np.array([layout.marker_id(slot, c) for c in range(4)], np.int32)
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary_name))
    return cv2.aruco.Board(points, dictionary, ids)


def _recover(
    detector: cv2.aruco.ArucoDetector,
    grey: np.ndarray,
    corners: Sequence[np.ndarray],
    ids: np.ndarray,
    rejected: Sequence[np.ndarray],
) -> tuple[Sequence[np.ndarray], np.ndarray]:
    """Look again for the missing fiducials of cards seen in part.

    Where two or three of a card's markers were found, the card's layout says where the others
    must be; a candidate the first pass rejected (a noisy or blurred bit) is taken if it sits
    there and decodes with the card's id.
    """
    slots = [int(i) // 4 for i in ids.ravel()]
    for slot in sorted(set(slots)):
        if 2 <= slots.count(slot) < 4 and slot < layout.MAX_CARDS and len(rejected):
            board = _card_board(slot, layout.ARUCO_DICTIONARY)
            corners, ids, rejected, _ = detector.refineDetectedMarkers(
                grey, board, corners, ids, rejected
            )
    return corners, ids


def _best_choice(slot: int, found: dict[int, list[np.ndarray]]) -> dict[int, np.ndarray] | None:
    """With a marker id seen twice, the one choice per corner that forms a flat card, if any."""
    if len(found) < 4:
        return None
    options = [found[c] for c in range(4)]
    best: tuple[float, dict[int, np.ndarray]] | None = None
    for combination in itertools.product(*options):
        chosen = dict(enumerate(combination))
        sighting = _pose(slot, chosen)
        if sighting.homography is not None and (best is None or sighting.misfit < best[0]):
            best = (sighting.misfit, chosen)
    return None if best is None else best[1]
