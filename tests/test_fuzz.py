"""Property-based fuzzing of every file facilitator reads and of every command's arguments.

The promises under test are the README's ("Bad input …"): a command given bad input ends with
exit code 2 and one line ``facilitator: error: …`` on standard error (``trivia-questions`` and
``--questions`` print one line, then one per bad row, so staff fix a spreadsheet in one pass);
never a traceback, never a hang; nothing is written when it fails; and no file that was there
before changes unless ``--force`` was given and the command succeeded.

Each file property starts from valid files the real commands write, made once for this module
(``demo``, ``learn``, ``materials``, ``room``, ``ros2 robot-file``, …), mutates them with
hypothesis — bytes flipped, cut or inserted; JSON values replaced by another type, by huge,
negative or non-finite numbers, by deep nesting or long strings; keys duplicated, unknown or
missing; bytes that are not UTF-8; WAV headers that lie about rate, channels, sample width
and sizes; PNG, JPEG and BMP headers that lie about the image — and runs the command that
reads them in this process, through ``main(argv)``, under an alarm so that a hang fails the
example. Standard output is a strict UTF-8 stream, as in a terminal of a UTF-8 locale, and
file descriptors 1 and 2 are captured as well, so a warning a C library prints counts as a
line. A mutation known to spoil the file must be refused; one known to keep it valid must
be accepted; and whatever a command accepts must load with the project's own reader and come
back equal through its writer, as every file facilitator writes does.

The arguments of every command, the plugins' included, are drawn from the parser itself
(``build_parser()``): each option with a value of its kind, valid or hostile (empty, ``-1``,
``10**400``, bytes that are not UTF-8, a 300-byte name, ``/dev/full``, a FIFO, a folder).
A value the option's type refuses must end the command with exit code 2.

A few successes are left out because they take the robot's or the room's time rather than
the command's: ``listen`` always reads ``--wav`` files (the microphone would listen for
ever), ``run`` never drives a ROS 2 robot or the simulated room (``--room sim`` plays whole
games) nor opens a working IR camera, and ``ros2 fake`` is given a ``--parent`` that has
already ended, so a fake robot that starts stops at once.

Runs (see docs/trajectories.md, "Fuzzing")::

    python -m pytest -q tests/test_fuzz.py                          # bounded and derandomized
    FACILITATOR_FUZZ=long python -m pytest -q tests/test_fuzz.py    # ten times more, fresh
    FACILITATOR_FUZZ=20 python -m pytest -q tests/test_fuzz.py      # 20 times more
"""

import argparse
import contextlib
import copy
import csv
import io
import json
import math
import os
import re
import shutil
import signal
import stat
import struct
import subprocess
import sys
import tempfile
import traceback
import warnings
import zlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from facilitator.cli.main import build_parser, main
from facilitator.errors import FacilitatorError

# --- how long, how many --------------------------------------------------------------------------

_FUZZ = os.environ.get("FACILITATOR_FUZZ", "").strip().lower()
#: The long run: new examples each time (not derandomized), ten times as many (or N times
#: for ``FACILITATOR_FUZZ=N``).
LONG = _FUZZ == "long" or (_FUZZ.isdigit() and int(_FUZZ) > 1)
SCALE = 10 if _FUZZ == "long" else int(_FUZZ) if _FUZZ.isdigit() and int(_FUZZ) > 0 else 1
#: No command given a hostile file takes more than a few seconds; a hang fails well before.
LIMIT = 60.0
#: Every line of an error begins so.
ERROR = "facilitator: error: "


def fuzz(examples: int) -> Callable[[Callable[..., None]], Callable[..., None]]:
    """Hypothesis settings for a property: ``examples`` in the bounded run, scaled when long.

    The bounded run is derandomized, so CI tries the same examples every time; no example
    database is kept, so a run leaves nothing in the tree.
    """
    return settings(
        max_examples=examples * SCALE,
        deadline=None,
        derandomize=not LONG,
        database=None,
        suppress_health_check=list(HealthCheck),
        print_blob=LONG,
        # Not the explain phase: it traces every line a failing example runs, which slows a
        # command past its time limit.
        phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.shrink],
    )


# --- running a command ---------------------------------------------------------------------------


class Hang(BaseException):
    """An example ran past :data:`LIMIT` (a BaseException, so no command's handler eats it)."""


@dataclass(frozen=True)
class Outcome:
    """What one command did: its arguments, exit code, standard output and error."""

    argv: tuple[str, ...]
    code: int
    out: str
    err: str

    def __str__(self) -> str:
        shown = " ".join(a if len(a) < 80 else f"{a[:40]}…({len(a)} chars)" for a in self.argv)
        return f"facilitator {shown}\n  exit code {self.code}\n  stderr: {self.err[:2000]!r}"


@contextlib.contextmanager
def _descriptors() -> Iterator[list[Any]]:
    """File descriptors 1 and 2 pointed at files, for what C libraries print there."""
    for stream in (sys.__stdout__, sys.__stderr__):
        if stream is not None:
            stream.flush()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        saved = [os.dup(1), os.dup(2)]
        try:
            os.dup2(out.fileno(), 1)
            os.dup2(err.fileno(), 2)
            yield [out, err]
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)


def _text_of(handle: Any) -> str:
    handle.seek(0)
    return handle.read().decode("utf-8", "backslashreplace")


def _expire(signum: int, frame: object) -> None:
    raise Hang


def _reset_activities() -> None:
    """Undo what a command's activity options set up, as the next process would start."""
    from facilitator.plugins import default_host

    host = default_host()
    for name in host.activities():
        host.configure(name, {})


def invoke(argv: Sequence[str], cwd: Path, *, stdin: str = "", limit: float = LIMIT) -> Outcome:
    """``facilitator argv`` run here in ``cwd``, its output captured, under an alarm."""
    out_bytes, err_bytes = io.BytesIO(), io.BytesIO()
    # As in a terminal of a UTF-8 locale: standard error escapes what it cannot encode,
    # standard output does not.
    out = io.TextIOWrapper(out_bytes, encoding="utf-8", errors="strict", write_through=True)
    err = io.TextIOWrapper(
        err_bytes, encoding="utf-8", errors="backslashreplace", write_through=True
    )
    saved_stdin, saved_env = sys.stdin, os.environ.get("XDG_DATA_HOME")
    os.environ["XDG_DATA_HOME"] = str(cwd / "xdg")  # the data folder lies in the snapshot
    previous = signal.signal(signal.SIGALRM, _expire)
    signal.setitimer(signal.ITIMER_REAL, limit)
    crash = ""
    try:
        with contextlib.chdir(cwd), _descriptors() as fds:
            sys.stdin = io.StringIO(stdin)
            try:
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    try:
                        code = main(list(argv))
                    except SystemExit as exc:  # --help, --version
                        code = exc.code if isinstance(exc.code, int) else int(bool(exc.code))
            except Hang:
                pytest.fail(f"facilitator {' '.join(argv)[:500]}: still running after {limit} s")
            except Exception:
                crash = traceback.format_exc()
                code = 1
            finally:
                sys.stdin = saved_stdin
            low_out, low_err = _text_of(fds[0]), _text_of(fds[1])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if saved_env is None:
            os.environ.pop("XDG_DATA_HOME", None)
        else:
            os.environ["XDG_DATA_HOME"] = saved_env
        _reset_activities()
    text_out = out_bytes.getvalue().decode("utf-8", "backslashreplace") + low_out
    text_err = err_bytes.getvalue().decode("utf-8", "backslashreplace") + low_err + crash
    return Outcome(tuple(argv), code, text_out, text_err)


# --- what a folder holds -------------------------------------------------------------------------

Entry = tuple[int, bytes | str | None]


def snapshot(folder: Path) -> dict[str, Entry]:
    """Every entry under ``folder``: its type, and its bytes or link target."""
    seen: dict[str, Entry] = {}
    for root, dirs, files in os.walk(folder):
        for name in [*dirs, *files]:
            path = Path(root) / name
            mode = os.lstat(path).st_mode
            if stat.S_ISLNK(mode):
                content: bytes | str | None = os.readlink(path)
            elif stat.S_ISREG(mode):
                content = path.read_bytes()
            else:
                content = None
            seen[os.fsdecode(path.relative_to(folder))] = (stat.S_IFMT(mode), content)
    return seen


def _changes(before: dict[str, Entry], after: dict[str, Entry]) -> str:
    added = sorted(set(after) - set(before))
    removed = sorted(set(before) - set(after))
    changed = sorted(k for k in set(before) & set(after) if before[k] != after[k])
    return f"added {added[:10]}, removed {removed[:10]}, changed {changed[:10]}"


