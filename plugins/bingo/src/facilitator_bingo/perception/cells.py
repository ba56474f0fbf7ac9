"""Reading the 5×5 grid of one card, seen straight on: which cells carry a marker.

The card's grid is first warped to a square view at :data:`CELL` pixels per cell and compared
with the card's own drawing at that size (its template). Then:

- **printed lines** must show along their length: markers lie inside their cells, so a line
  that fades means something lies across the card;
- **the paper just outside the grid** must look like paper (or the header): a finger reaching
  in from the side crosses it, even where only a sliver of it lies on the cells;
- **markers** are blobs that differ from the paper — colourful, darker than the paper around
  them, or print tinted red — and are round, red to pink, of a marker's size, inside one cell,
  and do not go on past its border (a fingertip does: its finger follows);
- **anything else** that differs from the paper in the grid (a finger, a pen, a cup, a sleeve)
  makes the card unreadable;
- **missing print**: where the template has the edges of printed digits and lines, the view
  must show them too (except under markers). A hand as pale as the paper hides them, and so
  does blur: too many missing edges in a cell, or too little contrast overall, and the card
  is unreadable.

Light is evened out first: the paper's colour (white balance) from the template's paper
pixels, and its brightness around each pixel (a lamp's spot, a shadow) from a coarse maximum
filter; a dim, noisy view is smoothed more.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import cv2
import numpy as np

from facilitator_bingo.rules import SIZE

#: Pixels per cell of the straightened grid.
CELL: Final = 28
#: Paper shown around the grid in the straightened view, in cells.
MARGIN: Final = 0.2
VIEW: Final = round((SIZE + 2 * MARGIN) * CELL)
_OFFSET: Final = round(MARGIN * CELL)

# Thresholds, from the synthetic photos' readable and unreadable cards (see docs/perception.md).
_PAPER_DARKER: Final = 0.72  # a paper pixel this much darker than the paper around it differs
_SATURATED: Final = 0.22  # a pixel this colourful differs from the paper
_LIT: Final = 0.3  # darker pixels' colour is noise
_INK_TINT: Final = 0.4  # ... except print this red, under a translucent marker
_INK_LIT: Final = 0.12
_MARKER_SATURATION: Final = 0.25
_MARKER_AREA: Final = (0.12, 0.8)  # share of a cell
_MARKER_FILL: Final = 0.6  # share of the smallest circle around the blob its outline fills
_MARKER_SOLIDITY: Final = 0.75  # share of its outline the blob fills
_MARKER_ASPECT: Final = (0.6, 1.6)
_MARKER_SLACK: Final = 0.1  # how far (in cells) a marker's box may reach past its cell
_LINE_FADED: Final = 0.4  # a line pixel keeping less of the card's typical line darkness is hidden
_LINE_HIDDEN: Final = 0.25  # share of a line segment that may be hidden
_LINE_FADED_SMALL: Final = 0.25  # the same, for cards whose cells are under _SMALL_CELL pixels
_SMALL_CELL: Final = 24.0
_MIN_BLOB: Final = 0.08  # smaller blobs (in cells²) are noise
_SPILL: Final = 0.03  # out-of-place pixels (in cells²) just past a marker's cell: no marker
_MISSING_EDGES: Final = 0.1  # share of a cell's printed edges that may be missing
_MISSING_RATIO: Final = 0.35  # an edge weaker than this share of the card's typical one is missing
_MIN_CONTRAST: Final = 0.35  # typical edge strength against the template's, below it: too blurred

_K3: Final = np.ones((3, 3), np.uint8)


def _disc(diameter: float) -> np.ndarray:
    size = max(3, round(diameter) | 1)
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))


_CLOSE: Final = _disc(0.25 * CELL)
_OPEN: Final = _disc(0.2 * CELL)
_GROW: Final = _disc(0.2 * CELL)
_SPILL_REACH: Final = _disc(0.3 * CELL)

# Blobs are cut along the grid's lines (three pixels wide) and everything outside the grid is
# left out, so markers in neighbouring cells, or next to the header, stay apart.
_CUTS: Final = np.ones((VIEW, VIEW), bool)
_CUTS[_OFFSET : _OFFSET + SIZE * CELL, _OFFSET : _OFFSET + SIZE * CELL] = False
for _i in range(SIZE + 1):
    _at = _OFFSET + _i * CELL
    _CUTS[:, _at - 1 : _at + 2] = True
    _CUTS[_at - 1 : _at + 2, :] = True


@dataclass(frozen=True)
class GridReading:
    """What the grid shows: marked cells as (row, column), or why it cannot be read."""

    marked: frozenset[tuple[int, int]] | None
    problem: str | None = None
    contrast: float = 0.0
    missing_edges: float = 0.0


def name_cells(cells: Sequence[tuple[int, int]]) -> str:
    """Cells given as (row, column) in words, counted from 1: "cells (5, 1), (5, 2)"."""
    names = ", ".join(f"({row + 1}, {column + 1})" for row, column in cells[:3])
    more = f" and {len(cells) - 3} more" if len(cells) > 3 else ""
    return f"cell {names}" if len(cells) == 1 else f"cells {names}{more}"


def view_from_units() -> np.ndarray:
    """Affine map from card units to the pixels of the straightened view."""
    return np.array([[CELL, 0, _OFFSET], [0, CELL, _OFFSET], [0, 0, 1]], dtype=np.float64)


def straighten(frame: np.ndarray, homography: np.ndarray) -> np.ndarray:
    """The card's grid warped from ``frame`` to the straight view (BGR uint8, VIEW × VIEW)."""
    to_frame = homography @ np.linalg.inv(view_from_units())
    return cv2.warpPerspective(
        frame, to_frame, (VIEW, VIEW), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
    )


