"""Reliability of the command line: nothing is overwritten, and every mistake is one line.

Each case runs the real command, in this process through ``main`` or in a subprocess where a
real pipe, a signal or a second process matters, and checks the exit code, that standard
error holds exactly one line naming what and where and no traceback, and that nothing was
written: existing files keep their bytes, links and special files stay what they were.
"""

import argparse
import json
import os
import signal
import stat
import subprocess
import sys
import textwrap
import threading
import time
import wave
from pathlib import Path

import numpy as np
import pytest
from test_fuzz import snapshot

from facilitator.cli.common import player_limit, players
from facilitator.cli.main import ArgumentParser, build_parser, main
from facilitator.errors import DataFileError, FacilitatorError
from facilitator.jsonio import (
    STALE_SECONDS,
    atomic_write_text,
    remove_stale_temporaries,
    temporary_path,
)
from facilitator.limits import MAX_PLAYERS, MAX_SEED
from facilitator.recording import TrajectoryWriter, load_trajectory

CLI = [sys.executable, "-m", "facilitator.cli.main"]


# --- helpers ----------------------------------------------------------------------------------


def one_line(err: str, *needles: str) -> str:
    """The single line of ``err``, which must be a facilitator error holding ``needles``."""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("facilitator: error: "), err
    assert "Traceback" not in err and "usage:" not in err
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def fails(capsys: pytest.CaptureFixture[str], argv: list[str], *needles: str) -> str:
    """Run ``facilitator argv`` here: exit code 2, one line on standard error, nothing out."""
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, err
    assert out == ""
    return one_line(err, *needles)


def cli(*args: str, **kwargs) -> subprocess.CompletedProcess[str]:
    """``facilitator args`` in a subprocess, bounded in time."""
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=300, **kwargs)


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> tuple[Path, Path]:
    """A recorded demonstration and the policy learned from it."""
    folder = tmp_path_factory.mktemp("made")
    demo, policy = folder / "game.jsonl", folder / "policy.json"
    assert main(["demo", "bingo", "--scripted", "--coverage", "--seed", "2", "-o", str(demo)]) == 0
    assert main(["learn", str(demo), "-o", str(policy)]) == 0
    return demo, policy


@pytest.fixture
def work(tmp_path: Path, made: tuple[Path, Path]) -> Path:
    """A folder holding copies of the demonstration and the policy."""
    demo, policy = made
    (tmp_path / "game.jsonl").write_bytes(demo.read_bytes())
    (tmp_path / "policy.json").write_bytes(policy.read_bytes())
    return tmp_path


# --- nothing is overwritten -------------------------------------------------------------------


def writers(work: Path, target: Path) -> dict[str, list[str]]:
    """Every command that writes a file, writing ``target``."""
    policy, demo = str(work / "policy.json"), str(work / "game.jsonl")
    return {
        "learn": ["learn", demo, "-o", str(target)],
        "facilitate": ["facilitate", "bingo", "--policy", policy, "--games", "1", "--json",
                       str(target)],
        "experiment": ["experiment", "bingo", "--scenario", "3", "--games", "1", "--json",
                       str(target)],
        "demo": ["demo", "bingo", "--scripted", "-o", str(target)],
        "room": ["room", "bingo", "-o", str(target)],
        "robot-file": ["ros2", "robot-file", "-o", str(target)],
        "run": ["run", "bingo", "--policy", policy, "--robot", "local", "--room", "sim",
                "--no-drive", "--mute", "--record", str(work / "run.jsonl"), "--json",
                str(target)],
    }  # fmt: skip


@pytest.mark.parametrize("command", ["facilitate", "experiment", "learn", "demo", "run"])
def test_an_existing_file_is_kept_unless_force(work, capsys, command) -> None:
    target = work / "game.jsonl"  # a demonstration: the file staff least want to lose
    before = snapshot(work)
    fails(capsys, writers(work, target)[command], f"{target}: already exists", "--force")
    assert snapshot(work) == before


def test_force_replaces_a_regular_file(work, capsys) -> None:
    target = work / "table.json"
    target.write_text("old")
    assert main([*writers(work, target)["facilitate"], "--force"]) == 0
    assert '"rows"' in target.read_text()
    assert main(["demo", "bingo", "--scripted", "-o", str(work / "game.jsonl"), "--force"]) == 0
    assert load_trajectory(work / "game.jsonl").complete


