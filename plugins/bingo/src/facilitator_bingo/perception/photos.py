"""Synthetic camera photos of Bingo cards on a table, with the truth about each card.

A printed card (the same drawing ``facilitator materials`` writes) gets markers placed by hand —
varied size, colour, opacity and position in the cell, never perfectly round — and is put in a
room scene: seen with perspective up to 40°, at any rotation and scale, under uneven tinted
light, through a blurring lens and a noisy sensor, saved as JPEG, perhaps with a hand or an
object over it, across the frame's edge, or with a corner fiducial or two cut off by the edge
or under a hand or an object. Each photo comes with the truth: which numbers carry markers, the
card's user activity state, and whether the card can be read at all. The markers are either
made up to put a card in a chosen state (:func:`make_photo`) or those a game has put on it
(:func:`photograph`).

A card is either clearly readable — every cell in view with a margin and untouched, two
fiducials or more wholly in view and untouched, large and sharp enough — or clearly not: a
cell a quarter covered or a quarter out of the frame, cells under 11 pixels, blur over a third
of a cell. Placements in between are drawn again, so the truth is never a guess. A card with
all its cells in view but three fiducials gone is drawn again too: the reader needs two.
"""

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Final, Literal

import cv2
import numpy as np

from facilitator.models import OCCLUDED, FrozenModel
from facilitator_bingo.perception import layout, occluders, scene
from facilitator_bingo.perception.markers import draw_markers, unit_to_image
from facilitator_bingo.perception.render import render_card
from facilitator_bingo.perception.scenarios import balanced_states, dress_cards
from facilitator_bingo.rules import SIZE, Card, card_state, session_cards

FRAME_SIZE: Final = (1280, 720)
#: Readable kinds whose card has a corner fiducial or two gone: cut off by the frame's edge
#: (one, two, or a near card turned so that its corners leave the frame), under a hand or an
#: object, or one of each.
CORNER_KINDS: Final = ("edge", "edge_two", "turned", "hand_corner", "object_corner", "hand_edge")
READABLE_KINDS: Final = (
    "plain", "perspective", "far", "near", "blur", "noise", "lighting", "jpeg", "hand_beside",
    "several", *CORNER_KINDS,
)  # fmt: skip
#: Unreadable kinds with corners gone too: cells cut off by the frame's edge though two
#: fiducials or more are in view, and a hand over a corner fiducial and a cell beside it.
CORNER_UNREADABLE_KINDS: Final = ("edge_cells", "corner_covered")
UNREADABLE_KINDS: Final = ("hand", "object", "out_of_view", "tiny", "blurred",
                           *CORNER_UNREADABLE_KINDS)  # fmt: skip
KINDS: Final = (*READABLE_KINDS, *UNREADABLE_KINDS, "several_covered")

Reason = Literal["readable", "covered", "out_of_view", "too_small", "too_blurred"]


class CardTruth(FrozenModel):
    """What is true about one card in a synthetic photo."""

    card_id: str
    slot: int
    marked: tuple[int, ...]
    state: str
    readable: bool
    reason: Reason
    cell_pixels: float
    #: How many of its fiducials are wholly in the frame and untouched by anything.
    fiducials: int = 4
    #: The cells (row, column, from 0) something covers or the frame's edge cuts, in part.
    hidden_cells: tuple[tuple[int, int], ...] = ()

    @property
    def expected(self) -> str:
        """The state a faultless reader reports: the card's state, or occluded if unreadable."""
        return self.state if self.readable else OCCLUDED


@dataclass(frozen=True)
class SyntheticPhoto:
    """A rendered camera frame (BGR uint8), the calls of its game and the truth per card."""

    image: np.ndarray
    called: tuple[int, ...]
    cards: tuple[CardTruth, ...]
    kind: str


@dataclass(frozen=True)
class _Placed:
    slot: int
    card: Card
    marked: tuple[int, ...]
    homography: np.ndarray  # card units → frame pixels
    cell_pixels: float


def _paper_quad(homography: np.ndarray) -> np.ndarray:
    lo, hi = layout.ORIGIN, layout.ORIGIN + layout.EXTENT
    return scene.project(homography, np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]]))


def _grid_cell_pixels(homography: np.ndarray) -> float:
    grid = scene.project(homography, np.array([[0, 0], [5, 0], [5, 5], [0, 5]]))
    return math.sqrt(cv2.contourArea(grid.astype(np.float32))) / SIZE


