"""JSON files on disk: written atomically, read back into validated models with one-line errors.

Every file the system writes (policies, whole trajectories, results) goes through
:func:`atomic_write_text`, so a crash or a full disk never leaves half a file behind and an
existing file is either wholly replaced or untouched; a link, folder, device or FIFO is never
written over (:func:`check_output`). :func:`read_json_model` turns every way a
file can be wrong into a single :class:`~facilitator.errors.DataFileError` line that names the
file and the field.

Reading never blocks and never recurses without bound: anything but a regular file is refused
before and after it is opened (a FIFO would block for ever), and JSON nested deeper than
:data:`MAX_DEPTH` is refused before a parser sees it. ``NaN``, ``Infinity`` and numbers too
large for a float are not JSON and never in a file facilitator writes: they are refused too.
"""

import contextlib
import json
import math
import os
import re
import secrets
import stat
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Final, TypeVar, overload

import pydantic_core
from pydantic import BaseModel, TypeAdapter, ValidationError

from facilitator.errors import DataFileError

ModelT = TypeVar("ModelT", bound=BaseModel)
T = TypeVar("T")

#: The files the system writes nest a few levels deep; far deeper JSON is refused unparsed, as
#: Python's own parser recurses once per level and would fail with a RecursionError.
MAX_DEPTH: Final = 64
# Opening a FIFO without O_NONBLOCK waits for a writer; O_NOCTTY keeps a terminal device from
# becoming the process's controlling terminal. Neither exists on Windows, which needs neither.
_OPEN_FLAGS: Final = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)


#: A temporary file is named ``.NAME.PID.HEX.tmp`` beside the file it becomes: the writer's
#: pid lets a later write tell what a killed writer left from what a live one is writing.
_TEMP_NAME = re.compile(r"\.(?P<name>.*)\.(?P<pid>\d+)\.[0-9a-f]{8}\.tmp")
#: Temporary files named before the pid was part of the name: ``.NAME.HEX.tmp``.
_OLD_TEMP_NAME = re.compile(r"\..*\.[0-9a-f]{8}\.tmp")
#: A temporary file without a pid is left over once it is this old (seconds): a write takes
#: well under a second, so nothing is still being written into it.
STALE_SECONDS: Final = 10 * 60
#: A temporary file whose writer's pid is alive is left over after a day: the pid was reused.
REUSED_PID_SECONDS: Final = 24 * 60 * 60
#: How much of a file's name its temporary file repeats, keeping that name under NAME_MAX.
_TEMP_STEM = 64


class OutputExistsError(DataFileError):
    """The file to write exists, and was not to be replaced."""


