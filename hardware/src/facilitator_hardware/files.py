"""The small JSON files a robot is set up with (room file, robot file): read and written safely.

Reading refuses what is not a regular file, anything far larger than such a file, and JSON
nested deeper than it would be (:data:`MAX_DEPTH`), before parsing, as every JSON reader of
:mod:`facilitator.jsonio` does. Writing is atomic, and replaces an existing file only when
asked (``--force``).
"""

import json
import stat
from pathlib import Path
from typing import Any, Final

from pydantic import BaseModel, TypeAdapter

from facilitator.errors import DataFileError
from facilitator.jsonio import atomic_write_text, nesting_depth, parse_json_model, read_bytes

# nesting_depth lives in the core now, with every other JSON reader; it is still found here.
__all__ = ["MAX_BYTES", "MAX_DEPTH", "load_file", "nesting_depth", "save_file"]

#: A settings file is a few kilobytes; anything far larger is not one.
MAX_BYTES: Final = 1 << 20
#: Settings files nest a few levels deep; deeper input is refused unparsed.
MAX_DEPTH: Final = 8


def load_file(path: Path, adapter: TypeAdapter[Any], what: str) -> Any:
    """Read ``path`` as ``what`` (``"room"``); each problem is one line naming file and field."""
    path = Path(path)
    data = read_bytes(path, f"a {what} file")
    if len(data) > MAX_BYTES:
        raise DataFileError(f"{path}: {len(data)} bytes is too large for a {what} file")
    return parse_json_model(path, data, adapter, what, max_depth=MAX_DEPTH)


def save_file(path: Path, model: BaseModel, what: str, *, force: bool = False) -> None:
    """Write ``model`` to ``path`` atomically; an existing file is replaced only with ``force``."""
    path = Path(path)
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise DataFileError(f"{path}: cannot check the file ({exc.strerror or exc})") from None
    if mode is not None:
        if not stat.S_ISREG(mode):
            raise DataFileError(f"{path}: is not a regular file; give a file name for the {what}")
        if not force:
            raise DataFileError(f"{path}: already exists; pass --force to replace it")
    text = json.dumps(model.model_dump(mode="json"), indent=2) + "\n"
    atomic_write_text(path, text, overwrite=force)
