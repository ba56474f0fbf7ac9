"""Image files in and out: frames read with one clear error, files written whole or not at all."""

from pathlib import Path

import cv2
import numpy as np

from facilitator.errors import DataFileError
from facilitator.imagefiles import decode_image
from facilitator.jsonio import atomic_write_bytes, read_bytes
from facilitator.perception import check_frame


def make_folder(folder: Path) -> Path:
    """``folder``, made with its parents if need be; one clear error if it cannot be."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DataFileError(f"{folder}: cannot create the folder ({exc.strerror})") from None
    return folder


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, never half."""
    atomic_write_bytes(path, data)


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
    flags = cv2.IMREAD_GRAYSCALE if ir else cv2.IMREAD_COLOR
    # A header claiming too many pixels is refused undecoded; libjpeg and libpng stay quiet.
    image = decode_image(path, data, flags)
    if image is None:
        raise DataFileError(f"{path}: not an image OpenCV can read; expected a PNG or JPEG file")
    check_frame(image, what=f"{path}", grey=ir)
    return image
