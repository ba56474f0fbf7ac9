"""Where everything sits on a printed Bingo card, in cell units.

The unit is one grid cell; the origin is the top-left corner of the 5×5 grid, x to the right
and y down. Four fiducial markers sit diagonally off the grid's corners, far enough apart that
a homography from them is accurate over the whole grid, and with the white quiet zone ArUco
decoding needs. Pure geometry: no OpenCV, so manifests and tests can use it cheaply.
"""

from typing import Final, Literal

import numpy as np

from facilitator_bingo.rules import SIZE

#: Side of a fiducial marker.
MARKER: Final = 1.0
#: White paper between a fiducial and the grid (at least one marker bit wide).
GAP: Final = 0.15
#: White paper between a fiducial and the edge of the card.
QUIET: Final = 0.35
#: The card's paper spans [ORIGIN, ORIGIN + EXTENT] on both axes.
ORIGIN: Final = -(GAP + MARKER + QUIET)
EXTENT: Final = SIZE - 2 * ORIGIN
#: The band above the grid that carries the column letters.
HEADER_TOP: Final = -0.95
#: The band below the grid that carries the human-readable card identifier.
FOOTER_BOTTOM: Final = SIZE + 0.95
#: Printed line widths: the lines between cells and the grid's outer border.
LINE: Final = 0.06
BORDER: Final = 0.09

#: Fiducial corners in the order ArUco reports a marker's corners, and marker ids: the card in
#: session slot ``s`` carries ids ``4 s + corner``.
Corner = Literal["top_left", "top_right", "bottom_right", "bottom_left"]
CORNERS: Final[tuple[Corner, Corner, Corner, Corner]] = (
    "top_left",
    "top_right",
    "bottom_right",
    "bottom_left",
)
# The 250-id dictionary rather than the 1000-id one: fewer valid codes, so a grid cell full of
# digits is less often mistaken for a marker. Four ids per card leave room for 62 cards.
ARUCO_DICTIONARY: Final = "DICT_4X4_250"
MAX_CARDS: Final = 62


def marker_id(slot: int, corner: int) -> int:
    """The ArUco id printed at ``corner`` (index into :data:`CORNERS`) of the card in ``slot``."""
    if not 0 <= slot < MAX_CARDS:
        raise ValueError(f"a session holds at most {MAX_CARDS} cards, slot {slot} is out of range")
    return 4 * slot + corner


def slot_and_corner(aruco_id: int) -> tuple[int, int]:
    """Inverse of :func:`marker_id`."""
    return aruco_id // 4, aruco_id % 4


def marker_square(corner: int) -> np.ndarray:
    """The four corners (TL, TR, BR, BL) of the fiducial at ``corner``, shape (4, 2)."""
    near, far = -GAP - MARKER, SIZE + GAP
    x0 = near if CORNERS[corner] in ("top_left", "bottom_left") else far
    y0 = near if CORNERS[corner] in ("top_left", "top_right") else far
    return np.array(
        [[x0, y0], [x0 + MARKER, y0], [x0 + MARKER, y0 + MARKER], [x0, y0 + MARKER]],
        dtype=np.float64,
    )


def all_marker_squares() -> np.ndarray:
    """Corners of the four fiducials in :data:`CORNERS` order, shape (4, 4, 2)."""
    return np.stack([marker_square(c) for c in range(len(CORNERS))])


def cell_box(row: int, column: int) -> tuple[float, float, float, float]:
    """(x, y, width, height) of a grid cell."""
    return float(column), float(row), 1.0, 1.0
