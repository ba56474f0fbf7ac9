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
import json
import os
from collections.abc import Mapping, Sequence
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Final, Literal

from pydantic import Field, ValidationError, field_validator

from facilitator.errors import FacilitatorError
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


def _row_problems(path: Path, row: int, exc: ValidationError) -> list[str]:
    lines = []
    for error in exc.errors():
        name = str(error["loc"][0]) if error["loc"] else "row"
        got = error.get("input")
        given = "is missing" if got is None else f"is {got!r}"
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
    reader = csv.DictReader(text.splitlines())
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
        fields = {(k or "").strip().lower(): v for k, v in line.items() if k is not None}
        if any(v for v in fields.values()):  # blank lines are no questions
            rows.append((number, fields))
    return rows


def _json_rows(path: Path, text: str) -> list[tuple[int, Mapping[str, object]]]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise FacilitatorError(
            f"{path}: row {exc.lineno}: not valid JSON ({exc.msg}); fix the file"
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
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise FacilitatorError(f"{path}: no such question file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FacilitatorError(f"{path}: cannot read the question file ({exc})") from None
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
