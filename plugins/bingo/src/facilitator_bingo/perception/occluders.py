"""Things that come between the camera and a card: a hand in a sleeve, a cup, a pen, a phone.

Each is drawn in frame pixels as a colour image and a coverage (alpha) map, so the photo maker
can composite it and measure exactly which cells and fiducials it hides (:func:`coverage` of
the card's :func:`warp_labels`). :func:`place` puts one where a photo kind wants it: over the
grid, beside the card, or over a corner fiducial while keeping off the grid.
"""

import math
from typing import Final

import cv2
import numpy as np

from facilitator_bingo.perception import layout, scene
from facilitator_bingo.perception.markers import unit_to_image
from facilitator_bingo.perception.render import card_size
from facilitator_bingo.rules import SIZE

#: Skin tones (BGR), from very light to dark.
SKIN: Final = (
    (180, 200, 235), (150, 180, 225), (120, 160, 210), (90, 130, 185), (60, 95, 150), (40, 65, 105),
)  # fmt: skip


def _pixel(point: np.ndarray) -> tuple[int, int]:
    x, y = np.asarray(point).round().astype(int)
    return int(x), int(y)


def _stroke(mask: np.ndarray, start: np.ndarray, end: np.ndarray, width: float) -> None:
    """A thick line with round ends: a finger, a pen, an arm."""
    cv2.line(mask, _pixel(start), _pixel(end), 255, max(2, round(width)), cv2.LINE_AA)


