"""Printable Bingo cards: drawing, manifests, the PDF, and that the session deals them reproducibly.

The checks read the drawn cards back with OpenCV's own ArUco detector and pixel values, so a
manifest that says one thing while the PNG shows another fails here.
"""

import json
import re
from pathlib import Path

import cv2
import numpy as np
import pytest

from facilitator.errors import DataFileError, FacilitatorError
from facilitator_bingo.perception import BingoPerception, layout
from facilitator_bingo.perception.fiducials import make_detector
from facilitator_bingo.perception.manifest import load_manifest, load_manifests
from facilitator_bingo.perception.reader import CardReader
from facilitator_bingo.perception.render import INK, render_card
from facilitator_bingo.perception.session import CardSession
from facilitator_bingo.rules import CORRECTLY_MARKED, MISSING_NUMBERS, session_cards


@pytest.fixture(scope="module")
def printed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, tuple[Path, ...]]:
    folder = tmp_path_factory.mktemp("cards") / "session-7"
    return folder, BingoPerception().render_materials(folder, seed=7, players=4)


def test_a_session_writes_a_png_and_a_manifest_per_player_and_one_pdf(printed) -> None:
    folder, written = printed
    names = sorted(p.name for p in written)
    expected = [f"card-{i}.{ext}" for i in range(1, 5) for ext in ("json", "png")]
    assert names == sorted([*expected, "cards.pdf"])
    assert not [p for p in folder.iterdir() if p.name.startswith(".")]  # no temporary left
    image = cv2.imread(str(folder / "card-1.png"))
    assert image.shape == (1440, 1440, 3)  # 4.8 inches at 300 dpi


def test_manifests_hold_the_cards_the_simulator_deals(printed) -> None:
    folder, _ = printed
    manifests = load_manifests(folder)
    dealt = session_cards(7, 4)
    assert [m.card for m in manifests] == list(dealt)
    assert [m.slot for m in manifests] == [0, 1, 2, 3]
    assert len({m.card.rows for m in manifests}) == 4  # unique within the session
    assert all(m.seed == 7 and m.dictionary == layout.ARUCO_DICTIONARY for m in manifests)


def test_the_same_seed_prints_the_same_cards(printed, tmp_path: Path) -> None:
    folder, _ = printed
    again = BingoPerception().render_materials(tmp_path, seed=7, players=2)
    for path in again:
        if path.suffix in (".png", ".json"):
            assert path.read_bytes() == (folder / path.name).read_bytes()
    other = BingoPerception().render_materials(tmp_path / "other", seed=8, players=2)
    assert other[0].read_bytes() != (folder / "card-1.png").read_bytes()


def test_each_cell_rectangle_frames_its_number_in_the_png(printed) -> None:
    folder, _ = printed
    manifest = load_manifest(folder / "card-2.json")
    image = cv2.imread(str(folder / manifest.image), cv2.IMREAD_GRAYSCALE)
    assert (manifest.width, manifest.height) == image.shape[::-1]
    for cell in manifest.cells:
        inside = image[cell.y : cell.y + cell.height, cell.x : cell.x + cell.width]
        # The grid line runs along the rectangle's edge; the number sits inside it.
        assert inside[0, cell.width // 2] <= INK[0] + 10
        assert inside[cell.height // 2, 0] <= INK[0] + 10
        core = inside[cell.height // 4 : -cell.height // 4, cell.width // 5 : -cell.width // 5]
        assert (core < 128).mean() > 0.05  # printed digits
        assert inside[cell.height // 8, cell.width // 8] > 240  # paper around them


def test_fiducials_decode_where_the_manifest_says(printed) -> None:
    folder, _ = printed
    manifest = load_manifest(folder / "card-3.json")
    grey = cv2.imread(str(folder / "card-3.png"), cv2.IMREAD_GRAYSCALE)
    corners, ids, _ = make_detector().detectMarkers(grey)
    found = {int(i): c.reshape(4, 2) for i, c in zip(ids.ravel(), corners, strict=True)}
    assert sorted(found) == [f.id for f in manifest.fiducials] == [8, 9, 10, 11]
    for fiducial in manifest.fiducials:
        assert np.abs(found[fiducial.id] - np.array(fiducial.points)).max() < 2.0


def test_the_printed_png_itself_reads_as_an_unmarked_card(printed) -> None:
    folder, _ = printed
    reader = CardReader(CardSession.from_folder(folder))
    frame = cv2.imread(str(folder / "card-4.png"))
    (card,) = reader.read(frame).materials
    assert card.material_id == "card-4" and card.marked == ()
    assert card.user_activity_state == CORRECTLY_MARKED
    number = session_cards(7, 4)[3].rows[2][2]
    (called,) = reader.read(frame, called=[number]).materials
    assert called.user_activity_state == MISSING_NUMBERS


def test_the_pdf_has_one_true_size_page_per_card(printed) -> None:
    folder, _ = printed
    data = (folder / "cards.pdf").read_bytes()
    assert data.startswith(b"%PDF-1.4") and data.rstrip().endswith(b"%%EOF")
    assert data.count(b"/Type /Page ") == 4
    # 1440 pixels at 300 dpi are 345.6 points: the card prints 4.8 inches wide.
    assert data.count(b"q 345.600 0 0 345.600") == 4
    # Every cross-reference entry points at the start of its object.
    start = int(re.search(rb"startxref\n(\d+)", data).group(1))
    table = data[start:].split(b"trailer")[0].splitlines()[3:]
    for number, entry in enumerate(table, start=1):
        offset = int(entry.split()[0])
        assert data[offset:].startswith(f"{number} 0 obj".encode())


def test_a_card_drawn_at_any_size_keeps_its_layout() -> None:
    card = session_cards(0, 1)[0]
    small = render_card(card, slot=0, seed=0, cell_pixels=20)
    assert small.shape == (160, 160, 3)
    big = cv2.resize(render_card(card, slot=0, seed=0), (160, 160), interpolation=cv2.INTER_AREA)
    assert np.abs(small.astype(int) - big.astype(int)).mean() < 12


def test_too_many_players_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(FacilitatorError, match=r"between 1 and 62"):
        BingoPerception().render_materials(tmp_path, seed=0, players=63)
    assert not list(tmp_path.iterdir())


def test_bad_manifests_name_the_file_and_the_field(printed, tmp_path: Path) -> None:
    folder, _ = printed
    broken = tmp_path / "card-1.json"
    data = json.loads((folder / "card-1.json").read_text())
    data["numbers"][0] = [1, 2, 3]
    broken.write_text(json.dumps(data))
    with pytest.raises(DataFileError, match=r"card-1\.json: .*5 rows of 5"):
        load_manifests(tmp_path)
    broken.write_text("{ not json")
    with pytest.raises(DataFileError, match=r"card-1\.json: not valid JSON at line 1"):
        load_manifests(tmp_path)
    with pytest.raises(DataFileError, match="no such folder"):
        load_manifests(tmp_path / "missing")
    mixed = tmp_path / "mixed"
    BingoPerception().render_materials(mixed, seed=1, players=1)
    other = json.loads((folder / "card-2.json").read_text())
    (mixed / "card-2.json").write_text(json.dumps(other))
    with pytest.raises(DataFileError, match="several sessions"):
        load_manifests(mixed)
