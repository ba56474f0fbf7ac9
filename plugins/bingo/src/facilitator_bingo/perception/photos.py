"""Synthetic camera photos of Bingo cards on a table, with the truth about each card.

A printed card (the same drawing ``facilitator cards`` writes) gets markers placed by hand —
varied size, colour, opacity and position in the cell, never perfectly round — and is put in a
room scene: seen with perspective up to 40°, at any rotation and scale, under uneven tinted
light, through a blurring lens and a noisy sensor, saved as JPEG, perhaps with a hand or an
object over it or half out of the frame. Each photo comes with the truth: which numbers carry
markers, the card's user activity state, and whether the card can be read at all. The markers
are either made up to put a card in a chosen state (:func:`make_photo`) or those a game has put
on it (:func:`photograph`).

A photo is either clearly readable (every cell and fiducial in view, uncovered, large and sharp
enough) or clearly not (a cell a quarter covered, a fiducial cut, cells under 11 pixels, blur
over a third of a cell); placements in between are drawn again, so the truth is never a guess.
"""

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Final, Literal

import cv2
import numpy as np

from facilitator.models import OCCLUDED, FrozenModel
from facilitator_bingo.perception import layout, scene
from facilitator_bingo.perception.markers import draw_markers, unit_to_image
from facilitator_bingo.perception.occluders import hand, put_down
from facilitator_bingo.perception.render import card_size, render_card
from facilitator_bingo.perception.scenarios import balanced_states, dress_cards
from facilitator_bingo.rules import SIZE, Card, card_state, session_cards

FRAME_SIZE: Final = (1280, 720)
READABLE_KINDS: Final = (
    "plain", "perspective", "far", "near", "blur", "noise", "lighting", "jpeg", "hand_beside",
    "several",
)  # fmt: skip
UNREADABLE_KINDS: Final = ("hand", "object", "out_of_view", "tiny", "blurred")
KINDS: Final = (*READABLE_KINDS, *UNREADABLE_KINDS, "several_covered")

Reason = Literal["readable", "covered", "out_of_view", "too_small", "too_blurred"]

# Label image values: cells 1–25 in row-major order, fiducials 26–29, the rest of the paper 30.
_FIDUCIAL_LABEL: Final = SIZE * SIZE + 1
_PAPER_LABEL: Final = _FIDUCIAL_LABEL + 4


class CardTruth(FrozenModel):
    """What is true about one card in a synthetic photo."""

    card_id: str
    slot: int
    marked: tuple[int, ...]
    state: str
    readable: bool
    reason: Reason
    cell_pixels: float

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


def _label_image(resolution: int) -> np.ndarray:
    """The card drawn as labels: which cell, fiducial or paper each pixel belongs to."""
    side = card_size(resolution)
    labels = np.full((side, side), _PAPER_LABEL, np.uint8)
    transform = unit_to_image(resolution)
    for row in range(SIZE):
        for column in range(SIZE):
            x0, y0 = transform[:2, :2] @ [column, row] + transform[:2, 2]
            labels[round(y0) : round(y0 + resolution), round(x0) : round(x0 + resolution)] = (
                1 + row * SIZE + column
            )
    for corner in range(4):
        square = layout.marker_square(corner) @ transform[:2, :2].T + transform[:2, 2]
        (x0, y0), (x1, y1) = square[0].round().astype(int), square[2].round().astype(int)
        labels[y0:y1, x0:x1] = _FIDUCIAL_LABEL + corner
    return labels


def _paper_quad(homography: np.ndarray) -> np.ndarray:
    lo, hi = layout.ORIGIN, layout.ORIGIN + layout.EXTENT
    return scene.project(homography, np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]]))


def _part_areas(homography: np.ndarray) -> np.ndarray:
    """Area in frame pixels of each label's region, in or out of the frame."""
    areas = np.zeros(_PAPER_LABEL + 1)
    for row in range(SIZE):
        for column in range(SIZE):
            quad = np.array(
                [[column, row], [column + 1, row], [column + 1, row + 1], [column, row + 1]]
            )
            areas[1 + row * SIZE + column] = cv2.contourArea(
                scene.project(homography, quad).astype(np.float32)
            )
    for corner in range(4):
        square = scene.project(homography, layout.marker_square(corner))
        areas[_FIDUCIAL_LABEL + corner] = cv2.contourArea(square.astype(np.float32))
    return areas


def _grid_cell_pixels(homography: np.ndarray) -> float:
    grid = scene.project(homography, np.array([[0, 0], [5, 0], [5, 5], [0, 5]]))
    return math.sqrt(cv2.contourArea(grid.astype(np.float32))) / SIZE


