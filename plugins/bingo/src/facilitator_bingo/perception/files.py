"""Image files in and out: frames read with one clear error, files written whole or not at all."""

import contextlib
import os
import secrets
from pathlib import Path

import cv2
import numpy as np

from facilitator.errors import DataFileError
from facilitator.jsonio import read_bytes
from facilitator.perception import check_frame


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, never half."""
    path = Path(path)
    temporary = path.parent / f".{path.name}.{secrets.token_hex(4)}.tmp"
    try:
        with open(temporary, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            temporary.unlink()
        raise DataFileError(f"{path}: cannot write ({exc.strerror or exc})") from None


def write_png(path: Path, image: np.ndarray, dpi: int) -> None:
    """Write ``image`` as a PNG, atomically. ``dpi`` is only for the caller's records."""
    ok, encoded = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, 6])
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 image
        raise DataFileError(f"{path}: could not encode the image as PNG")
    write_bytes_atomic(path, encoded.tobytes())


def load_frame(path: Path, *, ir: bool = False) -> np.ndarray:
    """An image file as a BGR frame (or a grey one for ``ir``); one clear error otherwise."""
    path = Path(path)
    what = "an IR frame" if ir else "a camera frame"
    data = read_bytes(path, f"{what} image")
    if not data:
        raise DataFileError(f"{path}: empty file; expected {what} image (PNG or JPEG)")
    buffer = np.frombuffer(data, dtype=np.uint8)
    flags = cv2.IMREAD_GRAYSCALE if ir else cv2.IMREAD_COLOR
    image = cv2.imdecode(buffer, flags)
    if image is None:
        raise DataFileError(f"{path}: not an image OpenCV can read; expected a PNG or JPEG file")
    check_frame(image, what=f"{path}", grey=ir)
    return image
