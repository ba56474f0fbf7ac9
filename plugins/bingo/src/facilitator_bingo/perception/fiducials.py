"""Finding cards in a frame by their ArUco fiducials, and where each card lies.

Every card carries four markers whose ids say its session slot and which corner each is. A
card counts as found when at least two of its markers appear where a card's layout puts them.
A lone marker is ignored: the digits of a grid cell can now and then decode as a marker, and
one such ghost must not conjure up a card.

The card's pose is a homography from card units to frame pixels. All four markers, in a
geometry a flat card can have, give it directly. Two or three markers (the others cut off by
the frame's edge, or under a hand or a cup), or four of which one does not fit the rest, give
only an estimate: off by up to half a cell far from the markers, too rough to read by. The
estimate is then lined up with the printed grid itself (:func:`line_up`): each cell, with its
digits and lines, is looked for near where the estimate puts it, and one homography must fit
the cells found and the markers alike. Digits differ from cell to cell, so the grid cannot be
taken one cell off; a grid that does not line up leaves the card occluded, never guessed.
"""

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Final

import cv2
import numpy as np

from facilitator_bingo.perception import cells, layout
from facilitator_bingo.rules import SIZE

#: Largest corner misfit of the markers' homography, as a share of a cell, for a pose.
MAX_MISFIT: Final = 0.12
#: Fewest of the 25 cells that must be found where one homography puts them to line up a grid.
MIN_CELLS_FOUND: Final = 20
#: A partly seen card's markers may lie this much nearer or farther apart than their sizes say.
_SPACING_SLACK: Final = (0.45, 1.8)


@dataclass(frozen=True)
class Sighting:
    """One card's fiducials as found in a frame.

    ``corners`` maps a corner index (see :data:`layout.CORNERS`) to the marker's four image
    points; ``homography`` (card units → pixels) is set only when the pose can be trusted, and
    ``problem`` says otherwise why not. ``estimate`` is the rough pose two or three markers
    give, for :func:`line_up` to make sure of against the grid.
    """

    slot: int
    corners: dict[int, np.ndarray]
    homography: np.ndarray | None = None
    problem: str | None = None
    misfit: float = field(default=0.0)
    estimate: np.ndarray | None = None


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


def cell_pixels(homography: np.ndarray) -> float:
    """The side of a grid cell in frame pixels, on average over the grid."""
    grid = cv2.perspectiveTransform(
        np.array([[[0, 0]], [[SIZE, 0]], [[SIZE, SIZE]], [[0, SIZE]]], np.float64), homography
    ).reshape(-1, 2)
    return math.sqrt(max(cv2.contourArea(grid.astype(np.float32)), 1e-9)) / SIZE