#: The header line of a question file's problems; each problem follows on a line of its own.
_ROWS_HEADER = re.compile(r"facilitator: error: (\d+) problems? in the question file:")


def check_promises(
    outcome: Outcome,
    before: dict[str, Entry],
    after: dict[str, Entry],
    *,
    force: bool = False,
    valid: bool | None = None,
    rows: bool = False,
    stops: bool = False,
) -> None:
    """The README's promises for one run.

    ``valid`` says whether the input is known to be good (exit 0) or bad (exit 2); ``rows``
    allows a question file's shape of error (a header line, then a line per bad row);
    ``stops`` a robot session's exit code 1, when it was stopped.
    """
    assert "Traceback" not in outcome.err, outcome
    assert outcome.code in ((0, 1, 2) if stops else (0, 2)), outcome
    if outcome.code == 2:
        lines = outcome.err.rstrip("\n").split("\n")
        header = _ROWS_HEADER.fullmatch(lines[0]) if rows else None
        if header is not None:
            assert len(lines) == 1 + int(header[1]), outcome
            assert all(": row " in line for line in lines[1:]), outcome
        else:
            assert len(lines) == 1 and lines[0].startswith(ERROR), outcome
        assert after == before, f"{outcome}\n  wrote on failure: {_changes(before, after)}"
    else:
        for name, entry in before.items():
            kept = after.get(name) == entry
            regular = stat.S_ISREG(entry[0]) or stat.S_ISDIR(entry[0])
            assert kept or (force and regular), f"{outcome}\n  {name} changed without --force"
    if valid is not None:
        assert outcome.code == (0 if valid else 2), f"{outcome}\n  the input was {valid=}"


@dataclass
class Example:
    """One example's folder: copies of the valid files, and a few things that are no files."""

    folder: Path
    before: dict[str, Entry] = field(default_factory=dict)

    def run(self, argv: Sequence[str], **kwargs: Any) -> tuple[Outcome, dict[str, Entry]]:
        """Run ``argv`` in the folder; the outcome and what the folder then holds."""
        self.before = snapshot(self.folder)
        outcome = invoke(argv, self.folder, **kwargs)
        return outcome, snapshot(self.folder)

    def check(self, argv: Sequence[str], **promises: Any) -> Outcome:
        """Run ``argv`` and check every promise; the outcome."""
        outcome, after = self.run(argv, stdin=promises.pop("stdin", ""))
        check_promises(outcome, self.before, after, **promises)
        return outcome


# --- valid files, as the commands write them -----------------------------------------------------


def _ok(argv: list[str], cwd: Path) -> None:
    outcome = invoke(argv, cwd)
    assert outcome.code == 0, outcome


def _undone_trajectory(source: Path, target: Path) -> None:
    """``source``'s steps recorded again with two undos, and left without its end line."""
    from facilitator.recording import TrajectoryWriter, load_trajectory

    game = load_trajectory(source)
    writer = TrajectoryWriter.create(target, game.header)
    steps = game.steps[:12]
    for number, step in enumerate(steps):
        writer.append(step.observation, step.command)
        if number in (3, 7):  # a command taken back and given again
            writer.undo()
            writer.append(step.observation, step.command)
    writer.close()


def _wav(path: Path, seconds: float = 0.3, rate: int = 16000) -> None:
    import wave

    t = np.arange(int(rate * seconds)) / rate
    samples = np.round(3000 * np.sin(2 * np.pi * 440 * t)).astype("<i2")
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(rate)
        out.writeframes(samples.tobytes())


