"""Cameras: real video files and image folders read back through the Camera interface."""

import os
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from facilitator.errors import FacilitatorError
from facilitator_hardware.cameras import (
    Camera,
    FolderCamera,
    VideoCamera,
    load_image,
    open_camera,
)

WIDTH, HEIGHT = 160, 120


def rendered(index: int) -> np.ndarray:
    """Frame ``index``: a grey level and a white square that both move with the index."""
    assert 0 <= index < 50
    frame = np.full((HEIGHT, WIDTH, 3), 20 + 4 * index, np.uint8)
    x = 4 + 2 * index
    frame[40:70, x : x + 30] = 255
    return frame


def write_video(path: Path, frames: int, fps: float) -> Path:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"MJPG"), fps, (WIDTH, HEIGHT))
    assert writer.isOpened()
    for index in range(frames):
        writer.write(rendered(index))
    writer.release()
    return path


def which(frame: np.ndarray, frames: int) -> int:
    """The index of the rendered frame ``frame`` is closest to; asserts it is close."""
    grey = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
    errors = [
        float(np.abs(grey.astype(int) - cv2.cvtColor(rendered(i), cv2.COLOR_BGR2GRAY)).mean())
        for i in range(frames)
    ]
    best = int(np.argmin(errors))
    assert errors[best] < 1.5, f"frame matches no rendered frame (closest {best}, {errors[best]})"
    return best


def read_all(camera: Camera, *, limit: int, timeout: float = 0.5) -> list[np.ndarray]:
    """Frames until the camera is silent, at most ``limit`` reads."""
    frames = []
    for _ in range(limit):
        frame = camera.read(timeout)
        if frame is None:
            break
        frames.append(frame)
    return frames


def one_line(exc: pytest.ExceptionInfo[BaseException]) -> str:
    text = str(exc.value)
    assert "\n" not in text and text
    return text


