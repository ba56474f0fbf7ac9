"""Image files decoded safely: a header's claimed size checked first, C libraries kept quiet.

Every reader of image files (``facilitator perceive``, a camera that replays a folder of
frames, a compressed image from a ROS topic) decodes through :func:`decode_image`:

- the size a PNG, JPEG or BMP header claims is read before anything is decoded, and more than
  :data:`MAX_PIXELS` is refused: a file of a few hundred bytes can claim 100000×100000 pixels,
  for which OpenCV would set gigabytes aside (or fail with an error of its own);
- what libjpeg and libpng print on standard error themselves ("Corrupt JPEG data: …",
  "libpng warning: iCCP: …") is kept off it, so a refusal stays one line;
- OpenCV's own errors become one :class:`~facilitator.errors.DataFileError` line.

OpenCV is imported only when an image is decoded.
"""

import contextlib
import os
import struct
import sys
import threading
from collections.abc import Iterator
from typing import Any, Final

from facilitator.errors import DataFileError

#: The most pixels an image may have, 64 megapixels: more than any camera the robot carries
#: or a phone's photo.
MAX_PIXELS: Final = 1 << 26
#: JPEG markers that begin a frame header (SOF0–SOF15 but DHT, JPG and DAC), which holds the
#: image's size.
_JPEG_FRAMES: Final = frozenset(range(0xC0, 0xD0)) - {0xC4, 0xC8, 0xCC}
#: JPEG markers that stand alone, without a length: TEM, RST0–RST7, SOI.
_JPEG_ALONE: Final = frozenset({0x01, *range(0xD0, 0xD9)})


def claimed_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) the header of a PNG, JPEG or BMP file claims; None for other data.

    Read from the header alone, before anything is decoded.
    """
    if data.startswith(b"\x89PNG\r\n\x1a\n") and data[12:16] == b"IHDR" and len(data) >= 24:
        width, height = struct.unpack(">II", data[16:24])
        return width, height
    if data.startswith(b"BM") and len(data) >= 26:
        if int.from_bytes(data[14:18], "little") == 12:  # the old OS/2 header: 16-bit sizes
            width, height = struct.unpack("<HH", data[18:22])
        else:  # a negative height stores the rows top-down
            width, height = struct.unpack("<ii", data[18:26])
        return abs(width), abs(height)
    if data.startswith(b"\xff\xd8"):
        return _jpeg_size(data)
    return None


def _jpeg_size(data: bytes) -> tuple[int, int] | None:
    """The size in a JPEG's frame header, found by walking its segments."""
    at = 2
    while at + 4 <= len(data):
        if data[at] != 0xFF:
            return None
        marker = data[at + 1]
        if marker == 0xFF:  # fill bytes may pad between segments
            at += 1
            continue
        if marker in _JPEG_ALONE:
            at += 2
            continue
        if marker in _JPEG_FRAMES:
            if at + 9 > len(data):
                return None
            height, width = struct.unpack(">HH", data[at + 5 : at + 9])
            return width, height
        at += 2 + int.from_bytes(data[at + 2 : at + 4], "big")
    return None


def check_claimed_size(where: object, data: bytes) -> None:
    """One ``DataFileError`` line if ``data``'s header claims more than :data:`MAX_PIXELS`."""
    size = claimed_size(data)
    if size is not None and size[0] * size[1] > MAX_PIXELS:
        raise DataFileError(
            f"{where}: its header claims {size[0]}×{size[1]} pixels, more than the "
            f"{MAX_PIXELS / 1e6:.0f} megapixels an image may have; give a smaller image"
        )


#: Held while standard error is closed, so that two blocks never swap it back wrongly.
_QUIET = threading.Lock()


@contextlib.contextmanager
def c_output_discarded() -> Iterator[None]:
    """Standard error closed to C libraries meanwhile (Python's own writes are flushed first).

    The process's file descriptor 2 points at the null device while the block runs, so what
    any thread writes there meanwhile is lost: it is for short calls of a command that reads
    its files in one thread, as ``facilitator perceive`` does.
    """
    with _QUIET:
        try:
            sys.stderr.flush()
            saved = os.dup(2)
        except (OSError, ValueError):  # no standard error to keep quiet
            yield
            return
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 2)
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            os.close(null)


def decode_image(
    where: object, data: bytes, flags: int, *, what: str = "a PNG or JPEG file", quiet: bool = True
) -> Any:
    """``data`` decoded by ``cv2.imdecode`` with ``flags``, or None where OpenCV cannot read it.

    ``where`` names the file (or topic) in the one-line error of a header that claims too
    many pixels or of an image OpenCV refuses; ``what`` says what to give instead. With
    ``quiet`` the C libraries' own warnings are discarded (:func:`c_output_discarded`); a
    reader in a thread of a running session passes False, keeping the others' output.
    """
    import cv2
    import numpy as np

    check_claimed_size(where, data)
    quieting = c_output_discarded() if quiet else contextlib.nullcontext()
    try:
        with quieting:
            return cv2.imdecode(np.frombuffer(data, dtype=np.uint8), flags)
    except cv2.error as exc:  # OpenCV's own limits, for formats whose size is not read here
        reason = str(exc).strip().splitlines()[-1].strip()
        raise DataFileError(
            f"{where}: not an image OpenCV can read ({reason}); expected {what}"
        ) from None
