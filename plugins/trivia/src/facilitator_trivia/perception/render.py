"""Drawing printable Trivia answer cards.

A card is drawn at ``ppi`` pixels per inch: at the default 300 it is a 2550×3300 PNG that
prints as a full US Letter page. The same drawing at a few pixels per inch is what the photo
maker puts in front of its camera.
"""

from typing import Final

import cv2
import numpy as np

from facilitator_bingo.perception.render import put_centred
from facilitator_trivia.perception import layout

DPI: Final = 300

PAPER: Final = (255, 255, 255)
INK: Final = (30, 30, 30)
FOOTER_INK: Final = (110, 110, 110)
#: One deep colour per team (BGR), so players tell their cards apart at a glance: blue, red,
#: green, purple, orange, teal.
TEAM_COLOURS: Final = (
    (160, 70, 20), (40, 40, 190), (50, 130, 30), (130, 40, 120), (20, 110, 220), (130, 120, 10),
)  # fmt: skip


def card_pixels(ppi: int) -> tuple[int, int]:
    """(width, height) of a card drawn at ``ppi`` pixels per inch."""
    return round(layout.WIDTH * ppi), round(layout.HEIGHT * ppi)


def _put_centred(
    image: np.ndarray,
    text: str,
    centre: tuple[float, float],
    height: float,
    colour: tuple[int, int, int],
    weight: float,
) -> None:
    """Draw ``text`` centred on ``centre``, its capital letters ``height`` tall."""
    put_centred(image, text, centre, height, colour, weight, reference="A")


def render_card(
    team: int, letter: str, *, seed: int, ppi: int = DPI, text: bool = True
) -> np.ndarray:
    """Team ``team``'s answer card ``letter`` as a BGR image: fiducials, letter, team band.

    ``text=False`` leaves out the small footer (card id and session), which only people read.
    """
    card_slot = layout.slot(team, letter)
    width, height = card_pixels(ppi)
    image = np.full((height, width, 3), PAPER, dtype=np.uint8)
    colour = TEAM_COLOURS[team - 1]

    def at(x: float, y: float) -> tuple[int, int]:
        return round(x * ppi), round(y * ppi)

    # The team band between the top fiducials, a marker's quiet zone away from them.
    inner = layout.MARGIN + layout.MARKER + 0.3
    band_top, band_bottom = layout.MARGIN + 0.25, layout.MARGIN + layout.MARKER - 0.25
    cv2.rectangle(
        image, at(inner, band_top), at(layout.WIDTH - inner, band_bottom), colour, -1, cv2.LINE_AA
    )
    middle = layout.WIDTH / 2
    _put_centred(image, "TEAM", (middle * ppi, (band_top + 0.5) * ppi), 0.42 * ppi, PAPER,
                 0.06 * ppi)  # fmt: skip
    _put_centred(image, str(team), (middle * ppi, (band_bottom - 0.6) * ppi), 0.75 * ppi, PAPER,
                 0.11 * ppi)  # fmt: skip

    # The answer letter, big enough to read across a room, with a frame in the team's colour.
    top = layout.MARGIN + layout.MARKER + 0.35
    bottom = layout.HEIGHT - layout.MARGIN - layout.MARKER - 0.35
    frame = max(1, round(0.1 * ppi))
    cv2.rectangle(image, at(0.6, top), at(layout.WIDTH - 0.6, bottom), colour, frame, cv2.LINE_AA)
    _put_centred(image, letter, (middle * ppi, (top + bottom) / 2 * ppi), 0.85 * (bottom - top)
                 * ppi, INK, 0.5 * ppi)  # fmt: skip

    # Fiducials, drawn at whole pixels so their bits stay crisp in print.
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, layout.ARUCO_DICTIONARY))
    side = round(layout.MARKER * ppi)
    for corner in range(len(layout.CORNERS)):
        x0, y0 = at(*layout.marker_square(corner)[0])
        marker = cv2.aruco.generateImageMarker(
            dictionary, layout.marker_id(card_slot, corner), side
        )
        image[y0 : y0 + side, x0 : x0 + side] = marker[:, :, None]

    if text:
        label = f"{layout.card_id(team, letter)}   session {seed}"
        foot = layout.HEIGHT - layout.MARGIN - layout.MARKER / 2
        _put_centred(image, label, (middle * ppi, foot * ppi), 0.16 * ppi, FOOTER_INK, 0.02 * ppi)
    # A thin cutting outline.
    cv2.rectangle(image, (0, 0), (width - 1, height - 1), (200, 200, 200), max(1, ppi // 100))
    return image