#: How far (in cells) the card's paper reaches past the frame's edge, by kind.
_PAST_EDGE: Final = {
    "edge": (0.5, 2.4), "edge_two": (0.7, 1.6), "turned": (0.3, 2.4), "hand_edge": (0.5, 2.4),
    "edge_cells": (2.0, 4.0),
}  # fmt: skip
#: How many fiducials the frame's edge cuts off, by kind (see :func:`_fits`).
_CUT: Final = {"edge": (1,), "edge_two": (2,), "turned": (1, 2), "hand_edge": (1,)}


def _pose(rng: np.random.Generator, kind: str, size: tuple[int, int], cell: float) -> np.ndarray:
    """A card pose for ``kind``; out-of-view poses put the card's centre near an edge."""
    width, height = size
    tilt = rng.uniform(25, 40) if kind == "perspective" else rng.uniform(0, 25)
    if kind in _PAST_EDGE:
        # Turned 25–65° off square, a near card's corners stick out past the frame's edges.
        turn = rng.uniform(25, 65) + 90 * int(rng.integers(4))
        rotation = turn if kind == "turned" else rng.uniform(0, 360)
        extent = (layout.ORIGIN, layout.ORIGIN + layout.EXTENT)
        return scene.at_edge(
            rng, size, cell, rotation, tilt, rng.uniform(0, 360), _PAST_EDGE[kind], extent
        )
    if kind == "out_of_view":
        edge = rng.integers(4)
        depth = rng.uniform(0.5, 2.5) * cell
        centre = [
            (rng.uniform(0, width), depth),
            (rng.uniform(0, width), height - depth),
            (depth, rng.uniform(0, height)),
            (width - depth, rng.uniform(0, height)),
        ][edge]
    else:
        centre = (rng.uniform(0, width), rng.uniform(0, height))
    return scene.pose_homography(size, centre, cell, rng.uniform(0, 360), tilt, rng.uniform(0, 360))


def _cell_size(rng: np.random.Generator, kind: str, count: int) -> float:
    if kind == "tiny":
        return rng.uniform(5, 9)
    if kind == "far":
        return rng.uniform(20, 24)
    if kind == "near":
        return rng.uniform(55, 75)
    if kind == "turned":
        return rng.uniform(45, 80)
    if count > 1:
        return rng.uniform(20, 34)
    return rng.uniform(22, 50)


def _place(
    rng: np.random.Generator, kind: str, cards: Sequence[tuple[int, Card, tuple[int, ...]]],
    size: tuple[int, int],
) -> list[_Placed]:  # fmt: skip
    """Poses for all cards: in view (but for an out-of-view first card) and not overlapping."""
    placed: list[_Placed] = []
    taken = np.zeros(size[::-1], np.uint8)
    for index, (slot, card, marked) in enumerate(cards):
        card_kind = kind if index == 0 else "plain"
        for _ in range(300):
            cell = _cell_size(rng, card_kind, len(cards))
            homography = _pose(rng, card_kind, size, cell)
            quad = _paper_quad(homography)
            if not _fits(card_kind, homography, size):
                continue
            mask = np.zeros_like(taken)
            cv2.fillConvexPoly(mask, quad.round().astype(np.int32), 255)
            if np.any(mask & taken):
                continue
            taken |= cv2.dilate(mask, np.ones((9, 9), np.uint8))
            placed.append(_Placed(slot, card, marked, homography, _grid_cell_pixels(homography)))
            break
        else:
            raise RuntimeError(f"could not place {len(cards)} cards for a {kind!r} photo")
    return placed


def _fiducials_in_view(homography: np.ndarray, size: tuple[int, int]) -> tuple[int, int]:
    """How many fiducials are wholly in the frame with their quiet zone, and how many are cut
    off (under 60 % in the frame)."""
    whole = cut = 0
    for corner in range(4):
        whole += occluders.fiducial_in_frame(homography, corner, size)
        cut += scene.in_frame(scene.project(homography, layout.marker_square(corner)), size) < 0.6
    return whole, cut


def _fits(kind: str, homography: np.ndarray, size: tuple[int, int]) -> bool:
    """Whether a pose suits ``kind``: wholly in view, or across the frame's edge as it says."""
    if kind == "out_of_view":
        return True
    if kind not in _PAST_EDGE:
        return scene.inside(_paper_quad(homography), size, 3)
    whole, cut = _fiducials_in_view(homography, size)
    if kind == "edge_cells":
        return whole >= 2 and _cells_in_frame(homography, size).min() < 0.75
    grid = scene.inside(scene.project(homography, occluders.GRID_ZONE), size, 3)
    return grid and cut in _CUT[kind] and whole == 4 - cut


def _cells_in_frame(homography: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """The share of each cell (row-major) that lies in the frame."""
    unit = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)
    return np.array(
        [
            scene.in_frame(scene.project(homography, unit + np.array([column, row])), size)
            for row in range(SIZE)
            for column in range(SIZE)
        ]
    )