def fsync_folder(folder: Path) -> None:
    """Make a rename or a new file in ``folder`` survive a power cut (POSIX only)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # platforms that cannot open a folder (Windows) need no such step
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def check_output(path: Path, *, overwrite: bool) -> None:
    """One ``DataFileError`` line unless ``path`` may be written.

    A new name may be written, in a folder that exists or can be made; an existing regular
    file only with ``overwrite`` (else :class:`OutputExistsError`). A symbolic link, folder,
    device, FIFO or socket never may, not even with ``overwrite``: a rename over it would put a
    plain file in place of the link or the device node itself (``/dev/stdout``, ``/dev/null``).
    Writers call it first, so a command can also call it before long work to fail early.
    """
    path = Path(path)
    if path.name in ("", ".", ".."):
        raise DataFileError(f"{path}: not a file name; give the name of the file to write")
    try:
        mode = os.lstat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        _check_folders(path)
        return
    except OSError as exc:
        raise DataFileError(f"{path}: cannot write ({exc.strerror or exc})") from None
    if stat.S_ISLNK(mode):
        raise DataFileError(
            f"{path}: is a symbolic link; give the path of a regular file, not of a link"
        )
    if stat.S_ISDIR(mode):
        raise DataFileError(f"{path}: is a folder; give the name of a file to write")
    if not stat.S_ISREG(mode):
        raise DataFileError(
            f"{path}: is {_kind_of(mode)}, not a regular file; give the name of a file to write"
        )
    if not overwrite:
        raise _exists_error(path)


def _kind_of(mode: int) -> str:
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a special file"


def _check_folders(path: Path) -> None:
    """One line if the nearest existing folder of ``path`` is not a folder (a file, say)."""
    for folder in path.parents:
        try:
            mode = os.stat(folder).st_mode
        except (FileNotFoundError, NotADirectoryError):
            continue
        except OSError as exc:
            raise DataFileError(
                f"{path}: cannot write in {folder} ({exc.strerror or exc})"
            ) from None
        if not stat.S_ISDIR(mode):
            raise DataFileError(
                f"{path}: {folder} is not a folder; give a path whose parent is a folder"
            )
        return


def _make_folder(path: Path) -> Path:
    """The folder of ``path``, made with its parents if need be; one line if it cannot be."""
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _check_folders(path)  # a file in the way is named as such
        raise DataFileError(f"{folder}: cannot create the folder ({exc.strerror})") from None
    return folder


def temporary_path(path: Path) -> Path:
    """A new name for a temporary file that will become ``path``, in the same folder."""
    stem = Path(path).name[:_TEMP_STEM]
    return Path(path).with_name(f".{stem}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def remove_stale_temporaries(folder: Path, *, now: float | None = None) -> list[Path]:
    """Remove the temporary files killed writers left in ``folder``; returns those removed.

    A file whose writer is still running is never touched, nor anything that is not a regular
    file. Cleaning up never stops a write: what cannot be removed stays.
    """
    now = time.time() if now is None else now
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        if not (entry.name.startswith(".") and entry.name.endswith(".tmp")):
            continue
        try:
            info = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if not stat.S_ISREG(info.st_mode):
            continue
        age = now - info.st_mtime
        match = _TEMP_NAME.fullmatch(entry.name)
        if match is not None:
            stale = not _running(int(match["pid"])) or age > REUSED_PID_SECONDS
        else:
            stale = _OLD_TEMP_NAME.fullmatch(entry.name) is not None and age > STALE_SECONDS
        if stale:
            with contextlib.suppress(OSError):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
    return removed


def _running(pid: int) -> bool:
    """True unless process ``pid`` is known not to run on this computer."""
    if pid <= 0 or os.name == "nt":  # Windows' os.kill would end the process, not probe it
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OverflowError:  # no process has such a number
        return False
    except OSError:  # another user's process (EPERM) is running
        return True
    return True


def atomic_write_text(path: Path, text: str, *, overwrite: bool = True) -> None:
    """Write ``text`` (UTF-8) to ``path`` as :func:`atomic_write_bytes` does."""
    atomic_write_bytes(path, text.encode("utf-8"), overwrite=overwrite)


def atomic_write_bytes(path: Path, data: bytes, *, overwrite: bool = True) -> None:
    """Write ``data`` to ``path`` so that readers see the old file or the new one.

    The bytes go to a temporary file in the same folder, are flushed to disk, then renamed over
    ``path``; if anything fails the temporary file is removed and ``path`` is left as it was.
    ``path`` must pass :func:`check_output`: with ``overwrite=False`` an existing ``path`` is
    never replaced (:class:`OutputExistsError`, decided atomically, so of two writers racing
    for a new name exactly one wins), and what is not a regular file never is. Missing parent
    folders are created; temporary files killed writers left in the folder are removed.
    """
    path = Path(path)
    check_output(path, overwrite=overwrite)
    folder = _make_folder(path)
    remove_stale_temporaries(folder)
    temp = temporary_path(path)
    try:
        # os.open with 0o666 lets the umask decide the permissions, as for any new file.
        fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with open(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        if overwrite:
            # Checked again just before the rename: the write may have taken a while.
            check_output(path, overwrite=True)
            with contextlib.suppress(OSError):
                os.chmod(temp, os.lstat(path).st_mode & 0o7777)
            os.replace(temp, path)
        else:
            _publish_new(temp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            temp.unlink()
        if isinstance(exc, OSError) and not isinstance(exc, FileExistsError):
            raise DataFileError(f"{path}: cannot write ({exc.strerror or exc})") from None
        raise
    fsync_folder(folder)


def _publish_new(temp: Path, path: Path) -> None:
    """Give ``temp`` the name ``path`` only if nothing is there, then drop ``temp``.

    Atomic either way: a hard link, or on file systems without them an exclusive create of
    ``path`` that the rename then fills, refuses a name another writer took first.
    """
    try:
        os.link(temp, path)
    except FileExistsError:
        raise _exists_error(path) from None
    except OSError:
        try:
            os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            raise _exists_error(path) from None
        os.replace(temp, path)
        return
    temp.unlink()


def _exists_error(path: Path) -> OutputExistsError:
    return OutputExistsError(f"{path}: already exists; choose another file name")


def format_location(loc: Sequence[int | str]) -> str:
    """A pydantic error location as a field path: ``("users", 0, "id")`` → ``users[0].id``."""
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


def describe_validation_error(exc: ValidationError, *, skip: int = 0) -> str:
    """The first problem of ``exc`` as ``field path: message``, noting how many more there are.

    ``skip`` drops that many leading location parts (the tag of a discriminated union).
    """
    errors = exc.errors(include_url=False)
    first = errors[0]
    message = str(first["msg"]).removeprefix("Value error, ")
    where = format_location(first["loc"][skip:])
    text = f"{where}: {message}" if where else message
    if len(errors) > 1:
        others = len(errors) - 1
        text += f" (and {others} more problem{'s' if others > 1 else ''})"
    return text


def json_error_position(data: bytes | str) -> tuple[int, int, str] | None:
    """(line, column, reason) where ``data`` stops being JSON, or None if it parses."""
    try:
        json.loads(data)
    except json.JSONDecodeError as exc:
        return exc.lineno, exc.colno, exc.msg
    except UnicodeDecodeError as exc:
        return 1, exc.start + 1, "not UTF-8 text"
    except (ValueError, RecursionError) as exc:
        # Python's own limits (an integer longer than sys.get_int_max_str_digits(), nesting
        # deeper than the recursion limit) say nothing of where: pydantic's parser does.
        line, column, reason = _parser_position(data)
        if "integer string conversion" in str(exc):
            reason = f"a number longer than {sys.get_int_max_str_digits()} digits"
        return line, column, reason
    return None


_POSITION = re.compile(r"^(?P<reason>.*) at line (?P<line>\d+) column (?P<column>\d+)$")


def _parser_position(data: bytes | str) -> tuple[int, int, str]:
    """Where pydantic's JSON parser stops in ``data`` that Python's refuses."""
    try:
        pydantic_core.from_json(data)
    except ValueError as exc:
        found = _POSITION.match(str(exc))
        if found:
            return int(found["line"]), int(found["column"]), found["reason"]
        return 1, 1, str(exc)
    return 1, 1, "beyond what Python's JSON reader accepts"


_STRING: Final = re.compile(rb'"[^"\\]*(?:\\.[^"\\]*)*"?', re.DOTALL)
_NOT_BRACKET: Final = bytes(b for b in range(256) if b not in b"[]{}")


def nesting_depth(data: bytes) -> int:
    """How deep JSON arrays and objects nest in ``data`` (brackets inside strings ignored)."""
    # Strings go first (a string cut short runs to the end), then everything but brackets,
    # both in C; only the brackets are counted in Python.
    brackets = _STRING.sub(b"", data).translate(None, _NOT_BRACKET)
    depth = deepest = 0
    for byte in brackets:
        if byte in (0x5B, 0x7B):  # [ {
            depth += 1
            deepest = max(deepest, depth)
        else:
            depth -= 1
    return deepest


def check_depth(where: object, data: bytes, what: str, limit: int = MAX_DEPTH) -> None:
    """One ``DataFileError`` line if JSON ``data`` nests deeper than ``limit``.

    ``where`` names the file (and line) for the message; ``what`` the kind of file, with its
    article ("a policy file").
    """
    depth = nesting_depth(data)
    if depth > limit:
        raise DataFileError(
            f"{where}: JSON nested {depth} deep, but {what} nests at most {limit}; "
            f"give {what} that facilitator wrote"
        )


class _NotFinite(ValueError):
    """A number JSON cannot hold was found: ``NaN``, ``Infinity`` or one beyond a float."""

    def __init__(self, token: str) -> None:
        super().__init__(token)
        self.token = token


def _refuse_constant(token: str) -> float:
    raise _NotFinite(token)


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _NotFinite(text if len(text) <= 20 else f"{text[:20]}…")
    return value


def _float_sized_int(text: str) -> int:
    value = int(text)
    try:
        float(value)
    except OverflowError:  # a validator would take it for a float as infinity
        raise _NotFinite(f"{text[:20]}… ({len(text)} digits)") from None
    return value


def _loads_finite(data: bytes, *, ints: bool = False) -> Any:
    """``json.loads`` that raises :class:`_NotFinite` for a number that is not finite; with
    ``ints``, for a whole number too large for a float too."""
    return json.loads(
        data,
        parse_constant=_refuse_constant,
        parse_float=_finite_float,
        parse_int=_float_sized_int if ints else None,
    )


def _not_finite_error(path: Path, exc: _NotFinite, what: str) -> DataFileError:
    return DataFileError(
        f"{path}: holds the number {exc.token}, but {what} holds only finite numbers; "
        f"give {what} that facilitator wrote"
    )


def check_finite(path: Path, data: bytes, what: str) -> None:
    """One ``DataFileError`` line if JSON ``data`` holds ``NaN``, ``Infinity`` or a number
    too large for a float; data that is not JSON at all is left for the validator to place.

    A whole number too large for a float is refused too: no file facilitator writes holds one,
    and a field of floats would take it as infinity.
    """
    try:
        _loads_finite(data, ints=True)
    except _NotFinite as exc:
        raise _not_finite_error(path, exc, what) from None
    except (ValueError, RecursionError):
        pass


def check_regular(path: Path, what: str) -> None:
    """One ``DataFileError`` line unless ``path`` is a regular file (or a link to one).

    A FIFO, device or socket is refused before it is opened: reading one could block for ever.
    """
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise DataFileError(f"{path}: not found; give the path of {what}") from None
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(mode):
        raise DataFileError(f"{path}: is a folder; give the path of {what}")
    if not stat.S_ISREG(mode):
        raise DataFileError(f"{path}: is not a regular file; give the path of {what}")


def read_bytes(path: Path, what: str) -> bytes:
    """The bytes of ``path``, or one ``DataFileError`` line saying what went wrong and what
    to give instead (``what`` names it with its article: "a policy file").

    The file is checked before it is opened, opened without blocking, and checked again on
    the open descriptor, so a FIFO put in its place between the two cannot block the read.
    """
    path = Path(path)
    check_regular(path, what)
    try:
        fd = os.open(path, _OPEN_FLAGS)
    except FileNotFoundError:
        raise DataFileError(f"{path}: not found; give the path of {what}") from None
    except IsADirectoryError:
        raise DataFileError(f"{path}: is a folder; give the path of {what}") from None
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            raise DataFileError(f"{path}: is a folder; give the path of {what}")
        if not stat.S_ISREG(mode):
            raise DataFileError(f"{path}: is not a regular file; give the path of {what}")
        # O_NONBLOCK does not apply to regular files: this reads the whole file.
        with open(fd, "rb", closefd=False) as handle:
            return handle.read()
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)


def read_json_value(path: Path, what: str, *, max_depth: int = MAX_DEPTH) -> Any:
    """``path`` parsed as plain JSON, for a reader that looks inside before it validates.

    Every problem is one ``DataFileError`` line: not a regular file, empty, nested deeper than
    ``max_depth``, a number that is not finite, not JSON (with line and column). ``what`` names
    the file with its article.
    """
    path = Path(path)
    return parse_json_value(path, read_bytes(path, what), what, max_depth=max_depth)


def parse_json_value(path: Path, data: bytes, what: str, *, max_depth: int = MAX_DEPTH) -> Any:
    """``data``, read from ``path``, parsed as :func:`read_json_value` does."""
    if not data.strip():
        raise DataFileError(f"{path}: empty file; expected {what}")
    check_depth(path, data, what, max_depth)
    try:
        return _loads_finite(data)
    except _NotFinite as exc:
        raise _not_finite_error(path, exc, what) from None
    except (ValueError, RecursionError):
        position = json_error_position(data) or (1, 1, "not JSON")
        line, column, reason = position
        raise DataFileError(
            f"{path}: not valid JSON at line {line} column {column} ({reason}); expected {what}"
        ) from None


@overload
def read_json_model(path: Path, adapter_or_model: type[ModelT], what: str) -> ModelT: ...


@overload
def read_json_model(path: Path, adapter_or_model: TypeAdapter[T], what: str) -> T: ...


def read_json_model(path: Path, adapter_or_model: Any, what: str) -> Any:
    """Read ``path`` as JSON and validate it with a model class or a ``TypeAdapter``.

    ``what`` names the kind of file for the reader ("policy", "results"). Every problem is one
    ``DataFileError`` line: ``<path>: not found``, ``<path>: not valid JSON at line L column C``
    or ``<path>: <field path>: <message>``.
    """
    path = Path(path)
    return parse_json_model(path, read_bytes(path, f"a {what} file"), adapter_or_model, what)


def parse_json_model(
    path: Path, data: bytes, adapter_or_model: Any, what: str, *, max_depth: int = MAX_DEPTH
) -> Any:
    """Validate ``data``, read from ``path``, as :func:`read_json_model` does.

    JSON nested deeper than ``max_depth`` is refused before it is parsed; a number that is not
    finite, after validation, so that a model that forbids it names the field instead.
    """
    if not data.strip():
        raise DataFileError(f"{path}: empty file; expected a {what} file")
    check_depth(path, data, f"a {what} file", max_depth)
    is_model = isinstance(adapter_or_model, type) and issubclass(adapter_or_model, BaseModel)
    try:
        if is_model:
            value = adapter_or_model.model_validate_json(data)
        else:
            value = adapter_or_model.validate_json(data)
    except ValidationError as exc:
        if exc.errors()[0]["type"] == "json_invalid":
            position = json_error_position(data)
            if position is not None:
                line, column, reason = position
                raise DataFileError(
                    f"{path}: not valid JSON at line {line} column {column} ({reason}); "
                    f"expected a {what} file"
                ) from None
        raise DataFileError(f"{path}: {describe_validation_error(exc)}") from None
    check_finite(path, data, f"a {what} file")
    return value