def _local_white(luminance: np.ndarray) -> np.ndarray:
    """The paper's brightness around each pixel: a coarse maximum filter, smoothed."""
    small = cv2.resize(
        luminance, (VIEW // 4, VIEW // 4), interpolation=cv2.INTER_AREA
    )  # averaging 4×4 pixels first keeps sensor noise from biasing the maximum
    size = max(3, round(CELL / 4) | 1)
    small = cv2.GaussianBlur(cv2.dilate(small, np.ones((size, size), np.uint8)), (0, 0), CELL / 16)
    return cv2.resize(small, (VIEW, VIEW), interpolation=cv2.INTER_LINEAR)


def _gradient(image: np.ndarray) -> np.ndarray:
    gx = cv2.Sobel(image, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(image, cv2.CV_32F, 0, 1, ksize=3)
    return cv2.magnitude(gx, gy)


_WINDOW_PAD: Final = 0.08  # each cell's window takes in the lines around it
_WINDOW_STARTS: Final = np.array(
    [round(_OFFSET + (i - _WINDOW_PAD) * CELL) for i in range(SIZE)], dtype=np.intp
)
_WINDOW_ENDS: Final = np.array(
    [round(_OFFSET + (i + 1 + _WINDOW_PAD) * CELL) for i in range(SIZE)], dtype=np.intp
)


def _window_sums(mask: np.ndarray) -> np.ndarray:
    """Count of set pixels in each cell's window, as a 5×5 array (from an integral image)."""
    total = cv2.integral(mask.astype(np.uint8))
    y0, y1 = _WINDOW_STARTS[:, None], _WINDOW_ENDS[:, None]
    x0, x1 = _WINDOW_STARTS[None, :], _WINDOW_ENDS[None, :]
    return (total[y1, x1] - total[y0, x1] - total[y1, x0] + total[y0, x0]).astype(np.float64)


class GridTemplate:
    """The card's drawing in the straight view, and the masks derived from it."""

    def __init__(self, grey: np.ndarray) -> None:
        """``grey``: the drawn grid as float32 in [0, 1], VIEW × VIEW."""
        self.grey = grey
        self.paper = cv2.erode((grey > 0.75).astype(np.uint8), _K3) > 0
        self.ink = grey < 0.5
        # Every third paper pixel is plenty to measure the paper's colour and noise.
        every_third = np.arange(grey.size).reshape(grey.shape) % 3 == 0
        self.paper_sample = self.paper & every_third
        core = cv2.erode(self.paper.astype(np.uint8), _K3, iterations=2) > 0
        self.paper_core_sample = core & every_third
        smooth = cv2.GaussianBlur(grey, (0, 0), 0.7)
        self.gradient = _gradient(smooth)
        self.edges = self.gradient > 0.3 * float(self.gradient.max())
        # The printed header band, the only colour the view should show around the grid.
        self.header = _CUTS & (grey < 0.6)
        self.header[_OFFSET - 1 :, :] = False


def _noise(view: np.ndarray, template: GridTemplate) -> float:
    """Sensor noise on the paper, as a share of the paper's brightness (robust estimate)."""
    grey = cv2.cvtColor(view, cv2.COLOR_BGR2GRAY).astype(np.float32)
    fine = (grey - cv2.GaussianBlur(grey, (0, 0), 1.5))[template.paper_core_sample]
    level = float(np.median(grey[template.paper_core_sample])) if fine.size else 1.0
    return 1.4826 * float(np.median(np.abs(fine))) / max(level, 1.0) if fine.size else 0.0


def _balanced(view: np.ndarray, template: GridTemplate) -> np.ndarray:
    """The view in float, smoothed and white-balanced against the card's paper.

    A dim, noisy view is smoothed more, so noise does not form blobs that look like markers.
    """
    sigma = float(np.clip(0.8 + 10 * (_noise(view, template) - 0.05), 0.8, 1.6))
    smooth = cv2.GaussianBlur(view, (0, 0), sigma)
    paper = smooth[template.paper_sample]
    brightness = paper.sum(axis=1, dtype=np.int32)
    lit = paper[brightness >= np.median(brightness)]
    white = np.median(lit, axis=0) if lit.size else np.full(3, 255.0)
    return smooth.astype(np.float32) * (1 / np.maximum(white.astype(np.float32), 1.0))


@dataclass(frozen=True)
class _Look:
    """Per-pixel measures of the straightened view, computed once."""

    saturation: np.ndarray
    colourful: np.ndarray
    red_hue: np.ndarray  # hue between orange and magenta
    reddish: np.ndarray  # a red hue, saturated and lit
    relative: np.ndarray  # brightness against the paper around the pixel
    differs: np.ndarray  # not what paper looks like
    spill: np.ndarray  # differs from what the template shows there (header included)


def _look(view: np.ndarray, template: GridTemplate) -> _Look:
    balanced = _balanced(view, template)
    blue, green, red = cv2.split(balanced)
    top = cv2.max(cv2.max(blue, green), red)
    saturation = (top - cv2.min(cv2.min(blue, green), red)) / np.maximum(top, 0.05)
    luminance = 0.114 * blue + 0.587 * green + 0.299 * red
    relative = luminance / np.maximum(_local_white(luminance), 0.02)
    # Dark pixels (ink, shadow) have no reliable colour: only lit ones count as colourful.
    colourful = (saturation > _SATURATED) & (top > _LIT)
    scaled = np.clip(balanced * 255, 0, 255).astype(np.uint8)
    hue = cv2.cvtColor(scaled, cv2.COLOR_BGR2HSV)[..., 0]
    red_hue = (hue <= 22) | (hue >= 150)
    # Print under a translucent marker is dark but tinted: where the template has ink, a
    # strongly red tint counts too, so a small marker on a number is seen whole.
    tinted_ink = template.ink & red_hue & (saturation > _INK_TINT) & (top > _INK_LIT)
    differs = colourful | tinted_ink | (template.paper & (relative < _PAPER_DARKER))
    reddish = colourful & (saturation > _MARKER_SATURATION) & red_hue
    # The blue header is colourful by design: there only something reddish is out of place.
    spill = np.where(template.header, reddish, differs)
    return _Look(saturation, colourful, red_hue, reddish, relative, differs, spill)


def read_grid(view: np.ndarray, template: GridTemplate, cell_pixels: float = CELL) -> GridReading:
    """Which cells of the straightened ``view`` carry a marker, or why that cannot be told.

    ``cell_pixels`` is the cells' size in the camera's frame: on a small card the printed
    lines, barely a pixel wide, fade with where they fall on the sensor's pixels, so a line
    must fade further before it counts as hidden.
    """
    look = _look(view, template)
    faded = _LINE_FADED if cell_pixels >= _SMALL_CELL else _LINE_FADED_SMALL
    hidden = _hidden_line(look.relative, faded)
    if hidden is not None:
        return GridReading(None, f"something lies across {hidden}")
    crossed = _border_crossed(look, template)
    if crossed is not None:
        return GridReading(None, f"something reaches over {crossed}")

    inside = look.differs & ~_CUTS
    blobs = cv2.morphologyEx(inside.astype(np.uint8), cv2.MORPH_CLOSE, _CLOSE)
    blobs[_CUTS] = 0
    blobs = cv2.morphologyEx(blobs, cv2.MORPH_OPEN, _OPEN)

    marked: set[tuple[int, int]] = set()
    under_markers = np.zeros((VIEW, VIEW), np.uint8)
    contours, _ = cv2.findContours(blobs, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    for contour in contours:
        area = cv2.contourArea(contour) / CELL**2
        if area < _MIN_BLOB:
            continue
        x, y, w, h = cv2.boundingRect(contour)
        column = int(np.floor((x + w / 2 - _OFFSET) / CELL))
        row = int(np.floor((y + h / 2 - _OFFSET) / CELL))
        if not (0 <= row < SIZE and 0 <= column < SIZE):
            continue  # on the paper around the grid, where nothing is read
        window = _around_cell(row, column)
        mask = np.zeros(
            (window[0].stop - window[0].start, window[1].stop - window[1].start), np.uint8
        )
        cv2.drawContours(mask, [contour], -1, 1, -1, offset=(-window[1].start, -window[0].start))
        problem = _not_a_marker(contour, mask, window, area, (row, column), look)
        if problem is not None:
            return GridReading(None, f"something covers cell ({row + 1}, {column + 1}): {problem}")
        if (row, column) in marked:
            return GridReading(None, f"cell ({row + 1}, {column + 1}) holds two blobs")
        marked.add((row, column))
        under_markers[window] |= mask

    return _check_print(view, template, under_markers, frozenset(marked))


def _segment_name(line: int, cell: int, *, horizontal: bool) -> str:
    """The segment of printed ``line`` along ``cell``, named by the cells on either side."""

    def at(across: int) -> str:
        return f"({across + 1}, {cell + 1})" if horizontal else f"({cell + 1}, {across + 1})"

    if 0 < line < SIZE:
        return f"the line between cells {at(line - 1)} and {at(line)}"
    side = ("top", "bottom") if horizontal else ("left", "right")
    return f"the {side[line == SIZE]} edge of cell {at(min(line, SIZE - 1))}"


def _segments() -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Every printed line segment one cell long: names, and pixel rows and columns.

    The arrays are (segment, pixel along, 5 across): the ends, where lines cross, are left
    out, and each pixel comes with two neighbours on each side across the line, so a line up
    to two pixels off where the fiducials put it is still found.
    """
    names, rows, cols = [], [], []
    along = np.arange(round(0.15 * CELL), round(0.85 * CELL))[:, None]
    across = np.array([-2, -1, 0, 1, 2])[None, :]
    for line in range(SIZE + 1):
        at = _OFFSET + line * CELL + across + 0 * along
        for cell in range(SIZE):
            start = _OFFSET + cell * CELL + along + 0 * across
            names.append(_segment_name(line, cell, horizontal=True))
            rows.append(at)
            cols.append(start)
            names.append(_segment_name(line, cell, horizontal=False))
            rows.append(start)
            cols.append(at)
    return tuple(names), np.stack(rows), np.stack(cols)


_SEGMENT_NAMES, _SEGMENT_ROWS, _SEGMENT_COLS = _segments()


def _hidden_line(relative: np.ndarray, faded: float) -> str | None:
    """The first printed line segment that something covers, or None if all show.

    Markers lie inside their cells, so a line hidden along part of its length means something
    else lies across the card: a finger, a pen, a sleeve. The typical line's darkness is the
    yardstick, so blur, which fades every line alike, does not count as hiding them.
    """
    band = relative[_SEGMENT_ROWS, _SEGMENT_COLS]
    darkness = 1 - band.min(axis=2)
    typical = float(np.median(darkness))
    hidden = np.mean(darkness < faded * typical, axis=1) > _LINE_HIDDEN
    return _SEGMENT_NAMES[int(np.argmax(hidden))] if hidden.any() else None


def _rim() -> tuple[tuple[str, tuple[slice, slice]], ...]:
    """The paper just outside the grid's border, one cell long a piece: names and pixels.

    Three pixels or more from the border line's middle, so a blurred line stays out of it, to
    the view's edge: four pixels deep at the top and left, two at the bottom and right.
    """
    near, far = slice(0, _OFFSET - 2), slice(_OFFSET + SIZE * CELL + 3, VIEW)
    pieces = []
    for cell in range(SIZE):
        along = slice(_OFFSET + cell * CELL, _OFFSET + (cell + 1) * CELL)
        pieces += [
            (_segment_name(0, cell, horizontal=True), (near, along)),
            (_segment_name(SIZE, cell, horizontal=True), (far, along)),
            (_segment_name(0, cell, horizontal=False), (along, near)),
            (_segment_name(SIZE, cell, horizontal=False), (along, far)),
        ]
    return tuple(pieces)


_RIM: Final = _rim()
_RIM_CROSSED: Final = 0.2  # share of a rim piece that may differ from paper (or header)


def _border_crossed(look: _Look, template: GridTemplate) -> str | None:
    """The first edge of the grid something reaches over from outside, or None.

    Only the template's paper and header count, and on the header only something reddish
    (:attr:`_Look.spill`), so the printed header is no finger.
    """
    plain = template.paper | template.header
    for name, piece in _RIM:
        count = np.count_nonzero(plain[piece])
        if count and np.count_nonzero(look.spill[piece] & plain[piece]) > _RIM_CROSSED * count:
            return name
    return None


def _around_cell(row: int, column: int) -> tuple[slice, slice]:
    """The cell with half a cell around it: all a marker check needs to look at."""
    pad = CELL // 2
    y0, x0 = _OFFSET + row * CELL - pad, _OFFSET + column * CELL - pad
    return (
        slice(max(0, y0), min(VIEW, y0 + CELL + 2 * pad)),
        slice(max(0, x0), min(VIEW, x0 + CELL + 2 * pad)),
    )


def _not_a_marker(
    contour: np.ndarray,
    mask: np.ndarray,
    window: tuple[slice, slice],
    area: float,
    cell: tuple[int, int],
    look: _Look,
) -> str | None:
    """Why a blob in ``cell`` is not a marker, or None if it is one.

    ``mask`` is the blob within ``window`` (see :func:`_around_cell`) of the view.
    """
    row, column = cell
    x, y, w, h = cv2.boundingRect(contour)
    left, top = (x - _OFFSET) / CELL - column, (y - _OFFSET) / CELL - row
    right, bottom = left + w / CELL, top + h / CELL
    if min(left, top) < -_MARKER_SLACK or max(right, bottom) > 1 + _MARKER_SLACK:
        return "it reaches into the next cell"
    low, high = _MARKER_AREA
    if not low <= area <= high:
        return f"it is {area:.2f} of a cell, no marker's size"
    # A translucent marker on a number can look notched where the print shows through: the
    # outline (convex hull) must be round, and the blob must fill most of it.
    _, radius = cv2.minEnclosingCircle(contour)
    hull = cv2.contourArea(cv2.convexHull(contour))
    if (
        hull < _MARKER_FILL * np.pi * radius**2
        or area * CELL**2 < _MARKER_SOLIDITY * hull
        or not _MARKER_ASPECT[0] <= w / h <= _MARKER_ASPECT[1]
    ):
        return "it is not round"
    # A fingertip is round too, but the finger goes on past the cell's border.
    around = cv2.dilate(mask, _SPILL_REACH).astype(bool)
    y0, x0 = _OFFSET + row * CELL - window[0].start, _OFFSET + column * CELL - window[1].start
    around[max(0, y0 - 1) : y0 + CELL + 2, max(0, x0 - 1) : x0 + CELL + 2] = False
    if np.count_nonzero(around & look.spill[window]) > _SPILL * CELL**2:
        return "it goes on past the cell's border"
    inside = mask.astype(bool)
    if float(np.median(look.saturation[window][inside])) < _MARKER_SATURATION:
        return "it is not coloured like a marker"
    tinted = inside & look.colourful[window]  # the ink under a translucent marker has no hue
    if not tinted.any() or np.mean(look.red_hue[window][tinted]) < 0.6:
        return "it is not red"
    return None


def _check_print(
    view: np.ndarray,
    template: GridTemplate,
    under_markers: np.ndarray,
    marked: frozenset[tuple[int, int]],
) -> GridReading:
    """Whether the printed digits and lines show where no marker covers them."""
    grey: np.ndarray = cv2.cvtColor(view, cv2.COLOR_BGR2GRAY).astype(np.float32) / 255
    grey = cv2.GaussianBlur(grey, (0, 0), 0.7)
    relative = grey / np.maximum(_local_white(grey), 0.02)
    seen = cv2.dilate(_gradient(relative), _K3)  # a pixel of misregistration is no miss
    edges = template.edges & (cv2.dilate(under_markers, _GROW, iterations=2) == 0)
    if not edges.any():
        return GridReading(None, "markers hide all of the print")
    ratio = seen[edges] / template.gradient[edges]
    contrast = float(np.median(ratio))
    if contrast < _MIN_CONTRAST:
        return GridReading(None, "it is too blurred", contrast=contrast)
    missing = edges & (seen < _MISSING_RATIO * contrast * template.gradient)
    share = _window_sums(missing) / np.maximum(_window_sums(edges), 1)
    worst = float(share.max())
    if worst > _MISSING_EDGES:
        row, column = np.unravel_index(int(np.argmax(share)), share.shape)
        return GridReading(
            None,
            f"the print of cell ({row + 1}, {column + 1}) is hidden",
            contrast=contrast,
            missing_edges=worst,
        )
    return GridReading(marked, contrast=contrast, missing_edges=worst)
