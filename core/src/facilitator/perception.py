"""The perception contract: how an activity reads the real room into its observation type.

An activity that can run on a real robot returns a :class:`Perception` from
``Activity.perception()``. Its hooks cover what the paper's robot senses:

- **printed materials** the players use (cards, sheets), rendered for printing with whatever
  identifiers and fiducials the activity's reader needs, and recognised again in a folder so
  that one session's materials are never mixed with another's;
- **user activity states**, read from a camera frame by a :class:`StateReader`, which is told
  what the game knows so far (the activity's observation: for a game of calls, the numbers
  called, which decide whether a mark is right);
- **assistance requests**, found in an IR frame by a :class:`RequestDetector` and tied to seats;
- **player identity**: the printed material and the seat identify a player; an
  :class:`IdentityRecognizer` (a face recognizer, say) can be plugged in where one exists.

Readings are frozen models, so they print as JSON and compare in tests, and
:meth:`Perception.observe` folds them into the same observation the simulator produces, so a
policy learned in simulation decides from camera input unchanged. Frames are ``numpy`` arrays
as OpenCV gives them; this module itself needs no image library.

``facilitator perceive`` gives the reader the session's starting observation; an activity whose
reader needs more of the game (what was called, say) declares options for it
(:class:`facilitator.options.ActivityOption`), which that command offers, and folds their
values into the observation (:meth:`Perception.observation_from_options`).
"""

from abc import ABC, abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Generic, Protocol, TypeVar, runtime_checkable

import numpy as np
from pydantic import Field, SerializeAsAny

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, FrozenModel, Observation, ObsT, WorldState
from facilitator.options import ActivityOption

#: A camera frame: ``uint8`` of shape (height, width, 3) in BGR order; an IR frame may also be
#: (height, width).
Frame = np.ndarray


class FrameError(FacilitatorError, ValueError):
    """A frame that is not an image the readers can take (wrong type, shape or size)."""


def check_frame(frame: object, *, what: str = "camera frame", grey: bool = False) -> np.ndarray:
    """``frame`` if it is a non-empty ``uint8`` image, otherwise one clear :class:`FrameError`.

    Colour frames must be (height, width, 3); with ``grey=True`` (height, width) is accepted too.
    """
    if not isinstance(frame, np.ndarray):
        raise FrameError(f"{what} must be a numpy array, got {type(frame).__name__}")
    shapes = "(height, width, 3)" + (" or (height, width)" if grey else "")
    colour = frame.ndim == 3 and frame.shape[2] == 3
    if not (colour or (grey and frame.ndim == 2)):
        raise FrameError(f"{what} must have shape {shapes}, got {frame.shape}")
    if frame.dtype != np.uint8:
        raise FrameError(f"{what} must hold uint8 pixels, got {frame.dtype}")
    if frame.shape[0] < 8 or frame.shape[1] < 8:
        raise FrameError(f"{what} is too small to read ({frame.shape[1]}×{frame.shape[0]} pixels)")
    return frame


# --- readings -------------------------------------------------------------------------------


class MaterialReading(FrozenModel):
    """The user activity state read from one piece of a player's printed material.

    ``material_id`` names the piece (and so, through :meth:`Perception.material_owner`, its
    player). ``user_activity_state`` is one of the activity's states, or ``occluded`` when the
    material was seen but could not be read; then ``reason`` says why. Activities subclass this
    to add what they read (the marked numbers of a card, the letter shown, say).
    """

    material_id: str
    user_activity_state: str
    reason: str | None = None

    @property
    def readable(self) -> bool:
        """True when a state was read, False when the material is reported occluded."""
        return self.user_activity_state != OCCLUDED


class StateReading(FrozenModel):
    """Everything read from one camera frame: one entry per piece of material found."""

    materials: tuple[SerializeAsAny[MaterialReading], ...] = ()

    def material(self, material_id: str) -> MaterialReading | None:
        """The reading of ``material_id``, or None if it was not found in the frame."""
        return next((m for m in self.materials if m.material_id == material_id), None)


