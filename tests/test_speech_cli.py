"""``facilitator listen``: one JSON line per utterance of real espeak-ng recordings, and one
clear line (exit 2) for a bad recording, a bad option or a missing microphone."""

import json

import numpy as np
import pytest
from test_speech_audio import write_wav
from test_speech_recognizer import espeak

from facilitator.cli.main import main
from facilitator.speech.audio import read_wav


def listen(capsys, *args: str) -> tuple[int, list[dict], str]:
    """Run ``facilitator listen``; its exit code, JSON lines and standard error."""
    code = main(["listen", *args])
    out, err = capsys.readouterr()
    return code, [json.loads(line) for line in out.splitlines()], err


def test_each_recording_gives_a_line_with_what_was_heard_and_understood(tmp_path, capsys):
    command = espeak(tmp_path, "go to player two")
    chatter = espeak(tmp_path, "what a lovely day it is today")
    yes = espeak(tmp_path, "yes")
    code, lines, err = listen(capsys, "bingo", "--wav", str(command), str(chatter), str(yes))
    assert code == 0, err
    assert [line["source"] for line in lines] == [str(command), str(chatter), str(yes)]
    first, second, third = lines
    assert first["text"] == "go to player two" and first["understood"]
    assert first["command"] == {"behavior": "navigate_to_user", "target": "p2"}
    assert first["control"] is None
    assert second["command"] is None and second["control"] is None and not second["understood"]
    assert third["control"] == "yes" and third["command"] is None
    for line in lines:
        assert 0 <= line["confidence"] <= 1 and line["decode_ms"] > 0
        assert set(line) >= {"text", "command", "confidence", "decode_ms", "start_s", "end_s"}


def test_one_recording_with_several_commands_gives_a_line_each(tmp_path, capsys):
    parts = [read_wav(espeak(tmp_path, text)) for text in ("call a number", "tell a joke")]
    gap = np.zeros(16000, np.int16)
    path = write_wav(tmp_path / "two.wav", np.concatenate([parts[0], gap, parts[1], gap]), 16000)
    code, lines, _ = listen(capsys, "bingo", "--wav", str(path))
    assert code == 0
    assert [line["command"]["behavior"] for line in lines] == ["call_number", "joke"]
    assert lines[0]["end_s"] <= lines[1]["start_s"]


def test_the_session_players_names_are_listened_for(tmp_path, capsys):
    path = espeak(tmp_path, "celebrate siobhan")
    code, lines, err = listen(
        capsys, "bingo", "--names", "Siobhan,Bob", "--pronounce", "siobhan=SH AH V AO N",
        "--wav", str(path),
    )  # fmt: skip
    assert code == 0, err
    assert lines[0]["command"] == {"behavior": "celebrate", "target": "p1"}


def test_silence_is_reported_not_printed(tmp_path, capsys):
    path = write_wav(tmp_path / "quiet.wav", np.zeros(16000, np.int16), 16000)
    code, lines, err = listen(capsys, "bingo", "--wav", str(path))
    assert code == 0 and lines == []
    assert f"{path}: no speech heard" in err


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--wav", "missing.wav"], "missing.wav: no such file"),
        (["--names", "Ann,Bob", "--players", "3", "--wav", "x.wav"], "2 names for 3 players"),
        (["--pronounce", "siobhan", "--wav", "x.wav"], "write WORD=PHONES"),
        (["--pronounce", "zed=Q Q", "--wav", "x.wav"], "unknown phones Q"),
        (["--min-confidence", "2", "--wav", "x.wav"], "between 0 and 1"),
        (["--device", "4242"], "no microphone"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch, args, expected):
    monkeypatch.chdir(tmp_path)
    write_wav(tmp_path / "x.wav", np.zeros(1600, np.int16), 16000)
    code, lines, err = listen(capsys, "bingo", *args)
    assert code == 2 and lines == []
    assert expected in err and err.count("\n") == 1 and "Traceback" not in err


def test_an_unknown_activity_is_one_line(capsys):
    code, _, err = listen(capsys, "chess", "--wav", "x.wav")
    assert code == 2 and "chess" in err and err.count("\n") == 1
