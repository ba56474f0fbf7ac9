"""The room file: layout, validation, goals, one-line errors, and ``facilitator room``."""

import argparse
import io
import json
import os
from pathlib import Path

import pytest

from facilitator.errors import FacilitatorError
from facilitator.memory import NavigationGoal
from facilitator.models import Point
from facilitator_hardware import cli_room
from facilitator_hardware.files import nesting_depth
from facilitator_hardware.navigation import Pose
from facilitator_hardware.room import (
    RoomFile,
    SeatPose,
    load_room,
    room_from_layout,
    save_room,
)

#: Where the simulated Bingo room seats four players.
LAYOUT = [Point(x=3.0, y=y) for y in (-1.5, -0.5, 0.5, 1.5)]


def one_line(exc: pytest.ExceptionInfo[BaseException]) -> str:
    text = str(exc.value)
    assert text and "\n" not in text
    return text


def room_json(**changes: object) -> dict:
    data = json.loads(room_from_layout(LAYOUT).model_dump_json())
    data.update(changes)
    return data


# --- the layout -----------------------------------------------------------------------------


def test_the_robot_stands_in_front_of_each_player_facing_them() -> None:
    room = room_from_layout(LAYOUT)
    assert room.front == Pose(x=0, y=0, yaw=0)
    assert room.frame == "map" and room.format == "facilitator.room" and room.version == 1
    assert [s.seat for s in room.seats] == [0, 1, 2, 3]
    assert [s.pose for s in room.seats] == [Pose(x=2.4, y=y, yaw=0) for y in (-1.5, -0.5, 0.5, 1.5)]


def test_the_layout_takes_seat_numbers_and_a_distance() -> None:
    room = room_from_layout(LAYOUT[:2], seats=[4, 7], beside=1.0)
    assert room.seat_numbers == (4, 7)
    assert room.seat_pose(7) == Pose(x=2.0, y=-0.5)
    with pytest.raises(FacilitatorError, match="2 locations but 1 seat"):
        room_from_layout(LAYOUT[:2], seats=[1])
    with pytest.raises(FacilitatorError, match="more than once"):
        room_from_layout(LAYOUT[:2], seats=[1, 1])


# --- goals ----------------------------------------------------------------------------------


def test_goals_become_poses_and_a_missing_seat_is_refused() -> None:
    room = room_from_layout(LAYOUT)
    assert room.goal_pose(NavigationGoal(kind="front")) == room.front
    assert room.goal_pose(NavigationGoal(kind="seat", seat=2, user="p3")) == Pose(x=2.4, y=0.5)
    with pytest.raises(FacilitatorError) as exc:
        room.goal_pose(NavigationGoal(kind="seat", seat=5), source="room.json")
    text = one_line(exc)
    assert text.startswith("seat 5 is not in room.json (it has seats 0, 1, 2, 3)")
    assert "calibrate it with 'facilitator room" in text
    with pytest.raises(FacilitatorError, match="names no seat"):
        room.goal_pose(NavigationGoal(kind="seat"))


def test_where_names_a_pose_for_staff() -> None:
    room = RoomFile(
        front=Pose(x=0, y=0),
        seats=(SeatPose(seat=0, pose=Pose(x=2, y=0), label="by the window"),
               SeatPose(seat=1, pose=Pose(x=2, y=1))),
    )  # fmt: skip
    assert room.where(Pose(x=0, y=0)) == "the front of the room"
    assert room.where(Pose(x=2, y=0)) == "seat 0 (by the window)"
    assert room.where(Pose(x=2, y=1)) == "seat 1"
    assert room.where(Pose(x=5, y=5)).startswith("x=5.00 m")


# --- files ----------------------------------------------------------------------------------


def test_a_room_file_round_trips(tmp_path: Path) -> None:
    room = room_from_layout(LAYOUT, note="measured")
    path = tmp_path / "room.json"
    save_room(path, room)
    assert load_room(path) == room
    assert json.loads(path.read_text())["format"] == "facilitator.room"


def test_saving_never_replaces_a_file_without_force(tmp_path: Path) -> None:
    path = tmp_path / "room.json"
    path.write_text("keep me")
    with pytest.raises(FacilitatorError) as exc:
        save_room(path, room_from_layout(LAYOUT))
    assert "already exists; pass --force" in one_line(exc)
    assert path.read_text() == "keep me"
    save_room(path, room_from_layout(LAYOUT), force=True)
    assert load_room(path) == room_from_layout(LAYOUT)


