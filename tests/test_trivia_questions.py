"""Trivia's question banks: the shipped one, staff's CSV and JSON files, and their errors."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from facilitator.errors import FacilitatorError
from facilitator_trivia.activity import TriviaActivity
from facilitator_trivia.questions import (
    QUESTIONS_ENV,
    bank_from_environment,
    default_bank,
    load_bank,
)

CLI = [sys.executable, "-m", "facilitator.cli.main"]
HEADER = "question,a,b,c,d,answer,hint,fact\n"


def run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*CLI, *args],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, **(env or {})},
    )


def test_the_shipped_bank_has_thirty_original_questions_with_hints_and_some_facts() -> None:
    bank = default_bank()
    assert len(bank) >= 30
    assert len({q.question for q in bank}) == len(bank)
    assert all(len(set(q.options)) == 4 and q.hint for q in bank)
    assert 0 < sum(q.fact is not None for q in bank) < len(bank)


def test_a_staff_csv_is_read_with_padding_and_small_letters_forgiven(tmp_path: Path) -> None:
    path = tmp_path / "ours.csv"
    path.write_text(
        HEADER + "Who sang Moon River first?, Audrey Hepburn ,Doris Day,Judy Garland,Peggy Lee, a ,"
        "She starred in Breakfast at Tiffany's.,\n\n"
        + 'Which river runs through Paris?,Thames,Seine,Danube,Tiber,B,"It starts with S.",'
        "It has 37 bridges.\n",
        encoding="utf-8",
    )
    first, second = load_bank(path)
    assert first.options[0] == "Audrey Hepburn" and first.answer == "A" and first.fact is None
    assert second.answer_text == "B, Seine" and second.fact == "It has 37 bridges."


def test_a_staff_json_file_is_read(tmp_path: Path) -> None:
    path = tmp_path / "ours.json"
    row = {
        "question": "2 + 2?",
        "a": "3",
        "b": "4",
        "c": "5",
        "d": "6",
        "answer": "B",
        "hint": "Even.",
    }
    path.write_text(json.dumps([row, {**row, "question": "1 + 1?", "id": "sum"}]))
    assert [q.id for q in load_bank(path)] == ["row-1", "sum"]


def test_every_bad_row_is_named_in_one_line_with_what_to_do(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(
        HEADER
        + "Fine question?,A1,B1,C1,D1,C,a hint,\n"
        + "No answer?,A1,B1,C1,D1,E,a hint,\n"
        + ",A1,B1,C1,D1,A,,\n",
        encoding="utf-8",
    )
    with pytest.raises(FacilitatorError) as caught:
        load_bank(path)
    lines = str(caught.value).splitlines()
    assert lines[0] == "3 problems in the question file:"
    assert lines[1] == (
        f"{path}: row 3: field 'answer' is 'E'; write the letter of the right option: A, B, C or D"
    )
    assert lines[2] == f"{path}: row 4: field 'question' is missing; write the question"
    assert lines[3].startswith(f"{path}: row 4: field 'hint' is missing; write a hint")


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("x.csv", "question,a,b\n", "row 1: the header lacks c, d, answer, hint"),
        ("x.json", "{", "row 1: not valid JSON"),
        ("x.json", '{"question": 1}', "expected a list of questions"),
        ("x.json", "[1]", "row 1: expected an object"),
        ("x.json", '[{"question": "q", "colour": "red"}]', "row 1: unknown field 'colour'"),
        ("x.json", "[]", "no questions; add at least one row"),
        ("x.txt", "", "must end in .csv or .json"),
    ],
)
def test_files_that_are_no_bank_say_what_to_do(tmp_path: Path, name, text, message) -> None:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(FacilitatorError, match=message):
        load_bank(path)


def test_a_missing_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(FacilitatorError, match=r"none\.csv: not found; give the path of a"):
        load_bank(tmp_path / "none.csv")


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    fifo = tmp_path / "questions.csv"
    os.mkfifo(fifo)
    with pytest.raises(FacilitatorError, match="not a regular file"):
        load_bank(fifo)


def test_text_that_is_not_utf8_is_one_error(tmp_path: Path) -> None:
    path = tmp_path / "questions.csv"
    path.write_bytes(b"question,a\n\xff\xfe,b\n")
    with pytest.raises(FacilitatorError, match="is not UTF-8 text"):
        load_bank(path)


def test_the_environment_chooses_the_bank(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "two.csv"
    path.write_text(HEADER + "Q1?,a,b,c,d,A,h,\nQ2?,a,b,c,d,B,h,fact\n")
    monkeypatch.delenv(QUESTIONS_ENV, raising=False)
    assert bank_from_environment() == default_bank()
    monkeypatch.setenv(QUESTIONS_ENV, str(path))
    observation = TriviaActivity().simulator().reset(seed=0, players=2)
    assert observation.rounds == 2
    assert TriviaActivity(default_bank()).simulator().reset(seed=0, players=2).rounds == 6


def test_commands_given_a_bad_bank_exit_2_with_one_line_per_bad_row(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(HEADER + "Q?,a,b,c,d,Z,h,\nQ2?,a,b,c,d,A,,\n")
    checked = run("trivia-questions", str(path))
    assert checked.returncode == 2 and "Traceback" not in checked.stderr
    lines = checked.stderr.strip().splitlines()
    assert lines[0] == "facilitator: error: 2 problems in the question file:"
    assert lines[1].startswith(f"{path}: row 2: field 'answer'")
    assert lines[2].startswith(f"{path}: row 3: field 'hint'")
    demo = run(
        "demo",
        "trivia",
        "--scripted",
        "-o",
        str(tmp_path / "g.jsonl"),
        env={QUESTIONS_ENV: str(path)},
    )
    assert demo.returncode == 2 and "Traceback" not in demo.stderr
    assert demo.stderr.strip().splitlines()[1:] == lines[1:]


def test_the_check_command_counts_a_good_file(tmp_path: Path) -> None:
    path = tmp_path / "good.csv"
    path.write_text(HEADER + "Q1?,a,b,c,d,A,h,\nQ2?,a,b,c,d,B,h,fact\n")
    result = run("trivia-questions", str(path))
    assert result.returncode == 0, result.stderr
    assert f"{path}: 2 questions, 1 with a fun fact" in result.stdout
