"""User, robot and activity state: the world state and what the robot can observe of it.

The world state is the simulator's ground truth. The observation is what the robot's sensors
could perceive of it (a card out of view is *occluded*); the simulator and the real sensors
produce the same observation type, so a policy learned in simulation runs on the robot.
Activities subclass :class:`WorldState` and :class:`Observation` to add their own fields.
"""

from collections.abc import Callable
from typing import Any, Self, TypeVar

from pydantic import Field, model_validator

from facilitator.limits import MAX_COUNT, MAX_PLAYERS
from facilitator.models.base import FrozenModel
from facilitator.models.commands import Command

#: The user activity state of a user whose state the robot cannot see.
OCCLUDED = "occluded"


class Point(FrozenModel):
    """A 2-D location in the activity room, in metres; the robot's home position is (0, 0).

    Only finite values are accepted: a NaN or infinite position has no place in a room.
    """

    x: float = Field(allow_inf_nan=False)
    y: float = Field(allow_inf_nan=False)


class UserState(FrozenModel):
    """A user u = {ID, s_ua, s_h, l} as the simulator knows them.

    ``visible`` says whether the robot could read the user's activity state if it were beside
    them (a card held out of the camera's view is not visible).
    """

    id: str = Field(pattern=r"^[A-Za-z0-9_-]+$")
    name: str
    seat: int = Field(ge=0)
    location: Point
    activity_state: str
    assistance_request: bool = False
    request_since: int | None = None
    visible: bool = True

    @model_validator(mode="after")
    def _request_time(self) -> Self:
        if self.assistance_request != (self.request_since is not None):
            raise ValueError("request_since is set exactly when assistance is requested")
        return self


class RobotState(FrozenModel):
    """Where the robot is and what it did last. ``at_user`` is None at its home position."""

    location: Point = Point(x=0.0, y=0.0)
    at_user: str | None = None
    last_command: Command | None = None


class Event(FrozenModel):
    """Something that happened during one simulator step, in words a person can read."""

    kind: str
    text: str
    user: str | None = None


class WorldState(FrozenModel):
    """Ground truth of an activity at discrete time step ``k``."""

    k: int = Field(ge=0)
    robot: RobotState
    users: tuple[UserState, ...] = Field(min_length=1)
    done: bool = False

    def user(self, user_id: str) -> UserState:
        """The user with id ``user_id``."""
        for user in self.users:
            if user.id == user_id:
                return user
        raise KeyError(f"no user {user_id!r}")


class UserObservation(FrozenModel):
    """What the robot perceives of one user; ``activity_state`` is ``occluded`` when unseen.

    ``request_since`` is the step at which the user's request for assistance began.
    """

    id: str
    name: str
    seat: int = Field(ge=0, lt=MAX_PLAYERS)
    location: Point
    activity_state: str
    assistance_request: bool
    request_since: int | None = Field(default=None, ge=0, le=MAX_COUNT)


class Observation(FrozenModel):
    """The activity state s_a = {k, s_ua of every user, s_h of every user} the robot perceives.

    Each user has an id and a seat of their own, and the robot can only be beside one of
    them. An activity checks its own fields (and which user activity states it knows) with
    validators on its subclass.
    """

    k: int = Field(ge=0, le=MAX_COUNT)
    robot: RobotState
    users: tuple[UserObservation, ...] = Field(min_length=1, max_length=MAX_PLAYERS)
    done: bool = False

    @model_validator(mode="after")
    def _distinct_users(self) -> Self:
        ids = [user.id for user in self.users]
        if len(set(ids)) != len(ids):
            twice = next(i for i in ids if ids.count(i) > 1)
            raise ValueError(f"user id {twice!r} appears more than once")
        seats = [user.seat for user in self.users]
        if len(set(seats)) != len(seats):
            twice_seat = next(s for s in seats if seats.count(s) > 1)
            raise ValueError(f"seat {twice_seat} is taken by more than one user")
        at = self.robot.at_user
        if at is not None and at not in ids:
            raise ValueError(f"robot.at_user: {at!r} is not one of the users ({', '.join(ids)})")
        return self

    def user(self, user_id: str) -> UserObservation:
        """The observed user with id ``user_id``."""
        for user in self.users:
            if user.id == user_id:
                return user
        raise KeyError(f"no user {user_id!r}")

    @property
    def user_ids(self) -> tuple[str, ...]:
        """Ids of the users in seat order."""
        return tuple(u.id for u in self.users)

    @property
    def requests(self) -> tuple[UserObservation, ...]:
        """Users asking for assistance, longest-waiting first (ties by seat)."""
        waiting = [u for u in self.users if u.assistance_request]
        return tuple(sorted(waiting, key=lambda u: (u.request_since or 0, u.seat)))

    @property
    def beside(self) -> UserObservation | None:
        """The user the robot is beside, or None when it is at its home position."""
        at = self.robot.at_user
        return None if at is None else self.user(at)

    @classmethod
    def from_world(
        cls,
        world: WorldState,
        *,
        seen: Callable[[UserState], bool] | None = None,
        **fields: Any,
    ) -> Self:
        """What the robot observes of ``world``, without copying field by field.

        Every user becomes a :class:`UserObservation` with the world's activity state where
        ``seen(user)`` holds and ``occluded`` elsewhere; by default a user is seen when their
        ``visible`` is true. Every field this observation type shares by name with the world's
        type is copied (``k``, ``robot``, ``done``, and an activity's own such as ``called``).
        ``fields`` give the fields the world does not hold, or replace what the robot knows
        differently from the truth::

            BingoObservation.from_world(world, seen=lambda u: u.id == world.robot.at_user)
        """
        is_seen = seen or (lambda user: user.visible)
        users = tuple(
            UserObservation(
                id=user.id,
                name=user.name,
                seat=user.seat,
                location=user.location,
                activity_state=user.activity_state if is_seen(user) else OCCLUDED,
                assistance_request=user.assistance_request,
                request_since=user.request_since,
            )
            for user in world.users
        )
        shared = {
            name: getattr(world, name)
            for name in cls.model_fields.keys() & type(world).model_fields.keys()
            if name != "users"
        }
        return cls(**{**shared, "users": users, **fields})


#: The observation type an activity's simulator, extractor, memory and perception share, as
#: Gymnasium's ``Env[ObsType, ActType]``: a plugin writes ``Activity[BingoObservation]``.
ObsT = TypeVar("ObsT", bound=Observation)
