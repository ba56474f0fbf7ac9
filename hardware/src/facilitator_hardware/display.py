"""The robot's chest display: a behavior's caption and image, on a screen or written down.

Two :class:`Display` drivers share one interface. :class:`FileDisplay` draws the screen as
the robot's tablet would show it (the image above, the caption below) and writes it to
``display.png``, replaced atomically so a viewer refreshing the file never sees half a
picture; :class:`TextDisplay` writes one line per change, for a terminal. OpenCV is imported
only when a screen is drawn, so importing this module stays light.
"""

import unicodedata
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol, runtime_checkable

from facilitator.errors import DataFileError, FacilitatorError
from facilitator.jsonio import atomic_write_bytes

if TYPE_CHECKING:
    import numpy as np

#: Width and height of the drawn screen in pixels (a 7-inch tablet).
SCREEN_SIZE = (800, 480)
#: Extensions tried, in order, for an image named without one ("wave" → "wave.png").
IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp")

_BACKGROUND = (255, 255, 255)  # BGR
_INK = (40, 40, 40)
_PLACEHOLDER = (225, 225, 225)
_PLACEHOLDER_INK = (110, 110, 110)
_MARGIN = 20
_IMAGE_BOTTOM = 320  # the image above this row, the caption below
_CAPTION_LINES = 3
_LARGEST_TEXT, _SMALLEST_TEXT = 1.6, 0.5  # OpenCV font scales tried for the caption
_Box = tuple[int, int, int, int]  # left, top, right, bottom


@runtime_checkable
class Display(Protocol):
    """What the robot's chest screen shows (a behavior's ``display``: text and image)."""

    def show(self, text: str, image: str | None = None) -> None:
        """Show ``text`` as the caption, with the image called ``image`` if one is named."""
        ...

    def clear(self) -> None:
        """Show nothing."""
        ...


class Screen(NamedTuple):
    """One thing the display showed."""

    text: str
    image: str | None


class TextDisplay:
    """Writes each change of the screen as one line, ``display: …``, to ``write``."""

    def __init__(self, write: Callable[[str], object] = print) -> None:
        self._write = write

    def show(self, text: str, image: str | None = None) -> None:
        """Write the caption, and the image's name in brackets."""
        self._write(f"display: {text}" + (f" [{image}]" if image else ""))

    def clear(self) -> None:
        """Write that the screen was cleared."""
        self._write("display: (cleared)")


