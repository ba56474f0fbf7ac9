"""The JSON manifest written beside a session's printed answer cards.

One file, ``cards.json``, lists every card: its id, team, letter, PNG and the ids and pixel
corners of its fiducials, so any program can tell which card a photo shows without knowing
how the cards were drawn.
"""

import json
import re
from pathlib import Path
from typing import Final, Literal, Self

from pydantic import Field, TypeAdapter, model_validator

from facilitator.errors import DataFileError
from facilitator.jsonio import atomic_write_text, read_json_model
from facilitator.models import FrozenModel
from facilitator_trivia.perception import layout

MANIFEST_FORMAT: Final = "facilitator-trivia.cards"
MANIFEST_VERSION: Final = 1
#: The manifest's file name in a materials folder.
MANIFEST_NAME: Final = "cards.json"

Point2 = tuple[float, float]
Letter = Literal["A", "B", "C", "D"]


class Fiducial(FrozenModel):
    """An ArUco marker printed on a card: its id and its corners (TL, TR, BR, BL) in pixels."""

    corner: Literal["top_left", "top_right", "bottom_right", "bottom_left"]
    id: int = Field(ge=0)
    points: tuple[Point2, Point2, Point2, Point2]


class AnswerCard(FrozenModel):
    """One printed answer card: which team's, which letter, its PNG and its fiducials."""

    card_id: str
    team: int = Field(ge=1, le=layout.MAX_TEAMS)
    letter: Letter
    image: str
    fiducials: tuple[Fiducial, Fiducial, Fiducial, Fiducial]

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        if self.card_id != layout.card_id(self.team, self.letter):
            raise ValueError(
                f"card {self.card_id!r} must be named {layout.card_id(self.team, self.letter)!r}"
            )
        card_slot = layout.slot(self.team, self.letter)
        for index, fiducial in enumerate(self.fiducials):
            wanted = layout.marker_id(card_slot, index)
            if fiducial.corner != layout.CORNERS[index] or fiducial.id != wanted:
                raise ValueError(
                    f"{self.card_id}: fiducial {index} must be the {layout.CORNERS[index]} "
                    f"marker with id {wanted}, got {fiducial.corner} with id {fiducial.id}"
                )
        return self

    @property
    def slot(self) -> int:
        """The card's slot (see :func:`facilitator_trivia.perception.layout.slot`)."""
        return layout.slot(self.team, self.letter)


class CardsManifest(FrozenModel):
    """Everything a reader needs to know about one session's answer cards."""

    format: Literal["facilitator-trivia.cards"] = MANIFEST_FORMAT
    version: Literal[1] = MANIFEST_VERSION
    seed: int = Field(ge=0)
    teams: int = Field(ge=layout.MIN_TEAMS, le=layout.MAX_TEAMS)
    dpi: int = Field(gt=0)
    width: int = Field(gt=0)
    height: int = Field(gt=0)
    dictionary: Literal["DICT_4X4_250"] = layout.ARUCO_DICTIONARY
    cards: tuple[AnswerCard, ...]

    @model_validator(mode="after")
    def _complete(self) -> Self:
        wanted = [
            layout.card_id(t, letter) for t in range(1, self.teams + 1) for letter in layout.LETTERS
        ]
        got = [card.card_id for card in self.cards]
        if got != wanted:
            raise ValueError(
                f"cards must be the {len(wanted)} cards of {self.teams} teams in order "
                f"({wanted[0]} … {wanted[-1]}), got {', '.join(got) or 'none'}"
            )
        return self

    def card(self, card_id: str) -> AnswerCard | None:
        """The card named ``card_id``, or None."""
        return next((c for c in self.cards if c.card_id == card_id), None)


MANIFEST_ADAPTER: TypeAdapter[CardsManifest] = TypeAdapter(CardsManifest)
# A list holding only numbers: a point.
_NUMBER_LIST = re.compile(r"\[\s*([-+0-9.eE,\s]+?)\s*\]")


def manifest_json(manifest: CardsManifest) -> str:
    """The manifest as indented JSON with each point on one line."""
    text = json.dumps(manifest.model_dump(mode="json"), indent=1)
    return _NUMBER_LIST.sub(
        lambda m: "[" + ", ".join(p.strip() for p in m.group(1).split(",")) + "]", text
    )


def save_manifest(manifest: CardsManifest, path: Path) -> None:
    """Write a manifest as JSON, atomically."""
    atomic_write_text(Path(path), manifest_json(manifest) + "\n")


def load_manifest(path: Path) -> CardsManifest:
    """Read a manifest file, or the ``cards.json`` of a materials folder.

    A missing or bad file raises one :class:`DataFileError` naming the file and field.
    """
    path = Path(path)
    if path.is_dir():
        # Anything else by that name (a FIFO, a folder) is refused by the reader, unopened.
        if not (path / MANIFEST_NAME).exists():
            raise DataFileError(
                f"{path}: holds no {MANIFEST_NAME}; write the answer cards with "
                f"'facilitator materials trivia -o {path}'"
            )
        path = path / MANIFEST_NAME
    return read_json_model(path, MANIFEST_ADAPTER, "Trivia card manifest")
