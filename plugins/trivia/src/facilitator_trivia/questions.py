"""Trivia's question banks: the one shipped with the plugin, and staff's own from a file.

A bank is a CSV or JSON file of rows with the fields ``question``, ``a``, ``b``, ``c``, ``d``
(the four options), ``answer`` (the letter of the right option), ``hint`` and, optionally,
``fact`` (a fun fact the robot tells after the round) and ``id``. A CSV file has these as
its header line; a JSON file is a list of objects with these keys. Every bad row is reported
at once, one line each, naming the file, the row and the field and saying what to do, so
staff fix their spreadsheet in one pass.

Which bank a game uses: :func:`bank_from_environment` reads the file named by the
environment variable ``FACILITATOR_TRIVIA_QUESTIONS``, or the shipped bank when it is unset —
the core's commands take no activity options, so the variable reaches ``facilitator demo``,
``experiment``, ``facilitate`` and ``teach`` alike. The plugin reads it when the activity is
first asked for, so a bad file stops a command before it starts; code that builds
:class:`~facilitator_trivia.activity.TriviaActivity` itself may pass a bank instead.
``facilitator trivia-questions FILE`` checks a file without playing.
"""

import csv
import io
import json
import os
import sys
from collections.abc import Mapping, Sequence
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Final, Literal

from pydantic import Field, ValidationError, field_validator

from facilitator.errors import FacilitatorError
from facilitator.jsonio import nesting_depth, read_bytes
from facilitator.models import FrozenModel

#: The environment variable that names staff's own question file.
QUESTIONS_ENV: Final = "FACILITATOR_TRIVIA_QUESTIONS"
LETTERS: Final = ("A", "B", "C", "D")
#: The fields a row may have; the first eight are the columns staff's files use.
FIELDS: Final = ("question", "a", "b", "c", "d", "answer", "hint", "fact", "id")
_REQUIRED: Final = ("question", "a", "b", "c", "d", "answer", "hint")

Letter = Literal["A", "B", "C", "D"]


class Question(FrozenModel):
    """One multiple-choice question: four options A–D, the right letter, a hint, a fun fact."""

    id: str
    question: str
    options: tuple[str, str, str, str]
    answer: Letter
    hint: str
    fact: str | None = None

    def option(self, letter: str) -> str:
        """The text of option ``letter``."""
        return self.options[LETTERS.index(letter)]

    @property
    def answer_text(self) -> str:
        """The right option as the robot says it: "C, Mars"."""
        return f"{self.answer}, {self.option(self.answer)}"


class _Row(FrozenModel):
    """A row of a staff file as written, checked field by field."""

    question: str = Field(min_length=1)
    a: str = Field(min_length=1)
    b: str = Field(min_length=1)
    c: str = Field(min_length=1)
    d: str = Field(min_length=1)
    answer: Letter
    hint: str = Field(min_length=1)
    fact: str | None = None
    id: str | None = None

    @field_validator("*", mode="before")
    @classmethod
    def _strip(cls, value: object) -> object:
        # Spreadsheets pad cells and write "b" for "B"; an empty optional cell means none.
        if isinstance(value, str):
            try:
                value.encode("utf-8")
            except UnicodeEncodeError:  # a lone surrogate, which JSON's \udXXX can write
                raise ValueError("not text the robot can say or a file can hold") from None
            value = value.strip()
            return value or None
        return value

    @field_validator("answer", mode="before")
    @classmethod
    def _upper(cls, value: object) -> object:
        return value.upper() if isinstance(value, str) else value


_WHAT_TO_DO: Final = {
    "question": "write the question",
    "a": "write option A",
    "b": "write option B",
    "c": "write option C",
    "d": "write option D",
    "answer": "write the letter of the right option: A, B, C or D",
    "hint": "write a hint the robot can give a team that asks",
    "fact": "write a fun fact or leave the cell empty",
    "id": "write a short id or leave the cell empty",
}


#: How much of a bad cell a problem shows.
_SHOWN: Final = 60
#: Where csv puts the cells of a row beyond the header's columns.
_BEYOND: Final = " beyond"
#: Question files are a list of objects; nothing deeper is a question.
_MAX_DEPTH: Final = 8


def _row_problems(path: Path, row: int, exc: ValidationError) -> list[str]:
    lines = []
    for error in exc.errors():
        name = str(error["loc"][0]) if error["loc"] else "row"
        got = error.get("input")
        shown = repr(got)
        if len(shown) > _SHOWN:  # a cell pasted whole into another would fill the screen
            shown = f"{shown[: _SHOWN - 1]}…"
        given = "is missing" if got is None else f"is {shown}"
        todo = _WHAT_TO_DO.get(name, "remove it")
        lines.append(f"{path}: row {row}: field {name!r} {given}; {todo}")
    return lines


