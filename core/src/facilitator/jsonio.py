"""JSON files on disk: written atomically, read back into validated models with one-line errors.

Every file the system writes (policies, whole trajectories, results) goes through
:func:`atomic_write_text`, so a crash or a full disk never leaves half a file behind and an
existing file is either wholly replaced or untouched. :func:`read_json_model` turns every way a
file can be wrong into a single :class:`~facilitator.errors.DataFileError` line that names the
file and the field.
"""

import contextlib
import json
import os
import secrets
import stat
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeVar, overload

from pydantic import BaseModel, TypeAdapter, ValidationError

from facilitator.errors import DataFileError

ModelT = TypeVar("ModelT", bound=BaseModel)
T = TypeVar("T")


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


def atomic_write_text(path: Path, text: str, *, overwrite: bool = True) -> None:
    """Write ``text`` (UTF-8) to ``path`` as :func:`atomic_write_bytes` does."""
    atomic_write_bytes(path, text.encode("utf-8"), overwrite=overwrite)


def atomic_write_bytes(path: Path, data: bytes, *, overwrite: bool = True) -> None:
    """Write ``data`` to ``path`` so that readers see the old file or the new one.

    The bytes go to a temporary file in the same folder, is flushed to disk, then renamed over
    ``path``; if anything fails the temporary file is removed and ``path`` is left as it was.
    With ``overwrite=False`` an existing ``path`` is never replaced (``DataFileError``). Missing
    parent folders are created.
    """
    path = Path(path)
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DataFileError(f"{folder}: cannot create the folder ({exc.strerror})") from None
    if not overwrite and path.exists():
        raise _exists_error(path)
    temp = folder / f".{path.name}.{secrets.token_hex(4)}.tmp"
    try:
        # os.open with 0o666 lets the umask decide the permissions, as for any new file.
        fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with open(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        if path.exists():
            with contextlib.suppress(OSError):
                os.chmod(temp, path.stat().st_mode & 0o7777)
        if overwrite:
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
    """Give ``temp`` the name ``path`` only if nothing is there, then drop ``temp``."""
    try:
        # A hard link refuses an existing target atomically, closing the gap after exists().
        os.link(temp, path)
    except FileExistsError:
        raise _exists_error(path) from None
    except OSError:  # file systems without hard links: the exists() check above must do
        if path.exists():
            raise _exists_error(path) from None
        os.replace(temp, path)
        return
    temp.unlink()


def _exists_error(path: Path) -> DataFileError:
    return DataFileError(f"{path}: already exists; choose another file name")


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
    return None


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
    to give instead (``what`` names it with its article: "a policy file")."""
    check_regular(Path(path), what)
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise DataFileError(f"{path}: not found; give the path of {what}") from None
    except IsADirectoryError:
        raise DataFileError(f"{path}: is a folder; give the path of {what}") from None
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read ({exc.strerror or exc})") from None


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


def parse_json_model(path: Path, data: bytes, adapter_or_model: Any, what: str) -> Any:
    """Validate ``data``, read from ``path``, as :func:`read_json_model` does."""
    if not data.strip():
        raise DataFileError(f"{path}: empty file; expected a {what} file")
    is_model = isinstance(adapter_or_model, type) and issubclass(adapter_or_model, BaseModel)
    try:
        if is_model:
            return adapter_or_model.model_validate_json(data)
        return adapter_or_model.validate_json(data)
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
