"""Demonstration trajectories on disk: append-only JSON Lines that survive a crash.

A trajectory file holds one JSON object per line, each with a ``kind``::

    {"kind": "header", "activity": "…", "seed": 3, …}     who, which activity, how it was set up
    {"kind": "step", "index": 0, "observation": …, "command": …}
    {"kind": "undo", "index": 0}                          step 0 was taken back
    {"kind": "step", "index": 0, …}                       the step given instead
    {"kind": "end", "steps": 1, "finished": "…"}          the demonstration is complete

:class:`TrajectoryWriter` writes a line per step and forces it to disk, so a crash loses at most
the step in progress; a file without its end line can be resumed or loaded as an incomplete
demonstration. :func:`load_trajectory` validates every observation with the activity's own
observation class and reports a bad line as ``<path>:<line>: <field path>: <message>``.
"""

import contextlib
import errno
import functools
import hashlib
import json
import os
import stat
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Annotated, Any, Self

from pydantic import Field, TypeAdapter, ValidationError, create_model

from facilitator.errors import DataFileError, FacilitatorError, UnknownActivityError
from facilitator.jsonio import (
    OutputExistsError,
    atomic_write_bytes,
    atomic_write_text,
    check_depth,
    describe_validation_error,
    json_error_position,
    read_bytes,
)
from facilitator.models import Command, Observation
from facilitator.models.trajectory import (
    TRAJECTORY_FORMAT,
    TRAJECTORY_VERSION,
    Step,
    Trajectory,
    TrajectoryEnd,
    TrajectoryHeader,
    Undo,
)
from facilitator.plugins import default_host

try:  # POSIX: keep two programs from recording into the same file at once
    import fcntl
except ImportError:  # pragma: no cover - Windows has no fcntl
    fcntl = None  # type: ignore[assignment]

#: The file name suffix of trajectory files.
TRAJECTORY_SUFFIX = ".jsonl"

_KINDS = "header, step, undo or end"


class TruncatedTrajectoryWarning(UserWarning):
    """A trajectory file's last line was cut short, most likely by a crash while writing it."""


class RecordingError(FacilitatorError, ValueError):
    """A recording was used in a way that would make its file wrong (nothing was written)."""


class NothingToUndoError(RecordingError):
    """``undo`` was asked for while the recording holds no step."""


# --- line formats ---------------------------------------------------------------------------


@functools.cache
def step_model(observation_type: type[Observation]) -> type[Step]:
    """A :class:`Step` model whose observation validates as ``observation_type``."""
    if not (isinstance(observation_type, type) and issubclass(observation_type, Observation)):
        raise TypeError(f"{observation_type!r} is not an Observation class")
    if observation_type is Observation:
        return Step
    return create_model(
        f"{observation_type.__name__}Step",
        __base__=Step,
        __module__=__name__,
        observation=(observation_type, ...),
    )


@functools.cache
def line_adapter(observation_type: type[Observation]) -> TypeAdapter[Any]:
    """The ``TypeAdapter`` of one trajectory line for an activity's observation class."""
    line = step_model(observation_type) | TrajectoryHeader | Undo | TrajectoryEnd
    # The union is built at run time from the activity's class, so it has no static type.
    annotated: Any = Annotated[line, Field(discriminator="kind")]
    return TypeAdapter(annotated)


_header_adapter = TypeAdapter(TrajectoryHeader)


def _line_problem(exc: ValidationError) -> str:
    """What is wrong with one line, without the union tag pydantic puts first in locations."""
    first = exc.errors(include_url=False)[0]
    if first["type"] == "union_tag_not_found":
        return f"kind: missing; every line has a kind: {_KINDS}"
    if first["type"] == "union_tag_invalid":
        return f"kind: {first['input'].get('kind')!r} is not a line kind ({_KINDS})"
    if first["type"] in {"dict_type", "model_type"} and not first["loc"]:
        return "expected a JSON object"
    return describe_validation_error(exc, skip=1)


# --- reading ----------------------------------------------------------------------------------


