"""Drawing printable Bingo cards and describing them in manifests.

A card is drawn at ``cell_pixels`` pixels per grid cell; at the default 180 pixels and 300 dpi
a cell is 0.6 inch and the square card 4.8 inches, a common Bingo card size. The same drawing
at a few pixels per cell is the template the reader compares a photographed card against.
"""

from typing import Final

import cv2
import numpy as np

from facilitator_bingo.perception import layout
from facilitator_bingo.perception.manifest import CardManifest, CellBox, Fiducial
from facilitator_bingo.rules import LETTERS, SIZE, Card

DPI: Final = 300
CELL_PIXELS: Final = 180

PAPER: Final = (255, 255, 255)
INK: Final = (25, 25, 25)
HEADER: Final = (150, 70, 20)  # a deep blue: nowhere near the red of the markers
FOOTER_INK: Final = (90, 90, 90)
FONT: Final = cv2.FONT_HERSHEY_DUPLEX


def to_pixels(points: np.ndarray, cell_pixels: int) -> np.ndarray:
    """Card coordinates (cell units, grid origin) to pixel coordinates of the drawn card."""
    return (np.asarray(points, dtype=np.float64) - layout.ORIGIN) * cell_pixels


def card_size(cell_pixels: int) -> int:
    """Side of the (square) drawn card in pixels."""
    return round(layout.EXTENT * cell_pixels)


def put_centred(
    image: np.ndarray,
    text: str,
    centre: tuple[float, float],
    height: float,
    colour: tuple[int, int, int],
    weight: float,
    *,
    reference: str = "8",
) -> None:
    """Draw ``text`` with its box centred on ``centre``, ``reference`` ``height`` tall (a
    digit for numbers, a capital for letters)."""
    (_, base_height), _ = cv2.getTextSize(reference, FONT, 1.0, 1)
    scale = height / base_height
    thickness = max(1, round(weight))
    (width, text_height), _ = cv2.getTextSize(text, FONT, scale, thickness)
    origin = (round(centre[0] - width / 2), round(centre[1] + text_height / 2))
    cv2.putText(image, text, origin, FONT, scale, colour, thickness, cv2.LINE_AA)


def _rectangle(image: np.ndarray, x0: float, y0: float, x1: float, y1: float, colour) -> None:
    cv2.rectangle(image, (round(x0), round(y0)), (round(x1) - 1, round(y1) - 1), colour, -1)


def render_card(
    card: Card, *, slot: int, seed: int, cell_pixels: int = CELL_PIXELS, text: bool = True
) -> np.ndarray:
    """The printable card as a BGR image: header, numbered grid, fiducials, identifier.

    ``text=False`` leaves out the footer text, which the reader never looks at.
    """
    side = card_size(cell_pixels)
    image = np.full((side, side, 3), PAPER, dtype=np.uint8)
    px = cell_pixels

    def at(u: float) -> float:
        return (u - layout.ORIGIN) * px

    # Header band with the column letters.
    _rectangle(image, at(0), at(layout.HEADER_TOP), at(SIZE), at(-layout.LINE), HEADER)
    for column, letter in enumerate(LETTERS):
        put_centred(
            image, letter, (at(column + 0.5), at(layout.HEADER_TOP / 2)), 0.55 * px, PAPER, 0.1 * px
        )

    # Grid lines, then the numbers.
    for i in range(SIZE + 1):
        width = layout.BORDER if i in (0, SIZE) else layout.LINE
        lo, hi = i - width / 2, i + width / 2
        _rectangle(image, at(lo), at(-layout.BORDER / 2), at(hi), at(SIZE + layout.BORDER / 2), INK)
        _rectangle(image, at(-layout.BORDER / 2), at(lo), at(SIZE + layout.BORDER / 2), at(hi), INK)
    for row in range(SIZE):
        for column in range(SIZE):
            number = card.rows[row][column]
            put_centred(
                image, str(number), (at(column + 0.5), at(row + 0.5)), 0.4 * px, INK, 0.075 * px
            )

    # Fiducials: ArUco markers drawn at whole pixels so their bits stay crisp in print.
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, layout.ARUCO_DICTIONARY))
    marker_px = round(layout.MARKER * px)
    for corner in range(len(layout.CORNERS)):
        x0, y0 = (round(v) for v in to_pixels(layout.marker_square(corner)[0], px))
        marker = cv2.aruco.generateImageMarker(
            dictionary, layout.marker_id(slot, corner), marker_px
        )
        image[y0 : y0 + marker_px, x0 : x0 + marker_px] = marker[:, :, None]

    if text:
        label = f"{card.card_id}   session {seed}"
        put_centred(
            image,
            label,
            (at(SIZE / 2), at((SIZE + layout.FOOTER_BOTTOM) / 2 + 0.05)),
            0.22 * px,
            FOOTER_INK,
            0.03 * px,
        )
    # A thin cutting outline.
    cv2.rectangle(image, (0, 0), (side - 1, side - 1), (200, 200, 200), max(1, px // 60))
    return image


def card_manifest(
    card: Card, *, slot: int, seed: int, image: str, cell_pixels: int = CELL_PIXELS, dpi: int = DPI
) -> CardManifest:
    """The manifest of a card drawn by :func:`render_card` with the same arguments."""
    side = card_size(cell_pixels)
    cells = []
    for row in range(SIZE):
        for column in range(SIZE):
            x, y = to_pixels(np.array([column, row], dtype=np.float64), cell_pixels)
            cells.append(
                CellBox(
                    row=row,
                    column=column,
                    number=card.rows[row][column],
                    x=round(x),
                    y=round(y),
                    width=cell_pixels,
                    height=cell_pixels,
                )
            )
    fiducials = []
    for corner, name in enumerate(layout.CORNERS):
        points = to_pixels(layout.marker_square(corner), cell_pixels)
        tl, tr, br, bl = ((round(float(x), 2), round(float(y), 2)) for x, y in points)
        fiducials.append(
            Fiducial(corner=name, id=layout.marker_id(slot, corner), points=(tl, tr, br, bl))
        )
    top_left, top_right, bottom_right, bottom_left = fiducials
    return CardManifest(
        card_id=card.card_id,
        seed=seed,
        slot=slot,
        image=image,
        dpi=dpi,
        width=side,
        height=side,
        cell_pixels=cell_pixels,
        numbers=card.rows,
        fiducials=(top_left, top_right, bottom_right, bottom_left),
        cells=tuple(cells),
    )