def test_saving_refuses_a_folder_or_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    for target in (tmp_path, fifo):
        with pytest.raises(FacilitatorError) as exc:
            save_room(target, room_from_layout(LAYOUT), force=True)
        assert "is not a regular file" in one_line(exc)
    assert fifo.is_fifo()


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("", "empty file"),
        ("{", "not valid JSON at line 1 column 2"),
        (json.dumps(room_json(format="facilitator.policy")), "format: Input should be"),
        (json.dumps(room_json(version=2)), "version: Input should be 1"),
        (json.dumps(room_json(colour="red")), "colour: Extra inputs are not permitted"),
        (json.dumps(room_json(seats=[])), "seats: Tuple should have at least 1 item"),
        (json.dumps(room_json(front={"x": 0})), "front.y: Field required"),
        (
            json.dumps(room_json()).replace('"seat": 3', '"seat": 2'),
            "seat 2 appears more than once",
        ),
        (
            json.dumps(room_json()).replace('"seat": 3', '"seat": -3'),
            "seats[3].seat: Input should be greater than or equal to 0",
        ),
        (
            '{"format": "facilitator.room", "front": {"x": NaN, "y": 0}}',
            "front.x: Input should be a finite",
        ),
        ('{"front": {"x": 0, "y": Infinity}}', "front.y: Input should be a finite"),
        ('{"front": {"x": 1e999, "y": 0}}', "front.x: Input should be a finite"),
        ("[" * 50 + "]" * 50, "nested 50 deep"),
    ],
)
def test_bad_room_files_are_one_line_naming_file_and_field(
    tmp_path: Path, content: str, words: str
) -> None:
    path = tmp_path / "room.json"
    path.write_text(content)
    with pytest.raises(FacilitatorError) as exc:
        load_room(path)
    text = one_line(exc)
    assert text.startswith(f"{path}: ") and words in text, text


def test_missing_folder_and_fifo_paths_are_refused(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    for path, words in [
        (tmp_path / "missing.json", "not found"),
        (tmp_path, "is a folder"),
        (fifo, "is not a regular file"),
    ]:
        with pytest.raises(FacilitatorError) as exc:
            load_room(path)
        assert words in one_line(exc)


def test_nesting_depth_ignores_brackets_in_strings() -> None:
    assert nesting_depth(b'{"a": [1, {"b": "[[[[\\"{{"}]}') == 3
    assert nesting_depth(b"3") == 0


# --- facilitator room -----------------------------------------------------------------------


def room_command(argv: list[str]) -> int:
    """Run ``facilitator room`` from its own parser, as the CLI would."""
    parser = argparse.ArgumentParser(prog="facilitator")
    cli_room.add_parser(parser.add_subparsers(dest="command"))
    return cli_room.run(parser.parse_args(["room", *argv]))


def test_room_writes_the_activity_layout(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = tmp_path / "room.json"
    assert room_command(["bingo", "--players", "3", "-o", str(path)]) == 0
    room = load_room(path)
    assert room.seat_numbers == (0, 1, 2)
    assert [s.pose for s in room.seats] == [Pose(x=2.4, y=y) for y in (-1.0, 0.0, 1.0)]
    assert room.note == "bingo layout for 3 players"
    assert f"{path}: 3 seats" in capsys.readouterr().out
    with pytest.raises(FacilitatorError, match="already exists; pass --force"):
        room_command(["bingo", "--players", "3", "-o", str(path)])
    assert room_command(["bingo", "--players", "2", "-o", str(path), "--force"]) == 0
    assert load_room(path).seat_numbers == (0, 1)


def test_room_measure_asks_seat_by_seat(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO("\n3.5 -1.2\n\n"))
    path = tmp_path / "room.json"
    assert room_command(["bingo", "--players", "3", "-o", str(path), "--measure"]) == 0
    room = load_room(path)
    assert [s.pose for s in room.seats] == [
        Pose(x=2.4, y=-1.0), Pose(x=2.9, y=-1.2), Pose(x=2.4, y=1.0)
    ]  # fmt: skip
    assert room.note == "bingo layout for 3 players; seats 1 measured by staff"
    assert "seat 1 [3 0]: " in capsys.readouterr().out


@pytest.mark.parametrize(
    ("answers", "words"),
    [
        ("3\n", "seat 0: '3' is not a position"),
        ("1 2 3\n", "is not a position"),
        ("nan 1\n", "is not a position"),
        ("a b\n", "is not a position"),
        ("\n", "no answer for seat 1: the input ended"),
    ],
)
def test_room_measure_refuses_bad_answers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, answers: str, words: str
) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO(answers))
    path = tmp_path / "room.json"
    with pytest.raises(FacilitatorError) as exc:
        room_command(["bingo", "--players", "2", "-o", str(path), "--measure"])
    assert words in one_line(exc)
    assert not path.exists()


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["bingo", "--players", "0"], "--players must be at least 1"),
        (["bingo", "--beside", "0"], "--beside must be more than 0"),
        (["bingo", "--beside", "nan"], "--beside must be more than 0"),
        (["no-such-activity"], "no-such-activity"),
    ],
)
def test_room_refuses_bad_options(tmp_path: Path, argv: list[str], words: str) -> None:
    with pytest.raises(FacilitatorError) as exc:
        room_command([*argv, "-o", str(tmp_path / "room.json")])
    assert words in one_line(exc)


def test_room_through_the_facilitator_command(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    from facilitator.cli.main import main

    path = tmp_path / "room.json"
    assert main(["room", "bingo", "--players", "4", "-o", str(path)]) == 0
    assert load_room(path).seat_numbers == (0, 1, 2, 3)
    assert main(["room", "bingo", "--players", "4", "-o", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "already exists; pass --force" in err