def _composite(image: np.ndarray, colour: np.ndarray, alpha: np.ndarray) -> None:
    image *= 1 - alpha[:, :, None]
    image += colour * alpha[:, :, None]


def make_photo(
    rng: np.random.Generator,
    kind: str,
    cards: Sequence[tuple[int, Card]],
    states: Sequence[str],
    *,
    size: tuple[int, int] = FRAME_SIZE,
) -> SyntheticPhoto:
    """A photo of ``cards`` (slot, card) in ``states``; ``kind`` picks the distortion.

    The kind applies to the first card; others (``several``, ``several_covered``) are plain.
    Markers and calls are made up to give each card its state.
    """
    _check_kind(kind)
    while True:
        called, marks = dress_cards(rng, [card for _, card in cards], states)
        dressed = [(slot, card, m) for (slot, card), m in zip(cards, marks, strict=True)]
        photo = _render(rng, kind, dressed, called, size)
        if photo is not None:
            return photo


def photograph(
    rng: np.random.Generator,
    kind: str,
    cards: Sequence[tuple[int, Card, Collection[int]]],
    called: Sequence[int],
    *,
    size: tuple[int, int] = FRAME_SIZE,
) -> SyntheticPhoto:
    """A photo of ``cards`` (slot, card, the numbers carrying markers) after ``called``.

    As :func:`make_photo`, but the markers and calls are given, as a game has them.
    """
    _check_kind(kind)
    for _, card, numbers in cards:
        if stray := sorted(set(numbers) - card.numbers):
            raise ValueError(f"{card.card_id} has no {', '.join(map(str, stray))} to mark")
    marked = [(slot, card, tuple(sorted(numbers))) for slot, card, numbers in cards]
    while True:
        photo = _render(rng, kind, marked, tuple(called), size)
        if photo is not None:
            return photo


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise ValueError(f"unknown photo kind {kind!r}; expected one of {', '.join(KINDS)}")


def _render(
    rng: np.random.Generator,
    kind: str,
    cards: Sequence[tuple[int, Card, tuple[int, ...]]],
    called: tuple[int, ...],
    size: tuple[int, int],
) -> SyntheticPhoto | None:
    """The photo, or None when the first card came out other than its kind says, or in
    between readable and not (draw again)."""
    first_kind = "hand" if kind == "several_covered" else kind
    placement_kind = first_kind if first_kind == "out_of_view" else "plain"
    if first_kind in ("perspective", "far", "near", "tiny", *_PAST_EDGE):
        placement_kind = first_kind
    placed = _place(rng, placement_kind, cards, size)
    image = scene.table_top(rng, size)
    keep_out = np.zeros(size[::-1], np.uint8)
    for item in placed:
        cv2.fillConvexPoly(keep_out, _paper_quad(item.homography).round().astype(np.int32), 255)
    scene.clutter(
        rng, image, cv2.dilate(keep_out, np.ones((15, 15), np.uint8)), placed[0].cell_pixels
    )

    label_maps = []
    for item in placed:
        resolution = int(np.clip(round(2.5 * item.cell_pixels), 12, 180))
        drawn = render_card(item.card, slot=item.slot, seed=0, cell_pixels=resolution)
        paper = np.array([rng.uniform(225, 250), rng.uniform(235, 252), rng.uniform(240, 255)])
        drawn = (drawn.astype(np.float32) * paper / 255).astype(np.uint8)
        draw_markers(rng, drawn, item.card, item.marked, resolution)
        to_frame = item.homography @ np.linalg.inv(unit_to_image(resolution))
        warped = cv2.warpPerspective(drawn, to_frame, size, flags=cv2.INTER_LINEAR).astype(
            np.float32
        )
        coverage = cv2.warpPerspective(
            np.ones(drawn.shape[:2], np.float32), to_frame, size, flags=cv2.INTER_LINEAR
        )
        shadow = cv2.GaussianBlur(coverage, (0, 0), max(1.0, item.cell_pixels * 0.15))
        shadow = np.roll(shadow, (2, 3), axis=(0, 1))
        image *= (1 - 0.25 * shadow)[:, :, None]
        _composite(image, warped, coverage)
        label_maps.append(occluders.warp_labels(item.homography, size))

    if first_kind in ("hand", "object", "hand_beside", *occluders.OVER_CORNER):
        keep_off = np.zeros(size[::-1], bool)  # the other cards stay readable
        for item, labels in zip(placed[1:], label_maps[1:], strict=True):
            keep_off |= occluders.keep_clear(item.homography, labels, size)
        target = placed[0]
        colour, alpha = occluders.place(
            rng, first_kind, target.homography, target.cell_pixels, label_maps[0], keep_off, size
        )
        _composite(image, colour, alpha)
    else:
        alpha = np.zeros(size[::-1], np.float32)

    strength = 1.0 if kind == "lighting" else rng.uniform(0, 0.5)
    scene.lighting(rng, image, strength=strength, shadow=kind == "lighting" or rng.random() < 0.25,
                   cell=placed[0].cell_pixels)  # fmt: skip
    cell = placed[0].cell_pixels
    blur = rng.uniform(0.2, 0.9)
    motion = 0.0
    if kind == "blur":
        blur = max(blur, min(2.5, rng.uniform(0.03, 0.05) * cell))
        motion = min(4.0, rng.uniform(0, 0.08) * cell)
    elif kind == "blurred":
        blur = rng.uniform(0.34, 0.5) * cell
    noise = rng.uniform(1, 4)
    if kind == "noise":
        image *= rng.uniform(0.3, 0.5)
        noise = rng.uniform(5, 9)
    jpeg = int(rng.integers(25, 46)) if kind == "jpeg" else int(rng.integers(70, 96))
    frame = scene.lens_and_sensor(rng, image, blur=blur, motion=motion, noise=noise, jpeg=jpeg)

    judged = _judge(first_kind, placed[0].homography, label_maps[0], alpha, size)
    if judged is None or (judged[0] == "readable") != (first_kind in READABLE_KINDS):
        return None
    truths = []
    for index, item in enumerate(placed):
        reason, fiducials, hidden = judged if index == 0 else ("readable", 4, ())
        truths.append(
            CardTruth(
                card_id=item.card.card_id,
                slot=item.slot,
                marked=item.marked,
                state=card_state(item.card, item.marked, called),
                readable=reason == "readable",
                reason=reason,
                cell_pixels=round(item.cell_pixels, 2),
                fiducials=fiducials,
                hidden_cells=hidden,
            )
        )
    return SyntheticPhoto(image=frame, called=called, cards=tuple(truths), kind=kind)


