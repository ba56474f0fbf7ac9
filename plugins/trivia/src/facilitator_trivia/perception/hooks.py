"""Trivia's perception hooks: what the Trivia activity's ``perception()`` returns.

- printable answer cards: four a team (A–D), a PNG each at 300 dpi, one ``cards.json``
  manifest, and all of them in ``cards.pdf``, one card per Letter page at true size
  (:mod:`.materials`);
- the answer-card reader (:class:`~facilitator_trivia.perception.reader.AnswerCardReader`);
- the help-request detector: Bingo's triangle detector, with the seats of Bingo's room layout,
  a saved seat map or a calibration frame;
- the simulated room (:class:`~facilitator_trivia.perception.room.TriviaRoom`);
- team identity from the card: card ``tN-X`` belongs to team N, whose user id is ``tN``.
"""

from pathlib import Path
from typing import TYPE_CHECKING

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED
from facilitator.perception import (
    Frame,
    IdentityRecognizer,
    MaterialReading,
    Perception,
    RequestDetector,
    RequestReading,
    StateReader,
    StateReading,
)
from facilitator_trivia.world import TriviaObservation

if TYPE_CHECKING:
    from facilitator_trivia.perception.room import TriviaRoom


def team_user_id(team: int) -> str:
    """The user id of team ``team`` (1-based): ``t1`` … ``tN``, in seat order."""
    return f"t{team}"


class TriviaPerception(Perception[TriviaObservation]):
    """The Trivia plugin's perception hooks; cheap to make, OpenCV loads on first use.

    Teams are the players: the team in seat ``s`` (0-based) is team ``s + 1``, its user id is
    ``t{s + 1}`` and its cards are ``t{s + 1}-A`` … ``t{s + 1}-D``. The Trivia world and
    simulator must name their team users so for :meth:`material_owner` to find them. Its reader
    needs nothing of the game but the cards in view, so ``facilitator perceive trivia`` takes
    no options of its own.
    """

    def render_materials(self, folder: Path, *, seed: int, players: int) -> tuple[Path, ...]:
        """Write ``t1-A.png`` … ``tN-D.png``, ``cards.json`` and ``cards.pdf`` for N teams."""
        from facilitator_trivia.perception.materials import render_materials

        return render_materials(Path(folder), seed=seed, players=players)

    def materials_in(self, folder: Path) -> tuple[Path, ...]:
        """Every ``tN-X.png``, ``cards.json`` and ``cards.pdf`` in ``folder``, by name."""
        from facilitator_trivia.perception.layout import parse_card_id
        from facilitator_trivia.perception.manifest import MANIFEST_NAME
        from facilitator_trivia.perception.materials import PDF_NAME

        folder = Path(folder)
        if not folder.is_dir():
            return ()

        def ours(path: Path) -> bool:
            if path.name in (MANIFEST_NAME, PDF_NAME):
                return True
            return path.suffix == ".png" and parse_card_id(path.stem) is not None

        return tuple(sorted(p for p in folder.iterdir() if p.is_file() and ours(p)))

    def load_frame(self, path: Path, *, ir: bool = False) -> Frame:
        """Read a PNG or JPEG as a BGR camera frame, or a grey IR frame."""
        from facilitator_bingo.perception.files import load_frame

        return load_frame(Path(path), ir=ir)

    def state_reader(self, *, materials: Path | None = None, seed: int = 0) -> StateReader:
        """A card reader for the teams in ``materials`` (a folder or its ``cards.json``).

        Without ``materials`` it reads the cards of all six teams; ``seed`` plays no part, as
        the cards' fiducials do not depend on it.
        """
        from facilitator_trivia.perception.manifest import load_manifest
        from facilitator_trivia.perception.reader import AnswerCardReader

        if seed < 0:
            raise FacilitatorError(f"--seed must be 0 or more, got {seed}")
        if materials is None:
            return AnswerCardReader()
        return AnswerCardReader.from_manifest(load_manifest(Path(materials)))

    def request_detector(
        self, *, seats: Path | None = None, players: int | None = None
    ) -> RequestDetector:
        """Bingo's help-request detector for ``players`` teams' seats (see Bingo's hooks).

        ``seats`` is a seat map saved as JSON or an IR calibration frame; without it, Bingo's
        room layout for ``players`` teams (four by default), as :class:`TriviaRoom` draws it.
        """
        from facilitator_bingo.perception.hooks import BingoPerception

        return BingoPerception().request_detector(seats=seats, players=players)

    def room_renderer(self, *, players: int) -> "TriviaRoom":
        """Camera and IR frames of a simulated room of ``players`` teams."""
        from facilitator_trivia.perception.room import TriviaRoom

        return TriviaRoom(players)

    def identity_recognizer(self) -> IdentityRecognizer | None:
        """None: a team's cards identify it."""
        return None

    def material_owner(self, material_id: str, observation: TriviaObservation) -> str | None:
        """The team user holding card ``material_id``: ``t2-C`` → ``t2``, if the observation
        has it."""
        from facilitator_trivia.perception.layout import parse_card_id

        parsed = parse_card_id(material_id)
        if parsed is None:
            return None
        user = team_user_id(parsed[0])
        return user if any(u.id == user for u in observation.users) else None

    def observe(
        self,
        observation: TriviaObservation,
        *,
        states: StateReading | None = None,
        requests: RequestReading | None = None,
    ) -> TriviaObservation:
        """``observation`` with what the cameras now show folded in, as Trivia reads it.

        With ``states``, a team whose card was read is ``answered`` (and, if the observation
        has ``answers``, its letter goes there, in seat order); one whose card was seen but
        not read is ``occluded``; one showing no card is ``thinking`` while a question is open
        (``question_open``) and ``waiting`` otherwise. Requests fold in as the core does.
        """
        from facilitator_trivia.perception.reader import ANSWERED

        folded = super().observe(observation, requests=requests)
        if states is None:
            return folded
        read: dict[str, MaterialReading] = {}
        for found in states.materials:
            owner = self.material_owner(found.material_id, folded)
            if owner is not None:
                read[owner] = found
        idle = "thinking" if getattr(folded, "question_open", False) else "waiting"
        users, letters = [], []
        for user in folded.users:
            card = read.get(user.id)
            letter = getattr(card, "letter", None) if card is not None else None
            if card is None:  # no card in view: the camera cannot tell "none held" apart
                state = idle
            elif letter is None:
                state = OCCLUDED
            else:
                state = ANSWERED
            users.append(user.model_copy(update={"activity_state": state}))
            letters.append(letter if state == ANSWERED else None)
        update: dict[str, object] = {"users": tuple(users)}
        if "answers" in type(folded).model_fields:
            update["answers"] = tuple(letters)
        return folded.model_copy(update=update)