class FileDisplay:
    """Draws the screen into ``folder/display.png`` each time it changes.

    An image is named as a behavior names it: a file name, with or without an extension
    (:data:`IMAGE_EXTENSIONS` are tried), looked up in ``images`` (the working folder if not
    given) unless the name is an absolute path. A named image that cannot be found or read is
    drawn as a placeholder saying so, so a missing file is seen rather than silently absent.
    """

    def __init__(self, folder: Path, *, images: Path | None = None) -> None:
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DataFileError(
                f"{self.folder}: cannot create the folder ({exc.strerror})"
            ) from None
        self.images = Path(images) if images is not None else Path()
        #: The file holding the current screen.
        self.path = self.folder / "display.png"
        #: Everything shown so far, in order; None where the screen was cleared.
        self.shown: list[Screen | None] = []

    def show(self, text: str, image: str | None = None) -> None:
        """Draw ``text`` under the image and write the screen."""
        cv2 = _load_cv2()
        screen = _blank()
        if image:
            self._draw_image(cv2, screen, image)
        _draw_caption(cv2, screen, _printable(cv2, text), top=_IMAGE_BOTTOM if image else 0)
        self._write(cv2, screen)
        self.shown.append(Screen(text, image))

    def clear(self) -> None:
        """Write an empty screen."""
        cv2 = _load_cv2()
        self._write(cv2, _blank())
        self.shown.append(None)

    def find_image(self, image: str) -> Path | None:
        """The file an image name stands for, or None if there is none."""
        base = self.images / image
        for candidate in (base, *(base.with_name(base.name + ext) for ext in IMAGE_EXTENSIONS)):
            if candidate.is_file():
                return candidate
        return None

    def _draw_image(self, cv2: Any, screen: "np.ndarray", image: str) -> None:
        area = (_MARGIN, _MARGIN, SCREEN_SIZE[0] - _MARGIN, _IMAGE_BOTTOM - _MARGIN // 2)
        found = self.find_image(image)
        picture = cv2.imread(str(found), cv2.IMREAD_COLOR) if found else None
        if picture is None or picture.size == 0:
            why = "cannot be read" if found else "not found"
            _draw_placeholder(cv2, screen, area, f"image {image!r} {why}")
            return
        _paste_fitted(cv2, screen, picture, area)

    def _write(self, cv2: Any, screen: "np.ndarray") -> None:
        ok, encoded = cv2.imencode(".png", screen)
        if not ok:
            raise FacilitatorError("the chest display: OpenCV could not encode the screen")
        atomic_write_bytes(self.path, encoded.tobytes())


def _load_cv2() -> Any:
    try:
        import cv2
    except ImportError:
        raise FacilitatorError(
            "the chest display needs OpenCV (pip install opencv-python-headless)"
        ) from None
    return cv2


def _blank() -> "np.ndarray":
    import numpy as np

    width, height = SCREEN_SIZE
    return np.full((height, width, 3), _BACKGROUND, dtype=np.uint8)


def _printable(cv2: Any, text: str) -> str:
    """``text`` on one line, in characters OpenCV's font can draw."""
    text = " ".join(text.split())
    if int(cv2.__version__.split(".")[0]) >= 5:  # its own font draws accented letters
        return text
    # OpenCV 4's Hershey fonts are ASCII only: "Zoë" as "Zoe" rather than "Zo?".
    folded = unicodedata.normalize("NFKD", text)
    plain = "".join(c for c in folded if not unicodedata.combining(c))
    return plain.encode("ascii", "replace").decode("ascii")


def _paste_fitted(cv2: Any, screen: "np.ndarray", picture: "np.ndarray", area: _Box) -> None:
    """Scale ``picture`` to fit ``area`` (left, top, right, bottom), keeping its shape."""
    left, top, right, bottom = area
    height, width = picture.shape[:2]
    scale = min((right - left) / width, (bottom - top) / height)
    size = (max(1, round(width * scale)), max(1, round(height * scale)))
    shrinking = scale < 1
    fitted = cv2.resize(
        picture, size, interpolation=cv2.INTER_AREA if shrinking else cv2.INTER_LINEAR
    )
    x = left + (right - left - size[0]) // 2
    y = top + (bottom - top - size[1]) // 2
    screen[y : y + size[1], x : x + size[0]] = fitted


def _draw_placeholder(cv2: Any, screen: "np.ndarray", area: _Box, message: str) -> None:
    left, top, right, bottom = area
    cv2.rectangle(screen, (left, top), (right, bottom), _PLACEHOLDER, thickness=-1)
    cv2.rectangle(screen, (left, top), (right, bottom), _PLACEHOLDER_INK, thickness=2)
    cv2.line(screen, (left, top), (right, bottom), _PLACEHOLDER_INK, thickness=1)
    cv2.line(screen, (left, bottom), (right, top), _PLACEHOLDER_INK, thickness=1)
    font = cv2.FONT_HERSHEY_SIMPLEX
    text = _printable(cv2, message)
    (width, height), _ = cv2.getTextSize(text, font, 0.7, 2)
    x = left + max(0, (right - left - width) // 2)
    y = top + (bottom - top + height) // 2
    cv2.rectangle(screen, (x - 8, y - height - 8), (x + width + 8, y + 8), _PLACEHOLDER, -1)
    cv2.putText(screen, text, (x, y), font, 0.7, _PLACEHOLDER_INK, 2, cv2.LINE_AA)


def _draw_caption(cv2: Any, screen: "np.ndarray", text: str, *, top: int) -> None:
    """Centre ``text`` between ``top`` and the bottom margin, as large as fits."""
    if not text:
        return
    font = cv2.FONT_HERSHEY_SIMPLEX
    width = SCREEN_SIZE[0] - 2 * _MARGIN
    room = SCREEN_SIZE[1] - _MARGIN - top
    scale, lines = _fit(cv2, text, font, width, room)
    thickness = max(1, round(scale * 2))
    line_height = round(cv2.getTextSize("Ag", font, scale, thickness)[0][1] * 1.6)
    y = top + (room - line_height * len(lines)) // 2 + line_height
    for line in lines:
        (line_width, _), _ = cv2.getTextSize(line, font, scale, thickness)
        x = _MARGIN + max(0, (width - line_width) // 2)
        cv2.putText(screen, line, (x, y), font, scale, _INK, thickness, cv2.LINE_AA)
        y += line_height


def _fit(cv2: Any, text: str, font: int, width: int, room: int) -> tuple[float, list[str]]:
    """The largest font scale at which ``text`` wraps into the caption's lines and room."""
    scale = _LARGEST_TEXT
    lines = [text]
    while scale >= _SMALLEST_TEXT:
        thickness = max(1, round(scale * 2))
        lines = _wrap(cv2, text, font, scale, thickness, width)
        height = cv2.getTextSize("Ag", font, scale, thickness)[0][1] * 1.6 * len(lines)
        if len(lines) <= _CAPTION_LINES and height <= room:
            return scale, lines
        scale = round(scale - 0.1, 2)
    if len(lines) > _CAPTION_LINES:  # too long even in the smallest text: show it was cut
        lines = [*lines[: _CAPTION_LINES - 1], lines[_CAPTION_LINES - 1] + " ..."]
    return _SMALLEST_TEXT, lines


def _wrap(cv2: Any, text: str, font: int, scale: float, thickness: int, width: int) -> list[str]:
    lines: list[str] = []
    for word in text.split():
        joined = f"{lines[-1]} {word}" if lines else word
        if lines and cv2.getTextSize(joined, font, scale, thickness)[0][0] <= width:
            lines[-1] = joined
        else:
            lines.append(word)
    return lines