class AssistanceRequest(FrozenModel):
    """A player asking for help: their seat and where the signal was seen in the IR frame."""

    seat: int = Field(ge=0)
    x: float
    y: float


class RequestReading(FrozenModel):
    """The assistance requests found in one IR frame, in seat order."""

    requests: tuple[AssistanceRequest, ...] = ()

    @property
    def seats(self) -> frozenset[int]:
        """Seats asking for help."""
        return frozenset(r.seat for r in self.requests)


class IdentityMatch(FrozenModel):
    """A person recognised in a frame: which user, how sure, and where (x, y, width, height)."""

    user_id: str
    confidence: float = Field(ge=0, le=1)
    box: tuple[int, int, int, int]


# --- the hooks ------------------------------------------------------------------------------

#: The observation type a reader takes: a reader of any observation reads an activity's own too.
ObsContra = TypeVar("ObsContra", bound=Observation, contravariant=True)


@runtime_checkable
class StateReader(Protocol[ObsContra]):
    """Reads user activity states from camera frames, for one session's materials."""

    def read(self, frame: Frame, observation: ObsContra | None = None) -> StateReading:
        """Every piece of material found in ``frame``.

        ``observation`` is what the game knows so far (the robot's own calls, for one); a
        state that depends on it (a mark on a number not yet called is wrong) is read against
        it. Without it the reader assumes the game has just started.
        """
        ...


@runtime_checkable
class RequestDetector(Protocol):
    """Finds assistance requests in IR frames and ties each to a seat."""

    def detect(self, frame: Frame) -> RequestReading:
        """The requests visible in ``frame``."""
        ...


@runtime_checkable
class IdentityRecognizer(Protocol):
    """Recognises players (by face, say) in camera frames."""

    def identify(self, frame: Frame) -> tuple[IdentityMatch, ...]:
        """The people recognised in ``frame``."""
        ...


@runtime_checkable
class RoomRenderer(Protocol):
    """Renders what the robot's cameras would see of a simulated world.

    It is how the robot side is tested without a room: the simulator plays the players, this
    draws their materials and requests as camera and IR frames, and the robot stack under test
    receives only those frames. Each call draws a new frame (a new pose, light and noise).
    """

    def camera(self, world: WorldState, rng: np.random.Generator) -> Frame:
        """The frame of the robot's camera: the material of the user it stands beside, if any."""
        ...

    def ir(self, world: WorldState, rng: np.random.Generator) -> Frame:
        """The frame of the IR camera behind the robot, with every request that is signalled."""
        ...


