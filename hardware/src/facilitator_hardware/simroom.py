"""The hardware-in-the-loop room: the simulator plays the room, the robot senses frames.

The activity simulator plays the players and their materials; the activity's
:class:`~facilitator.perception.RoomRenderer` draws what the robot's cameras would see of it
(for Bingo the card of the player beside the robot, through the photo maker's tilt, light and
occlusions, and IR frames with a triangle at each seat asking for help). The robot stack
under test receives only those frames and its drivers' feedback; what it does reaches the
room as the players would notice it. Only the scoring side asks the room for its truth.
"""

from collections.abc import Sequence

import numpy as np

from facilitator.activity import Activity
from facilitator.errors import FacilitatorError
from facilitator.models import Command, Observation, WorldState
from facilitator.perception import Frame, RoomRenderer, perception_of


class SimulatedRoom:
    """A simulated room of players, and the frames the robot's cameras get from it."""

    def __init__(self, activity: Activity, *, players: int) -> None:
        renderer = perception_of(activity).room_renderer(players=players)
        if renderer is None:
            raise FacilitatorError(
                f"activity {activity.name!r} cannot draw its materials, so its robot cannot "
                "run in the simulated room; its perception must supply room_renderer()"
            )
        self.renderer: RoomRenderer = renderer
        self.simulator = activity.simulator()
        self.rng = np.random.default_rng(0)
        self.frames = 0
        self._world: WorldState | None = None

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> None:
        """Seat the players of game ``seed``; its frames are drawn reproducibly from it too."""
        self.simulator.reset(seed=seed, players=players, names=names, coverage=coverage)
        self._world = None
        self.rng = np.random.default_rng([seed, 0x5EE])

    def witness(self, command: Command) -> None:
        """The players see and hear the robot's behavior, and react."""
        if not self._now().done:
            self.simulator.apply(command)
            self._world = None

    def truth(self) -> Observation:
        """What perfect sensors would show now."""
        return self.simulator.observe()

    def camera_frame(self) -> Frame:
        """A new frame of the robot's camera."""
        self.frames += 1
        return self.renderer.camera(self._now(), self.rng)

    def ir_frame(self) -> Frame:
        """A new frame of the IR camera."""
        self.frames += 1
        return self.renderer.ir(self._now(), self.rng)

    def _now(self) -> WorldState:
        # The world only changes when the players react; frames of one moment share it.
        if self._world is None:
            self._world = self.simulator.world
        return self._world


class RoomCamera:
    """A camera looking into a :class:`SimulatedRoom`; it can be silenced, as a cable pulled."""

    def __init__(self, room: SimulatedRoom, *, ir: bool = False) -> None:
        self.room = room
        self.ir = ir
        self.silent = False
        self.closed = False

    def read(self, timeout: float) -> Frame | None:
        """A newly drawn frame; None (after ``timeout``) while silenced or once closed."""
        if self.silent or self.closed:
            import time

            time.sleep(min(timeout, 0.2))
            return None
        return self.room.ir_frame() if self.ir else self.room.camera_frame()

    def close(self) -> None:
        """Stop giving frames."""
        self.closed = True

    def describe(self) -> str:
        """What the camera is."""
        return f"simulated room {'IR ' if self.ir else ''}camera"
