"""Choosing a staff member's voice profile: ``--voice`` on ``listen`` and ``teach``, and in the app.

The profiles are made for real without Debian's ``sphinxtrain``: a ``profile.json`` and an MLLR
transform in the text format ``mllr_solve`` writes and PocketSphinx's ``ps_mllr_read`` reads
(classes, streams, then per stream its length, the matrix A, the bias b and the variance
scale). The identity transform (A = I, b = 0, scale 1) leaves the model as it is, so a
recognizer with it must hear exactly what the standard model hears; a transform that moves
every mean must not. The wheel's en-us model keeps its 39 features as three streams of 13,
read here from its ``means`` header: a transform with one stream of 39 would crash the decoder,
and must be one line instead. The recordings are espeak-ng's, the decoder PocketSphinx's, and
the app is driven by Textual's Pilot with the recordings as its voice input.
"""

import asyncio
import contextlib
import json
import os
import struct
import subprocess
import sys
import threading
from pathlib import Path
from typing import Literal

import pytest
from test_speech_recognizer import espeak
from test_tui_staff import settle, start

from facilitator.cli.main import main
from facilitator.speech import enrol
from facilitator.tui.app import TeachingApp
from facilitator.tui.screens.demonstrate import DemonstrateScreen
from facilitator.tui.screens.dialogs import ConfirmDialog
from facilitator.tui.session import StartOptions
from facilitator.tui.voice import VoiceInput

pytestmark = pytest.mark.activity("bingo")

#: Commands said in the recordings, and what each must be heard as.
SAID = {"go to player two": ("navigate_to_user", "p2"), "greeting": ("greeting", None)}


def model_streams() -> list[int]:
    """The feature streams' lengths of the wheel's model, from its ``means`` header (after
    ``endhdr``: the byte-order mark, codebooks, streams, densities, then each length)."""
    data = (enrol.base_model() / "means").read_bytes()
    start = data.index(b"endhdr\n") + 7
    assert struct.unpack_from("<I", data, start)[0] == 0x11223344, "not little-endian"
    _, streams, _ = struct.unpack_from("<III", data, start + 4)
    return list(struct.unpack_from(f"<{streams}I", data, start + 16))


def transform(streams: list[int], bias: float = 0.0) -> str:
    """An MLLR transform of one class as ``mllr_solve`` writes it: A = I, b = ``bias``."""
    lines = ["1", str(len(streams))]
    for length in streams:
        lines.append(str(length))
        for row in range(length):
            lines.append(" ".join("1.000000" if row == k else "0.000000" for k in range(length)))
        lines.append(" ".join([f"{bias:f}"] * length))
        lines.append(" ".join(["1.0"] * length))
    return "\n".join(lines) + "\n"


def make_profile(
    root: Path, name: str, matrix: str | None = None, method: Literal["mllr", "map"] = "mllr"
) -> Path:
    """A profile folder ``root/name``: ``profile.json`` and the transform (identity by default)."""
    folder = root / name
    folder.mkdir(parents=True)
    profile = enrol.Profile(name=name, method=method, recordings=40, speech_s=120.0)
    (folder / enrol.PROFILE_FILE).write_text(profile.model_dump_json(indent=2) + "\n")
    if method == "mllr":
        (folder / "mllr_matrix").write_text(
            matrix if matrix is not None else transform(model_streams())
        )
    else:
        (folder / "model").mkdir()  # a MAP model PocketSphinx cannot load: no files in it
    return folder


