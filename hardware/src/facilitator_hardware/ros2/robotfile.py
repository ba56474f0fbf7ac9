"""The robot file: how a ROS 2 robot is reached, kept next to the room file.

Topic names, how arrival is judged, and how the robot speaks. Every field has the default a
robot running Nav2 expects, so a file need only name what differs::

    {"format": "facilitator.ros2-robot", "version": 1,
     "topics": {"speech": "/tts/say", "camera": "/camera/color/image_raw"},
     "speech": "topic", "arrival": "status"}

The map frame is the room file's ``frame``: the seat poses were recorded in it. Without a
robot file the defaults apply. ``facilitator ros2 robot-file -o robot.json`` writes one to
edit.
"""

from pathlib import Path
from typing import Annotated, Final, Literal

from pydantic import Field, TypeAdapter

from facilitator.models import FrozenModel
from facilitator_hardware.files import load_file, save_file

FORMAT: Final = "facilitator.ros2-robot"
VERSION: Final = 1
#: The robot file's name when it sits beside the room file.
NAME: Final = "robot.json"

#: A ROS 2 topic or service name, absolute.
TopicName = Annotated[str, Field(pattern=r"^(/[A-Za-z_][A-Za-z0-9_]*)+$", max_length=200)]


class Topics(FrozenModel):
    """The topic (and service) names the robot is reached by."""

    #: Navigation goals, ``geometry_msgs/PoseStamped``, as Nav2 and RViz send them.
    goal: TopicName = "/goal_pose"
    #: Nav2's goal status, ``action_msgs/GoalStatusArray``.
    status: TopicName = "/navigate_to_pose/_action/status"
    #: Nav2's cancel service, ``action_msgs/srv/CancelGoal``.
    cancel: TopicName = "/navigate_to_pose/_action/cancel_goal"
    #: The robot's pose on the map, ``geometry_msgs/PoseWithCovarianceStamped``.
    pose: TopicName = "/amcl_pose"
    #: What the robot says, ``std_msgs/String``, for a robot that speaks itself.
    speech: TopicName = "/speech"
    #: The gesture to play, by name, ``std_msgs/String``.
    gesture: TopicName = "/gesture"
    #: The chest display's caption, ``std_msgs/String``.
    display: TopicName = "/display/text"
    #: The camera that reads the players' materials.
    camera: TopicName = "/camera/image_raw"
    #: The IR camera that sees assistance requests.
    ir_camera: TopicName = "/ir_camera/image_raw"
    #: A help button, ``std_msgs/Int32`` carrying the seat that pressed it; none by default.
    help_button: TopicName | None = None


class RobotFile(FrozenModel):
    """How to reach one ROS 2 robot; see the module's documentation."""

    format: Literal["facilitator.ros2-robot"] = FORMAT
    version: Literal[1] = VERSION
    topics: Topics = Topics()
    #: Camera topics carry ``sensor_msgs/Image`` (raw) or ``sensor_msgs/CompressedImage``.
    camera_type: Literal["raw", "compressed"] = "raw"
    ir_camera_type: Literal["raw", "compressed"] = "raw"
    #: How camera images are delivered: ``reliable`` (as most camera drivers offer), or
    #: ``best_effort`` for a driver that offers only that.
    camera_reliability: Literal["reliable", "best_effort"] = "reliable"
    #: ``status``: a goal has arrived when Nav2 says it succeeded; ``pose``: when the robot's
    #: pose is within ``arrival_tolerance`` metres of it (for a base without Nav2's action).
    arrival: Literal["status", "pose"] = "status"
    arrival_tolerance: float = Field(default=0.25, gt=0, le=5)
    #: A drive during which neither goal status nor pose is heard for this many seconds has
    #: lost the base (its navigation stopped or restarted): the session pauses until it is back.
    lost_after: float = Field(default=10.0, gt=0, le=600)
    #: ``topic``: the robot speaks what it is sent; ``local``: this computer's voice speaks.
    speech: Literal["topic", "local"] = "topic"
    #: How fast a robot that speaks itself talks, to wait for a line to end before the next.
    words_per_minute: float = Field(default=150.0, gt=0, le=1000)
    note: str = Field(default="", max_length=2000)


ROBOT_ADAPTER: Final = TypeAdapter(RobotFile)


def beside(room: Path) -> Path:
    """Where the robot file of ``room`` is: ``robot.json`` in the room file's folder."""
    return Path(room).parent / NAME


def load_robot_file(path: Path) -> RobotFile:
    """Read a robot file; every problem is one line naming file and field."""
    robot: RobotFile = load_file(path, ROBOT_ADAPTER, "robot")
    return robot


def save_robot_file(path: Path, robot: RobotFile, *, force: bool = False) -> None:
    """Write ``robot`` to ``path`` atomically; an existing file is replaced only with ``force``."""
    save_file(path, robot, "robot", force=force)
