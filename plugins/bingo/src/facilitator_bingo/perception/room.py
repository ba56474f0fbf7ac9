"""What the robot's cameras would see of a simulated Bingo room.

This is how the robot side is tested without a room: the simulator plays the players, and
:class:`BingoRoom` draws each moment of its world as the robot's cameras would see it. Beside
a player, the robot's camera sees that player's card with the markers the player has put on it
— photographed any way a readable card can be (perspective, far, near, blur, noise, uneven
light, JPEG, a hand beside it) while the card is in view, and held out of the frame or under a
hand or an object while it is not. Away from the players it sees the bare table. The IR camera
behind the robot sees the triangle of every player asking for help, at the seats of the room
layout the default request detector uses.
"""

from typing import Final

import numpy as np

from facilitator.errors import FacilitatorError
from facilitator.models import WorldState
from facilitator.perception import Frame
from facilitator_bingo.perception import scene
from facilitator_bingo.perception.irframes import make_ir_frame
from facilitator_bingo.perception.photos import (
    FRAME_SIZE,
    READABLE_KINDS,
    SyntheticPhoto,
    photograph,
)
from facilitator_bingo.perception.seats import SeatMap
from facilitator_bingo.world import BingoWorld

#: How a card in view may be photographed: every readable kind that shows one card.
IN_VIEW_KINDS: Final = tuple(kind for kind in READABLE_KINDS if kind != "several")
#: How a card held out of view shows: cut by the frame's edge, or under a hand or an object.
OUT_OF_VIEW_KINDS: Final = ("out_of_view", "hand", "object")


class BingoRoom:
    """Renders camera and IR frames of a simulated Bingo world (a ``RoomRenderer``).

    ``seats`` places the players' devices in the IR image; ``distractors`` is how many other
    things shine in each IR frame (none by default, so every request is seen).
    """

    def __init__(
        self, seats: SeatMap, *, distractors: int = 0, size: tuple[int, int] = FRAME_SIZE
    ) -> None:
        """A room whose IR camera sees ``seats``; camera frames are ``size`` (width, height)."""
        self.seats = seats
        self.distractors = distractors
        self.size = size

    def camera(self, world: WorldState, rng: np.random.Generator) -> Frame:
        """The robot's camera: the card of the player it is beside, or the bare table."""
        photo = self.photo(world, rng)
        if photo is not None:
            return photo.image
        # Nothing to read away from the players: a plain table top is all the reader needs.
        return np.clip(scene.table_top(rng, self.size), 0, 255).astype(np.uint8)

    def photo(self, world: WorldState, rng: np.random.Generator) -> SyntheticPhoto | None:
        """The photo of the card of the player the robot is beside, with its truth; else None.

        A card in view is photographed readable, one held out of view unreadable.
        """
        game = self._check(world)
        if game.robot.at_user is None:
            return None
        index = next(i for i, u in enumerate(game.users) if u.id == game.robot.at_user)
        user = game.users[index]
        kinds = IN_VIEW_KINDS if user.visible else OUT_OF_VIEW_KINDS
        kind = kinds[int(rng.integers(len(kinds)))]
        card = (user.seat, game.cards[index], game.marked[index])
        return photograph(rng, kind, [card], game.called, size=self.size)

    def ir(self, world: WorldState, rng: np.random.Generator) -> Frame:
        """The IR camera: the triangle of every player asking for help shines at their seat."""
        game = self._check(world)
        pressed = {u.seat for u in game.users if u.assistance_request}
        return make_ir_frame(rng, self.seats, pressed, distractors=self.distractors).image

    def _check(self, world: WorldState) -> BingoWorld:
        if not isinstance(world, BingoWorld):
            raise FacilitatorError(f"the Bingo room draws a BingoWorld, got {type(world).__name__}")
        if len(world.users) != len(self.seats.seats):
            raise FacilitatorError(
                f"the room was laid out for {len(self.seats.seats)} players, "
                f"the game has {len(world.users)}"
            )
        return world
