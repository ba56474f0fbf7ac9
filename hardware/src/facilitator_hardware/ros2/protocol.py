"""What the robot stack and the fake robot's simulated room say to each other, over ROS 2.

A real room needs none of this: its players see and hear the robot. The fake robot's room is
the activity simulator, so the robot tells it, on ``/facilitator/room``, when a game opens and
which behavior it performed (as ``std_msgs/String`` JSON, in order, each numbered); the room
answers each with its ground truth on ``/facilitator/truth``, for scoring. Staff's test
controls reach the fake robot on ``/fake_robot/control``. The robot's devices (goals, pose,
speech, cameras) go over the usual robot topics, as on any robot.
"""

from typing import Any, Final, Literal

from pydantic import Field

from facilitator.limits import MAX_PLAYERS
from facilitator.models import Command, FrozenModel

#: The robot's announcements to the simulated room.
ROOM: Final = "/facilitator/room"
#: The room's ground truth after each announcement.
TRUTH: Final = "/facilitator/truth"
#: Test controls of the fake robot (see :data:`CONTROLS`).
CONTROL: Final = "/fake_robot/control"

#: What the fake robot can be told on :data:`CONTROL`: silence or restore a camera, make the
#: base stop moving towards its goals (as a blocked robot) or move again.
CONTROLS: Final = ("camera off", "camera on", "ir off", "ir on", "stuck", "free")


class GameSetup(FrozenModel):
    """A game opening: the players seated with the materials of ``seed``."""

    seed: int
    # No activity seats more; a larger count would be set up before any activity refused it.
    players: int = Field(ge=1, le=MAX_PLAYERS)
    names: tuple[str, ...] | None = None
    coverage: bool = False


class RoomEvent(FrozenModel):
    """One announcement: a game opens, or the robot performed a command.

    ``session`` tells one robot session from another; ``seq`` counts the session's events
    from 1, so an event sent again is applied once.
    """

    session: str = Field(min_length=1, max_length=64)
    seq: int = Field(ge=1)
    kind: Literal["game", "command"]
    game: GameSetup | None = None
    command: Command | None = None


class RoomTruth(FrozenModel):
    """The room's ground truth after event ``seq`` of ``session``."""

    session: str
    seq: int = Field(ge=0)
    #: The activity's observation, with its own fields (read back with its type).
    observation: dict[str, Any]
