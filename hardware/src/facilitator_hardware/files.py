"""The small JSON files a robot is set up with (room file, robot file): read and written safely.

Reading refuses what is not a regular file, anything far larger than such a file, and JSON
nested deeper than it would be, before parsing. Writing is atomic, and replaces an existing
file only when asked (``--force``).
"""

import json
import stat
from pathlib import Path
from typing import Any, Final

from pydantic import BaseModel, TypeAdapter

from facilitator.errors import DataFileError
from facilitator.jsonio import atomic_write_text, parse_json_model, read_bytes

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
    depth = nesting_depth(data)
    if depth > MAX_DEPTH:
        raise DataFileError(f"{path}: nested {depth} deep; a {what} file nests at most {MAX_DEPTH}")
    return parse_json_model(path, data, adapter, what)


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


def nesting_depth(data: bytes) -> int:
    """How deep JSON arrays and objects nest in ``data`` (brackets inside strings ignored)."""
    depth = deepest = 0
    in_string = escaped = False
    for byte in data:
        if in_string:
            if escaped:
                escaped = False
            elif byte == 0x5C:  # backslash
                escaped = True
            elif byte == 0x22:  # quote
                in_string = False
        elif byte == 0x22:
            in_string = True
        elif byte in (0x5B, 0x7B):  # [ {
            depth += 1
            deepest = max(deepest, depth)
        elif byte in (0x5D, 0x7D):  # ] }
            depth -= 1
    return deepest
