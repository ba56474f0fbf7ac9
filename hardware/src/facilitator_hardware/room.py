"""The room file: where the robot stands for each seat, and where the front of the room is.

A command that goes to a player becomes a :class:`~facilitator.memory.NavigationGoal` (a seat
or the front); the room file turns it into a :class:`~facilitator_hardware.navigation.Pose`
on the robot's map. It is versioned JSON, written by ``facilitator room`` from an activity's
simulated layout or from staff's measurements::

    {"format": "facilitator.room", "version": 1, "frame": "map",
     "front": {"x": 0.0, "y": 0.0, "yaw": 0.0},
     "seats": [{"seat": 0, "pose": {"x": 2.4, "y": -1.5, "yaw": 0.0}, "label": ""}, ...],
     "note": "bingo layout for 4 players"}

A seat missing from the file is an error, never a guess: the robot drives only where the room
file says it may.
"""

from collections.abc import Sequence
from pathlib import Path
from typing import Final, Literal, Self

from pydantic import Field, TypeAdapter, ValidationError, model_validator

from facilitator.errors import FacilitatorError
from facilitator.jsonio import describe_validation_error
from facilitator.memory import NavigationGoal
from facilitator.models import FrozenModel, Point
from facilitator_hardware.files import load_file, save_file
from facilitator_hardware.navigation import Pose

FORMAT: Final = "facilitator.room"
VERSION: Final = 1
#: How far in front of a player the robot stands, in metres, as in the simulated room.
BESIDE: Final = 0.6
CALIBRATE: Final = "facilitator room ACTIVITY --players N -o FILE"


class SeatPose(FrozenModel):
    """Where the robot stands to attend to one seat, with an optional name for staff."""

    seat: int = Field(ge=0)
    pose: Pose
    label: str = Field(default="", max_length=200)


class RoomFile(FrozenModel):
    """A room's seat poses and front on the map frame ``frame``; seats are distinct."""

    format: Literal["facilitator.room"] = FORMAT
    version: Literal[1] = VERSION
    frame: str = Field(default="map", min_length=1, max_length=200, pattern=r"^[A-Za-z0-9_/]+$")
    front: Pose
    seats: tuple[SeatPose, ...] = Field(min_length=1, max_length=1000)
    note: str = Field(default="", max_length=2000)

    @model_validator(mode="after")
    def _distinct_seats(self) -> Self:
        seen: set[int] = set()
        for entry in self.seats:
            if entry.seat in seen:
                raise ValueError(f"seat {entry.seat} appears more than once")
            seen.add(entry.seat)
        return self

    @property
    def seat_numbers(self) -> tuple[int, ...]:
        """The seats in the file, in ascending order."""
        return tuple(sorted(entry.seat for entry in self.seats))

    def seat_pose(self, seat: int, *, source: str = "the room file") -> Pose:
        """Where the robot stands for ``seat``; one clear error if the file lacks it."""
        for entry in self.seats:
            if entry.seat == seat:
                return entry.pose
        raise FacilitatorError(
            f"seat {seat} is not in {source} (it has seats "
            f"{', '.join(map(str, self.seat_numbers))}); calibrate it with '{CALIBRATE}'"
        )

    def goal_pose(self, goal: NavigationGoal, *, source: str = "the room file") -> Pose:
        """The pose of ``goal``: the front, or its seat's pose (an error if the file lacks it).

        ``source`` names the file in the error (``room.json``).
        """
        if goal.kind == "front":
            return self.front
        if goal.seat is None:
            raise FacilitatorError(f"goal {goal.model_dump_json()} names no seat")
        return self.seat_pose(goal.seat, source=source)

    def where(self, pose: Pose) -> str:
        """``pose`` in words for staff: its seat (and label), the front, or its coordinates."""
        if pose == self.front:
            return "the front of the room"
        for entry in self.seats:
            if entry.pose == pose:
                return f"seat {entry.seat}" + (f" ({entry.label})" if entry.label else "")
        return str(pose)


ROOM_ADAPTER: Final = TypeAdapter(RoomFile)


def room_from_layout(
    locations: Sequence[Point],
    *,
    beside: float = BESIDE,
    seats: Sequence[int] | None = None,
    note: str = "",
) -> RoomFile:
    """A room whose robot stands ``beside`` metres in front of each player, facing them.

    ``locations[i]`` is where the player of seat ``seats[i]`` (default ``i``) sits. Players
    face the front of the room, at the origin, along −x (as in the simulated rooms), so the
    robot stands at ``x - beside`` with heading 0. The front is (0, 0), facing the players.
    """
    if seats is None:
        seats = range(len(locations))
    if len(seats) != len(locations):
        raise FacilitatorError(f"{len(locations)} locations but {len(seats)} seat numbers")
    entries = tuple(
        SeatPose(seat=seat, pose=Pose(x=point.x - beside, y=point.y, yaw=0.0))
        for seat, point in zip(seats, locations, strict=True)
    )
    try:
        return RoomFile(front=Pose(x=0.0, y=0.0, yaw=0.0), seats=entries, note=note)
    except ValidationError as exc:
        raise FacilitatorError(f"room layout: {describe_validation_error(exc)}") from None


def load_room(path: Path) -> RoomFile:
    """Read a room file; every problem is one ``DataFileError`` line naming file and field."""
    room: RoomFile = load_file(path, ROOM_ADAPTER, "room")
    return room


def save_room(path: Path, room: RoomFile, *, force: bool = False) -> None:
    """Write ``room`` to ``path`` atomically; an existing file is replaced only with ``force``."""
    save_file(path, room, "room", force=force)