@pytest.fixture(scope="module")
def audio(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("voice-profiles")


@pytest.fixture(scope="module")
def recordings(audio: Path) -> list[Path]:
    return [espeak(audio, said) for said in SAID]


def heard(out: str) -> list[dict]:
    """``listen``'s lines without the timings, which differ from run to run."""
    lines = [json.loads(line) for line in out.splitlines()]
    for line in lines:
        line.pop("decode_ms")
        line.pop("latency_ms", None)
    return lines


def one_line_error(capsys, code: int) -> str:
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("facilitator: error: "), err
    return err


# --- listen --voice ----------------------------------------------------------------------------


def test_the_wheels_model_keeps_three_streams_of_thirteen():
    assert model_streams() == [13, 13, 13]


def test_listen_with_the_identity_profile_hears_what_the_standard_model_hears(
    capsys, tmp_path, recordings
):
    voices = tmp_path / "voices"
    make_profile(voices, "ann_lee")
    make_profile(voices, "shifted", transform(model_streams(), bias=2.0))
    wavs = ["--wav", *map(str, recordings)]
    runs = {}
    for voice in (None, "ann_lee", "shifted"):
        chosen = [] if voice is None else ["--voice", voice, "--voices", str(voices)]
        assert main(["listen", "bingo", *wavs, *chosen]) == 0
        runs[voice] = heard(capsys.readouterr().out)
    standard = runs[None]
    assert [(r["command"]["behavior"], r["command"]["target"]) for r in standard] == list(
        SAID.values()
    )
    assert all(r["understood"] for r in standard)
    assert runs["ann_lee"] == standard
    # The profile is really used: a transform that moves every mean hears otherwise.
    assert runs["shifted"] != standard


def test_a_transform_for_other_streams_is_one_line_and_no_crash(tmp_path, recordings):
    # One stream of 39 where the model has three of 13: PocketSphinx would read past its
    # arrays. Run as a command of its own, so that a crash would fail this test, not the run.
    voices = tmp_path / "voices"
    make_profile(voices, "ann", transform([39]))
    command = [sys.executable, "-m", "facilitator.cli.main", "listen", "bingo"]
    command += ["--wav", str(recordings[0]), "--voice", "ann", "--voices", str(voices)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "3 feature streams" in lines[0], done.stderr
    assert "facilitator enroll" in lines[0] and done.stdout == ""


def test_an_unknown_profile_names_the_profiles_there_are(capsys, tmp_path, recordings):
    voices = tmp_path / "voices"
    make_profile(voices, "ann_lee")
    make_profile(voices, "bob")
    (voices / ".carl.tmp").mkdir()  # a profile being written: not one to offer
    wav = ["--wav", str(recordings[0])]
    err = one_line_error(
        capsys, main(["listen", "bingo", *wav, "--voice", "carl", "--voices", str(voices)])
    )
    assert "no voice profile 'carl'" in err and "profiles there: ann_lee, bob" in err
    assert "facilitator enroll ACTIVITY --name carl" in err
    err = one_line_error(
        capsys, main(["listen", "bingo", *wav, "--voice", "ann", "--voices", str(tmp_path / "x")])
    )
    assert "there are none yet" in err and "facilitator enroll ACTIVITY --name ann" in err


def test_a_bad_profile_name_is_one_line(capsys, tmp_path, recordings):
    wav = ["--wav", str(recordings[0])]
    for bad in ("../ann", "ann lee", ""):
        code = main(["listen", "bingo", *wav, "--voice", bad, "--voices", str(tmp_path)])
        assert "voice profile name" in one_line_error(capsys, code)


@pytest.mark.parametrize(
    ("broken", "said"),
    [
        ('{"name": "ann", "method": "mllr", "recordings": 4', "not valid JSON"),
        ('{"name": "ann", "method": "viterbi", "recordings": 4, "speech_s": 9}', "method"),
        (None, "no profile.json"),
    ],
)
def test_a_broken_profile_is_one_line_saying_to_enroll_again(
    capsys, tmp_path, recordings, broken, said
):
    voices = tmp_path / "voices"
    folder = make_profile(voices, "ann")
    if broken is None:
        (folder / enrol.PROFILE_FILE).unlink()
    else:
        (folder / enrol.PROFILE_FILE).write_text(broken)
    code = main(["listen", "bingo", "--wav", str(recordings[0]), "--voice", "ann",
                 "--voices", str(voices)])  # fmt: skip
    err = one_line_error(capsys, code)
    assert said in err and "enroll again" in err and str(folder) in err


@pytest.mark.parametrize("kind", ["pipe", "folder"])
def test_a_transform_that_is_not_a_file_is_one_line_and_no_hang(capsys, tmp_path, recordings, kind):
    voices = tmp_path / "voices"
    folder = make_profile(voices, "ann")
    (folder / "mllr_matrix").unlink()
    pipe = folder / "mllr_matrix"
    if kind == "pipe":
        os.mkfifo(pipe)  # nobody writes to it: a reader would block for ever
    else:
        pipe.mkdir()
    # Should the pipe be opened after all, a writer comes and goes after 20 s, so that the
    # reader sees an empty file and the test fails rather than hangs.
    release = threading.Timer(20.0, _open_and_close, (pipe,))
    release.start()
    try:
        code = main(["listen", "bingo", "--wav", str(recordings[0]), "--voice", "ann",
                     "--voices", str(voices)])  # fmt: skip
    finally:
        release.cancel()
    err = one_line_error(capsys, code)
    assert "mllr_matrix is missing" in err and "enroll again" in err


def _open_and_close(pipe: Path) -> None:
    with contextlib.suppress(OSError):  # no reader waits on it (ENXIO), or it is a folder
        os.close(os.open(pipe, os.O_WRONLY | os.O_NONBLOCK))


def test_voices_without_a_voice_is_one_line(capsys, tmp_path, recordings):
    code = main(["listen", "bingo", "--wav", str(recordings[0]), "--voices", str(tmp_path)])
    assert "--voice NAME" in one_line_error(capsys, code)


def test_teach_checks_the_profile_before_the_terminal(capsys, tmp_path):
    voices = tmp_path / "voices"
    make_profile(voices, "ann_lee")
    data = tmp_path / "data"
    code = main(["teach", "bingo", "--data", str(data), "--voice", "ann", "--voices", str(voices)])
    err = one_line_error(capsys, code)
    assert "no voice profile 'ann'" in err and "profiles there: ann_lee" in err
    assert not data.exists()
    (voices / "ann_lee" / "mllr_matrix").write_text("1\n3\n13\n1.0\n")
    code = main(["teach", "bingo", "--data", str(data), "--voice", "ann_lee",
                 "--voices", str(voices)])  # fmt: skip
    assert "cut short" in one_line_error(capsys, code)


# --- in the app --------------------------------------------------------------------------------


async def choose(pilot, entry: str) -> None:
    """Choose ``entry`` in the command palette, typed in full, and wait for it to be done."""
    await pilot.press("ctrl+p", *entry)
    await settle(pilot)
    await pilot.press("enter")
    await settle(pilot)


def indicator(screen: DemonstrateScreen) -> str:
    label = screen.query_one("#voice-profile")
    assert label.display
    return str(label.render())


def new_app(tmp_path: Path, voice: VoiceInput) -> TeachingApp:
    options = StartOptions(seed=3, coverage=True, guided=False)
    return TeachingApp("bingo", data_root=tmp_path / "data", options=options, voice=voice)


def test_the_app_shows_the_profile_and_switches_to_the_standard_model(tmp_path, audio):
    voices = tmp_path / "voices"
    ann = make_profile(voices, "ann_lee")
    make_profile(voices, "bob")
    greeting = espeak(audio, "greeting")
    voice = VoiceInput([greeting, greeting], profile=ann, voices=voices)

    async def scenario():
        app = new_app(tmp_path, voice)
        async with app.run_test(size=(100, 30)) as pilot:
            screen = await start(pilot)
            assert indicator(screen) == "voice: ann_lee"
            # Heard with the profile first (and dropped), so a recognizer is cached.
            await pilot.press("space")
            await settle(pilot)
            assert voice._recognizer is not None and voice._recognizer.voice == ann
            assert isinstance(app.screen, ConfirmDialog)
            await pilot.press("n")
            entries = {c.name: c.help for c in app.palette_commands(screen)}
            assert "in use" in entries["Voice: ann_lee"]
            assert "in use" not in entries["Voice: bob"] + entries["Voice: standard model"]

            await choose(pilot, "voice: standard model")
            assert isinstance(app.screen, DemonstrateScreen)
            assert indicator(screen) == "voice: standard" and voice.profile is None
            assert any("the standard model" in m.text for m in app.messages.messages)

            # The next command is heard with the standard model, and proposed.
            await pilot.press("space")
            await settle(pilot)
            assert voice._recognizer is not None and voice._recognizer.voice is None
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog), str(screen.query_one("#proposal").render())
            assert "“greeting”" in str(dialog.question) and "Greeting" in str(dialog.question)

    asyncio.run(scenario())


def test_a_profile_that_cannot_be_loaded_is_a_message_and_the_previous_stays(tmp_path, audio):
    voices = tmp_path / "voices"
    ann = make_profile(voices, "ann_lee")
    make_profile(voices, "broken", transform([39]))  # the decoder would crash on it
    make_profile(voices, "hollow", method="map")  # the decoder refuses it
    voice = VoiceInput([espeak(audio, "greeting")], profile=ann, voices=voices)

    async def scenario():
        app = new_app(tmp_path, voice)
        async with app.run_test(size=(100, 30)) as pilot:
            screen = await start(pilot)
            for name, said in (("broken", "3 feature streams"), ("hollow", "cannot load it")):
                await choose(pilot, f"voice: {name}")
                errors = [m.text for m in app.messages.messages if m.kind == "error"]
                assert errors and said in errors[-1], errors
                assert "still listening with ann_lee's voice profile" in errors[-1]
                assert voice.profile == ann and indicator(screen) == "voice: ann_lee"
            await pilot.press("space")
            await settle(pilot)
            assert voice._recognizer is not None and voice._recognizer.voice == ann
            assert isinstance(app.screen, ConfirmDialog)
            assert "Greeting" in str(app.screen.question)

    asyncio.run(scenario())


def test_without_voice_input_the_app_shows_no_profile(tmp_path):
    async def scenario():
        app = TeachingApp("bingo", data_root=tmp_path, options=StartOptions(seed=3, guided=False))
        async with app.run_test(size=(100, 30)) as pilot:
            screen = await start(pilot)
            assert not screen.query_one("#voice-profile").display
            assert not [c for c in app.palette_commands(screen) if c.name.startswith("Voice")]

    asyncio.run(scenario())


def test_a_new_profile_waits_for_the_listening_under_way(tmp_path, bingo):
    """Listening holds the voice input: a profile chosen meanwhile takes over after it."""
    voices = tmp_path / "voices"
    ann = make_profile(voices, "ann_lee")
    voice = VoiceInput(profile=ann, voices=voices)
    chosen = threading.Thread(target=voice.use, args=(None, bingo.repertoire()))
    with voice._lock:  # as a listening in a worker holds it
        chosen.start()
        chosen.join(timeout=0.5)
        assert chosen.is_alive() and voice.profile == ann
    chosen.join(timeout=60)
    assert not chosen.is_alive() and voice.profile is None
    assert voice._recognizer is not None and voice._recognizer.voice is None
