"""The data models: behaviors, commands, world state, observations and trajectories.

These import neither Textual, OpenCV nor pocketsphinx, so every part of the system (and any
outside script) can use them cheaply.
"""

from facilitator.models.base import FrozenModel
from facilitator.models.behaviors import Behavior, Display, Gesture, Keyframe, Repertoire
from facilitator.models.commands import Command
from facilitator.models.state import (
    OCCLUDED,
    Event,
    Observation,
    ObsT,
    Point,
    RobotState,
    UserObservation,
    UserState,
    WorldState,
)
from facilitator.models.trajectory import Step, Trajectory, TrajectoryEnd, TrajectoryHeader, Undo

__all__ = [
    "OCCLUDED",
    "Behavior",
    "Command",
    "Display",
    "Event",
    "FrozenModel",
    "Gesture",
    "Keyframe",
    "ObsT",
    "Observation",
    "Point",
    "Repertoire",
    "RobotState",
    "Step",
    "Trajectory",
    "TrajectoryEnd",
    "TrajectoryHeader",
    "Undo",
    "UserObservation",
    "UserState",
    "WorldState",
]
