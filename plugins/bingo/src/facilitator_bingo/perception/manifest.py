"""The JSON manifest written beside each printed card, and how to read a folder of them.

A manifest says which card a PNG is (identifier, session seed, slot), its 5×5 numbers, and
where its cells and fiducials are in the PNG's pixels, so any program can map a photo of the
card back to its numbers without knowing how the card was drawn.
"""

import json
import re
from pathlib import Path
from typing import Final, Literal, Self

from pydantic import Field, TypeAdapter, model_validator

from facilitator.errors import DataFileError
from facilitator.jsonio import atomic_write_text, parse_json_model, read_bytes, read_json_model
from facilitator.models import FrozenModel
from facilitator_bingo.perception.layout import ARUCO_DICTIONARY, CORNERS, Corner, marker_id
from facilitator_bingo.rules import SIZE, Card

MANIFEST_FORMAT: Final = "facilitator-bingo.card"
MANIFEST_VERSION: Final = 1
#: Manifest file name for a card PNG: ``card-3.png`` → ``card-3.json``.
MANIFEST_SUFFIX = ".json"

Point2 = tuple[float, float]


class CellBox(FrozenModel):
    """One cell of the grid: its number and its rectangle in the PNG, in pixels."""

    row: int = Field(ge=0, lt=SIZE)
    column: int = Field(ge=0, lt=SIZE)
    number: int = Field(ge=1, le=75)
    x: int
    y: int
    width: int = Field(gt=0)
    height: int = Field(gt=0)


class Fiducial(FrozenModel):
    """An ArUco marker printed on the card: its id and its corners (TL, TR, BR, BL) in pixels."""

    corner: Corner
    id: int = Field(ge=0)
    points: tuple[Point2, Point2, Point2, Point2]


class CardManifest(FrozenModel):
    """Everything a reader needs to know about one printed card."""

    format: Literal["facilitator-bingo.card"] = MANIFEST_FORMAT
    version: Literal[1] = MANIFEST_VERSION
    card_id: str
    seed: int
    slot: int = Field(ge=0)
    image: str
    dpi: int = Field(gt=0)
    width: int = Field(gt=0)
    height: int = Field(gt=0)
    cell_pixels: int = Field(gt=0)
    numbers: tuple[tuple[int, ...], ...]
    dictionary: Literal["DICT_4X4_250"] = ARUCO_DICTIONARY
    fiducials: tuple[Fiducial, Fiducial, Fiducial, Fiducial]
    cells: tuple[CellBox, ...]

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        if len(self.numbers) != SIZE or any(len(row) != SIZE for row in self.numbers):
            raise ValueError(f"numbers must be {SIZE} rows of {SIZE}")
        if len(self.cells) != SIZE * SIZE:
            raise ValueError(f"cells must list all {SIZE * SIZE} cells, got {len(self.cells)}")
        for cell in self.cells:
            if self.numbers[cell.row][cell.column] != cell.number:
                raise ValueError(
                    f"cell ({cell.row}, {cell.column}) holds {cell.number} but numbers say "
                    f"{self.numbers[cell.row][cell.column]}"
                )
        for index, fiducial in enumerate(self.fiducials):
            if fiducial.corner != CORNERS[index] or fiducial.id != marker_id(self.slot, index):
                raise ValueError(
                    f"fiducial {index} must be the {CORNERS[index]} marker with id "
                    f"{marker_id(self.slot, index)}, got {fiducial.corner} with id {fiducial.id}"
                )
        return self

    @property
    def card(self) -> Card:
        """The card as the rules see it."""
        return Card(card_id=self.card_id, rows=self.numbers)


MANIFEST_ADAPTER: TypeAdapter[CardManifest] = TypeAdapter(CardManifest)
_CARD_FILE = re.compile(r"^card-\d+\.json$")
# A list holding only numbers: a row of the card, or a point.
_NUMBER_LIST = re.compile(r"\[\s*([-+0-9.eE,\s]+?)\s*\]")


def manifest_json(manifest: CardManifest) -> str:
    """The manifest as indented JSON with each list of numbers on one line."""
    text = json.dumps(manifest.model_dump(mode="json"), indent=1)
    return _NUMBER_LIST.sub(_one_line, text)


def _one_line(match: re.Match[str]) -> str:
    return "[" + ", ".join(part.strip() for part in match.group(1).split(",")) + "]"


def save_manifest(manifest: CardManifest, path: Path) -> None:
    """Write a manifest as JSON, atomically."""
    atomic_write_text(Path(path), manifest_json(manifest) + "\n")


def load_manifest(path: Path) -> CardManifest:
    """Read one manifest; a bad file raises :class:`DataFileError` naming file and field."""
    return read_json_model(Path(path), MANIFEST_ADAPTER, "card manifest")


def load_manifests(folder: Path) -> tuple[CardManifest, ...]:
    """Every card manifest in ``folder``, in slot order; one session, no slot twice."""
    if not folder.is_dir():
        raise DataFileError(f"{folder}: no such folder of printed cards")
    manifests = []
    for path in sorted(folder.glob(f"*{MANIFEST_SUFFIX}")):
        # Read as every data file is (a FIFO among them must not block), and parsed from
        # these bytes, so the file is opened once.
        raw = read_bytes(path, "a card manifest file")
        if MANIFEST_FORMAT.encode() in raw or _CARD_FILE.match(path.name):
            manifests.append(parse_json_model(path, raw, MANIFEST_ADAPTER, "card manifest"))
        # Other JSON files (a seat map, say) may share the folder.
    if not manifests:
        raise DataFileError(
            f"{folder}: holds no card manifests; write them with "
            f"'facilitator materials bingo -o {folder}'"
        )
    seeds = sorted({m.seed for m in manifests})
    if len(seeds) > 1:
        raise DataFileError(
            f"{folder}: holds cards of several sessions (seeds {', '.join(map(str, seeds))}); "
            "keep one session per folder"
        )
    slots = [m.slot for m in manifests]
    twice = sorted({s for s in slots if slots.count(s) > 1})
    if twice:
        raise DataFileError(f"{folder}: two manifests describe slot {twice[0]}")
    return tuple(sorted(manifests, key=lambda m: m.slot))
