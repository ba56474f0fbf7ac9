"""The chest display: real screens drawn with OpenCV, written as PNG and read back.

What is checked is what a person would see: the picture where the image goes, a placeholder
saying so when the image is missing, ink where the caption is, a long caption kept on the
screen, and a file that is always a whole picture however often the screen changes.
"""

import subprocess
import sys
import threading

import cv2
import numpy as np
import pytest

from facilitator.errors import FacilitatorError
from facilitator_bingo.behaviors import REPERTOIRE
from facilitator_hardware.display import (
    SCREEN_SIZE,
    Display,
    FileDisplay,
    Screen,
    TextDisplay,
)

WIDTH, HEIGHT = SCREEN_SIZE
ORANGE = (0, 160, 255)  # BGR
IMAGE_ROWS = slice(0, 320)
CAPTION_ROWS = slice(320, HEIGHT)


def picture(path, color=ORANGE, size=(200, 300)):
    """A solid picture with a dark square in the middle, written to ``path``."""
    image = np.full((*size, 3), color, dtype=np.uint8)
    h, w = size
    image[h // 3 : 2 * h // 3, w // 3 : 2 * w // 3] = (30, 30, 30)
    assert cv2.imwrite(str(path), image)
    return path


def screen_of(display: FileDisplay) -> np.ndarray:
    """The screen as written, read back with OpenCV."""
    image = cv2.imread(str(display.path), cv2.IMREAD_COLOR)
    assert image is not None, f"{display.path} is not a readable picture"
    return image


def ink(region: np.ndarray) -> int:
    """How many pixels of ``region`` are dark (text, outlines)."""
    return int(np.count_nonzero(region.max(axis=2) < 128))


def share_of(region: np.ndarray, color) -> float:
    """The share of ``region``'s pixels that are ``color`` (within a few levels)."""
    close = np.all(np.abs(region.astype(int) - np.array(color)) <= 3, axis=2)
    return float(close.mean())


@pytest.fixture
def images(tmp_path):
    """A folder with the picture ``ball.png``."""
    folder = tmp_path / "images"
    folder.mkdir()
    picture(folder / "ball.png")
    return folder


def test_the_screen_shows_the_image_above_the_caption(tmp_path, images):
    display = FileDisplay(tmp_path / "screen", images=images)
    display.show("The next number is B 12", "ball")
    screen = screen_of(display)
    assert screen.shape == (HEIGHT, WIDTH, 3)
    assert share_of(screen[IMAGE_ROWS], ORANGE) > 0.3  # the picture, scaled up to fit
    assert share_of(screen[CAPTION_ROWS], ORANGE) == 0
    assert ink(screen[CAPTION_ROWS]) > 1000  # the caption's letters
    assert display.shown == [Screen("The next number is B 12", "ball")]


@pytest.mark.parametrize("name", ["ball.png", "ball"])
def test_an_image_is_found_with_or_without_its_extension(tmp_path, images, name):
    display = FileDisplay(tmp_path, images=images)
    display.show("", name)
    assert share_of(screen_of(display)[IMAGE_ROWS], ORANGE) > 0.3


def test_an_image_given_by_absolute_path_is_found(tmp_path, images):
    display = FileDisplay(tmp_path / "screen")  # no images folder
    display.show("", str(images / "ball.png"))
    assert share_of(screen_of(display)[IMAGE_ROWS], ORANGE) > 0.3


@pytest.mark.parametrize("broken", [False, True])
def test_a_missing_or_unreadable_image_is_a_placeholder_saying_so(tmp_path, images, broken):
    if broken:
        (images / "card.png").write_bytes(b"not a picture")
    display = FileDisplay(tmp_path / "screen", images=images)
    display.show("Please move your card closer", "card")
    screen = screen_of(display)
    assert share_of(screen[IMAGE_ROWS], (225, 225, 225)) > 0.5  # the grey placeholder
    assert ink(screen[CAPTION_ROWS]) > 1000
    # The placeholder names the image: another name changes the words in its middle.
    display.show("Please move your card closer", "stars")
    other = screen_of(display)
    middle = (slice(140, 190), slice(150, 650))
    assert np.count_nonzero(np.any(screen[middle] != other[middle], axis=2)) > 200
    assert np.array_equal(screen[CAPTION_ROWS], other[CAPTION_ROWS])


def test_the_caption_is_drawn_where_the_text_is(tmp_path):
    display = FileDisplay(tmp_path)
    display.show("Bingo!")
    bingo = screen_of(display)
    display.show("Thanks for playing!")
    thanks = screen_of(display)
    assert ink(bingo) > 500 and ink(thanks) > 500
    assert np.count_nonzero(np.any(bingo != thanks, axis=2)) > 500
    # Without an image the caption is centred on the whole screen.
    rows = np.flatnonzero((bingo.max(axis=2) < 128).any(axis=1))
    assert rows.min() > HEIGHT * 0.3 and rows.max() < HEIGHT * 0.7


def test_a_long_caption_stays_on_the_screen(tmp_path, images):
    display = FileDisplay(tmp_path, images=images)
    display.show(" ".join(["remove the markers"] * 30), "ball")
    screen = screen_of(display)
    dark = screen.max(axis=2) < 128
    assert dark[CAPTION_ROWS].sum() > 1000
    assert not dark[:, :5].any() and not dark[:, -5:].any() and not dark[-5:].any()


def test_accented_names_are_drawn(tmp_path):
    display = FileDisplay(tmp_path)
    display.show("On my way to Zoë")
    assert ink(screen_of(display)) > 500


def test_clear_shows_an_empty_screen(tmp_path, images):
    display = FileDisplay(tmp_path, images=images)
    display.show("Bingo!", "ball")
    display.clear()
    screen = screen_of(display)
    assert np.all(screen == 255)
    assert display.shown == [Screen("Bingo!", "ball"), None]


def test_every_bingo_behavior_display_is_drawn(tmp_path):
    display = FileDisplay(tmp_path / "screen", images=tmp_path / "no-images")
    for behavior in REPERTOIRE.behaviors:
        display.show(behavior.display.text, behavior.display.image)
        screen = screen_of(display)
        assert ink(screen) > 300, behavior.name
        if behavior.display.image:
            assert share_of(screen[IMAGE_ROWS], (225, 225, 225)) > 0.5, behavior.name
    assert len(display.shown) == len(REPERTOIRE.behaviors)
    assert [p.name for p in (tmp_path / "screen").iterdir()] == ["display.png"]  # no temporary


def test_a_reader_always_finds_a_whole_picture(tmp_path, images):
    display = FileDisplay(tmp_path, images=images)
    display.show("first", "ball")
    finished = threading.Event()

    def change_the_screen() -> None:
        for n in range(40):
            display.show(f"The next number is {n}", "ball" if n % 2 else None)
        finished.set()

    writer = threading.Thread(target=change_the_screen)
    writer.start()
    reads = 0
    for _ in range(2000):  # read while the writer replaces the file
        data = np.frombuffer(display.path.read_bytes(), dtype=np.uint8)
        assert cv2.imdecode(data, cv2.IMREAD_COLOR) is not None
        reads += 1
        if finished.is_set():
            break
    writer.join(timeout=10)
    assert finished.is_set() and reads > 1
    assert len(display.shown) == 41


def test_a_folder_that_cannot_be_made_is_one_clear_line(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(FacilitatorError, match="cannot create the folder"):
        FileDisplay(tmp_path / "file" / "screen")


def test_text_display_writes_one_line_per_change():
    lines: list[str] = []
    display = TextDisplay(write=lines.append)
    display.show("Welcome to Bingo!", "wave")
    display.show("Back to the front")
    display.clear()
    assert lines == [
        "display: Welcome to Bingo! [wave]",
        "display: Back to the front",
        "display: (cleared)",
    ]


def test_the_displays_share_the_interface(tmp_path):
    assert isinstance(TextDisplay(write=lambda line: None), Display)
    assert isinstance(FileDisplay(tmp_path), Display)


def test_importing_the_display_does_not_import_opencv():
    code = "import sys, facilitator_hardware.display; print('cv2' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"
