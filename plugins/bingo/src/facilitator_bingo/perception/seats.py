"""Where each seat's assistance device appears in the IR camera's image.

A seat map comes from the room layout (the simulator's seats, seen by an IR camera standing
behind the robot) or from one calibration frame in which every player shows their triangle.
Either way seats keep the room layout's numbering, so seat ``s`` is the player in seat ``s`` of
the activity's observation. Saved as JSON, a calibration serves a whole session.
"""

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Final, Literal, Self

import numpy as np
from pydantic import Field, model_validator

from facilitator.errors import DataFileError, FacilitatorError
from facilitator.jsonio import atomic_write_text, read_json_model
from facilitator.models import FrozenModel, Point

SEATS_FORMAT: Final = "facilitator-bingo.seats"
#: Height of the table top the devices stand on, in metres.
TABLE_HEIGHT = 0.75
#: How far in front of a player their device stands, towards the robot, in metres.
DEVICE_REACH = 0.45


class IRCamera(FrozenModel):
    """A pinhole IR camera in the room: position (metres), heading and tilt (degrees).

    The room's axes are the simulator's: x from the robot's home towards the players, y to the
    robot's left, z up. The default stands 0.8 m behind the robot at 1.6 m, looking at the
    players' table, with a 640×480 image about 58° across, as the robot's IR camera.
    """

    x: float = -0.8
    y: float = 0.0
    z: float = 1.6
    heading: float = 0.0
    tilt: float = 14.0
    focal: float = Field(default=580.0, gt=0)
    width: int = Field(default=640, gt=0)
    height: int = Field(default=480, gt=0)

    @classmethod
    def seeing(cls, locations: Sequence[Point]) -> "IRCamera":
        """The default camera, its lens widened if need be so every seat's device is in view."""
        camera = cls()
        for _ in range(20):
            spots = [camera.project(p.x - DEVICE_REACH, p.y, TABLE_HEIGHT) for p in locations]
            if all(s is not None and 0.08 * camera.width <= s[0] <= 0.92 * camera.width
                   for s in spots):  # fmt: skip
                return camera
            camera = camera.model_copy(update={"focal": camera.focal * 0.85})
        return camera

    def project(self, x: float, y: float, z: float) -> tuple[float, float] | None:
        """Pixel (column, row) of a room point, or None if it is behind the camera."""
        heading, tilt = math.radians(self.heading), math.radians(self.tilt)
        forward = np.array(
            [
                math.cos(tilt) * math.cos(heading),
                math.cos(tilt) * math.sin(heading),
                -math.sin(tilt),
            ]
        )
        right = np.array([math.sin(heading), -math.cos(heading), 0.0])
        up = np.cross(right, forward)
        offset = np.array([x - self.x, y - self.y, z - self.z])
        depth = float(offset @ forward)
        if depth <= 0.05:
            return None
        column = self.width / 2 + self.focal * float(offset @ right) / depth
        row = self.height / 2 - self.focal * float(offset @ up) / depth
        return column, row


class Seat(FrozenModel):
    """A seat's device in the IR image: its seat number and pixel position."""

    seat: int = Field(ge=0)
    x: float
    y: float


class SeatMap(FrozenModel):
    """The seats' devices in an IR image of ``width`` × ``height`` pixels.

    A signal belongs to the nearest seat within ``radius`` pixels, and to no seat beyond.
    """

    format: Literal["facilitator-bingo.seats"] = SEATS_FORMAT
    version: Literal[1] = 1
    width: int = Field(gt=0)
    height: int = Field(gt=0)
    radius: float = Field(gt=0)
    seats: tuple[Seat, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _distinct(self) -> Self:
        numbers = [s.seat for s in self.seats]
        if len(set(numbers)) != len(numbers):
            raise ValueError("each seat may appear once")
        return self

    def seat_at(self, x: float, y: float) -> int | None:
        """The seat whose device is nearest (x, y), if within :attr:`radius`."""
        best = min(self.seats, key=lambda s: math.hypot(s.x - x, s.y - y))
        return best.seat if math.hypot(best.x - x, best.y - y) <= self.radius else None

    @classmethod
    def from_points(cls, points: Sequence[tuple[float, float]], width: int, height: int) -> Self:
        """Seats 0, 1, … at ``points``; each claims up to half-way to its nearest neighbour."""
        if not points:
            raise FacilitatorError("a seat map needs at least one seat")
        gaps = [
            min(
                (math.dist(p, q) for j, q in enumerate(points) if j != i),
                default=float(max(width, height)),
            )
            for i, p in enumerate(points)
        ]
        # Half-way to the nearest neighbour, but never far from the device itself.
        radius = max(4.0, min(0.5 * min(gaps), 0.1 * max(width, height)))
        seats = tuple(Seat(seat=i, x=round(x, 1), y=round(y, 1)) for i, (x, y) in enumerate(points))
        return cls(width=width, height=height, radius=round(radius, 1), seats=seats)

    @classmethod
    def from_room(cls, locations: Sequence[Point], camera: IRCamera | None = None) -> Self:
        """Seats at the players' ``locations`` (seat order), as ``camera`` sees their devices.

        Without a ``camera``, the default one with a lens wide enough to see every seat.
        """
        camera = camera or IRCamera.seeing(locations)
        points = []
        for seat, where in enumerate(locations):
            # The device stands on the table between the player and the robot.
            towards = math.atan2(camera.y - where.y, camera.x - where.x)
            spot = camera.project(
                where.x + DEVICE_REACH * math.cos(towards),
                where.y + DEVICE_REACH * math.sin(towards),
                TABLE_HEIGHT,
            )
            if spot is None or not (0 <= spot[0] < camera.width and 0 <= spot[1] < camera.height):
                raise FacilitatorError(
                    f"seat {seat} is outside the IR camera's view; move the camera back or "
                    "give it a wider lens"
                )
            points.append(spot)
        return cls.from_points(points, camera.width, camera.height)

    def save(self, path: Path) -> None:
        """Write the map as JSON, atomically."""
        atomic_write_text(Path(path), self.model_dump_json(indent=1) + "\n")

    @classmethod
    def load(cls, path: Path) -> Self:
        """Read a map saved by :meth:`save`; a bad file is one :class:`DataFileError` line."""
        return read_json_model(Path(path), cls, "seat map")


def order_like_room(
    found: Sequence[tuple[float, float]], layout: "SeatMap"
) -> list[tuple[float, float]]:
    """Calibration points renumbered as the room layout numbers seats (by image column)."""
    if len(found) != len(layout.seats):
        raise DataFileError(
            f"the calibration frame shows {len(found)} triangles for {len(layout.seats)} seats; "
            "every player must show their triangle, and nothing else may shine"
        )
    by_column = sorted(found, key=lambda p: p[0])
    layout_by_column = sorted(layout.seats, key=lambda s: s.x)
    ordered: list[tuple[float, float]] = [(0.0, 0.0)] * len(found)
    for point, seat in zip(by_column, layout_by_column, strict=True):
        ordered[seat.seat] = point
    return ordered