def _warp_labels(homography: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    resolution = 8
    to_frame = homography @ np.linalg.inv(unit_to_image(resolution))
    return cv2.warpPerspective(_label_image(resolution), to_frame, size, flags=cv2.INTER_NEAREST)


def _inside(points: np.ndarray, size: tuple[int, int], margin: float) -> bool:
    width, height = size
    return bool(
        np.all(points[:, 0] >= margin)
        and np.all(points[:, 0] <= width - 1 - margin)
        and np.all(points[:, 1] >= margin)
        and np.all(points[:, 1] <= height - 1 - margin)
    )


def _pose(rng: np.random.Generator, kind: str, size: tuple[int, int], cell: float) -> np.ndarray:
    """A card pose for ``kind``; out-of-view poses put the card's centre near an edge."""
    width, height = size
    tilt = rng.uniform(25, 40) if kind == "perspective" else rng.uniform(0, 25)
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
            if card_kind != "out_of_view" and not _inside(quad, size, 3):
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


def _composite(image: np.ndarray, colour: np.ndarray, alpha: np.ndarray) -> None:
    image *= 1 - alpha[:, :, None]
    image += colour * alpha[:, :, None]


def _coverage(labels: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Fraction of each label's visible pixels under ``covered`` (a boolean mask)."""
    total = np.bincount(labels.ravel(), minlength=_PAPER_LABEL + 1).astype(np.float64)
    hidden = np.bincount(labels[covered].ravel(), minlength=_PAPER_LABEL + 1)
    return hidden / np.maximum(total, 1)


def _occluder(
    rng: np.random.Generator,
    kind: str,
    placed: Sequence[_Placed],
    label_maps: Sequence[np.ndarray],
    size: tuple[int, int],
):
    """An occluder for ``kind`` over (or, for hand_beside, only near) the first card.

    It never touches the grid or fiducials of the other cards, which stay readable.
    """
    target, labels = placed[0], label_maps[0]
    cell = target.cell_pixels
    for _ in range(200):
        if kind == "hand_beside":
            u = rng.choice([rng.uniform(-3.5, -1.45), rng.uniform(6.45, 8.5)])
            point = np.array([u, rng.uniform(-1.5, 6.5)])
            if rng.random() < 0.5:
                point = point[::-1]
        else:
            point = rng.uniform(0.3, 4.7, size=2)
        at = scene.project(target.homography, point[None, :])[0]
        colour, alpha = (hand if kind in ("hand", "hand_beside") else put_down)(rng, size, at, cell)
        grown = cv2.dilate((alpha > 0.02).astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        share = _coverage(labels, alpha > 0.5)
        touched = _coverage(labels, grown)
        if any(_coverage(other, grown)[1:_PAPER_LABEL].max() > 0 for other in label_maps[1:]):
            continue
        if kind == "hand_beside":
            if touched[1:_PAPER_LABEL].max() == 0:
                return colour, alpha
        elif (
            share[1:_FIDUCIAL_LABEL].max() >= 0.25
            or share[_FIDUCIAL_LABEL:_PAPER_LABEL].max() >= 0.4
        ):
            return colour, alpha
    raise RuntimeError(f"could not place a {kind!r} occluder")  # pragma: no cover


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
    """The photo, or None when an out-of-view card came out readable after all (draw again)."""
    first_kind = "hand" if kind == "several_covered" else kind
    placement_kind = first_kind if first_kind == "out_of_view" else "plain"
    if first_kind in ("perspective", "far", "near", "tiny"):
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
        label_maps.append(_warp_labels(item.homography, size))

    if first_kind in ("hand", "object", "hand_beside"):
        colour, alpha = _occluder(rng, first_kind, placed, label_maps, size)
        _composite(image, colour, alpha)
        occluded = alpha > 0.5
    else:
        occluded = np.zeros(size[::-1], bool)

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

    truths = []
    for index, item in enumerate(placed):
        reason: Reason = "readable"
        if index == 0:
            visible = np.bincount(label_maps[0].ravel(), minlength=_PAPER_LABEL + 1)
            seen = visible / np.maximum(_part_areas(item.homography), 1)
            hidden = _coverage(label_maps[0], occluded)
            if first_kind == "out_of_view":
                reason = "out_of_view"
                if (
                    seen[1:_FIDUCIAL_LABEL].min() > 0.75
                    and seen[_FIDUCIAL_LABEL:_PAPER_LABEL].min() > 0.6
                ):
                    return None
            elif hidden[1:_PAPER_LABEL].max() > 0:
                reason = "covered"
            elif first_kind == "tiny":
                reason = "too_small"
            elif first_kind == "blurred":
                reason = "too_blurred"
        truths.append(
            CardTruth(
                card_id=item.card.card_id,
                slot=item.slot,
                marked=item.marked,
                state=card_state(item.card, item.marked, called),
                readable=reason == "readable",
                reason=reason,
                cell_pixels=round(item.cell_pixels, 2),
            )
        )
    return SyntheticPhoto(image=frame, called=called, cards=tuple(truths), kind=kind)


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