@dataclass
class _Contents:
    """What a trajectory file holds, and where its last whole line ends."""

    header: TrajectoryHeader
    steps: list[Step] = field(default_factory=list)
    complete: bool = False
    #: Byte offset just past the last whole line, and whether that line lacks its newline.
    whole_end: int = 0
    needs_newline: bool = False
    #: Line number of a last line cut short by a crash, or None.
    cut_line: int | None = None


def _split_lines(data: bytes) -> list[tuple[int, bytes, int, bool]]:
    """(line number, text, end offset, terminated) of every line of ``data``."""
    lines = []
    start = 0
    number = 0
    while start < len(data):
        number += 1
        stop = data.find(b"\n", start)
        if stop < 0:
            lines.append((number, data[start:], len(data), False))
            break
        lines.append((number, data[start:stop], stop + 1, True))
        start = stop + 1
    return lines


def _parse_header(path: Path, number: int, text: bytes) -> TrajectoryHeader:
    where = f"{path}:{number}"
    try:
        return _header_adapter.validate_json(text)
    except ValidationError as exc:
        position = json_error_position(text)
        if position is not None:
            raise DataFileError(
                f"{where}: not valid JSON at column {position[1]} ({position[2]}); "
                "the first line of a trajectory file is its header"
            ) from None
        raw = _raw_object(text)
        if raw.get("kind") != "header":
            raise DataFileError(
                f"{where}: not a trajectory header (kind {raw.get('kind')!r}); "
                "the first line of a trajectory file is its header"
            ) from None
        if raw.get("format") != TRAJECTORY_FORMAT:
            raise DataFileError(
                f"{where}: not a facilitator trajectory (format {raw.get('format')!r}, "
                f"expected {TRAJECTORY_FORMAT!r})"
            ) from None
        version = raw.get("version")
        if isinstance(version, int) and version > TRAJECTORY_VERSION:
            raise DataFileError(
                f"{where}: written by a newer facilitator (trajectory version {version}, this "
                f"one reads version {TRAJECTORY_VERSION}); upgrade facilitator"
            ) from None
        raise DataFileError(f"{where}: header: {describe_validation_error(exc)}") from None


def _raw_object(text: bytes) -> dict[str, Any]:
    """``text`` (valid JSON) as a dict, or an empty one if it holds something else."""
    raw = json.loads(text)
    return raw if isinstance(raw, dict) else {}


def _observation_type_of(path: Path, header: TrajectoryHeader) -> type[Observation]:
    try:
        return default_host().activity(header.activity).observation_type
    except UnknownActivityError as exc:
        raise UnknownActivityError(f"{path}: {exc}") from None


def _read_contents(
    path: Path, observation_type: type[Observation] | None, data: bytes | None = None
) -> _Contents:
    """Validate the whole file line by line; a cut-short last line is noted, not an error.

    ``data`` is the file's content when the caller has read it already.
    """
    path = Path(path)
    if data is None:
        data = read_bytes(path, "a trajectory file")
    lines = [line for line in _split_lines(data) if line[1].strip()]
    if not lines:
        raise DataFileError(f"{path}: empty file; a trajectory file starts with its header line")
    # No line facilitator writes nests deeply: a deep one is refused before any parser
    # recurses into it, the last line too (a crash cuts a line short, it does not nest it).
    for number, text, _, _ in lines:
        check_depth(f"{path}:{number}", text, "a trajectory file")
    number, text, end, terminated = lines[0]
    if not terminated and json_error_position(text) is not None:
        raise DataFileError(
            f"{path}:{number}: the header line is cut short; the recording stopped before it "
            "began, so there is nothing to load"
        )
    contents = _Contents(header=_parse_header(path, number, text), whole_end=end)
    contents.needs_newline = not terminated
    if observation_type is None:
        observation_type = _observation_type_of(path, contents.header)
    adapter = line_adapter(observation_type)
    for number, text, end, terminated in lines[1:]:
        try:
            line = adapter.validate_json(text)
        except ValidationError as exc:
            position = json_error_position(text)
            if position is not None and not terminated:
                contents.cut_line = number
                break
            if position is not None:
                raise DataFileError(
                    f"{path}:{number}: not valid JSON at column {position[1]} ({position[2]})"
                ) from None
            raise DataFileError(f"{path}:{number}: {_line_problem(exc)}") from None
        problem = _apply_line(contents, line)
        if problem:
            raise DataFileError(f"{path}:{number}: {problem}")
        contents.whole_end = end
        contents.needs_newline = not terminated
    return contents


