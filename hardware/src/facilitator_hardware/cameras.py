"""Cameras: the newest frame from a device, a video, a stream or a folder of images.

Every camera shares the :class:`Camera` interface, so perception reads a webcam, a recorded
session and replayed test frames alike. :meth:`Camera.read` gives the newest frame, never a
stale buffered one, and None when nothing arrives within its time-out: a camera that has gone
silent (unplugged, or a video that has ended) never blocks the robot.

- :class:`VideoCamera` wraps OpenCV's ``VideoCapture`` (a device number, a video file or a
  stream URL). A thread grabs frames as they come and keeps only the newest; a video file is
  played at its own frame rate, as a live camera would deliver it.
- :class:`FolderCamera` replays the images of a folder in name order.
- :func:`open_camera` picks one from what the user typed.

IR cameras (``ir=True``) give grey (height, width) frames; colour cameras BGR ones.
"""

import math
import re
import threading
import time
from pathlib import Path
from typing import Final, Protocol, runtime_checkable

import cv2
import numpy as np

from facilitator.errors import DataFileError, FacilitatorError
from facilitator.imagefiles import decode_image
from facilitator.jsonio import check_regular, read_bytes
from facilitator.perception import Frame, FrameError, check_frame

#: Image files a :class:`FolderCamera` replays, by suffix.
IMAGE_SUFFIXES: Final = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp"})
#: The frame rate assumed for a video file that does not state one.
DEFAULT_FPS: Final = 30.0
#: Device reads that may fail in a row (a dropped USB frame) before a camera counts as silent.
MAX_FAILED_GRABS: Final = 30
_URL: Final = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*://")


@runtime_checkable
class Camera(Protocol):
    """A source of frames."""

    def read(self, timeout: float) -> Frame | None:
        """The newest frame not read before; None if none arrives within ``timeout`` s."""
        ...

    def close(self) -> None:
        """Release the device; reads after it return None."""
        ...

    def describe(self) -> str:
        """What this camera is, for logs and errors."""
        ...


def as_frame(image: np.ndarray, *, ir: bool, what: str) -> Frame:
    """``image`` as the readers take it: grey (H, W) for ``ir``, else BGR (H, W, 3)."""
    if ir and image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    elif not ir and image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    return check_frame(image, what=what, grey=ir)


def _check_timeout(timeout: float) -> float:
    if not (math.isfinite(timeout) and timeout >= 0):
        raise ValueError(f"timeout must be a finite number of seconds >= 0, got {timeout}")
    return timeout


class VideoCamera:
    """A camera read through OpenCV: device number, video file or stream URL.

    The first frame is read when the camera opens, so a camera that opens but gives nothing
    is reported at once. A thread then grabs frames continuously and keeps only the newest.
    A video file plays at its frame rate and the camera goes silent at its end; a device or
    stream goes silent after :data:`MAX_FAILED_GRABS` failed reads in a row.
    """

    def __init__(self, source: int | str, *, ir: bool = False) -> None:
        self.source = source
        self.ir = ir
        self._is_file = isinstance(source, str) and not _URL.match(source)
        if self._is_file:
            check_regular(Path(str(source)), "a video file")
        self._capture = _open_capture(source, self._name())
        ok, first = self._capture.read()
        if not ok or first is None:
            self._capture.release()
            raise FacilitatorError(f"{self._name()} opened but gave no frame; {_advice(source)}")
        try:
            frame = as_frame(first, ir=ir, what=f"a frame of {self._name()}")
        except FrameError:
            self._capture.release()
            raise
        fps = float(self._capture.get(cv2.CAP_PROP_FPS) or 0.0)
        self.fps = fps if math.isfinite(fps) and 0 < fps <= 1000 else DEFAULT_FPS
        self.size = (frame.shape[1], frame.shape[0])
        self._new = threading.Condition()
        self._frame: Frame | None = frame
        self._closed = threading.Event()
        self._thread = threading.Thread(target=self._grab, name="video-camera", daemon=True)
        self._thread.start()

    def read(self, timeout: float) -> Frame | None:
        """The newest frame not read before, waiting at most ``timeout`` seconds for one."""
        with self._new:
            self._new.wait_for(lambda: self._frame is not None, _check_timeout(timeout))
            frame, self._frame = self._frame, None
        return frame

    def close(self) -> None:
        """Stop grabbing and release the device (the grabbing thread releases it)."""
        self._closed.set()
        with self._new:
            self._frame = None
        self._thread.join(timeout=2.0)

    def describe(self) -> str:
        """The source, its frame size and rate."""
        width, height = self.size
        return f"{self._name()} ({width}×{height}, {self.fps:g} fps{', IR' if self.ir else ''})"

    def __enter__(self) -> "VideoCamera":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def live(self) -> bool:
        """True while frames can still come (not closed, not ended)."""
        return self._thread.is_alive()

    def _name(self) -> str:
        if isinstance(self.source, int):
            return f"camera {self.source}"
        return f"video file {self.source}" if self._is_file else f"stream {self.source}"

    def _grab(self) -> None:
        """Grab frames until closed or silent; only this thread touches the capture."""
        try:
            started, count, failures = time.monotonic(), 1, 0
            while not self._closed.is_set() and failures < MAX_FAILED_GRABS:
                if self._is_file:
                    # a file decodes faster than real time; pace it as a camera would deliver
                    due = started + count / self.fps
                    if self._closed.wait(max(0.0, due - time.monotonic())):
                        break
                ok, image = self._capture.read()
                if not ok or image is None:
                    if self._is_file:
                        break  # the end of the video: the camera goes silent
                    failures += 1
                    self._closed.wait(0.01)
                    continue
                failures, count = 0, count + 1
                self._publish(image)
        finally:
            self._capture.release()

    def _publish(self, image: np.ndarray) -> None:
        try:
            frame = as_frame(image, ir=self.ir, what=f"a frame of {self._name()}")
        except FrameError:
            return  # a corrupt frame is dropped; the next one replaces it
        with self._new:
            self._frame = frame
            self._new.notify_all()