def parse_rows(
    path: Path, rows: Sequence[tuple[int, Mapping[str, object]]]
) -> tuple[Question, ...]:
    """Questions from ``(row number, fields)`` pairs; every bad row named in one error."""
    problems: list[str] = []
    questions: list[Question] = []
    for number, fields in rows:
        beyond = fields.get(_BEYOND)
        if isinstance(beyond, list):
            # An unquoted comma splits a cell in two and shifts the rest: no cell can be trusted.
            problems.append(
                f"{path}: row {number}: {len(beyond)} more cell{'s' if len(beyond) != 1 else ''}"
                " than the header has columns; put a cell that holds a comma in double quotes"
            )
            continue
        unknown = sorted(k for k in fields if k not in FIELDS)
        if unknown:
            problems.append(
                f"{path}: row {number}: unknown field {', '.join(map(repr, unknown))}; "
                f"the fields are {', '.join(FIELDS)}"
            )
            continue
        try:
            row = _Row.model_validate(dict(fields))
        except ValidationError as exc:
            problems += _row_problems(path, number, exc)
            continue
        questions.append(
            Question(
                id=row.id or f"row-{number}",
                question=row.question,
                options=(row.a, row.b, row.c, row.d),
                answer=row.answer,
                hint=row.hint,
                fact=row.fact,
            )
        )
    if problems:
        raise FacilitatorError(
            f"{len(problems)} problem{'s' if len(problems) != 1 else ''} in the question "
            "file:\n" + "\n".join(problems)
        )
    if not questions:
        raise FacilitatorError(f"{path}: no questions; add at least one row")
    return tuple(questions)


def _csv_rows(path: Path, text: str) -> list[tuple[int, Mapping[str, object]]]:
    # As the csv module asks (newline=""): a line break inside a quoted cell stays in it.
    reader = csv.DictReader(io.StringIO(text, newline=""), restkey=_BEYOND)
    try:
        return _read_csv(path, reader)
    except csv.Error as exc:  # a cell beyond the csv module's limit, a stray quote
        # The error comes before the reader counts the line it was reading.
        raise FacilitatorError(
            f"{path}: row {reader.line_num + 1}: not a CSV row the file can be read by ({exc}); "
            "fix the row, or save the sheet as CSV again"
        ) from None


def _read_csv(path: Path, reader: csv.DictReader) -> list[tuple[int, Mapping[str, object]]]:
    header = [h.strip().lower() for h in reader.fieldnames or ()]
    missing = [f for f in _REQUIRED if f not in header]
    if missing:
        raise FacilitatorError(
            f"{path}: row 1: the header lacks {', '.join(missing)}; the first line must name "
            f"the columns {', '.join(_REQUIRED)} (and optionally fact, id)"
        )
    rows: list[tuple[int, Mapping[str, object]]] = []
    for line in reader:
        # The header is row 1, as a spreadsheet numbers it.
        number = reader.line_num
        fields = {k if k == _BEYOND else (k or "").strip().lower(): v for k, v in line.items()}
        if not any(cell.strip() for cell in fields.get(_BEYOND) or ()):
            fields.pop(_BEYOND, None)  # empty cells past the last column, as sheets save them
        if any(v for v in fields.values()):  # blank lines are no questions
            rows.append((number, fields))
    return rows


def _json_rows(path: Path, text: str) -> list[tuple[int, Mapping[str, object]]]:
    # Refused unparsed: Python's parser recurses once for every level.
    depth = nesting_depth(text.encode("utf-8"))
    if depth > _MAX_DEPTH:
        raise FacilitatorError(
            f"{path}: JSON nested {depth} deep; a question file is a list of questions, "
            "each an object of text fields"
        )
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise FacilitatorError(
            f"{path}: row {exc.lineno}: not valid JSON ({exc.msg}); fix the file"
        ) from None
    except ValueError:  # an integer of more digits than Python reads
        raise FacilitatorError(
            f"{path}: a number of more than {sys.get_int_max_str_digits()} digits; a question "
            "file holds text"
        ) from None
    if not isinstance(data, list):
        raise FacilitatorError(f"{path}: row 1: expected a list of questions, one object each")
    rows: list[tuple[int, Mapping[str, object]]] = []
    for number, item in enumerate(data, start=1):
        if not isinstance(item, dict):
            raise FacilitatorError(
                f"{path}: row {number}: expected an object with the fields "
                f"{', '.join(_REQUIRED)}; got {type(item).__name__}"
            )
        rows.append((number, item))
    return rows


def load_bank(path: Path | str) -> tuple[Question, ...]:
    """The questions of a CSV or JSON file; :class:`FacilitatorError` naming every bad row."""
    path = Path(path)
    # Read as every data file is: a FIFO or a device in its place is refused, never waited on.
    raw = read_bytes(path, "a question file (CSV or JSON)")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FacilitatorError(
            f"{path}: is not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return parse_rows(path, _csv_rows(path, text))
    if suffix == ".json":
        return parse_rows(path, _json_rows(path, text))
    raise FacilitatorError(f"{path}: a question file must end in .csv or .json")


@cache
def default_bank() -> tuple[Question, ...]:
    """The bank shipped with the plugin: questions written for this project."""
    source = resources.files("facilitator_trivia").joinpath("data/questions.json")
    path = Path(str(source))
    return parse_rows(path, _json_rows(path, source.read_text(encoding="utf-8")))


def bank_from_environment() -> tuple[Question, ...]:
    """Staff's bank named by ``FACILITATOR_TRIVIA_QUESTIONS``, else the shipped one."""
    named = os.environ.get(QUESTIONS_ENV, "").strip()
    return load_bank(named) if named else default_bank()
