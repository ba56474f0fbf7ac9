"""``facilitator teach`` on the command line: bad input is one line and exit code 2, and the
app's heavy libraries stay out of ``--help``, the models and the plugin's entry point."""

import subprocess
import sys

import pytest


def teach(*args: str, stdin=subprocess.DEVNULL) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "facilitator.cli.main", "teach", *args],
        capture_output=True,
        text=True,
        stdin=stdin,
        timeout=60,
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["chess"], "unknown activity 'chess'"),
        (["bingo", "--players", "0"], "--players must be between 1 and 12, got 0"),
        (["bingo", "--seed", "-1"], "--seed must be 0 or more"),
        (["bingo", "--players", "3", "--names", "Ada,Bo"], "2 names for --players 3"),
        (["bingo", "--wav", "missing.wav"], "missing.wav: no such recording"),
        (["bingo", "--pronounce", "siobhan"], "write WORD=PHONES"),
        (["bingo", "--pronounce", "siobhan=SH Q N"], "unknown phones Q"),
        (["bingo"], "the teaching app needs a terminal"),
    ],
)
def test_bad_input_is_one_clear_line_and_exit_code_2(tmp_path, args, message):
    done = teach(*args, "--data", str(tmp_path))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert "Traceback" not in done.stderr


def test_an_unwritable_data_folder_is_named(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    done = teach("bingo", "--data", str(blocker / "data"))
    assert done.returncode == 2 and "cannot create the data folder" in done.stderr
    assert str(blocker / "data") in done.stderr


CHECK = """
import sys
{code}
heavy = sorted(m for m in ("textual", "sklearn", "cv2", "pocketsphinx") if m in sys.modules)
print(",".join(heavy))
"""


@pytest.mark.parametrize(
    "code",
    [
        "from facilitator.cli.main import build_parser; build_parser()",
        "import facilitator.tui, facilitator.tui.session, facilitator.tui.demonstration",
        "from facilitator.plugins import default_host; h = default_host(); h.panels(); "
        "h.activity('bingo')",
    ],
)
def test_the_app_loads_textual_only_when_it_starts(code):
    done = subprocess.run(
        [sys.executable, "-c", CHECK.format(code=code)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == ""


def test_the_bingo_panel_is_registered_through_the_entry_point():
    from facilitator.plugins import default_host
    from facilitator_bingo.panel import BingoPanel

    factory = default_host().panels()["bingo"]
    assert isinstance(factory(), BingoPanel)
