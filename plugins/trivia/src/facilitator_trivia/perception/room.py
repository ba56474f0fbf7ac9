"""What the robot's cameras would see of a simulated Trivia room.

This is how the robot side is tested without a room: the simulator plays the teams, and
:class:`TriviaRoom` draws each moment as the robot's cameras would see it. The robot's camera,
at the front of the room, sees every team that holds up a card in view, each in its seat's
column from left to right, photographed any way a readable card can be (perspective, far,
near, blur, dim or uneven light, JPEG, stray fiducials); a team that holds up no card, or
whose card is out of view, shows none. The IR camera sees the triangle of every team asking for
help, at the seats of Bingo's room layout, which the default request detector expects.

The renderer draws from a plain description, one :class:`TeamView` per team in seat order;
:func:`team_views` is the thin adapter from a world state to that description.
"""

from collections.abc import Callable, Sequence
from typing import Final

import numpy as np

from facilitator.errors import FacilitatorError
from facilitator.models import FrozenModel, WorldState
from facilitator.perception import Frame
from facilitator_bingo.perception.irframes import make_ir_frame
from facilitator_bingo.perception.seats import SeatMap
from facilitator_bingo.simulator import seat_location
from facilitator_trivia.perception import layout
from facilitator_trivia.perception.manifest import Letter
from facilitator_trivia.perception.photos import FRAME_SIZE, SyntheticFrame, make_frame

#: How a frame of raised cards may be photographed: kinds that leave every card readable.
IN_VIEW_KINDS: Final = ("plain", "perspective", "far", "near", "blur", "dim", "lighting", "jpeg",
                        "clutter")  # fmt: skip


class TeamView(FrozenModel):
    """One team as the robot's cameras see it.

    ``seat`` is the team's seat (0-based; team ``seat + 1``, user id ``t{seat + 1}``);
    ``letter`` the answer card it holds up, or None; ``asking`` whether its help button is
    pressed; ``visible`` False when its card is held out of the camera's view.
    """

    seat: int
    letter: Letter | None = None
    asking: bool = False
    visible: bool = True


def team_views(world: WorldState) -> tuple[TeamView, ...]:
    """The teams of ``world`` as :class:`TeamView` s, in seat order.

    The thin adapter between the Trivia world and this renderer. It reads

    - ``world.users``: one user per team, with the core's ``seat`` (0-based),
      ``assistance_request`` and ``visible``;
    - ``world.cards[i]``, the letter ``users[i]`` holds up (None: no card), and
      ``world.readable[i]``, whether the robot can read it (``TriviaWorld``'s fields); a card
      that cannot be read, or a user who is not ``visible``, is drawn out of the camera's view;
    - failing ``cards``, ``world.shown`` (a mapping from user id to letter or None).

    If the Trivia world keeps the shown letter elsewhere, change only this function (or pass
    your own ``describe`` to :class:`TriviaRoom`).
    """
    cards = getattr(world, "cards", None)
    readable = getattr(world, "readable", None)
    shown = getattr(world, "shown", None)
    views = []
    for index, user in enumerate(world.users):
        if cards is not None:
            letter = cards[index]
        else:
            letter = shown.get(user.id) if shown is not None else None
        in_view = user.visible and (readable is None or bool(readable[index]))
        views.append(
            TeamView(seat=user.seat, letter=letter, asking=user.assistance_request, visible=in_view)
        )
    return tuple(sorted(views, key=lambda v: v.seat))


class TriviaRoom:
    """Renders camera and IR frames of a simulated Trivia room (a core ``RoomRenderer``).

    ``seats`` places the teams' help devices in the IR image (Bingo's room layout for
    ``teams`` seats by default); ``distractors`` is how many other things shine in each IR
    frame; ``describe`` turns a world into team views (:func:`team_views` by default).
    """

    def __init__(
        self,
        teams: int,
        *,
        seats: SeatMap | None = None,
        distractors: int = 0,
        size: tuple[int, int] = FRAME_SIZE,
        describe: Callable[[WorldState], Sequence[TeamView]] = team_views,
    ) -> None:
        """A room of ``teams`` teams; camera frames are ``size`` (width, height)."""
        if not layout.MIN_TEAMS <= teams <= layout.MAX_TEAMS:
            raise FacilitatorError(
                f"Trivia is played by {layout.MIN_TEAMS} to {layout.MAX_TEAMS} teams, got {teams}"
            )
        self.teams = teams
        self.seats = seats or SeatMap.from_room([seat_location(s, teams) for s in range(teams)])
        self.distractors = distractors
        self.size = size
        self.describe = describe

    def camera(self, world: WorldState, rng: np.random.Generator) -> Frame:
        """The robot's camera: every team's card held up in view."""
        return self.photo(self.describe(world), rng).image

    def ir(self, world: WorldState, rng: np.random.Generator) -> Frame:
        """The IR camera: the triangle of every team asking for help shines at its seat."""
        return self.ir_frame(self.describe(world), rng)

    def photo(self, views: Sequence[TeamView], rng: np.random.Generator) -> SyntheticFrame:
        """The camera frame of ``views`` with its truth; every card shown is readable."""
        answers = self._answers(views)
        for _ in range(50):
            kind = IN_VIEW_KINDS[int(rng.integers(len(IN_VIEW_KINDS)))]
            frame = make_frame(rng, kind, teams=self.teams, answers=answers, size=self.size)
            if all(card.readable for card in frame.cards):
                return frame
        raise RuntimeError("could not draw a frame with every card readable")  # pragma: no cover

    def ir_frame(self, views: Sequence[TeamView], rng: np.random.Generator) -> Frame:
        """The IR frame of ``views``: a shining triangle at the seat of each team asking."""
        self._answers(views)
        pressed = {view.seat for view in views if view.asking}
        return make_ir_frame(rng, self.seats, pressed, distractors=self.distractors).image

    def _answers(self, views: Sequence[TeamView]) -> list[str | None]:
        seats = sorted(view.seat for view in views)
        if seats != list(range(self.teams)):
            raise FacilitatorError(
                f"the room was laid out for {self.teams} teams in seats 0–{self.teams - 1}, "
                f"got seats {seats}"
            )
        by_seat = {view.seat: view for view in views}
        return [by_seat[s].letter if by_seat[s].visible else None for s in range(self.teams)]