def _open_capture(source: int | str, name: str) -> cv2.VideoCapture:
    """An opened ``VideoCapture`` of ``source``, or one clear error."""
    # OpenCV prints its own warnings for a missing device; the error below says it once.
    level = cv2.utils.logging.getLogLevel()
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
    try:
        capture = cv2.VideoCapture(source)
        opened = capture.isOpened()
    finally:
        cv2.utils.logging.setLogLevel(level)
    if not opened:
        capture.release()
        raise FacilitatorError(f"{name} cannot be opened; {_advice(source)}")
    return capture


def _advice(source: int | str) -> str:
    """What to do about a camera that does not work, by the kind of source."""
    if isinstance(source, int):
        return (
            "check it is plugged in and not used by another program, or give another "
            "device number, a video file or a stream URL"
        )
    if _URL.match(source):
        return "check the URL and that the stream is running"
    return "give a video file OpenCV can decode (MJPG .avi, H.264 .mp4) or a folder of images"


class FolderCamera:
    """Replays the image files of a folder in name order, one per read.

    ``interval`` seconds pass between two frames (0: each read gives the next image at once).
    After the last image the camera is silent unless ``loop``, which starts again from the
    first. Each image is read when it is due; a file that is not a readable image is one
    clear error.
    """

    def __init__(
        self, folder: Path | str, *, ir: bool = False, loop: bool = False, interval: float = 0.0
    ) -> None:
        self.folder = Path(folder)
        self.ir = ir
        self.loop = loop
        self.interval = _check_timeout(interval)
        self.files = _images_of(self.folder)
        self._next = 0
        self._due = time.monotonic()
        self._closed = threading.Event()
        self._lock = threading.Lock()

    def read(self, timeout: float) -> Frame | None:
        """The next image, when it is due within ``timeout`` seconds; else None after it."""
        timeout = _check_timeout(timeout)
        with self._lock:
            ended = self._next >= len(self.files) and not self.loop
            wait = self._due - time.monotonic()
            if ended or self._closed.is_set() or wait > timeout:
                self._closed.wait(timeout)
                return None
            if self._closed.wait(max(0.0, wait)):
                return None
            path = self.files[self._next % len(self.files)]
            self._next = self._next + 1 if not self.loop else (self._next + 1) % len(self.files)
            # a late reader gets the next image at once, then the cadence resumes from now
            self._due = max(self._due + self.interval, time.monotonic())
        return load_image(path, ir=self.ir)

    def close(self) -> None:
        """End the replay; reads return None."""
        self._closed.set()

    def describe(self) -> str:
        """The folder and how many images it replays."""
        kind = "IR " if self.ir else ""
        return f"{kind}image folder {self.folder} ({len(self.files)} images)"

    def __enter__(self) -> "FolderCamera":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _images_of(folder: Path) -> tuple[Path, ...]:
    """The image files of ``folder`` in name order; one clear error if it has none."""
    if not folder.exists():
        raise DataFileError(f"{folder}: not found; give a folder of camera images")
    if not folder.is_dir():
        raise DataFileError(f"{folder}: is not a folder; give a folder of camera images")
    try:
        entries = sorted(folder.iterdir(), key=lambda p: p.name)
    except OSError as exc:
        raise DataFileError(f"{folder}: cannot list ({exc.strerror or exc})") from None
    images = tuple(p for p in entries if p.suffix.lower() in IMAGE_SUFFIXES)
    if not images:
        suffixes = ", ".join(sorted(IMAGE_SUFFIXES))
        raise DataFileError(f"{folder}: holds no images ({suffixes}); give a folder of frames")
    for path in images:
        check_regular(path, "an image")
    return images


def load_image(path: Path, *, ir: bool = False) -> Frame:
    """An image file as a frame (grey for ``ir``); one clear ``DataFileError`` otherwise."""
    path = Path(path)
    check_regular(path, "an image")
    data = read_bytes(path, "an image file")
    # A header claiming too many pixels is refused undecoded. Read from a camera's thread
    # while a session runs: the C libraries' warnings are left to show.
    image = decode_image(path, data, cv2.IMREAD_UNCHANGED, quiet=False) if data else None
    if image is None:
        raise DataFileError(f"{path}: not an image OpenCV can read; expected a PNG or JPEG file")
    if image.dtype != np.uint8:
        raise DataFileError(f"{path}: holds {image.dtype} pixels; expected an 8-bit image")
    if image.ndim == 3 and image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    try:
        return as_frame(image, ir=ir, what=str(path))
    except FrameError as exc:
        raise DataFileError(str(exc)) from None


def open_camera(spec: str, *, ir: bool = False) -> Camera:
    """The camera ``spec`` names: a device number ("0"), an image folder, a video or a URL."""
    spec = spec.strip()
    if not spec:
        raise FacilitatorError("no camera given; give a device number, a video, a folder or a URL")
    if spec.isdigit():
        return VideoCamera(int(spec), ir=ir)
    if not _URL.match(spec) and Path(spec).is_dir():
        return FolderCamera(spec, ir=ir)
    return VideoCamera(spec, ir=ir)
