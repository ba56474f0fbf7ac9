"""Things that come between the camera and a card: a hand in a sleeve, a cup, a pen, a phone.

Each is drawn in frame pixels as a colour image and a coverage (alpha) map, so the photo maker
can composite it and measure exactly which cells and fiducials it hides.
"""

import math
from typing import Final

import cv2
import numpy as np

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
    rng: np.random.Generator, size: tuple[int, int], tip: np.ndarray, cell: float
) -> tuple[np.ndarray, np.ndarray]:
    """A hand reaching from outside towards ``tip``, in a sleeve: colour image and alpha."""
    width, height = size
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
