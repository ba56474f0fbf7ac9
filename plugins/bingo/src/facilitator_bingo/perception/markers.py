"""Markers as players put them down, drawn onto a card image.

Red to pink, off-centre, of varied size, shade and opacity — opaque chips lit from one side,
translucent daubers through which the number shows — and never perfectly round; each stays
inside its cell, as players place them.
"""

import math
from collections.abc import Sequence
from typing import Final

import cv2
import numpy as np

from facilitator_bingo.perception import layout
from facilitator_bingo.rules import Card

MARKER_COLOURS: Final = (  # BGR: the reds, scarlets, crimsons and pinks of chips and daubers
    (35, 35, 205), (40, 20, 225), (60, 25, 175), (40, 30, 140), (30, 80, 235), (100, 55, 225),
    (130, 40, 200),
)  # fmt: skip


def unit_to_image(resolution: int) -> np.ndarray:
    """Affine map from card units to the pixels of a card drawn at ``resolution`` per cell."""
    shift = -layout.ORIGIN * resolution
    return np.array([[resolution, 0, shift], [0, resolution, shift], [0, 0, 1]], dtype=np.float64)


def draw_markers(
    rng: np.random.Generator, image: np.ndarray, card: Card, marked: Sequence[int], resolution: int
) -> None:
    """Markers as a player puts them down: off-centre, of varied size and shade, not round."""
    transform = unit_to_image(resolution)
    for number in marked:
        row, column = card.position(number) or (0, 0)
        radius = rng.uniform(0.27, 0.38)
        angles = np.linspace(0, 2 * math.pi, 48, endpoint=False)
        bulge = (rng.uniform(0, 0.07), rng.uniform(0, 0.04))
        wobble = (
            1
            + bulge[0] * np.cos(2 * angles + rng.uniform(0, 6.3))
            + bulge[1] * np.cos(3 * angles + rng.uniform(0, 6.3))
            + rng.normal(0, 0.01, size=angles.size)
        )
        # Players put markers inside the cell: the widest point stays 0.08 cell from its edge.
        reach = max(0.0, 0.42 - radius * (1 + bulge[0] + bulge[1] + 0.03))
        offset = rng.uniform(-reach, reach, size=2)
        offset *= min(1.0, reach / max(1e-9, float(np.hypot(*offset))))
        centre = np.array([column + 0.5, row + 0.5]) + offset
        outline = centre + radius * wobble[:, None] * np.column_stack(
            [np.cos(angles), np.sin(angles)]
        )
        pts = (outline @ transform[:2, :2].T + transform[:2, 2]).round().astype(np.int32)
        colour = np.clip(
            np.array(MARKER_COLOURS[rng.integers(len(MARKER_COLOURS))]) + rng.normal(0, 10, 3),
            0,
            255,
        )
        x0, y0 = np.maximum(pts.min(axis=0) - 2, 0)
        x1, y1 = np.minimum(pts.max(axis=0) + 3, image.shape[1::-1])
        patch = image[y0:y1, x0:x1]
        mask = np.zeros(patch.shape[:2], np.uint8)
        cv2.fillPoly(mask, [pts - [x0, y0]], 255, cv2.LINE_AA)
        alpha = mask.astype(np.float32)[:, :, None] / 255
        region: np.ndarray = patch.astype(np.float32)
        if rng.random() < 0.35:  # a translucent dauber: the number shows through
            density = rng.uniform(0.6, 0.85)
            tinted = region * (colour / 255)
            region = region * (1 - alpha * density) + tinted * alpha * density
        else:  # an opaque chip, lit from one side
            cx, cy = centre @ transform[:2, :2].T + transform[:2, 2] - [x0, y0]
            yy, xx = np.mgrid[0 : patch.shape[0], 0 : patch.shape[1]].astype(np.float32)
            light = rng.uniform(0, 2 * math.pi)
            r_px = radius * resolution
            shade = 1 + 0.12 * ((xx - cx) * math.cos(light) + (yy - cy) * math.sin(light)) / r_px
            chip = np.clip(colour[None, None, :] * shade[:, :, None], 0, 255)
            region = region * (1 - alpha) + chip * alpha
        patch[:] = np.clip(region, 0, 255).astype(np.uint8)
