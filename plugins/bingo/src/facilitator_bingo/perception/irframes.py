"""Synthetic IR frames of the players' table, with the truth about who asks for help.

An IR camera sees a dim room: people and the table as soft grey shapes, the speckle of its own
projector, and whatever shines — lamps, a window, glasses, a watch. A pressed button uncovers
a retroreflective triangle that shines near white: seen at an angle (squashed), turned a little,
of a size that shrinks with distance, slightly blurred, beside the seat's device.
"""

import math
from collections.abc import Collection
from dataclasses import dataclass

import cv2
import numpy as np

from facilitator_bingo.perception.seats import SeatMap


@dataclass(frozen=True)
class SyntheticIRFrame:
    """An IR frame (grey uint8) and the seats whose triangles show in it."""

    image: np.ndarray
    pressed: frozenset[int]


def _triangle(rng: np.random.Generator, centre: tuple[float, float], side: float) -> np.ndarray:
    turn = math.radians(rng.uniform(-25, 25))
    squash = rng.uniform(0.6, 1.0)  # the device's face is tilted away from the camera
    points = []
    for k in range(3):
        angle = turn - math.pi / 2 + k * 2 * math.pi / 3
        radius = side / math.sqrt(3) * (1 + rng.normal(0, 0.04))
        points.append(
            (centre[0] + radius * math.cos(angle), centre[1] + squash * radius * math.sin(angle))
        )
    return np.array(points)


def _distractor(rng: np.random.Generator, image: np.ndarray, keep_out: np.ndarray) -> None:
    """Something else that shines: glints, a lamp, a window, a metal rim, a bright blob.

    It stays clear of ``keep_out`` (non-zero around the devices): what shines over a device
    hides it from any detector, and the truth would be a guess.
    """
    height, width = image.shape
    for _ in range(20):
        mask = np.zeros((height, width), np.uint8)
        x, y = float(rng.uniform(0, width)), float(rng.uniform(0, height))
        centre = (round(x), round(y))
        kind = rng.choice(["glint", "lamp", "window", "strip", "blob"])
        if kind == "glint":  # glasses, a watch face
            cv2.circle(mask, centre, int(rng.integers(2, 6)), 255, -1, cv2.LINE_AA)
        elif kind == "lamp":
            cv2.circle(mask, centre, int(rng.integers(8, 20)), 255, -1, cv2.LINE_AA)
        elif kind == "window":
            w, h = int(rng.integers(30, 90)), int(rng.integers(20, 60))
            cv2.rectangle(mask, centre, (centre[0] + w, centre[1] + h), 255, -1)
        elif kind == "strip":  # a metal rim
            angle = rng.uniform(0, math.pi)
            length = rng.uniform(20, 70)
            end = (round(x + length * math.cos(angle)), round(y + length * math.sin(angle)))
            cv2.line(mask, centre, end, 255, int(rng.integers(2, 5)), cv2.LINE_AA)
        else:
            axes = (int(rng.integers(6, 16)), int(rng.integers(4, 12)))
            cv2.ellipse(mask, centre, axes, rng.uniform(0, 180), 0, 360, 255, -1, cv2.LINE_AA)
        if not np.any((mask > 0) & (keep_out > 0)):
            alpha = mask.astype(np.float32) / 255
            image *= 1 - alpha
            image += alpha * float(rng.uniform(200, 255))
            keep_out |= cv2.dilate(mask, np.ones((9, 9), np.uint8))  # shapes stay apart too
            return


def make_ir_frame(
    rng: np.random.Generator,
    seats: SeatMap,
    pressed: Collection[int],
    *,
    distractors: int | None = None,
) -> SyntheticIRFrame:
    """An IR frame of the table in which the devices of the ``pressed`` seats shine."""
    width, height = seats.width, seats.height
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    image = rng.uniform(15, 45) + rng.uniform(-15, 15) * (xx / width - 0.5)
    image = image + rng.uniform(0, 20) * (yy / height)
    table_top = max(s.y for s in seats.seats) + 10
    image[yy > table_top - 40] += rng.uniform(15, 35)
    for seat in seats.seats:  # the players, dim and soft, behind their devices
        # Blurred within the body's box and four sigmas round it (beyond, the blur adds less
        # than a thousandth of a grey level), not over the whole frame: a frame a player.
        cx, cy = round(seat.x), round(seat.y - 70)
        left, top = max(0, cx - 40 - 32), max(0, cy - 80 - 32)
        right, bottom = min(width, cx + 40 + 33), min(height, cy + 80 + 33)
        body = np.zeros((max(0, bottom - top), max(0, right - left)), np.float32)
        cv2.ellipse(body, (cx - left, cy - top), (40, 80), 0, 0, 360, 1.0, -1)
        strength = rng.uniform(20, 50)
        if body.size:
            image[top:bottom, left:right] += strength * cv2.GaussianBlur(body, (0, 0), 8)
    image = image.astype(np.float32)
    truth = set()
    spots = []
    for seat in seats.seats:
        jitter = rng.normal(0, 0.15 * seats.radius, size=2)
        centre = (seat.x + float(jitter[0]), seat.y + float(jitter[1]))
        spots.append(centre)
        device = np.array(
            [[centre[0] - 14, centre[1] - 10], [centre[0] + 14, centre[1] - 10],
             [centre[0] + 14, centre[1] + 10], [centre[0] - 14, centre[1] + 10]]
        )  # fmt: skip
        cv2.fillConvexPoly(image, device.round().astype(np.int32), float(rng.uniform(50, 90)))
        if seat.seat in pressed:
            side = rng.uniform(16, 26)  # a 12 cm triangle about 3.5 m away
            corners = _triangle(rng, centre, side)
            cv2.fillConvexPoly(
                image, corners.round().astype(np.int32), float(rng.uniform(215, 255))
            )
            truth.add(seat.seat)
    keep_out = np.zeros((height, width), np.uint8)
    for x, y in spots:
        cv2.circle(keep_out, (round(x), round(y)), 30, 255, -1)
    count = int(rng.integers(0, 6)) if distractors is None else distractors
    for _ in range(count):
        _distractor(rng, image, keep_out)
    image = cv2.GaussianBlur(image, (0, 0), rng.uniform(0.4, 1.0))
    speckle = (rng.random((height, width)) < 0.01) * rng.uniform(40, 120)
    image = image + speckle + rng.normal(0, rng.uniform(2, 6), size=image.shape)
    frame = np.clip(image, 0, 255).astype(np.uint8)
    return SyntheticIRFrame(image=frame, pressed=frozenset(truth))