def _apply_line(contents: _Contents, line: object) -> str | None:
    """Add one validated line to ``contents``; a description of what is wrong, if anything."""
    steps = contents.steps
    if contents.complete:
        return "a line after the end line; the end line must be the last"
    if isinstance(line, TrajectoryHeader):
        return "a second header line; a trajectory file has one header, on its first line"
    if isinstance(line, Step):
        if line.index != len(steps):
            return f"step index {line.index} where index {len(steps)} comes next"
        seen = len(line.observation.users)
        if seen != contents.header.players:
            return (
                f"the step observes {seen} users, the header says {contents.header.players} players"
            )
        steps.append(
            Step(
                index=line.index,
                observation=line.observation,
                command=line.command,
                override=line.override,
            )
        )
    elif isinstance(line, Undo):
        if not steps:
            return f"undo of step {line.index}, but no step is left to take back"
        if line.index != len(steps) - 1:
            return f"undo of step {line.index}, but the last step is {len(steps) - 1}"
        steps.pop()
    elif isinstance(line, TrajectoryEnd):
        if line.steps != len(steps):
            return f"the end line counts {line.steps} steps, the file holds {len(steps)}"
        contents.complete = True
    return None


def load_trajectory(path: Path, observation_type: type[Observation] | None = None) -> Trajectory:
    """Load a trajectory file, validating each observation as ``observation_type``.

    Without ``observation_type`` the class comes from the installed activity the header names.
    A last line cut short by a crash is dropped with a :class:`TruncatedTrajectoryWarning`; a
    file without its end line loads with ``complete=False``. Any other problem raises one
    ``DataFileError`` line naming the file, the line and the field.
    """
    return _trajectory(Path(path), _read_contents(Path(path), observation_type))


def _trajectory(path: Path, contents: _Contents) -> Trajectory:
    """The trajectory ``contents`` hold, warning of a last line cut short."""
    if contents.cut_line is not None:
        warnings.warn(
            f"{path}:{contents.cut_line}: last line cut short (the recording stopped while "
            f"writing it); loaded the {len(contents.steps)} steps before it",
            TruncatedTrajectoryWarning,
            stacklevel=3,
        )
    return Trajectory(
        header=contents.header, steps=tuple(contents.steps), complete=contents.complete
    )


def load_trajectories(
    paths: Iterable[Path], observation_type: type[Observation] | None = None
) -> list[Trajectory]:
    """Load several trajectory files; a folder stands for its ``*.jsonl`` files, by name.

    A demonstration is learned from once: a file given twice (by two names, or inside a
    folder also given) or two files with the same content are one ``DataFileError`` line.
    """
    found: list[Path] = []
    for path in map(Path, paths):
        if path.is_dir():
            inside = sorted(path.glob(f"*{TRAJECTORY_SUFFIX}"))
            if not inside:
                raise DataFileError(
                    f"{path}: no trajectory files (*{TRAJECTORY_SUFFIX}) in this folder"
                )
            found.extend(inside)
        else:
            found.append(path)
    loaded: list[Trajectory] = []
    by_place: dict[Path, Path] = {}
    by_content: dict[str, Path] = {}
    for path in found:
        data = read_bytes(path, "a trajectory file")
        place, digest = path.resolve(), hashlib.sha256(data).hexdigest()
        first = by_place.get(place) or by_content.get(digest)
        if first is not None:
            why = (
                f"given twice (the same file as {first})"
                if place in by_place
                else f"the same demonstration as {first} (the files are identical)"
            )
            raise DataFileError(f"{path}: {why}; give each demonstration once, or it counts twice")
        by_place[place], by_content[digest] = path, path
        loaded.append(_trajectory(path, _read_contents(path, observation_type, data)))
    return loaded