@pytest.fixture(scope="module")
def video(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_video(tmp_path_factory.mktemp("video") / "session.avi", frames=25, fps=50)


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for index in range(5):
        # names sort in replay order; the numbers are deliberately not in creation order
        cv2.imwrite(str(tmp_path / f"frame_{4 - index:03d}.png"), rendered(4 - index))
    (tmp_path / "notes.txt").write_text("not an image")
    return tmp_path


# --- video ----------------------------------------------------------------------------------


def test_a_video_file_reads_back_in_order_with_its_frames(video: Path) -> None:
    with VideoCamera(str(video)) as camera:
        assert isinstance(camera, Camera)
        assert camera.size == (WIDTH, HEIGHT) and camera.fps == pytest.approx(50)
        frames = read_all(camera, limit=100)
    assert frames, "no frame came"
    assert all(f.shape == (HEIGHT, WIDTH, 3) and f.dtype == np.uint8 for f in frames)
    indices = [which(f, 25) for f in frames]
    assert indices == sorted(set(indices)), indices
    assert indices[0] == 0 and indices[-1] == 24


def test_a_slow_reader_gets_the_newest_frame_not_a_buffered_one(tmp_path: Path) -> None:
    video = write_video(tmp_path / "long.avi", frames=50, fps=25)
    with VideoCamera(str(video)) as camera:
        first = camera.read(1.0)
        assert first is not None
        time.sleep(0.5)  # about 12 frames pass meanwhile
        later = camera.read(1.0)
    assert later is not None
    assert which(later, 50) > which(first, 50) + 3


def test_a_video_goes_silent_at_its_end_within_the_timeout(video: Path) -> None:
    with VideoCamera(str(video)) as camera:
        read_all(camera, limit=100)
        start = time.monotonic()
        assert camera.read(0.2) is None
        waited = time.monotonic() - start
        assert not camera.live
    assert 0.15 <= waited < 2.0


def test_an_ir_video_gives_grey_frames(video: Path) -> None:
    with VideoCamera(str(video), ir=True) as camera:
        frame = camera.read(1.0)
        assert "IR" in camera.describe()
    assert frame is not None and frame.shape == (HEIGHT, WIDTH)
    assert which(frame, 25) == 0


def test_reads_after_close_are_silent(video: Path) -> None:
    camera = VideoCamera(str(video))
    assert camera.read(1.0) is not None
    time.sleep(0.05)  # a newer frame is waiting when the camera closes
    camera.close()
    assert not camera.live
    assert camera.read(0.05) is None


def test_a_missing_device_is_one_line_naming_it() -> None:
    with pytest.raises(FacilitatorError) as exc:
        VideoCamera(97)
    text = one_line(exc)
    assert "camera 97" in text and "plugged in" in text


@pytest.mark.parametrize("content", [b"", b"this is not a video"])
def test_a_file_that_is_not_a_video_is_one_line(tmp_path: Path, content: bytes) -> None:
    bad = tmp_path / "bad.avi"
    bad.write_bytes(content)
    with pytest.raises(FacilitatorError) as exc:
        VideoCamera(str(bad))
    assert str(bad) in one_line(exc)


def test_a_missing_video_or_a_fifo_is_refused_before_opening(tmp_path: Path) -> None:
    with pytest.raises(FacilitatorError) as exc:
        VideoCamera(str(tmp_path / "missing.avi"))
    assert "not found" in one_line(exc)
    fifo = tmp_path / "pipe.avi"
    os.mkfifo(fifo)
    with pytest.raises(FacilitatorError) as exc:
        VideoCamera(str(fifo))
    assert "not a regular file" in one_line(exc)


# --- folders --------------------------------------------------------------------------------


def test_a_folder_replays_its_images_in_name_order_then_goes_silent(folder: Path) -> None:
    with FolderCamera(folder) as camera:
        assert isinstance(camera, Camera)
        assert "5 images" in camera.describe()
        frames = read_all(camera, limit=20, timeout=0.1)
        start = time.monotonic()
        assert camera.read(0.1) is None
        assert 0.05 <= time.monotonic() - start < 1.0
    assert [which(f, 5) for f in frames] == [0, 1, 2, 3, 4]
    assert all(f.shape == (HEIGHT, WIDTH, 3) for f in frames)


def test_a_looping_folder_starts_again(folder: Path) -> None:
    with FolderCamera(folder, loop=True) as camera:
        frames = read_all(camera, limit=12, timeout=0.1)
    assert [which(f, 5) for f in frames] == [0, 1, 2, 3, 4] * 2 + [0, 1]


def test_a_folder_paced_by_interval_is_silent_until_the_next_frame_is_due(folder: Path) -> None:
    with FolderCamera(folder, interval=0.3) as camera:
        assert camera.read(0.1) is not None
        assert camera.read(0.01) is None  # the next image is not due for 0.3 s
        assert camera.read(1.0) is not None


def test_an_ir_folder_gives_grey_frames(folder: Path) -> None:
    with FolderCamera(folder, ir=True) as camera:
        frame = camera.read(0.1)
    assert frame is not None and frame.shape == (HEIGHT, WIDTH)


def test_bad_folders_are_one_line(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "readme.txt").write_text("no frames here")
    (tmp_path / "file.png").write_bytes(b"x")
    for path, words in [
        (tmp_path / "missing", "not found"),
        (tmp_path / "empty", "holds no images"),
        (tmp_path / "file.png", "is not a folder"),
    ]:
        with pytest.raises(FacilitatorError) as exc:
            FolderCamera(path)
        text = one_line(exc)
        assert str(path) in text and words in text


def test_a_folder_with_a_fifo_named_like_an_image_is_refused(folder: Path) -> None:
    os.mkfifo(folder / "frame_009.png")
    with pytest.raises(FacilitatorError) as exc:
        FolderCamera(folder)
    assert "frame_009.png: is not a regular file" in one_line(exc)


def test_a_corrupt_image_is_one_line_when_its_turn_comes(folder: Path) -> None:
    (folder / "frame_002.png").write_bytes(b"not a png")
    with FolderCamera(folder) as camera:
        assert camera.read(0.1) is not None
        assert camera.read(0.1) is not None
        with pytest.raises(FacilitatorError) as exc:
            camera.read(0.1)
    assert "frame_002.png: not an image" in one_line(exc)


def test_load_image_takes_grey_and_alpha_images(tmp_path: Path) -> None:
    grey = tmp_path / "grey.png"
    cv2.imwrite(str(grey), np.full((20, 30), 99, np.uint8))
    rgba = tmp_path / "rgba.png"
    cv2.imwrite(str(rgba), np.full((20, 30, 4), 99, np.uint8))
    assert load_image(grey).shape == (20, 30, 3)
    assert load_image(grey, ir=True).shape == (20, 30)
    assert load_image(rgba).shape == (20, 30, 3)


# --- choosing one ---------------------------------------------------------------------------


def test_open_camera_picks_by_what_was_typed(folder: Path, video: Path) -> None:
    chosen = [open_camera(str(folder)), open_camera(str(video), ir=True)]
    for camera in chosen:
        camera.close()
    assert isinstance(chosen[0], FolderCamera)
    assert isinstance(chosen[1], VideoCamera) and chosen[1].ir
    with pytest.raises(FacilitatorError) as exc:
        open_camera("96")
    assert "camera 96" in one_line(exc)
    with pytest.raises(FacilitatorError):
        open_camera("  ")
