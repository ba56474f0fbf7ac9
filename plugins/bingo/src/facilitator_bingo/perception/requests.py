"""Assistance requests from IR frames: bright reflective triangles, each tied to a seat.

Pressing the button of a player's device uncovers an IR-reflective triangle that shines in
the IR camera's image. The detector keeps bright blobs that are triangles — three corners,
filling the smallest triangle around them, no corner too sharp — and drops everything else
that shines: lamps, windows, glasses, the speckle of a depth camera's projector.
"""

import math
from dataclasses import dataclass
from typing import Final

import cv2
import numpy as np

from facilitator.perception import AssistanceRequest, RequestReading, check_frame
from facilitator_bingo.perception.seats import SeatMap, order_like_room

#: Triangles smaller than this many pixels of area (in a 640×480 frame) are speckle.
MIN_AREA: Final = 30.0
#: Share of the frame a triangle may cover at most (nearer than any seat is not a device).
MAX_SHARE: Final = 0.02
#: Share of the smallest enclosing triangle a blob must fill (a disc fills 0.6, a square 0.5).
MIN_FILL: Final = 0.7
#: Smallest corner angle, in degrees.
MIN_ANGLE: Final = 28.0


@dataclass(frozen=True)
class Triangle:
    """A bright triangle in an IR frame: centre, area and corners, in pixels."""

    x: float
    y: float
    area: float
    corners: np.ndarray


def _grey(frame: np.ndarray) -> np.ndarray:
    check_frame(frame, what="IR frame", grey=True)
    return frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)


def _angles(corners: np.ndarray) -> list[float]:
    out = []
    for i in range(3):
        a, b, c = corners[i], corners[(i + 1) % 3], corners[(i + 2) % 3]
        u, v = b - a, c - a
        cosine = float(u @ v) / max(float(np.linalg.norm(u) * np.linalg.norm(v)), 1e-9)
        out.append(math.degrees(math.acos(max(-1.0, min(1.0, cosine)))))
    return out


def find_triangles(frame: np.ndarray, *, min_area: float = MIN_AREA) -> list[Triangle]:
    """The reflective triangles in an IR frame (grey or BGR uint8), left to right."""
    grey = _grey(frame)
    # Reflectors shine near the top of the range whatever the exposure; nothing dimmer counts.
    level = float(np.clip(0.7 * float(grey.max()), 140, 220))
    _, bright = cv2.threshold(cv2.GaussianBlur(grey, (3, 3), 0), level, 255, cv2.THRESH_BINARY)
    contours, _ = cv2.findContours(bright, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    largest = MAX_SHARE * grey.shape[0] * grey.shape[1]
    found = []
    for contour in contours:
        area = cv2.contourArea(contour)
        if not min_area <= area <= largest:
            continue
        corners = cv2.approxPolyDP(contour, 0.08 * cv2.arcLength(contour, True), True)
        if len(corners) != 3:
            continue
        outer, enclosing = cv2.minEnclosingTriangle(contour.astype(np.float32))
        if outer <= 0 or area / outer < MIN_FILL:
            continue
        points = enclosing.reshape(3, 2).astype(np.float64)
        if min(_angles(points)) < MIN_ANGLE:
            continue
        moments = cv2.moments(contour)
        centre = (moments["m10"] / moments["m00"], moments["m01"] / moments["m00"])
        found.append(Triangle(x=centre[0], y=centre[1], area=area, corners=points))
    return sorted(found, key=lambda t: t.x)


class TriangleDetector:
    """Finds assistance requests in IR frames and says whose seat each is."""

    def __init__(self, seats: SeatMap) -> None:
        """A detector for the seats of ``seats``."""
        self.seats = seats

    def detect(self, frame: np.ndarray) -> RequestReading:
        """Requests in ``frame``: one per seat showing a triangle, in seat order."""
        grey = _grey(frame)
        sx = grey.shape[1] / self.seats.width
        sy = grey.shape[0] / self.seats.height
        requests: dict[int, AssistanceRequest] = {}
        # A frame smaller than the map's (a binned camera mode) shows everything smaller.
        for triangle in find_triangles(grey, min_area=MIN_AREA * min(1.0, sx * sy)):
            seat = self.seats.seat_at(triangle.x / sx, triangle.y / sy)
            if seat is not None and seat not in requests:
                requests[seat] = AssistanceRequest(
                    seat=seat, x=round(triangle.x, 1), y=round(triangle.y, 1)
                )
        return RequestReading(requests=tuple(requests[s] for s in sorted(requests)))


def calibrate(frame: np.ndarray, layout: SeatMap) -> SeatMap:
    """A seat map from a frame in which every device shows its triangle.

    Seats are numbered as in ``layout`` (the room layout), matched by image column.
    """
    grey = _grey(frame)
    found = [(t.x, t.y) for t in find_triangles(grey)]
    points = order_like_room(found, layout)
    return SeatMap.from_points(points, grey.shape[1], grey.shape[0])
