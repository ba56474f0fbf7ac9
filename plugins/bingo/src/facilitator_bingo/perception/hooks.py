"""Bingo's perception hooks: what ``BingoActivity.perception()`` returns.

- printable cards: a PNG per player at 300 dpi with its JSON manifest, and all of them in one
  PDF, one card per Letter page at true size;
- the card reader (:class:`~facilitator_bingo.perception.reader.CardReader`), which judges the
  markers against the numbers the observation says were called; ``facilitator perceive bingo``
  takes them as ``--called 5,12,33``;
- the help-request detector (:class:`~facilitator_bingo.perception.requests.RequestDetector`)
  with seats from the room layout, a saved calibration, or a calibration frame;
- the simulated room (:class:`~facilitator_bingo.perception.room.BingoRoom`): camera and IR
  frames of a simulated game, for running the robot side without a room;
- player identity from the card and the seat: card ``card-N`` is dealt to seat ``N - 1``, as
  in the simulator. No face recognizer is built in; :meth:`identity_recognizer` is where one
  would be returned.
"""

import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Final

from facilitator.errors import DataFileError, FacilitatorError
from facilitator.options import ActivityOption
from facilitator.perception import (
    Frame,
    IdentityRecognizer,
    Perception,
    RequestDetector,
    StateReader,
)
from facilitator_bingo.rules import HIGHEST, session_cards
from facilitator_bingo.world import BingoObservation

if TYPE_CHECKING:
    from facilitator_bingo.perception.room import BingoRoom
    from facilitator_bingo.perception.seats import SeatMap

_CARD_ID = re.compile(r"^card-(\d+)$")
_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
#: The PDF of a session's cards, beside ``card-N.png`` and ``card-N.json``.
PDF_NAME: Final = "cards.pdf"
#: ``facilitator perceive bingo --called N,N,...``: the numbers called so far.
CALLED: Final = ActivityOption(
    name="called",
    metavar="N,N,...",
    help="numbers called so far, which decide whether a marker is right, e.g. 5,12,33 "
    "(default: none, as at the start of a game)",
)


def _check_seed(seed: int) -> None:
    if seed < 0:
        raise FacilitatorError(f"--seed must be 0 or more, got {seed}")


def card_slot(card_id: str) -> int | None:
    """The session slot of a card id: ``card-3`` → 2; None for anything else."""
    match = _CARD_ID.match(card_id)
    return int(match.group(1)) - 1 if match and int(match.group(1)) >= 1 else None


def parse_called(text: str) -> tuple[int, ...]:
    """``"5,12,33"`` → (5, 12, 33): numbers from 1 to 75, each once; one clear error otherwise."""
    numbers: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        # ASCII digits only: str.isdigit accepts "²", which int() then refuses.
        if not re.fullmatch(r"[0-9]+", part):
            raise FacilitatorError(f"--called: {part!r} is not a whole number; write e.g. 5,12,33")
        number = int(part)
        if not 1 <= number <= HIGHEST:
            raise FacilitatorError(
                f"--called: called numbers run from 1 to {HIGHEST}, got {number}"
            )
        if number in numbers:
            raise FacilitatorError(f"--called: {number} is given twice; a number is called once")
        numbers.append(number)
    return tuple(numbers)


