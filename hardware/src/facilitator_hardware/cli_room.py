"""``facilitator room ACTIVITY --players N -o room.json``: write the room file the robot drives by.

Without ``--measure`` the seats are the activity's simulated layout. With it, staff give each
seat's position as measured in the real room (``x y`` in metres on the robot's map), or press
Enter to keep the layout's; the robot then stands in front of each measured seat.
"""

import argparse
from typing import TYPE_CHECKING

from facilitator.cli.common import add_activity, file_path, whole_number
from facilitator.errors import FacilitatorError

if TYPE_CHECKING:  # the models load only when the command runs, keeping --help fast
    from collections.abc import Callable

    from facilitator.models import Point


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "room",
        help="write the room file: where the robot stands for each seat",
        description="Write the room file the robot navigates by: the front of the room and, "
        "for each seat, the pose in front of its player, facing them. The seats come from the "
        "activity's simulated layout, or with --measure from staff's measurements.",
    )
    add_activity(parser)
    parser.add_argument(
        "--players", type=whole_number, default=None, help="players (default: the activity's)"
    )
    parser.add_argument(
        "-o", "--output", type=file_path, required=True, metavar="FILE", help="room file to write"
    )
    parser.add_argument("--force", action="store_true", help="replace an existing room file")
    parser.add_argument(
        "--measure",
        action="store_true",
        help="ask for each seat's measured position (x y in metres) on the terminal",
    )
    parser.add_argument(
        "--beside",
        type=float,
        default=0.6,
        metavar="METRES",
        help="how far in front of a player the robot stands (default 0.6)",
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Build the room from the layout (and staff's answers) and write it."""
    from facilitator.cli.common import activity, players
    from facilitator.jsonio import check_output
    from facilitator_hardware.room import room_from_layout, save_room

    # A link or a device is refused before staff measure; replacing is save_room's to say.
    check_output(args.output, overwrite=True)
    if not (0 < args.beside <= 5):
        raise FacilitatorError(
            f"--beside must be more than 0 and at most 5 metres, got {args.beside}"
        )
    chosen = activity(args.activity)
    count = players(args.players, chosen)
    users = sorted(chosen.simulator().reset(seed=0, players=count).users, key=lambda u: u.seat)
    seats = [user.seat for user in users]
    locations = [user.location for user in users]
    note = f"{chosen.name} layout for {count} players"
    if args.measure:
        locations, changed = measure(seats, locations, ask=input)
        if changed:
            note += f"; seats {', '.join(map(str, changed))} measured by staff"
    room = room_from_layout(locations, beside=args.beside, seats=seats, note=note)
    save_room(args.output, room, force=args.force)
    print(f"{args.output}: {len(room.seats)} seats, the front at {room.front}")
    return 0


def measure(
    seats: "list[int]", locations: "list[Point]", *, ask: "Callable[[str], str]"
) -> "tuple[list[Point], list[int]]":
    """Each seat's location as staff give it (``x y``) or the layout's; and the seats changed."""
    from facilitator.models import Point

    print(
        "For each seat, type where its player sits as 'x y' in metres, or press Enter to keep it."
    )
    measured: list[Point] = []
    changed: list[int] = []
    for seat, point in zip(seats, locations, strict=True):
        prompt = f"seat {seat} [{point.x:g} {point.y:g}]: "
        try:
            answer = ask(prompt)
        except EOFError:
            raise FacilitatorError(f"no answer for seat {seat}: the input ended") from None
        new = parse_position(answer, seat)
        if new is None:
            measured.append(point)
        else:
            measured.append(new)
            changed.append(seat)
    return measured, changed


def parse_position(answer: str, seat: int) -> "Point | None":
    """``"x y"`` in metres as a point, None for an empty answer, one clear error otherwise."""
    import math

    from facilitator.models import Point

    parts = answer.replace(",", " ").split()
    if not parts:
        return None
    try:
        x, y = (float(part) for part in parts)
    except ValueError:  # not numbers, or not two of them
        x = y = math.nan
    if not (math.isfinite(x) and math.isfinite(y)) or max(abs(x), abs(y)) > 1000:
        raise FacilitatorError(
            f"seat {seat}: {answer.strip()!r} is not a position; type two numbers in metres "
            "such as '3 -1.5', or press Enter to keep the layout's"
        )
    return Point(x=x, y=y)