def _marker_points(corners: dict[int, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The found markers' corners in card units and in frame pixels, (N, 2) each."""
    squares = layout.all_marker_squares()
    source = np.concatenate([squares[c] for c in sorted(corners)])
    target = np.concatenate([corners[c] for c in sorted(corners)]).astype(np.float64)
    return source, target


def _misfit(homography: np.ndarray, source: np.ndarray, target: np.ndarray) -> float:
    """How far ``homography`` puts ``source`` from ``target`` at worst, in cells."""
    fitted = cv2.perspectiveTransform(source.reshape(-1, 1, 2), homography).reshape(-1, 2)
    return float(np.abs(fitted - target).max()) / cell_pixels(homography)


def _pose(slot: int, corners: dict[int, np.ndarray]) -> Sighting:
    """The homography of the card through its markers found, if they agree.

    With all four it is the pose; with two or three it is the estimate :func:`line_up` starts
    from.
    """
    source, target = _marker_points(corners)
    homography, _ = cv2.findHomography(source, target, 0)
    if homography is None:
        return Sighting(slot, corners, problem="its fiducials do not form a card")
    misfit = _misfit(homography, source, target)
    if misfit > MAX_MISFIT:
        return Sighting(slot, corners, problem="its fiducials do not lie flat", misfit=misfit)
    if len(corners) == 4:
        return Sighting(slot, corners, homography=homography, misfit=misfit)
    missing = ", ".join(layout.CORNERS[c] for c in range(4) if c not in corners)
    return Sighting(
        slot,
        corners,
        problem=f"it is not wholly in view (no {missing} fiducial)",
        misfit=misfit,
        estimate=homography,
    )


def _without_one(slot: int, corners: dict[int, np.ndarray]) -> Sighting | None:
    """The card through three of four markers that do not lie flat together, if three do.

    A hand half over a marker can leave it decoded with a corner out of place; the other three
    then still fit one flat card, and the grid decides.
    """
    fits = [
        _pose(slot, {c: q for c, q in corners.items() if c != left_out}) for left_out in range(4)
    ]
    fits = [f for f in fits if f.estimate is not None]
    if not fits:
        return None
    best = min(fits, key=lambda f: f.misfit)
    odd = next(c for c in range(4) if c not in best.corners)
    return replace(best, problem=f"its {layout.CORNERS[odd]} fiducial does not fit the others")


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
            sighting = _pose(slot, single)
            if sighting.homography is None:
                sighting = _without_one(slot, single) or sighting
            sightings.append(sighting)
        elif _plausible(single):
            sightings.append(_pose(slot, single))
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
    """With a marker id seen twice, the one choice per corner that forms a flat card, if any.

    With all four corners the best fit is taken. With two or three, the choice must be the
    only one whose markers sit as one card's would: the grid then still has to line up.
    """
    corners = sorted(found)
    fits: list[tuple[float, dict[int, np.ndarray]]] = []
    for combination in itertools.product(*(found[c] for c in corners)):
        chosen = dict(zip(corners, combination, strict=True))
        if len(chosen) < 4 and not _plausible(chosen):
            continue
        sighting = _pose(slot, chosen)
        if sighting.homography is not None or sighting.estimate is not None:
            fits.append((sighting.misfit, chosen))
    if not fits or (len(corners) < 4 and len(fits) > 1):
        return None
    return min(fits, key=lambda fit: fit[0])[1]


# Lining up the grid: each stage looks for every cell at ``scale`` pixels a cell, up to
# ``reach`` cells from where the pose so far puts it, keeps matches scoring ``least`` or more
# (normalised correlation) and fits one homography, with RANSAC, to them and the markers, a
# point lying within ``fit`` of a cell of it or left out. The coarse stage finds the cells from
# an estimate up to half a cell off; the fine one pins them.
_STAGES: Final = ((14, 0.6, 0.5, 0.15), (28, 0.12, 0.6, 0.08))  # scale, reach, least, fit
#: Card around the grid, in cells, in the views the cells are looked for in.
_AROUND: Final = 0.8
#: Each cell is looked for with this much of its neighbours (in cells) around it: its lines.
_PATCH_PAD: Final = 0.12


def _registration(grey: np.ndarray) -> np.ndarray:
    """Where the template's inner grid lines lie against :func:`cells.view_from_units`, px.

    The template is drawn finely and scaled down, which shifts it by a pixel or so; measuring
    the shift on its own lines keeps the poses found by it true to the card.
    """
    dark = 1 - grey
    to_view = cells.view_from_units()
    inner = slice(round(to_view[0, 2] + 0.1 * cells.CELL), round(to_view[0, 2] + 4.9 * cells.CELL))
    shift = []
    for profile in (dark[inner, :].mean(axis=0), dark[:, inner].mean(axis=1)):
        offsets = []
        for line in range(1, SIZE):  # the outer lines run into the header band
            at = to_view[0, 2] + line * cells.CELL
            half = 0.12 * cells.CELL
            pixels = np.arange(math.floor(at - half), math.ceil(at + half))
            weight = profile[pixels] - profile[pixels].min()
            offsets.append(float((pixels * weight).sum() / max(weight.sum(), 1e-9)) - at)
        shift.append(float(np.mean(offsets)))
    return np.array(shift)


@dataclass(frozen=True)
class _Patches:
    """The cells of a template at one scale, each with its lines, to look for in a frame."""

    cells: tuple[tuple[int, int], ...]  # (row, column)
    centres: np.ndarray  # (25, 2): each patch's centre in card units
    patches: tuple[np.ndarray, ...]


@functools.lru_cache(maxsize=128)
def _cell_patches(template: cells.GridTemplate, scale: int) -> _Patches:
    """Each cell of ``template`` at ``scale`` pixels a cell, with its lines around it."""
    factor = cells.CELL // scale
    grey = template.grey
    if factor > 1:
        grey = cv2.resize(grey, None, fx=1 / factor, fy=1 / factor, interpolation=cv2.INTER_AREA)
    # Pixel j of the scaled drawing averages fine pixels factor·j … factor·j + factor − 1.
    origin = cells.view_from_units()[:2, 2] + _registration(template.grey)

    def pixel(units: np.ndarray) -> np.ndarray:
        return (units * cells.CELL + origin - (factor - 1) / 2) / factor

    found, centres, patches = [], [], []
    for row in range(SIZE):
        for column in range(SIZE):
            x0, y0 = np.maximum(np.floor(pixel(np.array([column, row]) - _PATCH_PAD)), 0)
            x1, y1 = np.ceil(pixel(np.array([column, row]) + 1 + _PATCH_PAD))
            patch = grey[int(y0) : int(y1), int(x0) : int(x1)]
            middle = np.array([x0, y0]) + (np.array(patch.shape[::-1]) - 1) / 2
            found.append((row, column))
            centres.append((factor * middle + (factor - 1) / 2 - origin) / cells.CELL)
            patches.append(np.ascontiguousarray(patch))
    return _Patches(tuple(found), np.array(centres), tuple(patches))


def _peak(scores: np.ndarray) -> tuple[float, float, float]:
    """The best score's place (x, y), to a fraction of a pixel, and the score."""
    _, best, _, (x, y) = cv2.minMaxLoc(scores)

    def vertex(before: float, after: float) -> float:
        curve = before - 2 * best + after
        return 0.5 * (before - after) / curve if curve < 0 else 0.0

    dx = vertex(scores[y, x - 1], scores[y, x + 1]) if 0 < x < scores.shape[1] - 1 else 0.0
    dy = vertex(scores[y - 1, x], scores[y + 1, x]) if 0 < y < scores.shape[0] - 1 else 0.0
    return x + dx, y + dy, float(best) if math.isfinite(best) else -1.0


def _find_cells(
    frame: np.ndarray,
    homography: np.ndarray,
    template: cells.GridTemplate,
    scale: int,
    reach: float,
) -> tuple[list[tuple[int, int]], np.ndarray, np.ndarray, np.ndarray]:
    """Each cell looked for near where ``homography`` puts it: cells, units, pixels, scores.

    The red channel is searched: markers, red to pink, nearly vanish in it while print stays
    dark, so a marked cell is found by its lines as well as an unmarked one by its digits.
    """
    to_view = np.array(
        [[scale, 0, _AROUND * scale], [0, scale, _AROUND * scale], [0, 0, 1]], np.float64
    )
    side = round((SIZE + 2 * _AROUND) * scale)
    view_to_frame = homography @ np.linalg.inv(to_view)
    view = cv2.warpPerspective(
        frame, view_to_frame, (side, side), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
    )[:, :, 2].astype(np.float32)
    patches = _cell_patches(template, scale)
    pad = math.ceil(reach * scale)
    middles = patches.centres * scale + _AROUND * scale
    found, units, points, scores = [], [], [], []
    for index, patch in enumerate(patches.patches):
        height, width = patch.shape
        x0, y0 = np.round(middles[index] - (np.array([width, height]) - 1) / 2).astype(int) - pad
        if x0 < 0 or y0 < 0 or x0 + width + 2 * pad > side or y0 + height + 2 * pad > side:
            continue
        region = view[y0 : y0 + height + 2 * pad, x0 : x0 + width + 2 * pad]
        x, y, score = _peak(cv2.matchTemplate(region, patch, cv2.TM_CCOEFF_NORMED))
        found.append(patches.cells[index])
        units.append(patches.centres[index])
        points.append((x0 + x + (width - 1) / 2, y0 + y + (height - 1) / 2))
        scores.append(score)
    if not found:
        return [], np.empty((0, 2)), np.empty((0, 2)), np.empty(0)
    pixels = cv2.perspectiveTransform(np.array(points, np.float64).reshape(-1, 1, 2), view_to_frame)
    return found, np.array(units), pixels.reshape(-1, 2), np.array(scores)


def line_up(frame: np.ndarray, sighting: Sighting, template: cells.GridTemplate) -> Sighting:
    """``sighting``'s estimated pose made sure of against the printed grid, or why it cannot be.

    The pose is trusted when at least :data:`MIN_CELLS_FOUND` cells lie within a twelfth of a
    cell of where it puts them, and every marker corner found within :data:`MAX_MISFIT`.
    """
    if sighting.estimate is None:
        return sighting
    marker_units, marker_pixels = _marker_points(sighting.corners)
    homography = sighting.estimate
    seen: list[tuple[int, int]] = []
    for scale, reach, least, fit in _STAGES:
        found, units, pixels, scores = _find_cells(frame, homography, template, scale, reach)
        good = scores >= least
        source = np.concatenate([units[good], marker_units])
        target = np.concatenate([pixels[good], marker_pixels])
        if good.sum() < MIN_CELLS_FOUND:
            return _not_lined_up(sighting, found, good)
        fitted, inliers = cv2.findHomography(
            source, target, cv2.RANSAC, fit * cell_pixels(homography)
        )
        if fitted is None:
            return _not_lined_up(sighting, found, good)
        homography = fitted
        seen = [cell for cell, ok in zip(found, good, strict=True) if ok]
        kept = inliers.ravel()[: len(seen)].astype(bool)
        seen = [cell for cell, ok in zip(seen, kept, strict=True) if ok]
    misfit = _misfit(homography, marker_units, marker_pixels)
    if len(seen) < MIN_CELLS_FOUND or misfit > MAX_MISFIT:
        problem = f"its grid does not line up with its fiducials ({len(seen)} of 25 cells fit)"
        return replace(sighting, problem=f"{problem}: {sighting.problem}")
    return replace(sighting, homography=homography, misfit=misfit)


def _not_lined_up(sighting: Sighting, found: list[tuple[int, int]], good: np.ndarray) -> Sighting:
    """The sighting with the reason its grid could not be lined up: the cells not found."""
    shown = {cell for cell, ok in zip(found, good, strict=True) if ok}
    lost = [(r, c) for r in range(SIZE) for c in range(SIZE) if (r, c) not in shown]
    return replace(
        sighting,
        problem=f"its grid cannot be lined up ({cells.name_cells(lost)} not found): "
        f"{sighting.problem}",
    )