def _questions(folder: Path) -> None:
    from facilitator_trivia.questions import default_bank

    rows = [
        {
            "question": q.question,
            "a": q.options[0],
            "b": q.options[1],
            "c": q.options[2],
            "d": q.options[3],
            "answer": q.answer,
            "hint": q.hint,
            "fact": q.fact or "",
            "id": q.id,
        }
        for q in default_bank()[:4]
    ]
    with open(folder / "questions.csv", "w", newline="", encoding="utf-8") as out:
        writer = csv.DictWriter(out, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    (folder / "questions.json").write_text(json.dumps(rows, indent=1, ensure_ascii=False))


def _journal(game: Path, target: Path) -> None:
    """A fake robot's journal of a game: its opening and the first commands performed."""
    from facilitator.recording import load_trajectory
    from facilitator_hardware.ros2.protocol import GameSetup, RoomEvent

    steps = load_trajectory(game).steps[:6]
    events = [
        RoomEvent(
            session="fuzz", seq=1, kind="game", game=GameSetup(seed=2, players=2, coverage=True)
        )
    ]
    events += [
        RoomEvent(session="fuzz", seq=n, kind="command", command=step.command)
        for n, step in enumerate(steps, start=2)
    ]
    target.write_text("".join(e.model_dump_json() + "\n" for e in events))


@pytest.fixture(scope="module")
def template(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of valid files, each written by the command that writes it for staff."""
    import cv2

    from facilitator_bingo.perception.seats import SeatMap

    folder = tmp_path_factory.mktemp("fuzz-template")
    for argv in (
        [
            "demo",
            "bingo",
            "--scripted",
            "--coverage",
            "--seed",
            "2",
            "--players",
            "2",
            "-o",
            "game.jsonl",
        ],
        ["demo", "trivia", "--scripted", "--seed", "1", "--players", "2", "-o", "trivia.jsonl"],
        ["learn", "game.jsonl", "-o", "policy.json"],
        ["learn", "trivia.jsonl", "-o", "trivia-policy.json"],
        ["room", "bingo", "--players", "4", "-o", "room.json"],
        ["ros2", "robot-file", "-o", "robot.json"],
        ["materials", "bingo", "--players", "2", "-o", "cards"],
        ["materials", "trivia", "--players", "2", "-o", "tcards"],
    ):
        _ok(argv, folder)
    _undone_trajectory(folder / "game.jsonl", folder / "undo.jsonl")
    (folder / "runs").mkdir()
    shutil.copy(folder / "game.jsonl", folder / "runs" / "one.jsonl")
    SeatMap.from_points([(20.0, 30.0), (80.0, 30.0)], 100, 60).save(folder / "seats.json")
    small = np.full((64, 96, 3), 200, np.uint8)
    cv2.rectangle(small, (10, 10), (40, 50), (0, 0, 0), -1)
    cv2.imwrite(str(folder / "photo.png"), small)
    cv2.imwrite(str(folder / "photo.jpg"), small)
    cv2.imwrite(str(folder / "photo.bmp"), small)
    cv2.imwrite(str(folder / "ir.png"), np.zeros((60, 100), np.uint8))
    _wav(folder / "speech.wav")
    _questions(folder)
    _journal(folder / "game.jsonl", folder / "journal.jsonl")
    (folder / "data").mkdir()
    return folder


@pytest.fixture(scope="module")
def examples(tmp_path_factory: pytest.TempPathFactory, template: Path) -> Callable[..., Any]:
    """Makes an example's folder: a copy of ``template`` (or of the files named), a FIFO,
    an empty folder and a link, removed again when the example ends."""
    base = tmp_path_factory.mktemp("fuzz-examples")

    @contextlib.contextmanager
    def example(*names: str) -> Iterator[Example]:
        folder = Path(tempfile.mkdtemp(dir=base))
        try:
            for name in names or [p.name for p in template.iterdir()]:
                source = template / name
                if source.is_dir():
                    shutil.copytree(source, folder / name)
                else:
                    shutil.copy(source, folder / name)
            os.mkfifo(folder / "fifo")
            (folder / "folder").mkdir()
            os.symlink("policy.json", folder / "link.json")
            yield Example(folder)
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    return example


# --- mutations -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Mutated:
    """A file's bytes after a mutation, what the mutation was, and whether it must be
    refused (False), must be accepted (True) or may go either way (None)."""

    data: bytes
    what: str
    valid: bool | None


@dataclass(frozen=True)
class Raw:
    """JSON text put into a document as it is: what ``json.dumps`` cannot write."""

    text: bytes
    spoils: bool  # no reader may accept a document holding it

    def __repr__(self) -> str:
        shown = self.text if len(self.text) < 40 else self.text[:30] + b"..."
        return f"Raw({shown!r}, {len(self.text)} bytes)"


def deep(levels: int) -> bytes:
    return b"[" * levels + b"]" * levels


RAW_TOKENS = [
    Raw(b"NaN", True),
    Raw(b"Infinity", True),
    Raw(b"-Infinity", True),
    Raw(b"1e999", True),
    Raw(b"-1e999", True),
    Raw(b"9" * 5000, True),
    Raw(b'"\xff\xfe"', True),
    Raw(b'"\\udcff"', True),
    Raw(b'"\\ud800x"', True),
    Raw(deep(70), True),
    Raw(deep(100_000), True),
    Raw(b"-" + b"9" * 400, False),
    Raw(b"1" + b"0" * 400, False),
    Raw(b"1e308", False),
    Raw(b"-0", False),
    Raw(b"1E-400", False),
    Raw(b'"' + b"x" * 2_000_000 + b'"', False),
]

HOSTILE_VALUES: list[Any] = [
    None,
    True,
    False,
    0,
    -1,
    1,
    2,
    7,
    75,
    76,
    255,
    256,
    2**31 - 1,
    2**31,
    2**32,
    2**53 + 1,
    2**63,
    2**64,
    -(2**63) - 1,
    10**400,
    0.5,
    -0.0,
    1e308,
    -1e308,
    5e-324,
    3.0,
    "",
    " ",
    "0",
    "-1",
    "true",
    "null",
    "x",
    "é",
    "\U0001f642",
    "\u202e",
    "a\nb",
    "\u0000",
    "x" * 300,
    "x" * 100_000,
    "p1",
    "p99",
    "A",
    "E",
    "yes",
    [],
    {},
    [None],
    {"": None},
    [[]],
    [0] * 1000,
    *RAW_TOKENS,
]


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], Any]]:
    """Every (path, value) in a JSON document, the document itself first."""
    yield prefix, value
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from _paths(item, (*prefix, index))


def _get(document: Any, path: tuple[Any, ...]) -> Any:
    for part in path:
        document = document[part]
    return document


def _set(document: Any, path: tuple[Any, ...], value: Any) -> Any:
    if not path:
        return value
    _get(document, path[:-1])[path[-1]] = value
    return document


def _swapped(value: Any) -> Any:
    """``value`` as another JSON type that means the same to a person."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int):
        return str(value) if value % 2 else float(value)
    if isinstance(value, float):
        return int(value) if math.isfinite(value) and value == int(value) else str(value)
    if isinstance(value, str):
        try:
            return json.loads(value)
        except ValueError:
            return [value]
    if isinstance(value, list):
        return {str(i): v for i, v in enumerate(value)}
    if isinstance(value, dict):
        return list(value.values())
    return 0


class _Writer:
    """Serialises a document holding :class:`Raw` values and duplicate keys."""

    def __init__(self) -> None:
        self.raw: dict[str, bytes] = {}

    def place(self, text: bytes) -> str:
        marker = f"@@raw{len(self.raw)}@@"
        self.raw[marker] = text
        return marker

    def prepare(self, value: Any) -> Any:
        if isinstance(value, Raw):
            return self.place(value.text)
        if isinstance(value, dict):
            return {k: self.prepare(v) for k, v in value.items()}
        if isinstance(value, list):
            return [self.prepare(v) for v in value]
        return value

    def dumps(self, document: Any, **options: Any) -> bytes:
        text = json.dumps(self.prepare(document), ensure_ascii=False, **options).encode()
        for marker, raw in self.raw.items():
            text = text.replace(json.dumps(marker).encode(), raw)
        return text


@st.composite
def json_mutations(
    draw: st.DrawFn,
    document: Any,
    required: Sequence[str] = (),
    *,
    model_at: int = 0,
    one_line: bool = False,
) -> Mutated:
    """``document`` mutated once, as JSON text.

    ``required`` are the keys the top-level model needs; ``model_at`` the depth of the first
    object that refuses unknown keys (0: the document, 1: the items of a top-level list).
    ``one_line`` keeps the text on one line (a JSON Lines record).
    """
    document = copy.deepcopy(document)
    writer = _Writer()
    places = list(_paths(document))
    kind = draw(
        st.sampled_from(
            [
                "replace",
                "replace",
                "replace",
                "swap",
                "delete",
                "unknown",
                "duplicate",
                "list",
                "reformat",
                "whole",
            ]
        )
    )
    valid: bool | None = None
    if kind == "reformat":
        sort = draw(st.booleans())
        indent = None if one_line else draw(st.sampled_from([None, 0, 1, 4, "\t"]))
        separators = draw(st.sampled_from([(",", ":"), (", ", ": "), (" ,  ", " :\t")]))
        text = json.dumps(
            document,
            indent=indent,
            sort_keys=sort,
            separators=separators,
            ensure_ascii=draw(st.booleans()),
        ).encode()
        if not one_line:
            text = b" \n\t" * draw(st.integers(0, 2)) + text + b"\n \n" * draw(st.integers(0, 2))
        return Mutated(text, f"reformat indent={indent!r} sort={sort}", True)
    if kind == "whole":
        value = draw(st.sampled_from(HOSTILE_VALUES))
        return Mutated(writer.dumps(value), f"the whole document is {value!r:.60}", False)
    path, value = draw(st.sampled_from(places))
    if kind == "replace":
        new = draw(st.sampled_from(HOSTILE_VALUES))
        if isinstance(new, Raw) and new.spoils:
            valid = False
        document = _set(document, path, new)
        what = f"{path} = {new!r:.60}"
    elif kind == "swap":
        new = _swapped(value)
        document = _set(document, path, new)
        what = f"{path} = {new!r:.60} (was {value!r:.40})"
    elif kind == "delete":
        if not path:
            return Mutated(b"", "nothing at all", False)
        parent = _get(document, path[:-1])
        del parent[path[-1]]
        what = f"{path} deleted"
        if len(path) == 1 + model_at and path[-1] in required and isinstance(parent, dict):
            valid = False
    elif kind == "unknown":
        holder_path = path if isinstance(value, dict) else path[:-1]
        holder = _get(document, holder_path)
        if not isinstance(holder, dict):
            return Mutated(writer.dumps(document), f"{path} left as it was", None)
        new = draw(st.sampled_from(HOSTILE_VALUES))
        holder["zz_unknown"] = new
        what = f"{holder_path} gains an unknown key"
        if len(holder_path) == model_at or (isinstance(new, Raw) and new.spoils):
            valid = False
    elif kind == "duplicate":
        holder_path = path if isinstance(value, dict) and value else path[:-1]
        holder = _get(document, holder_path)
        if not isinstance(holder, dict) or not holder:
            return Mutated(writer.dumps(document), f"{path} left as it was", None)
        key = draw(st.sampled_from(sorted(holder)))
        new = draw(st.sampled_from(HOSTILE_VALUES))
        twin = writer.place(json.dumps(key).encode()[1:-1])  # the key again, as JSON text
        items = list(holder.items())
        at = draw(st.integers(0, len(items)))
        items.insert(at, (twin, new))
        holder.clear()
        holder.update(items)
        what = f"{holder_path} holds key {key!r} twice, once as {new!r:.60}"
        if isinstance(new, Raw) and new.spoils:
            valid = False
    else:  # list
        holder_path = path if isinstance(value, list) else path[:-1]
        holder = _get(document, holder_path) if holder_path or isinstance(document, list) else None
        if not isinstance(holder, list):
            return Mutated(writer.dumps(document), f"{path} left as it was", None)
        how = draw(st.sampled_from(["empty", "double", "reverse", "drop", "repeat"]))
        if how == "empty":
            holder.clear()
        elif how == "double":
            holder.extend(copy.deepcopy(holder))
        elif how == "reverse":
            holder.reverse()
        elif how == "drop" and holder:
            holder.pop(draw(st.integers(0, len(holder) - 1)))
        elif how == "repeat" and holder:
            holder[:] = holder[:1] * 2000
        what = f"the list at {holder_path}: {how}"
    return Mutated(writer.dumps(document), what, valid)


@st.composite
def byte_mutations(draw: st.DrawFn, data: bytes) -> Mutated:
    """``data`` with bytes flipped, cut, inserted, removed or repeated."""
    kind = draw(st.sampled_from(["flip", "truncate", "insert", "delete", "repeat"]))
    at = draw(st.integers(0, max(0, len(data) - 1)))
    if kind == "flip":
        count = draw(st.integers(1, 8))
        out = bytearray(data)
        for _ in range(count):
            spot = draw(st.integers(0, max(0, len(data) - 1)))
            if out:
                out[spot] ^= draw(st.integers(1, 255))
        return Mutated(bytes(out), f"{count} bytes flipped from {at}", None)
    if kind == "truncate":
        return Mutated(data[:at], f"cut at byte {at} of {len(data)}", None)
    if kind == "insert":
        extra = draw(
            st.sampled_from(
                [
                    b"\x00",
                    b"\xff",
                    b"\xc3",
                    b"\n",
                    b"\r\n",
                    b'"',
                    b"{",
                    b"]",
                    b",",
                    b"\\",
                    b"\xef\xbb\xbf",
                    b"\x00" * 4096,
                ]
            )
        )
        return Mutated(data[:at] + extra + data[at:], f"{extra[:8]!r} inserted at {at}", None)
    if kind == "delete":
        length = draw(st.integers(1, 64))
        return Mutated(data[:at] + data[at + length :], f"{length} bytes removed at {at}", None)
    length = draw(st.integers(1, 256))
    return Mutated(data[:at] + data[at : at + length] * 50 + data[at:], f"bytes at {at} x50", None)


def _utf8(data: bytes) -> bool:
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


@st.composite
def json_file_mutations(
    draw: st.DrawFn, data: bytes, required: Sequence[str] = (), *, model_at: int = 0
) -> Mutated:
    """A JSON file mutated as bytes or as JSON; a cut-short document or one that is not
    UTF-8 must be refused."""
    if draw(st.integers(0, 3)) == 0:
        mutated = draw(byte_mutations(data))
        valid = mutated.valid
        if not _utf8(mutated.data):
            valid = False
        elif mutated.what.startswith("cut") and len(mutated.data) < len(data.rstrip()):
            valid = False  # no proper prefix of a JSON object or list is JSON
        elif mutated.data == data:
            valid = True
        return Mutated(mutated.data, mutated.what, valid)
    return draw(json_mutations(json.loads(data), required, model_at=model_at))


def required_fields(model: Any) -> list[str]:
    """The fields a pydantic model cannot do without."""
    return [name for name, info in model.model_fields.items() if info.is_required()]


# --- trajectories --------------------------------------------------------------------------------


def _line_kind(line: bytes) -> str:
    try:
        return str(json.loads(line).get("kind"))
    except (ValueError, AttributeError):
        return "?"


@st.composite
def trajectory_mutations(draw: st.DrawFn, data: bytes) -> Mutated:
    """A trajectory file mutated line by line, as bytes, or one line as JSON."""
    from facilitator.models.trajectory import Step, TrajectoryEnd, TrajectoryHeader, Undo

    lines = data.split(b"\n")[:-1]
    kinds = [_line_kind(line) for line in lines]
    kind = draw(
        st.sampled_from(
            [
                "line",
                "line",
                "line",
                "drop",
                "duplicate",
                "swap",
                "blank",
                "garbage",
                "bytes",
                "cut",
                "crash",
                "crlf",
            ]
        )
    )
    number = draw(st.integers(0, len(lines) - 1))
    what = kinds[number]
    if kind == "line":
        required = {
            "header": TrajectoryHeader,
            "step": Step,
            "undo": Undo,
            "end": TrajectoryEnd,
        }[what]
        changed = draw(
            json_mutations(
                # The header is the first line whatever it says: it may leave its kind out.
                json.loads(lines[number]),
                [*required_fields(required), *(["kind"] if what != "header" else [])],
                one_line=True,
            )
        )
        if b"\n" in changed.data:  # a document turned into several lines
            return Mutated(changed.data, changed.what, None)
        lines[number] = changed.data
        valid = changed.valid
        if valid is True and not changed.data.strip():
            valid = None
        return Mutated(
            b"\n".join(lines) + b"\n", f"{what} line {number + 1}: {changed.what}", valid
        )
    if kind == "drop":
        last = number == len(lines) - 1
        del lines[number]
        # Without its end line a demonstration is incomplete, still one to learn from; so is
        # one whose last step is gone, where no line comes after it.
        valid = what == "end" or (last and what == "step" and number > 1)
        return Mutated(b"\n".join(lines) + b"\n", f"{what} line {number + 1} dropped", valid)
    if kind == "duplicate":
        lines.insert(number, lines[number])
        return Mutated(b"\n".join(lines) + b"\n", f"{what} line {number + 1} twice", False)
    if kind == "swap":
        other = draw(st.integers(0, len(lines) - 1))
        lines[number], lines[other] = lines[other], lines[number]
        valid = True if lines[number] == lines[other] else None
        return Mutated(
            b"\n".join(lines) + b"\n", f"lines {number + 1} and {other + 1} swapped", valid
        )
    if kind == "blank":
        lines.insert(number, draw(st.sampled_from([b"", b"   ", b"\t"])))
        return Mutated(b"\n".join(lines) + b"\n", f"a blank line before {number + 1}", True)
    if kind == "garbage":
        junk = draw(
            st.sampled_from(
                [
                    b"garbage",
                    b"{}",
                    b"[]",
                    b"null",
                    b"1",
                    b'{"kind": "bogus"}',
                    b'{"kind": "step"}',
                    deep(100),
                    b'"\xff"',
                ]
            )
        )
        lines.insert(number, junk)
        return Mutated(b"\n".join(lines) + b"\n", f"{junk[:20]!r} before line {number + 1}", False)
    if kind == "cut":
        # What a crash leaves: the end line gone, the last step cut short.
        keep = lines[: max(2, number)]
        if _line_kind(keep[-1]) == "end":
            keep = keep[:-1]
        partial = draw(st.integers(1, max(1, len(keep[-1]) - 1)))
        text = b"\n".join(keep) + b"\n" + keep[-1][:partial]
        valid = True if _line_kind(keep[-1]) == "step" else None
        return Mutated(text, f"crashed after line {len(keep)}, {partial} bytes of the next", valid)
    if kind == "crash":
        return Mutated(b"\n".join(lines[: number + 1]), f"ends after line {number + 1}", None)
    if kind == "crlf":
        return Mutated(b"\r\n".join(lines) + b"\r\n", "Windows line ends", None)
    mutated = draw(byte_mutations(data))
    valid = mutated.valid
    if mutated.data == data:
        valid = True
    else:
        head = mutated.data.split(b"\n")[0]
        whole_lines = mutated.data.split(b"\n")[:-1]
        if not all(_utf8(line) for line in whole_lines):
            valid = False  # a whole line that is not text
        elif b"\n" not in mutated.data or json.loads(data.split(b"\n")[0]) != _loads(head):
            valid = None
    return Mutated(mutated.data, mutated.what, valid)


@st.composite
def trajectory_lines(draw: st.DrawFn, data: bytes, model: Any) -> Mutated:
    """A JSON Lines file of ``model`` records with one line mutated as JSON, or its bytes."""
    lines = data.split(b"\n")[:-1]
    if draw(st.integers(0, 3)) == 0:
        return draw(byte_mutations(data))
    number = draw(st.integers(0, len(lines) - 1))
    changed = draw(
        json_mutations(json.loads(lines[number]), [*required_fields(model)], one_line=True)
    )
    lines[number] = changed.data
    return Mutated(b"\n".join(lines) + b"\n", f"line {number + 1}: {changed.what}", None)


def _loads(data: bytes) -> Any:
    try:
        return json.loads(data)
    except ValueError:
        return None


def _roundtrip_trajectory(path: Path, folder: Path) -> None:
    """A trajectory a command accepted loads, and comes back equal through the writer."""
    from facilitator.recording import load_trajectory, save_trajectory

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a last line cut short is dropped with a warning
        game = load_trajectory(path)
        copy_path = folder / "roundtrip" / "again.jsonl"
        save_trajectory(copy_path, game)
        again = load_trajectory(copy_path)
    assert again == game, path
    shutil.rmtree(folder / "roundtrip")


@pytest.mark.parametrize("name", ["game.jsonl", "trivia.jsonl", "undo.jsonl"])
@fuzz(30)
@given(data=st.data())
def test_a_mutated_trajectory_is_learned_or_refused_in_one_line(examples, template, name, data):
    """``learn`` given a spoilt trajectory: one line and nothing written, or a policy."""
    mutated = data.draw(trajectory_mutations((template / name).read_bytes()), label="mutated")
    with examples(name, "policy.json") as example:
        (example.folder / name).write_bytes(mutated.data)
        outcome = example.check(["learn", name, "-o", "out/policy.json"], valid=mutated.valid)
        if outcome.code == 0:
            _roundtrip_trajectory(example.folder / name, example.folder)
            _roundtrip_policy(example.folder / "out" / "policy.json")


# --- policies ------------------------------------------------------------------------------------


def _roundtrip_policy(path: Path) -> None:
    """A policy a command accepted loads, and its document comes back equal from JSON."""
    from facilitator.policy import Policy, PolicyDocument

    policy = Policy.load(path)
    text = policy.document.model_dump_json()
    assert PolicyDocument.model_validate_json(text) == policy.document, path


@pytest.mark.parametrize("name", ["policy.json", "trivia-policy.json"])
@fuzz(30)
@given(data=st.data())
def test_a_mutated_policy_is_used_or_refused_in_one_line(examples, template, name, data):
    """``rules`` and ``facilitate`` given a spoilt policy, a hand-edited one say."""
    from facilitator.policy import PolicyDocument

    source = (template / name).read_bytes()
    mutated = data.draw(
        json_file_mutations(source, required_fields(PolicyDocument)), label="mutated"
    )
    activity = "bingo" if name == "policy.json" else "trivia"
    with examples(name) as example:
        (example.folder / name).write_bytes(mutated.data)
        rules = example.check(["rules", name], valid=mutated.valid)
        played = example.check(
            ["facilitate", activity, "--policy", name, "--games", "1", "--players", "2"],
            valid=mutated.valid,
        )
        assert rules.code == played.code, (rules, played)
        if rules.code == 0:
            _roundtrip_policy(example.folder / name)


# --- the robot's settings: room file, robot file -------------------------------------------------

#: What ``run --robot local`` says once the room file is read, for want of an IR camera.
_NO_IR_CAMERA = "the robot needs an IR camera"


@fuzz(40)
@given(data=st.data())
def test_a_mutated_room_file_is_read_or_refused_in_one_line(examples, template, data):
    """``run --robot local --room FILE``: the room file is read before any camera opens, so a
    good one ends at the missing IR camera and a bad one is named."""
    from facilitator_hardware.room import RoomFile, load_room, save_room

    source = (template / "room.json").read_bytes()
    mutated = data.draw(json_file_mutations(source, required_fields(RoomFile)), label="mutated")
    with examples("room.json", "policy.json") as example:
        room = example.folder / "room.json"
        room.write_bytes(mutated.data)
        outcome = example.check(
            [
                "run",
                "bingo",
                "--policy",
                "policy.json",
                "--robot",
                "local",
                "--room",
                "room.json",
                "--mute",
                "--no-drive",
                "--players",
                "2",
                "--record",
                "out/run.jsonl",
            ],
        )
        accepted = _NO_IR_CAMERA in outcome.err
        assert accepted or "room.json" in outcome.err, outcome
        if mutated.valid is not None:
            assert accepted == mutated.valid, outcome
        if accepted:
            loaded = load_room(room)
            save_room(example.folder / "again.json", loaded)
            assert load_room(example.folder / "again.json") == loaded


@pytest.fixture(scope="module")
def ros(ros_domain: int) -> int:
    """ROS 2 on this computer only, on a domain of this run's own."""
    pytest.importorskip("rclpy")
    return ros_domain


@fuzz(30)
@given(data=st.data())
def test_a_mutated_robot_file_is_read_or_refused_in_one_line(examples, template, ros, data):
    """``ros2 seats --robot-file FILE``: the robot file is read before staff are asked
    anything, so a good one ends at the first question (no one answers) and a bad one is
    named."""
    from facilitator_hardware.ros2.robotfile import RobotFile, load_robot_file, save_robot_file

    source = (template / "robot.json").read_bytes()
    mutated = data.draw(json_file_mutations(source, required_fields(RobotFile)), label="mutated")
    with examples("robot.json") as example:
        robot = example.folder / "robot.json"
        robot.write_bytes(mutated.data)
        outcome = example.check(
            [
                "ros2",
                "seats",
                "bingo",
                "--players",
                "1",
                "-o",
                "out/room.json",
                "--robot-file",
                "robot.json",
                "--timeout",
                "0.5",
            ],
        )
        accepted = "no answer for the front of the room" in outcome.err
        assert accepted or "robot.json" in outcome.err, outcome
        if mutated.valid is not None:
            assert accepted == mutated.valid, outcome
        if accepted:
            loaded = load_robot_file(robot)
            save_robot_file(example.folder / "again.json", loaded)
            assert load_robot_file(example.folder / "again.json") == loaded


@fuzz(10)
@given(data=st.data())
def test_a_mutated_room_journal_is_replayed_or_skipped(examples, template, ros, data):
    """``ros2 fake --journal FILE``: what a fake robot replays on starting again. A line it
    cannot use is skipped, as when it came, and the fake robot starts all the same."""
    from facilitator_hardware.ros2.protocol import RoomEvent

    source = (template / "journal.jsonl").read_bytes()
    mutated = data.draw(trajectory_lines(source, RoomEvent), label="mutated")
    with examples("journal.jsonl") as example:
        (example.folder / "journal.jsonl").write_bytes(mutated.data)
        outcome, after = example.run(
            [
                "ros2",
                "fake",
                "bingo",
                "--players",
                "2",
                "--journal",
                "journal.jsonl",
                "--fps",
                "1",
                "--parent",
                str(_finished_pid()),
            ],
        )
        # The journal is the fake robot's to add to; nothing else may change.
        before = {k: v for k, v in example.before.items() if k != "journal.jsonl"}
        check_promises(
            outcome, before, {k: v for k, v in after.items() if k != "journal.jsonl"}, valid=True
        )
        assert "fake robot ready" in outcome.out, outcome


# --- perception: seat maps, card manifests, images -----------------------------------------------


@fuzz(30)
@given(data=st.data())
def test_a_mutated_seat_map_is_read_or_refused_in_one_line(examples, template, data):
    """``perceive bingo --ir FRAME --seats MAP``."""
    from facilitator_bingo.perception.seats import SeatMap

    source = (template / "seats.json").read_bytes()
    mutated = data.draw(json_file_mutations(source, required_fields(SeatMap)), label="mutated")
    with examples("seats.json", "ir.png") as example:
        (example.folder / "seats.json").write_bytes(mutated.data)
        outcome = example.check(
            ["perceive", "bingo", "--ir", "ir.png", "--seats", "seats.json"], valid=mutated.valid
        )
        if outcome.code == 0:
            loaded = SeatMap.load(example.folder / "seats.json")
            loaded.save(example.folder / "again.json")
            assert SeatMap.load(example.folder / "again.json") == loaded


@fuzz(40)
@given(data=st.data())
def test_a_mutated_bingo_card_manifest_is_read_or_refused_in_one_line(examples, template, data):
    """``perceive bingo PHOTO --materials DIR`` with one card's manifest spoilt."""
    from facilitator_bingo.perception.manifest import (
        CardManifest,
        load_manifests,
        manifest_json,
    )

    name = data.draw(st.sampled_from(["card-1.json", "card-2.json"]), label="manifest")
    source = (template / "cards" / name).read_bytes()
    mutated = data.draw(json_file_mutations(source, required_fields(CardManifest)), label="mutated")
    with examples("cards", "photo.png") as example:
        (example.folder / "cards" / name).write_bytes(mutated.data)
        outcome = example.check(
            ["perceive", "bingo", "photo.png", "--materials", "cards"], valid=mutated.valid
        )
        if outcome.code == 0:
            for manifest in load_manifests(example.folder / "cards"):
                again = CardManifest.model_validate_json(manifest_json(manifest))
                assert again == manifest


@fuzz(40)
@given(data=st.data())
def test_a_mutated_trivia_card_manifest_is_read_or_refused_in_one_line(examples, template, data):
    """``perceive trivia PHOTO --materials DIR`` with the cards' manifest spoilt."""
    from facilitator_trivia.perception.manifest import (
        CardsManifest,
        load_manifest,
        manifest_json,
    )

    source = (template / "tcards" / "cards.json").read_bytes()
    mutated = data.draw(
        json_file_mutations(source, required_fields(CardsManifest)), label="mutated"
    )
    with examples("tcards", "photo.png") as example:
        (example.folder / "tcards" / "cards.json").write_bytes(mutated.data)
        outcome = example.check(
            ["perceive", "trivia", "photo.png", "--materials", "tcards"], valid=mutated.valid
        )
        if outcome.code == 0:
            manifest = load_manifest(example.folder / "tcards")
            assert CardsManifest.model_validate_json(manifest_json(manifest)) == manifest


def _chunk(kind: bytes, body: bytes, *, crc_ok: bool = True) -> bytes:
    crc = zlib.crc32(kind + body) & 0xFFFFFFFF
    return (
        struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc if crc_ok else crc ^ 1)
    )


#: (bit depths allowed, samples a pixel) of each PNG colour type.
_PNG_TYPES = {
    0: ((1, 2, 4, 8, 16), 1),
    2: ((8, 16), 3),
    3: ((1, 2, 4, 8), 1),
    4: ((8, 16), 2),
    6: ((8, 16), 4),
}


@st.composite
def png_images(draw: st.DrawFn) -> Mutated:
    """A small PNG whose header may lie: its size, depth, colour type, checksums, data."""
    honest = draw(st.booleans())
    ctype = draw(st.sampled_from(sorted(_PNG_TYPES)))
    depths, samples = _PNG_TYPES[ctype]
    depth = draw(st.sampled_from(depths))
    width, height = draw(st.integers(1, 48)), draw(st.integers(1, 48))
    claimed_w, claimed_h, claimed_depth, claimed_type = width, height, depth, ctype
    lie = "none"
    if not honest:
        lie = draw(
            st.sampled_from(
                [
                    "size",
                    "huge",
                    "zero",
                    "depth",
                    "type",
                    "crc",
                    "data",
                    "no-end",
                    "iccp",
                    "no-idat",
                ]
            )
        )
        if lie == "size":
            claimed_w, claimed_h = draw(st.integers(1, 4000)), draw(st.integers(1, 4000))
        elif lie == "huge":
            claimed_w = draw(st.sampled_from([20_000, 50_000, 100_000, 2**31 - 1]))
            claimed_h = draw(st.sampled_from([20_000, 50_000, 100_000, 2**31 - 1]))
        elif lie == "zero":
            claimed_w = 0
        elif lie == "depth":
            claimed_depth = draw(st.sampled_from([0, 3, 5, 7, 32, 255]))
        elif lie == "type":
            claimed_type = draw(st.sampled_from([1, 5, 7, 255, 3]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    row_bytes = math.ceil(width * samples * depth / 8)
    raw = b"".join(
        b"\x00" + rng.integers(0, 256, row_bytes, np.uint8).tobytes() for _ in range(height)
    )
    if lie == "data":
        raw = raw[: len(raw) // 2]
    ihdr = struct.pack(">IIBBBBB", claimed_w, claimed_h, claimed_depth, claimed_type, 0, 0, 0)
    parts = [b"\x89PNG\r\n\x1a\n", _chunk(b"IHDR", ihdr)]
    if ctype == 3 or claimed_type == 3:
        parts.append(_chunk(b"PLTE", rng.integers(0, 256, 3 * 16, np.uint8).tobytes()))
    if lie == "iccp":  # a broken colour profile: libpng warns about such
        parts.append(_chunk(b"iCCP", b"icc\x00\x00" + zlib.compress(b"not a profile" * 20)))
    if lie != "no-idat":
        parts.append(_chunk(b"IDAT", zlib.compress(raw), crc_ok=lie != "crc"))
    if lie != "no-end":
        parts.append(_chunk(b"IEND", b""))
    data = b"".join(parts)
    what = f"PNG {width}x{height} type {ctype} depth {depth}, lie: {lie}"
    big_enough = width >= 8 and height >= 8
    if lie == "none":
        valid: bool | None = big_enough
    elif lie in ("huge", "zero", "depth", "no-idat"):
        valid = False
    else:
        valid = None
    return Mutated(data, what, valid)


@st.composite
def images(draw: st.DrawFn, template: Path) -> Mutated:
    """A PNG made to lie, or a valid PNG, JPEG or BMP with bytes or header fields changed."""
    kind = draw(st.sampled_from(["png", "png", "jpeg", "bmp", "bytes"]))
    if kind == "png":
        return draw(png_images())
    if kind == "bytes":
        name = draw(st.sampled_from(["photo.png", "photo.jpg", "photo.bmp"]))
        mutated = draw(byte_mutations((template / name).read_bytes()))
        return Mutated(mutated.data, f"{name}: {mutated.what}", None)
    if kind == "jpeg":
        data = bytearray((template / "photo.jpg").read_bytes())
        at = data.find(b"\xff\xc0")  # the frame header: precision, height, width
        height = draw(st.sampled_from([0, 1, 7, 64, 65_000, 65_535]))
        width = draw(st.sampled_from([0, 1, 7, 96, 65_000, 65_535]))
        data[at + 5 : at + 9] = struct.pack(">HH", height, width)
        valid = None if (height, width) != (64, 96) else True
        if height * width > 50_000_000 or 0 in (height, width):
            valid = False
        return Mutated(bytes(data), f"JPEG claims {width}x{height}", valid)
    data = bytearray((template / "photo.bmp").read_bytes())
    width = draw(st.sampled_from([96, 0, 1, -96, 50_000, 2**31 - 1]))
    height = draw(st.sampled_from([64, -64, 0, 50_000, 2**31 - 1, -(2**31)]))
    bits = draw(st.sampled_from([24, 0, 1, 7, 32, 64]))
    data[18:26] = struct.pack("<ii", width, height)
    data[28:30] = struct.pack("<H", bits)
    valid = True if (width, abs(height), bits) == (96, 64, 24) else None
    if abs(width) * abs(height) > 50_000_000:
        valid = False
    return Mutated(bytes(data), f"BMP claims {width}x{height} at {bits} bits", valid)


@fuzz(40)
@given(data=st.data())
def test_a_hostile_image_is_read_or_refused_in_one_line(examples, template, data):
    """``perceive`` of a camera frame and of an IR frame, Bingo's and Trivia's readers."""
    image = data.draw(images(template), label="image")
    with examples("cards", "tcards") as example:
        (example.folder / "frame.img").write_bytes(image.data)
        for argv in (
            ["perceive", "bingo", "frame.img", "--materials", "cards"],
            ["perceive", "trivia", "frame.img", "--materials", "tcards"],
            ["perceive", "bingo", "--ir", "frame.img"],
        ):
            outcome = example.check(argv, valid=image.valid)
            if outcome.code == 0:
                assert outcome.out.count("\n") == 1, outcome
                assert json.loads(outcome.out)["image"] == "frame.img"
        # A camera replaying a folder of frames reads them with the robot's own reader.
        from facilitator_hardware.cameras import load_image

        for ir in (False, True):
            try:
                frame = load_image(example.folder / "frame.img", ir=ir)
            except FacilitatorError as exc:
                assert "\n" not in str(exc) and str(exc).startswith(str(example.folder)), exc
            else:
                assert frame.dtype == np.uint8 and frame.ndim == (2 if ir else 3)


# --- recordings ----------------------------------------------------------------------------------

COMMON_RATES = (8000, 11025, 16000, 22050, 24000, 32000, 44100, 48000, 88200, 96000)


@st.composite
def wav_files(draw: st.DrawFn) -> Mutated:
    """A WAV file whose header may lie about format, rate, channels, sample width, sizes."""
    audio_format = draw(st.sampled_from([1, 1, 1, 1, 3, 0xFFFE, 0, 2]))
    channels = draw(st.sampled_from([1, 1, 1, 2, 0, 3, 8, 65_535]))
    rate = draw(
        st.sampled_from([16000, 16000, 8000, 44100, 48000, 0, 1, 16001, 2**31 - 1, 2**32 - 1])
    )
    bits = draw(st.sampled_from([16, 16, 16, 8, 24, 32, 0, 1, 64]))
    frames = draw(st.integers(0, 6000))
    width = max(1, (bits + 7) // 8)
    count = min(frames * max(1, channels) * width, 64_000)
    samples = np.random.default_rng(frames).integers(-3000, 3000, count // 2 + 1, np.int16)
    body = samples.tobytes()[:count]
    size_lie = draw(st.sampled_from(["none", "none", "zero", "huge", "double", "half", "odd"]))
    data_size = {
        "none": len(body),
        "zero": 0,
        "huge": 0xFFFFFFFF,
        "double": 2 * len(body),
        "half": len(body) // 2,
        "odd": len(body) + 1,
    }[size_lie]
    byte_rate = draw(st.sampled_from([rate * channels * width, 0, 2**32 - 1])) & 0xFFFFFFFF
    block = draw(st.sampled_from([channels * width, 0, 7])) & 0xFFFF
    fmt = struct.pack("<HHIIHH", audio_format, channels, rate & 0xFFFFFFFF, byte_rate, block, bits)
    layout = draw(st.sampled_from(["plain", "plain", "list", "no-data", "data-first", "no-fmt"]))
    chunks = []
    if layout != "no-fmt" and layout != "data-first":
        chunks.append(b"fmt " + struct.pack("<I", len(fmt)) + fmt)
    if layout == "list":
        note = b"INFOISFT\x05\x00\x00\x00fuzz\x00\x00"
        chunks.append(b"LIST" + struct.pack("<I", len(note)) + note)
    if layout != "no-data":
        chunks.append(b"data" + struct.pack("<I", data_size) + body)
    if layout == "data-first":
        chunks.append(b"fmt " + struct.pack("<I", len(fmt)) + fmt)
    payload = b"WAVE" + b"".join(chunks)
    riff = draw(st.sampled_from([len(payload), 0, 0xFFFFFFFF, len(payload) // 2]))
    data = b"RIFF" + struct.pack("<I", riff) + payload
    what = (
        f"WAV format {audio_format}, {channels} ch, {rate} Hz, {bits} bits, {frames} frames,"
        f" sizes {size_lie}, riff {riff}, {layout}"
    )
    valid: bool | None = None
    honest = layout in ("plain", "list") and riff == len(payload) and size_lie == "none"
    if (audio_format, bits) == (1, 16) and rate in COMMON_RATES and 1 <= channels <= 8 and honest:
        valid = True
    if audio_format == 1 and (bits in (8, 24, 32, 0) or rate not in COMMON_RATES or not channels):
        valid = False
    if layout in ("no-data", "no-fmt", "data-first"):
        valid = False
    if draw(st.integers(0, 4)) == 0:
        mutated = draw(byte_mutations(data))
        return Mutated(mutated.data, f"{what}; {mutated.what}", None)
    return Mutated(data, what, valid)


@fuzz(15)
@given(data=st.data())
def test_a_hostile_recording_is_heard_or_refused_in_one_line(examples, template, data):
    """``listen --wav FILE``: a header that lies is one line; a true one is listened to."""
    wav = data.draw(wav_files(), label="wav")
    with examples() as example:
        (example.folder / "in.wav").write_bytes(wav.data)
        outcome = example.check(["listen", "bingo", "--wav", "in.wav"], valid=wav.valid)
        for line in outcome.out.splitlines():
            assert json.loads(line)["source"] == "in.wav", outcome


# --- Trivia's question banks ---------------------------------------------------------------------

_CELLS = [
    "",
    " ",
    "x" * 200_000,
    "a\nb",
    '"',
    "\x00",
    "\r",
    "é",
    "\U0001f642",
    "E",
    "b",
    " A ",
    "=1+1",
    "a,b",
    "\udcff",
]


@st.composite
def csv_mutations(draw: st.DrawFn, data: bytes) -> Mutated:
    """A question CSV with cells, the header or rows changed, or its bytes."""
    if draw(st.integers(0, 4)) == 0:
        mutated = draw(byte_mutations(data))
        valid = False if not _utf8(mutated.data.removeprefix(b"\xef\xbb\xbf")) else None
        return Mutated(mutated.data, mutated.what, valid)
    rows = list(csv.reader(io.StringIO(data.decode())))
    kind = draw(
        st.sampled_from(
            [
                "cell",
                "cell",
                "header",
                "drop-column",
                "extra-cells",
                "short-row",
                "drop-rows",
                "bom",
                "semicolons",
                "reorder",
            ]
        )
    )
    valid: bool | None = None
    if kind == "cell":
        row = draw(st.integers(1, len(rows) - 1))
        column = draw(st.integers(0, len(rows[0]) - 1))
        value = draw(st.sampled_from(_CELLS))
        name = rows[0][column]
        rows[row][column] = value
        what = f"row {row + 1} {name} = {value!r:.40}"
        required = name in ("question", "a", "b", "c", "d", "answer", "hint")
        if required and not value.strip():
            valid = False
        if name == "answer" and value.strip().upper() not in ("A", "B", "C", "D"):
            valid = False
    elif kind == "header":
        column = draw(st.integers(0, len(rows[0]) - 1))
        value = draw(st.sampled_from(["", "QUESTION", " hint ", "bogus", "a", "answer"]))
        what = f"header {rows[0][column]} -> {value!r}"
        rows[0][column] = value
        if value == "bogus":
            valid = False
    elif kind == "drop-column":
        column = draw(st.integers(0, len(rows[0]) - 1))
        what = f"column {rows[0][column]} dropped"
        valid = rows[0][column] in ("fact", "id")
        rows = [r[:column] + r[column + 1 :] for r in rows]
    elif kind == "extra-cells":
        rows[1] = [*rows[1], "stray", "more"]
        what = "a row with cells beyond the header"
        valid = False  # an unquoted comma shifted them: no cell of the row can be trusted
    elif kind == "short-row":
        rows[1] = rows[1][:3]
        what = "a row cut short"
        valid = False
    elif kind == "drop-rows":
        rows = rows[:1]
        what = "the header only"
        valid = False
    elif kind == "reorder":
        order = draw(st.permutations(range(len(rows[0]))))
        rows = [[r[i] for i in order] for r in rows]
        what = f"columns in order {order}"
        valid = True
    out = io.StringIO()
    delimiter = ";" if kind == "semicolons" else ","
    csv.writer(out, delimiter=delimiter).writerows(rows)
    text = out.getvalue().encode("utf-8", "surrogateescape")
    if kind == "bom":
        return Mutated(b"\xef\xbb\xbf" + text, "a byte order mark first", True)
    if kind == "semicolons":
        return Mutated(text, "cells split by semicolons", False)
    if not _utf8(text):
        valid = False
    return Mutated(text, what, valid)


def _check_bank(path: Path) -> None:
    """Every question of a bank a command accepted can be written to a file and spoken."""
    from facilitator_trivia.questions import load_bank

    for question in load_bank(path):
        question.model_dump_json().encode("utf-8")
        for text in (question.question, *question.options, question.hint, question.fact or "x"):
            text.encode("utf-8")
            assert text.strip(), question


@pytest.mark.parametrize("name", ["questions.csv", "questions.json"])
@fuzz(30)
@given(data=st.data())
def test_a_mutated_question_file_is_taken_or_refused_row_by_row(examples, template, name, data):
    """``trivia-questions FILE`` and ``demo trivia --questions FILE``."""
    source = (template / name).read_bytes()
    if name.endswith(".csv"):
        mutated = data.draw(csv_mutations(source), label="mutated")
    else:
        mutated = data.draw(
            json_file_mutations(
                source, ["question", "a", "b", "c", "d", "answer", "hint"], model_at=1
            ),
            label="mutated",
        )
    with examples(name) as example:
        (example.folder / name).write_bytes(mutated.data)
        checked = example.check(["trivia-questions", name], valid=mutated.valid, rows=True)
        played = example.check(
            [
                "demo",
                "trivia",
                "--scripted",
                "--players",
                "2",
                "--questions",
                name,
                "-o",
                "out/quiz.jsonl",
            ],
            valid=mutated.valid,
            rows=True,
        )
        assert checked.code == played.code, (checked, played)
        if checked.code == 0:
            _check_bank(example.folder / name)
            _roundtrip_trajectory(example.folder / "out" / "quiz.jsonl", example.folder)


# --- every command's arguments -------------------------------------------------------------------


def _leaves(
    parser: argparse.ArgumentParser, prefix: tuple[str, ...] = ()
) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    """Every command that runs something, with its parser: ``("ros2", "seats")``, …"""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield prefix, parser
    for sub in subs:
        for name, child in sub.choices.items():
            yield from _leaves(child, (*prefix, name))


def _commands() -> dict[tuple[str, ...], argparse.ArgumentParser]:
    """Every command's parser, built as for a command line naming it: a command offers the
    installed activities' options (Trivia's ``--questions``) only then."""
    found: dict[tuple[str, ...], argparse.ArgumentParser] = {}
    for top, _ in _leaves(build_parser()):
        parser = build_parser([top[0]])
        found.update((name, child) for name, child in _leaves(parser) if name == top)
    return found


COMMANDS = _commands()
#: Kept out of every draw: the fake robot's watch on the process that started it.
_NEVER = {"parent", "help", "version"}


@dataclass(frozen=True)
class Value:
    """A command-line value, and whether the option's type refuses it (False) or takes it
    (True), or it depends on what else is given (None)."""

    text: str
    valid: bool | None = None


def _v(*texts: str, valid: bool | None = None) -> list[Value]:
    return [Value(t, valid) for t in texts]


LONG_NAME = "n" * 300
#: Hostile values, for any option; those no path may be.
HOSTILE_PATHS = [
    *_v(
        "",
        LONG_NAME,
        f"folder/{LONG_NAME}/x",
        "/".join(["d" * 200] * 21),
        "/dev/full",
        "fifo",
        valid=False,
    ),
    *_v(
        "folder",
        "link.json",
        "\udcff.json",
        "nothere.json",
        ".",
        "/",
        "policy.json/x",
        "-1",
        "new/deeper/file.json",
        "é.json",
    ),
]
HOSTILE_NUMBERS = [
    *_v("", "x", "1e3", "0x10", "²", "1.5", "nan", valid=False),
    *_v("-1", "0", str(10**400), "4294967296", " 3", "٣", "+2"),
]
HOSTILE_FLOATS = [
    *_v("", "x", "1,5", valid=False),
    *_v("-1", "0", "nan", "inf", "-inf", "1e400", "1e-400", "0.0001", "1000"),
]
HOSTILE_TEXT = [
    *_v("\udcff", "Ann\udcff", "two\nlines", "tab\there", valid=False),
    *_v("", " ", "n" * 300, ",", "Ann,,Bo", "Siobhán", "-x", "--"),
]
HOSTILE_ANY = _v(
    "",
    "-1",
    str(10**400),
    "\udcff",
    LONG_NAME,
    "/dev/full",
    "fifo",
    "folder",
    "bogus",
    "=",
    "a=b",
    "0",
)

#: Values that may work, by option (the destination argparse gives it).
GOOD: dict[str, list[Value]] = {
    "activity": _v("bingo", "trivia", "BINGO", "singalong", "nope"),
    "output": _v("out.jsonl", "out.json", "new/out.json", "cards-new", "game.jsonl", "cards"),
    "trajectories": _v("game.jsonl", "trivia.jsonl", "undo.jsonl", "runs", "."),
    "policy": _v("policy.json", "trivia-policy.json", "game.jsonl"),
    "json": _v("table.json", "new/table.json", "policy.json"),
    "record": _v("rec.jsonl", "new/rec.jsonl", "game.jsonl"),
    "images": _v("photo.png", "photo.jpg", "ir.png", "cards/card-1.png"),
    "materials": _v("cards", "tcards", "folder"),
    "seats": _v("seats.json", "ir.png"),
    "wav": _v("speech.wav"),
    "data": _v("data", "data-new"),
    "questions": _v("questions.csv", "questions.json"),
    "file": _v("questions.csv", "questions.json"),
    "robot_file": _v("robot.json"),
    "journal": _v("journal-new.jsonl"),
    "robot": _v("local", "simulator", "bogus"),
    "room": _v("room.json", "policy.json"),
    "camera": _v("nothere.mp4", "folder"),
    "ir_camera": _v("nothere.mp4", "folder"),
    "option": _v("nav_timeout=1", "speedup=2", "bogus=1", "nav_timeout=x"),
    "pronounce": _v("siobhan=SH AH V AO N", "word=ZZ TOP", "x="),
    "names": _v("Ann,Bo", "Mary,John,Ruth,George", "Ann"),
    "called": _v("5,12,33", "", "5", "0", "76", "5,5", "²"),
    "device": _v("0", "nothing"),
    "scenario": _v("3", *(("1", "2") if LONG else ())),
    "algorithm": _v("c45", "cart"),
    "demonstrator": _v("Sam", "Siobhán"),
    "name": _v("Sam", "Siobhán"),
    "timeout": _v("0.3", "1"),
    "beside": _v("0.6", "1", "5"),
    "speedup": _v("10", "1000"),
    "fps": _v("15", "1000"),
    "distractors": _v("0", "3", "50", "51"),
    "min_confidence": _v("0.5", "0", "1"),
    "mistakes": _v("0", "0.1", "1"),
    "games": _v("1", "2"),
    "players": _v("1", "2", "4", "6", "12", "13"),
    "seed": _v("0", "1", "4294967295"),
}


def _kind(action: argparse.Action) -> str:
    """What an option's values are, from its type."""
    from facilitator.cli import common

    kinds = {
        common.file_path: "path",
        common.seed_number: "number",
        common.whole_number: "number",
        common.positive_number: "number",
        common.plain_text: "text",
        float: "float",
        int: "number",
    }
    return kinds.get(action.type, "str")  # type: ignore[arg-type]


def _hostile(action: argparse.Action) -> list[Value]:
    from facilitator.cli import common

    kind = _kind(action)
    pool = {
        "path": HOSTILE_PATHS,
        "float": HOSTILE_FLOATS,
        "text": HOSTILE_TEXT,
        "number": HOSTILE_NUMBERS,
        "str": HOSTILE_ANY,
    }[kind]
    if action.type is common.seed_number:
        pool = [*pool, *_v("-1", "4294967296", str(10**400), valid=False)]
    if action.type is common.positive_number:
        pool = [*pool, *_v("0", "-1", str(common.MAX_GAMES + 1), str(10**400), valid=False)]
    if action.choices is not None:
        pool = [*pool, *_v("9", "", "C45", valid=False)]
    return pool


def _name(action: argparse.Action) -> str:
    """The option's name: its destination, or an activity option's own name."""
    return action.dest.rpartition(":")[2]  # "activity_option:trivia:questions"


def _values(action: argparse.Action) -> st.SearchStrategy[Value]:
    good = GOOD.get(_name(action)) or [Value("1")]
    choices = [Value(str(c), True) for c in action.choices or ()]
    if action.dest == "scenario":
        choices = [c for c in choices if c.text in {v.text for v in good}]
    return st.one_of(
        st.sampled_from(choices or good),
        st.sampled_from(good),
        st.sampled_from(_hostile(action)),
    )


@st.composite
def command_lines(draw: st.DrawFn, command: tuple[str, ...]) -> tuple[list[str], list[Value]]:
    """A command line for ``command``: its required arguments, a random choice of the rest,
    each with a value drawn for its kind; and the values given."""
    parser = COMMANDS[command]
    actions = [a for a in parser._actions if a.dest not in _NEVER]
    positionals = [a for a in actions if not a.option_strings]
    optionals = [a for a in actions if a.option_strings]
    forced = {"listen": {"wav"}}.get(command[0], set())
    # An experiment's own count of games always, so that scenario 1 learns from a few games
    # rather than the minutes its default takes.
    forced |= {"experiment": {"games"}}.get(command[0], set())
    often = {"demo": {"scripted"}, "run": {"mute", "no_drive", "record"}}.get(command[0], set())
    chosen = [a for a in optionals if a.required or a.dest in forced]
    chosen += [a for a in optionals if a.dest in often and draw(st.integers(0, 3))]
    extra = [a for a in optionals if a not in chosen]
    chosen += draw(st.lists(st.sampled_from(extra), max_size=5, unique=True)) if extra else []
    given: list[Value] = []
    argv = list(command)

    def values_for(action: argparse.Action) -> list[str]:
        if action.nargs == 0:
            return []
        count = draw(st.integers(1, 3)) if action.nargs in ("+", "*") else 1
        if action.nargs == "?" and draw(st.booleans()):
            return []
        drawn = [draw(_values(action)) for _ in range(count)]
        given.extend(drawn)
        return [v.text for v in drawn]

    for action in positionals[:1]:  # the activity (or the first file) comes first
        argv += values_for(action)
    for action in chosen:
        flag = draw(st.sampled_from(action.option_strings))
        values = values_for(action)
        if values and draw(st.integers(0, 5)) == 0 and len(values) == 1:
            argv.append(f"{flag}={values[0]}")
        else:
            argv += [flag, *values]
    for action in positionals[1:]:
        argv += values_for(action)
    if draw(st.integers(0, 15)) == 0:
        stray = draw(st.sampled_from(["--bogus", "extra", "-z"]))
        argv.append(stray)
        given.append(Value(stray, False))
    return argv, given


_FINISHED: list[int] = []


def _finished_pid() -> int:
    """The id of a process that has ended, for ``ros2 fake --parent``."""
    if not _FINISHED:
        done = subprocess.run(
            [sys.executable, "-c", "import os; print(os.getpid())"],
            capture_output=True,
            text=True,
            check=True,
        )
        _FINISHED.append(int(done.stdout))
    return _FINISHED[0]


@pytest.mark.parametrize("command", sorted(COMMANDS), ids=" ".join)
@fuzz(8)
@given(data=st.data())
def test_any_command_line_is_done_or_refused_in_one_line(examples, request, command, data):
    """Options drawn from the command's own parser, with valid and hostile values."""
    if command[0] == "ros2":
        request.getfixturevalue("ros")
    argv, given_values = data.draw(command_lines(command), label="argv")
    if command == ("ros2", "fake"):
        argv += ["--parent", str(_finished_pid())]
    refused = any(v.valid is False for v in given_values)
    force = "--force" in argv
    # A robot told to wait for staff on unsure decisions stops when their input ends (here at
    # once), and says so: exit code 1, as for a session staff stopped.
    stops = command == ("run",) and "--confirm-unsure" in argv
    with examples() as example:
        check = example.check(argv, force=force, rows=True, stops=stops)
        if refused:
            assert check.code == 2, check
        if check.code == 1:
            assert check.err.endswith("the session was stopped by staff\n"), check


def test_every_command_is_fuzzed() -> None:
    """The plugins' commands are among those drawn from the parser."""
    names = {" ".join(c) for c in COMMANDS}
    assert {
        "room",
        "ros2 seats",
        "ros2 robot-file",
        "ros2 fake",
        "trivia-questions",
        "demo",
        "learn",
        "perceive",
        "listen",
        "run",
        "teach",
    } <= names