def make_special(work: Path, kind: str) -> tuple[Path, str]:
    """A target of ``kind`` that is not a regular file, and how its refusal names it."""
    if kind == "device":
        try:
            os.mknod(work / "null", 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # as /dev/null
        except OSError as exc:
            pytest.skip(f"cannot make a device node here ({exc.strerror}); needs root")
        return work / "null", "is a device"
    if kind == "symlink":
        (work / "precious.txt").write_text("keep me")
        os.symlink(work / "precious.txt", work / "link.json")
        return work / "link.json", "is a symbolic link"
    if kind == "stdout link":
        os.symlink("/proc/self/fd/1", work / "stdout")  # what /dev/stdout is
        return work / "stdout", "is a symbolic link"
    if kind == "fifo":
        os.mkfifo(work / "fifo")
        return work / "fifo", "is a named pipe"
    (work / "folder").mkdir()
    return work / "folder", "is a folder"


@pytest.mark.parametrize("command", ["learn", "facilitate", "experiment", "demo", "room", "run",
                                     "robot-file"])  # fmt: skip
@pytest.mark.parametrize("kind", ["symlink", "stdout link", "fifo", "folder", "device"])
def test_what_is_not_a_regular_file_is_refused_even_with_force(work, capsys, command, kind):
    target, words = make_special(work, kind)
    before = snapshot(work)
    fails(capsys, [*writers(work, target)[command], "--force"], str(target), words)
    assert snapshot(work) == before


def test_a_device_node_is_never_replaced(tmp_path) -> None:
    device = tmp_path / "full"
    try:
        os.mknod(device, 0o666 | stat.S_IFCHR, os.makedev(1, 7))  # as /dev/full
    except OSError as exc:
        pytest.skip(f"cannot make a device node here ({exc.strerror})")
    with pytest.raises(DataFileError, match="is a device, not a regular file"):
        atomic_write_text(device, "x", overwrite=True)
    assert stat.S_ISCHR(os.lstat(device).st_mode)


def test_every_writer_of_the_library_refuses_links(tmp_path) -> None:
    """The rule lives in jsonio, so writers that are not commands keep it too."""
    from facilitator.recording import save_trajectory

    real = tmp_path / "real.json"
    real.write_text("keep")
    link = tmp_path / "link.json"
    os.symlink(real, link)
    demo = tmp_path / "d.jsonl"
    assert main(["demo", "bingo", "--scripted", "--seed", "3", "-o", str(demo)]) == 0
    trajectory = load_trajectory(demo)
    header = trajectory.header
    for write in (
        lambda: atomic_write_text(link, "new"),
        lambda: save_trajectory(link, trajectory, overwrite=True),
        lambda: TrajectoryWriter.create(link, header, overwrite=True),
    ):
        with pytest.raises(DataFileError, match="is a symbolic link"):
            write()
        assert os.readlink(link) == str(real) and real.read_text() == "keep"


def test_a_file_in_the_place_of_a_folder_is_named_as_such(tmp_path, capsys) -> None:
    (tmp_path / "file").write_text("a file")
    before = snapshot(tmp_path)
    line = fails(capsys, ["demo", "bingo", "--scripted", "-o", str(tmp_path / "file" / "x.jsonl")])
    assert f"{tmp_path / 'file'} is not a folder" in line and "already exists" not in line
    deeper = tmp_path / "file" / "a" / "b.json"
    fails(capsys, ["room", "bingo", "-o", str(deeper)], "is not a folder")
    assert snapshot(tmp_path) == before


def test_two_learns_racing_for_one_name_give_one_policy(work) -> None:
    target = work / "same.json"
    command = [*CLI, "learn", str(work / "game.jsonl"), "-o", str(target)]
    racers = [
        subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    results = []
    for racer in racers:
        _, err = racer.communicate(timeout=300)
        results.append((racer.returncode, err))
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, err in results if code == 2)
    one_line(loser, f"{target}: already exists")
    assert '"format": "facilitator.policy"' in target.read_text()


@pytest.mark.parametrize("writer", ["atomic", "trajectory"])
def test_of_writers_racing_to_create_one_file_exactly_one_wins(tmp_path, writer) -> None:
    demo = tmp_path / "d.jsonl"
    assert main(["demo", "bingo", "--scripted", "-o", str(demo)]) == 0
    header = load_trajectory(demo).header
    target = tmp_path / "new.jsonl"
    start = threading.Barrier(8)
    won: list[int] = []
    lost: list[str] = []

    def race(i: int) -> None:
        start.wait(timeout=30)
        try:
            if writer == "atomic":
                atomic_write_text(target, f"writer {i}\n", overwrite=False)
            else:
                TrajectoryWriter.create(target, header).close()
        except DataFileError as exc:
            lost.append(str(exc))
        else:
            won.append(i)

    threads = [threading.Thread(target=race, args=(i,)) for i in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=60)
    assert len(won) == 1 and len(lost) == 7, (won, lost)
    assert all("already exists" in message for message in lost)
    if writer == "atomic":
        assert target.read_text() == f"writer {won[0]}\n"
    else:
        assert load_trajectory(target).header == header
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.jsonl", "new.jsonl"]


KILLED_WRITER = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from facilitator.jsonio import temporary_path

    temp = temporary_path(Path(sys.argv[1]))
    temp.write_bytes(b"half a file")  # the write that a kill -9 interrupts
    print(temp, flush=True)
    time.sleep(600)
    """
)


def test_what_a_killed_writer_left_is_cleaned_and_a_live_writers_file_kept(tmp_path) -> None:
    def writer() -> tuple[subprocess.Popen[str], Path]:
        process = subprocess.Popen(
            [sys.executable, "-c", KILLED_WRITER, str(tmp_path / "policy.json")],
            stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        assert process.stdout is not None
        return process, Path(process.stdout.readline().strip())

    killed, killed_temp = writer()
    live, live_temp = writer()
    try:
        killed.send_signal(signal.SIGKILL)
        killed.wait(timeout=30)
        assert killed_temp.exists() and live_temp.exists()
        old = tmp_path / ".notes.json.0123abcd.tmp"  # named before names held the pid
        old.write_text("old")
        os.utime(old, (time.time() - STALE_SECONDS - 60,) * 2)
        recent = tmp_path / ".other.json.4567cdef.tmp"
        recent.write_text("being written")
        own = temporary_path(tmp_path / "mine.json")
        own.write_text("this process writes it")
        atomic_write_text(tmp_path / "policy.json", "{}")
        assert not killed_temp.exists() and not old.exists()
        assert live_temp.read_bytes() == b"half a file"
        assert recent.exists() and own.exists()
        assert (tmp_path / "policy.json").read_text() == "{}"
    finally:
        live.kill()
        live.wait(timeout=30)
        if live.stdout:
            live.stdout.close()
        if killed.stdout:
            killed.stdout.close()


def test_cleaning_up_touches_only_regular_temporary_files(tmp_path) -> None:
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    pid = int(dead.stdout)
    (tmp_path / f".a.json.{pid}.0123abcd.tmp").mkdir()
    os.symlink(tmp_path / "x", tmp_path / f".b.json.{pid}.0123abcd.tmp")
    (tmp_path / f".c.json.{pid}.0123abcd.tmp").write_text("left by a dead writer")
    (tmp_path / "game.jsonl.tmp").write_text("not a temporary name")
    removed = remove_stale_temporaries(tmp_path)
    assert [p.name for p in removed] == [f".c.json.{pid}.0123abcd.tmp"]
    assert len(list(tmp_path.iterdir())) == 3


# --- usage errors are one line -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "help_of"),
    [
        (["bogus"], "facilitator"),
        (["demo"], "facilitator demo"),
        (["demo", "bingo", "--scripted", "-o", "x.jsonl", "--bogus"], "facilitator demo"),
        (["experiment", "bingo", "--scenario", "4"], "facilitator experiment"),
        (["learn"], "facilitator learn"),
        (["room", "bingo"], "facilitator room"),
        (["ros2"], "facilitator ros2"),
        (["ros2", "seats", "bingo"], "facilitator ros2 seats"),
        (["trivia-questions"], "facilitator trivia-questions"),
    ],
)
def test_a_usage_error_is_one_line_naming_the_help(tmp_path, capsys, monkeypatch, argv, help_of):
    monkeypatch.chdir(tmp_path)
    fails(capsys, argv, f"; see '{help_of} --help'")
    assert list(tmp_path.iterdir()) == []


def test_a_usage_error_in_a_subprocess_is_one_line_too() -> None:
    done = cli("demo", "bingo", "--seed", "many")
    assert done.returncode == 2
    one_line(done.stderr, "--seed: 'many' is not a whole number", "facilitator demo --help")


def parsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """``parser`` and every sub-parser under it."""
    found = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                found += parsers(child)
    return found


def test_every_sub_parser_plugins_included_words_errors_as_one_line() -> None:
    every = parsers(build_parser())
    names = {p.prog for p in every}
    assert {"facilitator room", "facilitator ros2 seats", "facilitator trivia-questions"} <= names
    assert all(isinstance(p, ArgumentParser) for p in every), [
        p.prog for p in every if not isinstance(p, ArgumentParser)
    ]


# --- standard output that goes away -----------------------------------------------------------


def closed_pipe_run(*args: str) -> subprocess.CompletedProcess[str]:
    """``facilitator args`` writing into a pipe nobody reads any more (``| head -0``)."""
    read, write = os.pipe()
    os.close(read)
    try:
        return subprocess.run(
            [*CLI, *args], stdout=write, stderr=subprocess.PIPE, text=True, timeout=300
        )
    finally:
        os.close(write)


@pytest.mark.parametrize(
    "args",
    [["rules", "{policy}"], ["behaviors", "bingo", "--json"], ["behaviors", "bingo"],
     ["activities"], ["--help"]],
)  # fmt: skip
def test_a_closed_pipe_ends_the_command_quietly(made, args) -> None:
    _, policy = made
    done = closed_pipe_run(*(a.format(policy=policy) for a in args))
    assert done.returncode in (0, 141)
    assert done.stderr == ""  # no traceback, no "Exception ignored"


def test_head_reading_one_line_ends_the_command_quietly(made) -> None:
    _, policy = made
    shell = f"{' '.join(CLI)} rules {policy} | head -1; exit ${{PIPESTATUS[0]}}"
    done = subprocess.run(["bash", "-c", shell], capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 141)
    assert done.stdout.count("\n") == 1 and done.stderr == ""


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full on this system")
@pytest.mark.parametrize("args", [["rules", "{policy}"], ["behaviors", "bingo"]])
def test_a_full_disk_is_one_line(made, args) -> None:
    _, policy = made
    with open("/dev/full", "w") as full:
        done = subprocess.run(
            [*CLI, *(a.format(policy=policy) for a in args)],
            stdout=full, stderr=subprocess.PIPE, text=True, timeout=300,
        )  # fmt: skip
    assert done.returncode == 2
    one_line(done.stderr, "standard output: cannot write (No space left on device)")


# --- seeds, counts, names, paths, players -------------------------------------------------------


SEEDED = {
    "demo": ["demo", "bingo", "--scripted", "-o", "x.jsonl"],
    "facilitate": ["facilitate", "bingo", "--policy", "p.json"],
    "experiment": ["experiment", "bingo", "--scenario", "3"],
    "listen": ["listen", "bingo", "--wav", "x.wav"],
    "run": ["run", "bingo", "--policy", "p.json", "--robot", "local"],
    "teach": ["teach", "bingo"],
}


@pytest.mark.parametrize("command", sorted(SEEDED))
@pytest.mark.parametrize("bad", ["-1", str(MAX_SEED + 1)])
def test_a_seed_numpy_cannot_take_is_refused_by_the_parser(tmp_path, capsys, monkeypatch,
                                                          command, bad) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    fails(capsys, [*SEEDED[command], "--seed", bad], "--seed must be 0 or more", f"got {bad}")
    assert list(tmp_path.iterdir()) == []


def test_the_largest_seed_is_taken(tmp_path) -> None:
    path = tmp_path / "g.jsonl"
    assert main(["demo", "bingo", "--scripted", "--seed", str(MAX_SEED), "-o", str(path)]) == 0
    assert load_trajectory(path).header.seed == MAX_SEED


def test_every_seed_option_uses_the_shared_type() -> None:
    from facilitator.cli.common import seed_number

    kept_out = {"facilitator perceive", "facilitator materials", "facilitator cards"}
    for parser in parsers(build_parser()):
        for action in parser._actions:
            if action.dest == "seed" and parser.prog not in kept_out:
                assert action.type is seed_number, parser.prog


@pytest.mark.parametrize(
    "argv",
    [["experiment", "bingo", "--scenario", "3", "--games", "0"],
     ["experiment", "bingo", "--scenario", "1", "--games", "-2"],
     ["facilitate", "bingo", "--policy", "p.json", "--games", "0"],
     ["run", "bingo", "--policy", "p.json", "--robot", "local", "--games", "0"]],
)  # fmt: skip
def test_no_games_is_refused_not_replaced_by_the_default(tmp_path, capsys, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    fails(capsys, argv, "--games must be at least 1")


@pytest.mark.parametrize(
    "argv",
    [["demo", "bingo", "--scripted", "-o", "{tmp}/x.jsonl", "--name", "\udcff"],
     ["listen", "bingo", "--names", "Ann,B\udcffb", "--wav", "{tmp}/x.wav"],
     ["teach", "bingo", "--demonstrator", "Sam\udcff", "--data", "{tmp}"],
     ["teach", "bingo", "--names", "Ann\udcff,Bo", "--data", "{tmp}"],
     ["demo", "bingo", "--scripted", "-o", "{tmp}/x.jsonl", "--name", "two\nlines"]],
)  # fmt: skip
def test_a_name_that_is_not_text_is_refused(tmp_path, capsys, argv) -> None:
    """Bytes that are not UTF-8 reach Python as lone surrogates, which no file can hold."""
    fails(capsys, [a.format(tmp=tmp_path) for a in argv], "--")
    assert list(tmp_path.iterdir()) == []


LONG = "n" * 300

PATHS = [
    ["demo", "bingo", "--scripted", "-o", "{p}"],
    ["learn", "{p}", "-o", "policy.json"],
    ["learn", "game.jsonl", "-o", "{p}"],
    ["facilitate", "bingo", "--policy", "{p}"],
    ["facilitate", "bingo", "--policy", "policy.json", "--json", "{p}"],
    ["experiment", "bingo", "--scenario", "3", "--json", "{p}"],
    ["rules", "{p}"],
    ["listen", "bingo", "--wav", "{p}"],
    ["run", "bingo", "--policy", "{p}", "--robot", "local"],
    ["run", "bingo", "--policy", "policy.json", "--robot", "local", "--record", "{p}"],
    ["teach", "bingo", "--data", "{p}"],
    ["teach", "bingo", "--wav", "{p}"],
    ["room", "bingo", "-o", "{p}"],
    ["ros2", "robot-file", "-o", "{p}"],
    ["ros2", "seats", "bingo", "-o", "{p}"],
    ["trivia-questions", "{p}"],
]


@pytest.mark.parametrize("argv", PATHS, ids=lambda a: " ".join(a[:3]))
@pytest.mark.parametrize(
    ("path", "words"),
    [("", "is empty"), (LONG, "a name of 300 bytes"), (f"folder/{LONG}/x", "a name of 300 bytes"),
     ("/".join(["d" * 200] * 21), "bytes long")],
    ids=["empty", "long name", "long folder name", "long path"],
)  # fmt: skip
def test_a_path_no_system_takes_is_one_line(work, capsys, monkeypatch, argv, path, words):
    monkeypatch.chdir(work)
    before = snapshot(work)
    fails(capsys, [a.format(p=path) for a in argv], words)
    assert snapshot(work) == before


def test_the_longest_name_the_system_takes_is_written(work, capsys) -> None:
    target = work / ("p" * 250 + ".json")  # its temporary file must not be longer than 255
    assert main(["learn", str(work / "game.jsonl"), "-o", str(target)]) == 0
    assert target.read_text().startswith("{")


def test_an_over_long_name_given_to_the_library_is_one_line(tmp_path) -> None:
    with pytest.raises(DataFileError) as caught:
        atomic_write_text(tmp_path / LONG, "x")
    assert "File name too long" in str(caught.value) and "\n" not in str(caught.value)


PLAYED = {
    "demo": ["demo", "bingo", "--scripted", "-o", "x.jsonl"],
    "experiment": ["experiment", "bingo", "--scenario", "3"],
    "facilitate": ["facilitate", "bingo", "--policy", "policy.json"],
    "listen": ["listen", "bingo", "--wav", "x.wav"],
    "run": ["run", "bingo", "--policy", "policy.json", "--robot", "local", "--room", "sim"],
    "room": ["room", "bingo", "-o", "room.json"],
    "teach": ["teach", "bingo", "--data", "."],
    "teach without activity": ["teach", "--data", "."],
}


@pytest.mark.parametrize("command", sorted(PLAYED))
@pytest.mark.parametrize("count", [str(MAX_PLAYERS + 1), "10000"])
def test_one_player_limit_for_every_command(work, capsys, monkeypatch, command, count) -> None:
    monkeypatch.chdir(work)
    before = snapshot(work)
    fails(capsys, [*PLAYED[command], "--players", count], f"between 1 and {MAX_PLAYERS}")
    assert snapshot(work) == before


def test_an_activity_may_allow_fewer_players() -> None:
    class Small:
        title = "Small"
        default_players = 2
        max_players = 3

    assert player_limit(Small()) == 3  # type: ignore[arg-type]
    assert players(3, Small()) == 3  # type: ignore[arg-type]
    with pytest.raises(FacilitatorError, match="between 1 and 3, got 4"):
        players(4, Small())  # type: ignore[arg-type]


def silent_wav(path: Path, seconds: float, rate: int = 16000, tail: np.ndarray | None = None):
    """``seconds`` of silence (then ``tail``) as a 16-bit WAV file, written a second at a time."""
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(rate)
        second = np.zeros(rate, np.int16).tobytes()
        for _ in range(int(seconds)):
            out.writeframes(second)
        if tail is not None:
            out.writeframes(tail.astype("<i2").tobytes())
    return path


def test_the_default_names_are_spoken_for_the_most_players(tmp_path, capsys) -> None:
    wav = silent_wav(tmp_path / "quiet.wav", 1)
    assert main(["listen", "bingo", "--players", str(MAX_PLAYERS), "--wav", str(wav)]) == 0
    assert "no speech heard" in capsys.readouterr().err


# --- a long recording is listened to in blocks ---------------------------------------------------


PEAK = textwrap.dedent(
    """
    import resource, sys
    from facilitator.cli.main import main

    code = main(["listen", "bingo", "--wav", sys.argv[1]])
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    print("PEAK", code, peak_kib, file=sys.stderr)
    """
)


def peak_of_listening(wav: Path) -> tuple[int, int, str]:
    """(exit code, peak memory in bytes, the JSON lines) of ``facilitator listen`` on ``wav``."""
    done = subprocess.run([sys.executable, "-c", PEAK, str(wav)], capture_output=True,
                          text=True, timeout=600)  # fmt: skip
    last = done.stderr.strip().splitlines()[-1].split()
    assert last[0] == "PEAK", done.stderr
    return int(last[1]), int(last[2]) * 1024, done.stdout


@pytest.mark.skipif(sys.platform != "linux", reason="ru_maxrss is in KiB on Linux only")
def test_a_long_recording_is_read_in_blocks_with_bounded_memory(tmp_path) -> None:
    from test_speech_recognizer import espeak

    from facilitator.speech.audio import read_wav

    command = read_wav(espeak(tmp_path, "call a number"))
    tail = np.concatenate([command, np.zeros(16000, np.int16)])
    minutes = 10
    long = silent_wav(tmp_path / "long.wav", minutes * 60, tail=tail)
    short = silent_wav(tmp_path / "short.wav", 1, tail=tail)
    code, short_peak, _ = peak_of_listening(short)
    assert code == 0
    code, long_peak, out = peak_of_listening(long)
    assert code == 0
    heard = [json.loads(line) for line in out.splitlines()]
    assert [(h["text"], h["start_s"] > minutes * 60 - 1) for h in heard] == [
        ("call a number", True)
    ]
    as_float64 = (minutes * 60 + 2) * 16000 * 8  # the recording's samples as float64: 77 MB
    assert long_peak - short_peak < as_float64 / 4, (long_peak, short_peak)


@pytest.mark.parametrize("rate", [16000, 44100, 8000])
def test_blocks_of_any_size_give_the_same_samples(tmp_path, rate) -> None:
    from test_speech_audio import tone, write_wav

    from facilitator.speech.audio import Resampler, open_wav, read_wav

    samples = tone(700, rate, 0.7) + tone(2300, rate, 0.7, 3000)
    recording = open_wav(write_wav(tmp_path / "t.wav", samples, rate))
    streams = [np.concatenate(list(recording.blocks(frames))) for frames in (97, 1000, 1 << 20)]
    whole = Resampler(rate)
    at_once = np.concatenate([whole.process(samples), whole.flush()])
    for streamed in streams:
        assert np.array_equal(streamed, at_once)
    polyphase = read_wav(recording.path)
    n = min(len(at_once), len(polyphase))
    assert abs(len(at_once) - len(polyphase)) <= 1
    middle = slice(200, n - 200)
    error = at_once[:n][middle].astype(float) - polyphase[:n][middle]
    assert np.sqrt(np.mean(error**2)) < 0.01 * np.sqrt(np.mean(polyphase[middle] ** 2.0))


def test_a_fifo_given_as_a_recording_is_refused_without_waiting(tmp_path, capsys) -> None:
    os.mkfifo(tmp_path / "in.wav")
    fails(capsys, ["listen", "bingo", "--wav", str(tmp_path / "in.wav")], "not a regular file")


# --- cases the fuzz suite (test_fuzz.py) found ----------------------------------------------------


@pytest.mark.parametrize("given", [["--data", "{tmp}/new/data"], []], ids=["--data", "default"])
def test_the_teaching_app_refused_makes_no_data_folder(tmp_path, capsys, monkeypatch, given):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    fails(capsys, ["teach", "bingo", *(a.format(tmp=tmp_path) for a in given)], "a terminal")
    assert list(tmp_path.iterdir()) == []


def test_a_data_folder_that_cannot_be_made_is_named_before_the_terminal(tmp_path, capsys):
    (tmp_path / "file").write_text("a file")
    fails(capsys, ["teach", "bingo", "--data", str(tmp_path / "file" / "data")],
          "cannot create the data folder (Not a directory)")  # fmt: skip
    fails(capsys, ["teach", "bingo", "--data", str(tmp_path / "file")],
          "cannot create the data folder (File exists)")  # fmt: skip


def test_a_path_of_bytes_that_are_not_utf8_is_printed_as_those_bytes(tmp_path) -> None:
    """On a UTF-8 terminal standard output is strict; the name goes out as the bytes it is."""
    name = os.fsdecode(b"caf\xe9.jsonl")  # Latin-1, as an old file system would name it
    env = {**os.environ, "PYTHONIOENCODING": "utf-8"}
    done = subprocess.run([*CLI, "demo", "bingo", "--scripted", "-o", name], cwd=tmp_path,
                          capture_output=True, timeout=300, env=env)  # fmt: skip
    assert done.returncode == 0 and done.stderr == b"", done.stderr
    assert done.stdout.endswith(b" to caf\xe9.jsonl\n"), done.stdout
    assert os.listdir(tmp_path) == [name]


@pytest.mark.parametrize("command", ["facilitate", "experiment", "run"])
@pytest.mark.parametrize("count", ["10001", str(10**400)])
def test_a_count_of_games_beyond_any_session_is_refused(tmp_path, capsys, monkeypatch, command,
                                                        count) -> None:  # fmt: skip
    """Ten thousand games at most: a mistyped count must not run for ever."""
    monkeypatch.chdir(tmp_path)
    argv = {
        "facilitate": ["facilitate", "bingo", "--policy", "p.json"],
        "experiment": ["experiment", "bingo", "--scenario", "3"],
        "run": ["run", "bingo", "--policy", "p.json", "--robot", "local"],
    }[command]
    shown = count if len(count) < 20 else "a number of 401 digits"
    fails(capsys, [*argv, "--games", count], f"--games must be at most 10000, got {shown}")