# --- writing --------------------------------------------------------------------------------


def _line(model: Step | TrajectoryHeader | Undo | TrajectoryEnd) -> bytes:
    # A step staff did not override is written as before overrides existed.
    exclude = {"override"} if isinstance(model, Step) and not model.override else None
    return model.model_dump_json(exclude=exclude).encode() + b"\n"


def save_trajectory(path: Path, trajectory: Trajectory, *, overwrite: bool = False) -> None:
    """Write a whole trajectory at once, atomically; an existing file is kept unless
    ``overwrite``. An incomplete trajectory is written without its end line."""
    parts = [_line(trajectory.header), *(_line(step) for step in trajectory.steps)]
    if trajectory.complete:
        parts.append(_line(TrajectoryEnd(steps=len(trajectory.steps))))
    atomic_write_text(Path(path), b"".join(parts).decode(), overwrite=overwrite)


class TrajectoryWriter:
    """Records a demonstration step by step into an append-only trajectory file.

    Make one with :meth:`create` (a new file) or :meth:`resume` (a file left unfinished).
    Each :meth:`append` and :meth:`undo` reaches the disk before it returns. Used as a context
    manager, a block that ends normally finishes the file; one that raises leaves it without an
    end line, ready to be resumed.
    """

    def __init__(
        self,
        path: Path,
        header: TrajectoryHeader,
        handle: Any,
        steps: list[Step],
        observation_type: type[Observation] | None,
    ) -> None:
        """Use :meth:`create` or :meth:`resume`; this takes an already open, locked file."""
        self._path = path
        self._header = header
        self._handle = handle
        self._steps = steps
        self._observation_type = observation_type
        self._finished: Trajectory | None = None

    # -- opening

    @classmethod
    def create(cls, path: Path, header: TrajectoryHeader, *, overwrite: bool = False) -> Self:
        """Start a new trajectory file holding ``header``.

        An existing file is never touched unless ``overwrite`` (``--force``), and what is not a
        regular file (a link, a device, a folder) never is. The file appears whole, header
        included, as :func:`~facilitator.jsonio.atomic_write_bytes` writes it.
        """
        path = Path(path)
        try:
            atomic_write_bytes(path, _line(header), overwrite=overwrite)
        except OutputExistsError:
            raise DataFileError(
                f"{path}: already exists; choose another file name for the new demonstration"
            ) from None
        return cls(path, header, _open_locked(path), [], None)

    @classmethod
    def resume(cls, path: Path, observation_type: type[Observation] | None = None) -> Self:
        """Reopen an unfinished trajectory file to append more steps.

        A last line cut short by a crash is removed first, with a warning.
        """
        path = Path(path)
        handle = _open_locked(path)
        try:
            contents = _read_contents(path, observation_type)
            if contents.complete:
                raise DataFileError(
                    f"{path}: already finished (it has an end line); record into a new file"
                )
            if contents.cut_line is not None:
                warnings.warn(
                    f"{path}:{contents.cut_line}: last line cut short (the recording stopped "
                    f"while writing it); removed it, resuming after {len(contents.steps)} steps",
                    TruncatedTrajectoryWarning,
                    stacklevel=2,
                )
            os.ftruncate(handle.fileno(), contents.whole_end)
            if contents.needs_newline:
                _write_all(handle.fileno(), b"\n")
            os.fsync(handle.fileno())
        except BaseException:
            handle.close()
            raise
        return cls(path, contents.header, handle, contents.steps, observation_type)

    # -- state

    @property
    def path(self) -> Path:
        """The trajectory file."""
        return self._path

    @property
    def header(self) -> TrajectoryHeader:
        """The header written on the file's first line."""
        return self._header

    @property
    def steps(self) -> tuple[Step, ...]:
        """The steps recorded so far, without those taken back."""
        return tuple(self._steps)

    @property
    def closed(self) -> bool:
        """True once the file is finished or closed; nothing more can be recorded."""
        return self._handle is None

    @property
    def trajectory(self) -> Trajectory:
        """The demonstration so far; ``complete`` once :meth:`finish` has run."""
        if self._finished is not None:
            return self._finished
        return Trajectory(header=self._header, steps=tuple(self._steps), complete=False)

    # -- recording

    def append(self, observation: Observation, command: Command, *, override: bool = False) -> Step:
        """Record that ``command`` was given on seeing ``observation``; on disk on return.

        ``override`` marks a command staff gave instead of the policy's on a robot.
        """
        self._check_open("append a step")
        if not isinstance(observation, self._observation_type or Observation):
            expected = (self._observation_type or Observation).__name__
            raise RecordingError(
                f"{self._path}: cannot record a {type(observation).__name__}; the steps so "
                f"far observe {expected}"
            )
        if len(observation.users) != self._header.players:
            raise RecordingError(
                f"{self._path}: the observation has {len(observation.users)} users, the "
                f"header says {self._header.players} players"
            )
        step = Step(
            index=len(self._steps), observation=observation, command=command, override=override
        )
        self._write(_line(step))
        self._steps.append(step)
        if self._observation_type is None:
            self._observation_type = type(observation)
        return step

    def undo(self) -> Step:
        """Take back the last step (an undo line is appended) and return it."""
        self._check_open("undo a step")
        if not self._steps:
            raise NothingToUndoError(f"{self._path}: nothing to undo; no step is recorded")
        last = self._steps[-1]
        self._write(_line(Undo(index=last.index)))
        self._steps.pop()
        return last

    def finish(self) -> Trajectory:
        """Write the end line, close the file and return the complete trajectory."""
        self._check_open("finish it")
        self._write(_line(TrajectoryEnd(steps=len(self._steps))))
        self._finished = Trajectory(header=self._header, steps=tuple(self._steps))
        self._close_handle()
        return self._finished

    def close(self) -> None:
        """Stop recording without an end line; :meth:`resume` can carry on later."""
        if self._handle is not None:
            self._close_handle()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if exc_type is None and self._handle is not None:
            self.finish()
        else:
            self.close()

    def __repr__(self) -> str:
        state = "finished" if self._finished is not None else "closed" if self.closed else "open"
        return f"<TrajectoryWriter {str(self._path)!r} {len(self._steps)} steps, {state}>"

    # -- file handling

    def _check_open(self, doing: str) -> None:
        if self._handle is None:
            state = "finished" if self._finished is not None else "closed"
            raise RecordingError(f"{self._path}: the recording is {state}; cannot {doing}")

    def _write(self, data: bytes) -> None:
        """Append ``data`` and force it to disk; on failure the file is cut back as it was."""
        fd = self._handle.fileno()
        size = os.fstat(fd).st_size
        try:
            _write_all(fd, data)
            os.fsync(fd)
        except OSError as exc:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, size)
            raise DataFileError(f"{self._path}: cannot write ({exc.strerror or exc})") from None

    def _close_handle(self) -> None:
        handle, self._handle = self._handle, None
        handle.close()  # closing also releases the lock


def _write_all(fd: int, data: bytes) -> None:
    """Write all of ``data`` straight to the file; no buffer can flush a stray tail later."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


#: Flags that keep opening for writing from following a link or waiting on a FIFO (POSIX).
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)


def _open_locked(path: Path) -> Any:
    """Open ``path`` for appending and take an exclusive lock on it; a regular file only."""
    try:
        # No O_CREAT: resuming must not make an empty file where none was. A link is not
        # followed, and a FIFO without a reader fails at once instead of blocking.
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | _NOFOLLOW | _NONBLOCK)
    except FileNotFoundError:
        raise DataFileError(f"{path}: not found; give the path of a trajectory file") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise DataFileError(
                f"{path}: is a symbolic link; give the path of the trajectory file itself"
            ) from None
        raise DataFileError(f"{path}: cannot open for writing ({exc.strerror or exc})") from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise DataFileError(f"{path}: is not a regular file; give the path of a trajectory file")
    handle = os.fdopen(fd, "ab", buffering=0)
    if fcntl is not None:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            raise DataFileError(
                f"{path}: another program is recording into it; finish or close it there first"
            ) from None
    return handle