def _judge(
    kind: str, homography: np.ndarray, labels: np.ndarray, alpha: np.ndarray, size: tuple[int, int]
) -> tuple[Reason, int, tuple[tuple[int, int], ...]] | None:
    """The truth about the first card: why it is (un)readable, how many fiducials are whole,
    and which cells are hidden in part; None when it lies in between readable and not."""
    seen = np.bincount(labels.ravel(), minlength=occluders.PAPER_LABEL + 1)
    seen = seen / np.maximum(occluders.part_areas(homography), 1)
    hidden = occluders.coverage(labels, alpha > 0.5)
    grown = cv2.dilate((alpha > 0.02).astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    touched = occluders.coverage(labels, grown)
    whole = sum(
        touched[occluders.FIDUCIAL_LABEL + corner] == 0
        and occluders.fiducial_in_frame(homography, corner, size)
        for corner in range(4)
    )
    # The label image is coarse, so what the frame's edge cuts is measured on the geometry.
    cut = _cells_in_frame(homography, size) < 0.999
    parts = tuple(
        divmod(cell, SIZE) for cell in range(SIZE * SIZE) if touched[1 + cell] > 0 or cut[cell]
    )
    if hidden[1 : occluders.FIDUCIAL_LABEL].max() >= 0.25:
        return "covered", whole, parts
    if seen[1 : occluders.FIDUCIAL_LABEL].min() < 0.75:
        return "out_of_view", whole, parts
    if kind == "tiny":
        return "too_small", whole, parts
    if kind == "blurred":
        return "too_blurred", whole, parts
    zone = scene.project(homography, occluders.GRID_ZONE)
    untouched = not np.any(occluders.grid_zone(homography, size)[grown])
    if scene.inside(zone, size, 3) and untouched and whole >= 2:
        return "readable", whole, ()
    return None


def random_photo(
    rng: np.random.Generator,
    kind: str,
    *,
    seed: int = 0,
    players: int = 8,
    states: Sequence[str] | None = None,
    size: tuple[int, int] = FRAME_SIZE,
) -> SyntheticPhoto:
    """A photo of cards dealt for session ``seed``: one card, or 2–4 for the ``several`` kinds."""
    count = int(rng.integers(2, 5)) if kind.startswith("several") else 1
    deck = session_cards(seed, players)
    slots = sorted(int(s) for s in rng.choice(len(deck), size=min(count, len(deck)), replace=False))
    chosen = [(slot, deck[slot]) for slot in slots]
    wanted = list(states) if states is not None else balanced_states(len(chosen), rng)
    return make_photo(rng, kind, chosen, wanted[: len(chosen)], size=size)