def hand(
    rng: np.random.Generator,
    size: tuple[int, int],
    tip: np.ndarray,
    cell: float,
    *,
    direction: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """A hand reaching from outside towards ``tip``, in a sleeve: colour image and alpha.

    ``direction`` (radians, in the image) is the way the fingers point; any way if None.
    """
    width, height = size
    if direction is None:
        direction = rng.uniform(0, 2 * math.pi)
    forward = np.array([math.cos(direction), math.sin(direction)])
    across = np.array([-forward[1], forward[0]])
    finger_length = cell * rng.uniform(1.6, 2.4)
    finger_width = cell * rng.uniform(0.38, 0.52)
    palm = tip - forward * (finger_length + cell * 0.9)
    flesh = np.zeros((height, width), np.uint8)
    axes = (round(cell * rng.uniform(1.1, 1.4)), round(cell * rng.uniform(1.0, 1.25)))
    cv2.ellipse(flesh, _pixel(palm), axes, math.degrees(direction), 0, 360, 255, -1, cv2.LINE_AA)
    spread = rng.uniform(0.9, 1.3) * finger_width
    for finger in range(4):
        lateral = (finger - 1.5) * spread
        base = palm + forward * cell * 0.6 + across * lateral
        reach = finger_length * (1 - 0.12 * abs(finger - 1.5))
        _stroke(flesh, base, base + forward * reach + across * lateral * 0.15, finger_width)
    side = 1 if rng.random() < 0.5 else -1
    thumb = palm + across * side * cell * 0.9
    _stroke(flesh, thumb, thumb + (forward * 0.8 + across * side * 0.7) * cell * 1.2, finger_width)
    sleeve = np.zeros_like(flesh)
    _stroke(sleeve, palm - forward * cell, palm - forward * max(width, height), cell * 2.2)

    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    along = ((xx - tip[0]) * forward[0] + (yy - tip[1]) * forward[1]) / (4 * cell)
    skin = np.array(SKIN[rng.integers(len(SKIN))], np.float32) + rng.normal(0, 6, 3)
    colour = skin * np.clip(1 + 0.15 * along, 0.7, 1.2)[:, :, None]  # lit from the fingertips
    colour[(sleeve > 0) & (flesh == 0)] = rng.uniform(20, 230, size=3)
    return colour.astype(np.float32), np.maximum(flesh, sleeve).astype(np.float32) / 255


def put_down(
    rng: np.random.Generator, size: tuple[int, int], at: np.ndarray, cell: float
) -> tuple[np.ndarray, np.ndarray]:
    """A cup, a pen, a phone or a napkin put down at ``at``: colour image and alpha."""
    width, height = size
    mask = np.zeros((height, width), np.uint8)
    colour = np.empty((height, width, 3), np.float32)
    kind = rng.choice(["cup", "pen", "phone", "napkin"])
    paint = rng.uniform(20, 235, size=3)
    centre = tuple(at.round().astype(int))
    if kind == "cup":
        radius = round(cell * rng.uniform(1.0, 1.8))
        cv2.circle(mask, centre, radius, 255, -1, cv2.LINE_AA)
    elif kind == "pen":
        angle = rng.uniform(0, math.pi)
        reach = cell * rng.uniform(2, 4) * np.array([math.cos(angle), math.sin(angle)])
        ends = [tuple((at + s * reach).round().astype(int)) for s in (-1, 1)]
        cv2.line(
            mask, ends[0], ends[1], 255, max(2, round(cell * rng.uniform(0.3, 0.45))), cv2.LINE_AA
        )
    elif kind == "phone":
        paint = rng.uniform(15, 60, size=3)
        box = (tuple(at), (float(cell * 2.2), float(cell * 4.4)), float(rng.uniform(0, 180)))
        cv2.fillConvexPoly(mask, cv2.boxPoints(box).astype(np.int32), 255, cv2.LINE_AA)
    else:
        paint = np.full(3, rng.uniform(215, 250))
        points = at + cell * rng.uniform(-2.2, 2.2, size=(6, 2))
        cv2.fillConvexPoly(mask, cv2.convexHull(points.astype(np.int32)), 255, cv2.LINE_AA)
    colour[:] = paint
    return colour, mask.astype(np.float32) / 255


# Where an occluder goes, and what it hides: a card's parts are told apart by a label image
# of it warped into the frame. Cells are 1–25 in row-major order, fiducials 26–29, the rest of
# the paper 30.
FIDUCIAL_LABEL: Final = SIZE * SIZE + 1
PAPER_LABEL: Final = FIDUCIAL_LABEL + 4


def label_image(resolution: int) -> np.ndarray:
    """The card drawn as labels: which cell, fiducial or paper each pixel belongs to."""
    side = card_size(resolution)
    labels = np.full((side, side), PAPER_LABEL, np.uint8)
    transform = unit_to_image(resolution)
    for row in range(SIZE):
        for column in range(SIZE):
            x0, y0 = transform[:2, :2] @ [column, row] + transform[:2, 2]
            labels[round(y0) : round(y0 + resolution), round(x0) : round(x0 + resolution)] = (
                1 + row * SIZE + column
            )
    for corner in range(4):
        square = layout.marker_square(corner) @ transform[:2, :2].T + transform[:2, 2]
        (x0, y0), (x1, y1) = square[0].round().astype(int), square[2].round().astype(int)
        labels[y0:y1, x0:x1] = FIDUCIAL_LABEL + corner
    return labels


def warp_labels(homography: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    resolution = 8
    to_frame = homography @ np.linalg.inv(unit_to_image(resolution))
    return cv2.warpPerspective(label_image(resolution), to_frame, size, flags=cv2.INTER_NEAREST)


def part_areas(homography: np.ndarray) -> np.ndarray:
    """Area in frame pixels of each label's region, in or out of the frame."""
    areas = np.zeros(PAPER_LABEL + 1)
    for row in range(SIZE):
        for column in range(SIZE):
            quad = np.array(
                [[column, row], [column + 1, row], [column + 1, row + 1], [column, row + 1]]
            )
            areas[1 + row * SIZE + column] = cv2.contourArea(
                scene.project(homography, quad).astype(np.float32)
            )
    for corner in range(4):
        square = scene.project(homography, layout.marker_square(corner))
        areas[FIDUCIAL_LABEL + corner] = cv2.contourArea(square.astype(np.float32))
    return areas


def coverage(labels: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Fraction of each label's visible pixels under ``covered`` (a boolean mask)."""
    total = np.bincount(labels.ravel(), minlength=PAPER_LABEL + 1).astype(np.float64)
    hidden = np.bincount(labels[covered].ravel(), minlength=PAPER_LABEL + 1)
    return hidden / np.maximum(total, 1)


def box_around(points: np.ndarray, by: float) -> np.ndarray:
    """The box around ``points`` (card units), grown by ``by`` cells on every side."""
    (x0, y0), (x1, y1) = points.min(axis=0) - by, points.max(axis=0) + by
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


#: The grid with the paper just around it, in card units: all of it must be in view and
#: untouched for a card to be readable, so that no printed line is cut or covered either.
GRID_ZONE: Final = box_around(np.array([[0.0, 0.0], [SIZE, SIZE]]), 0.15)


def grid_zone(homography: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Where :data:`GRID_ZONE` of the card seen through ``homography`` lies: a boolean mask."""
    zone = np.zeros(size[::-1], np.uint8)
    cv2.fillConvexPoly(zone, scene.project(homography, GRID_ZONE).round().astype(np.int32), 1)
    return zone > 0


def keep_clear(homography: np.ndarray, labels: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """What must stay untouched for the card to be readable: grid zone and fiducials, a mask."""
    fiducials = (labels >= FIDUCIAL_LABEL) & (labels < PAPER_LABEL)
    return grid_zone(homography, size) | fiducials


def fiducial_in_frame(homography: np.ndarray, corner: int, size: tuple[int, int]) -> bool:
    """Whether the fiducial at ``corner`` and its quiet zone lie wholly in the frame."""
    quiet = box_around(layout.marker_square(corner), layout.GAP)
    return scene.inside(scene.project(homography, quiet), size, 3)


#: Kinds whose occluder lies over a corner fiducial (for ``hand_edge``, one still in view).
OVER_CORNER: Final = ("hand_corner", "object_corner", "hand_edge", "corner_covered")


def place(
    rng: np.random.Generator,
    kind: str,
    homography: np.ndarray,
    cell: float,
    labels: np.ndarray,
    keep_off: np.ndarray,
    size: tuple[int, int],
) -> tuple[np.ndarray, np.ndarray]:
    """An occluder for ``kind`` over (or, for hand_beside, only near) the card seen through
    ``homography`` with ``cell`` pixels a cell, whose label map is ``labels``.

    Over the grid, it covers a quarter of a cell or more; over a corner, 40 % of the fiducial
    or more, and for ``corner_covered`` a quarter of a cell too, else it keeps off the grid and
    the paper just around it. It never touches ``keep_off`` (a boolean mask of the frame: the
    other cards' :func:`keep_clear`), so they stay readable.
    """
    zone = grid_zone(homography, size)
    corner = _corner_to_cover(rng, kind, homography, size)
    for _ in range(300):
        if kind == "hand_beside":
            u = rng.choice([rng.uniform(-3.5, -1.45), rng.uniform(6.45, 8.5)])
            point = np.array([u, rng.uniform(-1.5, 6.5)])
            if rng.random() < 0.5:
                point = point[::-1]
        elif corner is not None:
            point = _near_corner(rng, kind, corner)
        else:
            point = rng.uniform(0.3, 4.7, size=2)
        at = scene.project(homography, point[None, :])[0]
        if kind in ("object", "object_corner"):
            colour, alpha = put_down(rng, size, at, cell)
        else:
            # Over a corner the hand reaches in from outside the card, towards its middle.
            inwards = None
            if corner is not None:
                middle = scene.project(homography, np.array([[2.5, 2.5]]))[0]
                way = middle - at
                inwards = math.atan2(way[1], way[0]) + rng.uniform(-0.7, 0.7)
            colour, alpha = hand(rng, size, at, cell, direction=inwards)
        grown = cv2.dilate((alpha > 0.02).astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        if np.any(keep_off[grown]):
            continue
        share = coverage(labels, alpha > 0.5)
        over_cell = share[1:FIDUCIAL_LABEL].max() >= 0.25
        if kind == "hand_beside":
            if coverage(labels, grown)[1:PAPER_LABEL].max() == 0:
                return colour, alpha
        elif corner is None:
            if over_cell:
                return colour, alpha
        elif share[FIDUCIAL_LABEL + corner] >= 0.4 and (
            over_cell if kind == "corner_covered" else not np.any(zone[grown])
        ):
            return colour, alpha
    raise RuntimeError(f"could not place a {kind!r} occluder")  # pragma: no cover


def _corner_to_cover(
    rng: np.random.Generator, kind: str, homography: np.ndarray, size: tuple[int, int]
) -> int | None:
    """Which corner fiducial the occluder of ``kind`` goes over: one wholly in view."""
    if kind not in OVER_CORNER:
        return None
    whole = [corner for corner in range(4) if fiducial_in_frame(homography, corner, size)]
    return int(rng.choice(whole))


def _near_corner(rng: np.random.Generator, kind: str, corner: int) -> np.ndarray:
    """Where (in card units) a hand's fingertips or an object go over ``corner``'s fiducial.

    Fingertips come to rest short of this point, so for a hand over the fiducial alone it lies
    about the fiducial's middle; for ``corner_covered`` it lies in the grid's corner cell.
    """
    middle = layout.marker_square(corner).mean(axis=0)
    outwards = (middle - SIZE / 2) / np.linalg.norm(middle - SIZE / 2)
    across = np.array([-outwards[1], outwards[0]])
    if kind == "corner_covered":
        grid_corner = np.clip(middle, 0, SIZE)
        return grid_corner - outwards * rng.uniform(0.6, 1.6) + across * rng.uniform(-0.5, 0.5)
    if kind == "object_corner":
        return middle + outwards * rng.uniform(0.0, 1.4) + across * rng.uniform(-0.7, 0.7)
    return middle + outwards * rng.uniform(-1.0, -0.1) + across * rng.uniform(-0.4, 0.4)