class BingoPerception(Perception[BingoObservation]):
    """The Bingo plugin's perception hooks; cheap to make, OpenCV loads on first use."""

    def render_materials(self, folder: Path, *, seed: int, players: int) -> tuple[Path, ...]:
        """Write ``card-N.png``, ``card-N.json`` for each player and ``cards.pdf``."""
        from facilitator_bingo.perception import layout
        from facilitator_bingo.perception.files import make_folder, write_bytes_atomic, write_png
        from facilitator_bingo.perception.manifest import save_manifest
        from facilitator_bingo.perception.pdf import pages_pdf
        from facilitator_bingo.perception.render import DPI, card_manifest, render_card

        _check_seed(seed)
        if not 1 <= players <= layout.MAX_CARDS:
            raise FacilitatorError(
                f"--players must be between 1 and {layout.MAX_CARDS} (the cards' fiducials "
                f"number {layout.MAX_CARDS} cards a session), got {players}"
            )
        folder = make_folder(folder)
        written: list[Path] = []
        images = []
        for slot, card in enumerate(session_cards(seed, players)):
            image = render_card(card, slot=slot, seed=seed)
            png = folder / f"{card.card_id}.png"
            write_png(png, image, DPI)
            manifest = folder / f"{card.card_id}.json"
            save_manifest(card_manifest(card, slot=slot, seed=seed, image=png.name), manifest)
            written += [png, manifest]
            images.append(image)
        pdf = folder / PDF_NAME
        write_bytes_atomic(pdf, pages_pdf(images, DPI, f"Bingo cards, session {seed}"))
        return (*written, pdf)

    def materials_in(self, folder: Path) -> tuple[Path, ...]:
        """Every ``card-N.png``, ``card-N.json`` and ``cards.pdf`` in ``folder``, by name."""
        folder = Path(folder)
        if not folder.is_dir():
            return ()

        def ours(path: Path) -> bool:
            if path.name == PDF_NAME:
                return True
            return path.suffix in (".png", ".json") and card_slot(path.stem) is not None

        return tuple(sorted(p for p in folder.iterdir() if p.is_file() and ours(p)))

    def load_frame(self, path: Path, *, ir: bool = False) -> Frame:
        """Read a PNG or JPEG as a BGR camera frame, or a grey IR frame."""
        from facilitator_bingo.perception.files import load_frame

        return load_frame(Path(path), ir=ir)

    def state_reader(
        self, *, materials: Path | None = None, seed: int = 0
    ) -> StateReader[BingoObservation]:
        """A card reader for the cards in ``materials``, or for those dealt from ``seed``.

        It reads each card against the numbers its observation says were called.
        """
        from facilitator_bingo.perception.reader import CardReader
        from facilitator_bingo.perception.session import CardSession

        _check_seed(seed)
        session = CardSession.from_folder(materials) if materials else CardSession(seed)
        return CardReader(session)

    def reader_options(self) -> tuple[ActivityOption, ...]:
        """``--called N,N,...``: the numbers called, which the reader judges markers against."""
        return (CALLED,)

    def observation_from_options(
        self, values: Mapping[str, str], observation: BingoObservation
    ) -> BingoObservation:
        """``observation`` with ``--called`` as the numbers called so far."""
        if CALLED.name not in values:
            return observation
        return observation.model_copy(update={"called": parse_called(values[CALLED.name])})

    def request_detector(
        self, *, seats: Path | None = None, players: int | None = None
    ) -> RequestDetector:
        """A help-request detector.

        ``seats`` is a seat map saved as JSON, or an IR frame in which every player shows their
        triangle (calibrated on the spot); without it, the simulator's room layout for
        ``players`` players (four by default) seen by the default IR camera.
        """
        from facilitator_bingo.perception.requests import TriangleDetector

        return TriangleDetector(self.seat_map(seats=seats, players=players))

    def seat_map(self, *, seats: Path | None = None, players: int | None = None) -> "SeatMap":
        """The seat map :meth:`request_detector` uses (see there)."""
        from facilitator_bingo.perception.requests import calibrate, find_triangles
        from facilitator_bingo.perception.seats import SeatMap
        from facilitator_bingo.simulator import seat_location

        def room(count: int) -> SeatMap:
            return SeatMap.from_room([seat_location(s, count) for s in range(count)])

        if players is not None and players < 1:
            raise FacilitatorError(f"--players must be at least 1, got {players}")
        if seats is None:
            return room(players or 4)
        seats = Path(seats)
        if seats.suffix.lower() in _IMAGE_SUFFIXES:
            frame = self.load_frame(seats, ir=True)
            count = players or len(find_triangles(frame))
            if count == 0:
                raise DataFileError(
                    f"{seats}: shows no reflective triangle; calibrate from a frame in which "
                    "every player shows their triangle"
                )
            try:
                return calibrate(frame, room(count))
            except DataFileError as exc:
                raise DataFileError(f"{seats}: {exc}") from None
        return SeatMap.load(seats)

    def room_renderer(self, *, players: int) -> "BingoRoom":
        """Camera and IR frames of a simulated game of ``players`` players; the IR camera sees
        their seats where :meth:`request_detector` expects them for ``players``."""
        from facilitator_bingo.perception.room import BingoRoom

        return BingoRoom(self.seat_map(players=players))

    def identity_recognizer(self) -> IdentityRecognizer | None:
        """None: the card's identifier and the seat identify Bingo players."""
        return None

    def material_owner(self, material_id: str, observation: BingoObservation) -> str | None:
        """The user sitting in the seat card ``material_id`` (``card-N``) was dealt to."""
        slot = card_slot(material_id)
        return next((u.id for u in observation.users if u.seat == slot), None)