class Perception(ABC, Generic[ObsT]):
    """An activity's perception hooks on real sensors, folding readings into ``ObsT``.

    ``ObsT`` is the activity's observation type:
    ``class BingoPerception(Perception[BingoObservation])``.
    """

    @abstractmethod
    def render_materials(self, folder: Path, *, seed: int, players: int) -> tuple[Path, ...]:
        """Write the printable materials of a session into ``folder``; returns the files.

        The same ``seed`` and ``players`` give the same materials, and the simulator deals
        the same ones, so a game played in simulation and on paper match.
        """

    @abstractmethod
    def materials_in(self, folder: Path) -> tuple[Path, ...]:
        """The files in ``folder`` this activity recognises as its materials, of any session.

        Every file :meth:`render_materials` writes is among them. ``facilitator materials``
        refuses a folder that already holds some, and with ``--force`` deletes those the new
        session does not overwrite, so that no card of an earlier, larger session is left to be
        taken for one of this session's. An activity that prints nothing returns ``()``; a
        folder that does not exist holds none.
        """

    @abstractmethod
    def load_frame(self, path: Path, *, ir: bool = False) -> Frame:
        """An image file as a frame the readers take; a bad file is one clear error."""

    @abstractmethod
    def state_reader(self, *, materials: Path | None = None, seed: int = 0) -> StateReader[ObsT]:
        """A reader for the session whose materials are in ``materials`` (or dealt from seed)."""

    def reader_options(self) -> tuple[ActivityOption, ...]:
        """The options ``facilitator perceive`` offers for this activity's reader (none).

        An activity whose reader judges states against what the game knows declares here how
        to give that on the command line, and folds the values in
        :meth:`observation_from_options`.
        """
        return ()

    def observation_from_options(self, values: Mapping[str, str], observation: ObsT) -> ObsT:
        """``observation`` with the values of :meth:`reader_options` folded in.

        ``values`` maps the name of each option given to its text as typed; options not given
        are absent, so an empty mapping leaves the observation as it is. A bad value is one
        :class:`~facilitator.errors.FacilitatorError` naming the option. The default, for an
        activity without options, returns ``observation`` unchanged.
        """
        return observation

    @abstractmethod
    def request_detector(
        self, *, seats: Path | None = None, players: int | None = None
    ) -> RequestDetector:
        """A detector whose seats come from ``seats`` (a calibration file or IR frame).

        Without ``seats`` the activity's room layout for ``players`` players is used.
        """

    def identity_recognizer(self) -> IdentityRecognizer | None:
        """A recognizer of players' faces, or None: materials and seats identify players."""
        return None

    def room_renderer(self, *, players: int) -> RoomRenderer | None:
        """What the robot's cameras would see of a simulated room of ``players`` players.

        None when the activity cannot draw its materials; its robot side then cannot be run in
        the simulated test room (``facilitator run ... --room sim``).
        """
        return None

    @abstractmethod
    def material_owner(self, material_id: str, observation: ObsT) -> str | None:
        """The id of the user in ``observation`` who holds ``material_id``, or None."""

    def observe(
        self,
        observation: ObsT,
        *,
        states: StateReading | None = None,
        requests: RequestReading | None = None,
    ) -> ObsT:
        """``observation`` with what the sensors now show folded in.

        With ``states``, every user's activity state becomes what their material shows, or
        ``occluded`` where it was not read. With ``requests``, a user asks for help exactly when
        their seat does; a request already waiting keeps its start step, a new one starts now.
        """
        read: dict[str, MaterialReading] = {}
        if states is not None:
            for found in states.materials:
                owner = self.material_owner(found.material_id, observation)
                if owner is not None:
                    read[owner] = found
        users = []
        for user in observation.users:
            update: dict[str, object] = {}
            if states is not None:
                reading = read.get(user.id)
                update["activity_state"] = reading.user_activity_state if reading else OCCLUDED
            if requests is not None:
                asking = user.seat in requests.seats
                since = user.request_since if user.assistance_request else observation.k
                update["assistance_request"] = asking
                update["request_since"] = since if asking else None
            users.append(user.model_copy(update=update))
        return observation.model_copy(update={"users": tuple(users)})


def perception_of(activity: object) -> Perception[Any]:
    """The perception hooks of ``activity``, or one clear error if it has none."""
    name = getattr(activity, "name", type(activity).__name__)
    try:
        hooks = activity.perception() if hasattr(activity, "perception") else None
    except FacilitatorError:
        raise
    except Exception as exc:  # a plugin's bug is its failure, reported in one line
        raise FacilitatorError(
            f"activity {name!r} failed to give its perception hooks "
            f"({type(exc).__name__}: {exc}); its plugin must be fixed or reinstalled"
        ) from None
    if hooks is None:
        raise FacilitatorError(
            f"activity {name!r} has no perception hooks, so it cannot read cameras or print "
            "materials; its plugin must return them from Activity.perception()"
        )
    if not isinstance(hooks, Perception):
        raise FacilitatorError(
            f"activity {name!r} returned {type(hooks).__name__} from perception(), "
            "which is not a facilitator.perception.Perception"
        )
    return hooks
