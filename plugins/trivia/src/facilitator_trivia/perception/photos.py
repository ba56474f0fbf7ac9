"""Synthetic camera frames of teams holding up answer cards, with the truth about each card.

The robot stands at the front of the room; its camera (1280×720, about 60° across) sees the
teams seated across the room, each team in its seat order from left to right, and the answer
card each team holds up: 1.2 to 14 m away, turned up to 20° in its plane and tilted up to 55°,
under uneven tinted or dim light, through a blurring lens and a noisy sensor, saved as JPEG,
perhaps with a hand over a corner, at or past the edge of the frame, in front of people,
posters, windows and blocky patterns. Each frame comes with the truth: which card each team
shows and whether it can be read.

Truth is decided per fiducial and never a guess. A fiducial is **clear** when it and its quiet
zone are wholly in the frame, nothing lies over them, it is at least :data:`CLEAR_PIXELS`
across and the blur is under a third of one of its bits; it is **hidden** when under 60 % of it
is in the frame, a hand or an object covers 30 % of it, it is under :data:`HIDDEN_PIXELS`
across or the blur reaches four fifths of a bit. A card with two clear fiducials is readable;
one with at most one clear fiducial and the rest hidden is not. Placements in between are drawn
again. A team holding up two cards at once (kind ``two_cards``), or one of whose other cards
shows a fiducial (a spare card face up, kind ``clutter``), has given no answer: its cards are
unreadable.
"""

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final, Literal

import cv2
import numpy as np

from facilitator.models import OCCLUDED, FrozenModel
from facilitator_bingo.perception import scene
from facilitator_bingo.perception.occluders import hand, put_down
from facilitator_trivia.perception import layout
from facilitator_trivia.perception.reader import ANSWERED
from facilitator_trivia.perception.render import render_card

FRAME_SIZE: Final = (1280, 720)
#: Focal length in pixels of the robot's simulated camera (Bingo's: about 60° across).
FOCAL: Final = scene.FOCAL
INCH: Final = 0.0254
#: A fiducial this many pixels across (square root of its area) or more can be clear.
CLEAR_PIXELS: Final = 13.0
#: A fiducial under this many pixels across is hidden: too small to decode.
HIDDEN_PIXELS: Final = 7.0

#: Kinds whose first card is readable by design (its truth is still checked per fiducial).
READABLE_KINDS: Final = (
    "plain", "perspective", "far", "near", "blur", "dim", "lighting", "jpeg", "hand_corner",
    "edge", "clutter",
)  # fmt: skip
#: Kinds whose first card is mostly unreadable by design.
UNREADABLE_KINDS: Final = ("covered", "out_of_frame", "tiny", "blurred", "two_cards")
KINDS: Final = (*READABLE_KINDS, *UNREADABLE_KINDS)

Reason = Literal[
    "readable", "covered", "out_of_frame", "too_small", "too_blurred", "two_cards", "hidden"
]


class AnswerTruth(FrozenModel):
    """What is true about one card in a synthetic frame."""

    card_id: str
    team: int
    letter: str
    readable: bool
    reason: Reason
    clear: int
    marker_pixels: float

    @property
    def expected(self) -> str:
        """The state a faultless reader reports: ``answered``, or occluded if unreadable."""
        return ANSWERED if self.readable else OCCLUDED


@dataclass(frozen=True)
class SyntheticFrame:
    """A rendered camera frame (BGR uint8), its kind and the truth per card in it."""

    image: np.ndarray
    cards: tuple[AnswerTruth, ...]
    kind: str

    def truth(self, card_id: str) -> AnswerTruth | None:
        """The truth of ``card_id``, or None if it is not in the frame."""
        return next((c for c in self.cards if c.card_id == card_id), None)


@dataclass(frozen=True)
class Shown:
    """One team's card in front of the camera: team (1-based), letter, and where it is."""

    team: int
    letter: str
    homography: np.ndarray  # inches on the card → frame pixels


def card_homography(
    size: tuple[int, int],
    centre: tuple[float, float],
    distance: float,
    roll: float,
    tilt: float,
    tilt_direction: float,
) -> np.ndarray:
    """Homography from card inches to frame pixels of a card held ``distance`` m away.

    The card's centre is seen at ``centre``; it is turned ``roll`` degrees in its plane and
    tilted ``tilt`` degrees away from facing the camera about an axis at ``tilt_direction``.
    """
    width, height = size
    psi, theta, phi = (math.radians(a) for a in (roll, tilt, tilt_direction))
    spin = np.array(
        [[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]]
    )
    axis = np.array([math.cos(phi), math.sin(phi), 0.0])
    tilt_matrix, _ = cv2.Rodrigues(axis * theta)
    rotation = tilt_matrix @ spin
    principal = np.array([width / 2, height / 2])
    offset = (np.asarray(centre) - principal) * distance / FOCAL
    translation = np.array([offset[0], offset[1], distance])
    paper = layout.paper()
    middle = paper.mean(axis=0)
    plane = np.column_stack([(paper - middle) * INCH, np.zeros(4)])
    points = plane @ rotation.T + translation
    pixels = FOCAL * points[:, :2] / points[:, 2:3] + principal
    return cv2.getPerspectiveTransform(paper.astype(np.float32), pixels.astype(np.float32))


@functools.lru_cache(maxsize=256)
def _drawing(team: int, letter: str, ppi: int) -> np.ndarray:
    image = render_card(team, letter, seed=0, ppi=ppi, text=ppi >= 30)
    image.setflags(write=False)
    return image


def _smooth(rng: np.random.Generator, size: tuple[int, int], scale: int) -> np.ndarray:
    width, height = size
    coarse = rng.standard_normal((max(2, height // scale + 2), max(2, width // scale + 2)))
    field = cv2.resize(coarse.astype(np.float32), (width, height), interpolation=cv2.INTER_CUBIC)
    return np.clip(field / 2.5, -1, 1)


def room_background(
    rng: np.random.Generator, size: tuple[int, int], people: Sequence[tuple[float, float, float]]
) -> np.ndarray:
    """The room as float BGR 0–255: wall, floor, windows, posters, blocky prints, people.

    ``people`` are (x, y, scale) of the players behind the cards: a torso and a head each,
    ``scale`` pixels per inch.
    """
    width, height = size
    wall = rng.uniform(120, 235, size=3)
    image = np.empty((height, width, 3), np.float32)
    image[:] = wall
    image *= (1 + 0.05 * _smooth(rng, size, 80))[:, :, None]
    floor_top = int(height * rng.uniform(0.6, 0.85))
    image[floor_top:] = rng.uniform(40, 140, size=3)
    for _ in range(int(rng.integers(0, 3))):  # windows: bright, with a dark frame
        x, y = int(rng.uniform(0, width)), int(rng.uniform(0, height * 0.4))
        w, h = int(rng.uniform(80, 260)), int(rng.uniform(80, 200))
        cv2.rectangle(image, (x, y), (x + w, y + h), (70, 70, 70), -1)
        cv2.rectangle(image, (x + 6, y + 6), (x + w - 6, y + h - 6), (250, 250, 252), -1)
    for _ in range(int(rng.integers(0, 5))):  # posters with print, or blocky patterns
        x, y = int(rng.uniform(0, width)), int(rng.uniform(0, height * 0.7))
        w, h = int(rng.uniform(40, 160)), int(rng.uniform(50, 200))
        cv2.rectangle(image, (x, y), (x + w, y + h), (float(rng.uniform(210, 250)),) * 3, -1)
        if rng.random() < 0.5:
            for row in range(int(rng.integers(3, 9))):
                yy = y + (row + 1) * h // 10
                cv2.line(image, (x + 5, yy), (x + w - 8, yy), (40, 40, 40), 2)
        else:  # a checkerboard, a QR code, a crossword: black and white squares
            step = int(rng.integers(4, 12))
            for yy in range(y + step, y + h - step, step):
                for xx in range(x + step, x + w - step, step):
                    if rng.random() < 0.5:
                        cv2.rectangle(
                            image, (xx, yy), (xx + step - 1, yy + step - 1), (20,) * 3, -1
                        )
    for px, py, ppi in people:  # a player behind each raised card
        shirt = rng.uniform(20, 230, size=3).tolist()
        skin = [rng.uniform(40, 180), rng.uniform(65, 200), rng.uniform(105, 235)]
        torso = (round(px), round(py + 12 * ppi))
        cv2.ellipse(image, torso, (round(9 * ppi), round(14 * ppi)), 0, 0, 360, shirt, -1)
        head = (round(px + rng.uniform(-3, 3) * ppi), round(py - rng.uniform(2, 8) * ppi))
        cv2.ellipse(image, head, (round(3.2 * ppi), round(4.2 * ppi)), 0, 0, 360, skin, -1)
    return image


def _marker_quads(homography: np.ndarray, quiet: float = 0.0) -> list[np.ndarray]:
    out = []
    for corner in range(4):
        square = layout.marker_square(corner)
        centre = square.mean(axis=0)
        grown = centre + (square - centre) * (1 + 2 * quiet / layout.MARKER)
        out.append(scene.project(homography, grown))
    return out


def _mask(quad: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    mask = np.zeros(size[::-1], np.uint8)
    cv2.fillConvexPoly(mask, np.round(quad * 16).astype(np.int32), 1, cv2.LINE_8, 4)
    return mask.astype(bool)


def _fiducial_states(
    shown: Shown, size: tuple[int, int], cover: np.ndarray, blur: float
) -> tuple[list[str], float]:
    """Each fiducial of ``shown`` as clear, hidden or between; and its mean size in pixels."""
    width, height = size
    states, sides = [], []
    for quad, outer in zip(
        _marker_quads(shown.homography), _marker_quads(shown.homography, 0.3), strict=True
    ):
        area = float(cv2.contourArea(quad.astype(np.float32)))
        side = math.sqrt(max(area, 0.0))
        edges = np.linalg.norm(quad - np.roll(quad, 1, axis=0), axis=1)
        sides.append(side)
        inside = _mask(quad, size)
        in_frame = inside.sum() / max(area, 1.0)
        covered = (inside & (cover > 0.5)).sum() / max(inside.sum(), 1)
        bit = float(edges.min()) / 6
        whole = bool(
            np.all(outer[:, 0] >= 2) and np.all(outer[:, 0] <= width - 3)
            and np.all(outer[:, 1] >= 2) and np.all(outer[:, 1] <= height - 3)
        )  # fmt: skip
        touched = whole and bool(np.any(_mask(outer, size) & (cover > 0.01)))
        if whole and not touched and side >= CLEAR_PIXELS and blur <= bit / 3:
            states.append("clear")
        elif in_frame < 0.6 or covered >= 0.3 or side < HIDDEN_PIXELS or blur >= 0.8 * bit:
            states.append("hidden")
        else:
            states.append("between")
    return states, float(np.mean(sides))


def _pose(
    rng: np.random.Generator, kind: str, size: tuple[int, int], x: float
) -> tuple[tuple[float, float], float, float, float, float]:
    """(centre, distance, roll, tilt, tilt direction) of a card of ``kind`` near column x."""
    width, height = size
    distance = {
        "far": rng.uniform(4.0, 4.7),
        "near": rng.uniform(1.2, 1.8),
        "tiny": rng.uniform(9.0, 14.0),
    }.get(kind, rng.uniform(1.8, 3.8))
    tilt = rng.uniform(35, 55) if kind == "perspective" else rng.uniform(0, 30)
    centre = (x, rng.uniform(0.25, 0.65) * height)
    if kind in ("edge", "out_of_frame"):
        # Half a card (edge) or most of one (out of frame) past a side of the frame.
        reach = FOCAL * layout.WIDTH * INCH / distance
        depth = reach * (rng.uniform(-0.1, 0.35) if kind == "edge" else rng.uniform(-0.6, -0.25))
        side = int(rng.integers(4))
        centre = [
            (depth, centre[1]),
            (width - depth, centre[1]),
            (x, depth * 1.3),
            (x, height - depth * 1.3),
        ][side]
    return centre, distance, rng.uniform(-20, 20), tilt, rng.uniform(0, 360)


def _place(
    rng: np.random.Generator, kind: str, teams: int, raised: Sequence[tuple[int, str]],
    size: tuple[int, int],
) -> list[Shown]:  # fmt: skip
    """Poses for the raised cards, each near its team's column, not overlapping."""
    width, height = size
    taken = np.zeros((height, width), np.uint8)
    shown: list[Shown] = []
    for index, (team, letter) in enumerate(raised):
        card_kind = kind if index == 0 else "plain"
        if kind in ("far", "blur", "dim", "jpeg") and index > 0:
            card_kind = "far" if kind == "far" else "plain"
        for _ in range(200):
            column = (team - 0.5 + rng.uniform(-0.25, 0.25)) / teams * width
            if kind == "two_cards" and index == 1:
                column = (team - 0.5 + rng.choice([-0.4, 0.4])) / teams * width
            homography = card_homography(size, *_pose(rng, card_kind, size, column))
            quad = scene.project(homography, layout.paper())
            if card_kind not in ("edge", "out_of_frame") and not (
                np.all(quad >= 3)
                and np.all(quad[:, 0] < width - 3)
                and np.all(quad[:, 1] < height - 3)
            ):
                continue
            mask = np.zeros_like(taken)
            cv2.fillConvexPoly(mask, np.round(quad).astype(np.int32), 255)
            if np.any(mask & taken):
                continue
            taken = np.maximum(taken, cv2.dilate(mask, np.ones((15, 15), np.uint8)))
            shown.append(Shown(team, letter, homography))
            break
    return shown


def _composite(image: np.ndarray, colour: np.ndarray, alpha: np.ndarray) -> None:
    image *= 1 - alpha[:, :, None]
    image += colour * alpha[:, :, None]


def _pixels_per_inch(item: Shown) -> float:
    """How many frame pixels an inch of the card covers, on average."""
    quad = scene.project(item.homography, layout.paper()).astype(np.float32)
    return math.sqrt(abs(cv2.contourArea(quad)) / (layout.WIDTH * layout.HEIGHT))


def _stray_markers(
    rng: np.random.Generator, image: np.ndarray, shown: Sequence[Shown], size: tuple[int, int]
) -> set[int]:
    """Fiducials that are no raised card: Bingo's and other ids, and lone Trivia ones.

    A lone fiducial of a Trivia card (a spare card lying face up, say) is not a card held up;
    nor is a marker of another game. None of them may be reported as a card. Returns the slots
    of the lone Trivia fiducials drawn: a team one of whose spare cards shows has, by the
    reader's rule, shown two cards.
    """
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, layout.ARUCO_DICTIONARY))
    keep = np.zeros(size[::-1], np.uint8)
    for item in shown:
        quad = scene.project(item.homography, layout.paper())
        cv2.fillConvexPoly(keep, np.round(quad).astype(np.int32), 255)
    keep = cv2.dilate(keep, np.ones((25, 25), np.uint8))
    raised = {layout.slot(item.team, item.letter) for item in shown}
    strays: set[int] = set()
    for _ in range(int(rng.integers(2, 7))):
        side = int(rng.uniform(16, 40))
        x, y = int(rng.uniform(0, size[0] - side - 8)), int(rng.uniform(0, size[1] - side - 8))
        if np.any(keep[y - 6 : y + side + 6, x - 6 : x + side + 6]):
            continue
        if rng.random() < 0.5:
            marker = int(rng.integers(0, layout.ID_OFFSET))
        else:
            card_slot = int(rng.integers(layout.MAX_CARDS))
            if card_slot in raised:
                continue
            marker = layout.marker_id(card_slot, int(rng.integers(4)))
            strays.add(card_slot)
        drawn = cv2.aruco.generateImageMarker(dictionary, marker, side).astype(np.float32)
        x0, y0 = max(0, x - 5), max(0, y - 5)
        image[y0 : y + side + 5, x0 : x + side + 5] = rng.uniform(200, 245)
        image[y : y + side, x : x + side] = drawn[:, :, None] * 0.9
        keep[y0 : y + side + 5, x0 : x + side + 5] = 255
    return strays


def draw_cards(
    rng: np.random.Generator, image: np.ndarray, shown: Sequence[Shown], size: tuple[int, int]
) -> None:
    """Put each card in ``shown`` into ``image`` (float BGR), tinted paper with a soft shadow."""
    for item in shown:
        px_per_inch = _pixels_per_inch(item)
        ppi = int(np.clip(round(2.5 * px_per_inch), 8, 120))
        drawn = _drawing(item.team, item.letter, ppi)
        paper = np.array([rng.uniform(215, 250), rng.uniform(225, 252), rng.uniform(230, 255)])
        drawn = drawn.astype(np.float32) * (paper / 255)
        to_frame = item.homography @ np.diag([1 / ppi, 1 / ppi, 1.0])
        warped = cv2.warpPerspective(drawn, to_frame, size, flags=cv2.INTER_AREA)
        cover = cv2.warpPerspective(
            np.ones(drawn.shape[:2], np.float32), to_frame, size, flags=cv2.INTER_LINEAR
        )
        shadow = np.roll(cv2.GaussianBlur(cover, (0, 0), max(1.0, px_per_inch)), (4, 5), (0, 1))
        image *= (1 - 0.3 * shadow)[:, :, None]
        _composite(image, warped, cover)


def _occluder(
    rng: np.random.Generator, kind: str, target: Shown, others: Sequence[Shown],
    size: tuple[int, int], marker_px: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """A hand over one corner fiducial (hand_corner) or an object over the card (covered)."""
    cell = marker_px * 0.55
    keep = np.zeros(size[::-1], bool)
    for other in others:
        keep |= _mask(scene.project(other.homography, layout.paper()), size)
    for _ in range(100):
        if kind == "hand_corner":
            square = layout.marker_square(int(rng.integers(4)))
            point = square.mean(axis=0) + rng.uniform(-0.5, 0.5, size=2)
            colour, alpha = hand(rng, size, scene.project(target.homography, point[None])[0], cell)
        else:
            point = np.array([rng.uniform(2, 6.5), rng.uniform(3, 8)])
            at = scene.project(target.homography, point[None])[0]
            maker = hand if rng.random() < 0.5 else put_down
            colour, alpha = maker(rng, size, at, marker_px * rng.uniform(1.2, 2.2))
            # Over the card means over its fiducials: at most one left in clear view.
            states, _ = _fiducial_states(target, size, alpha, 0.0)
            if states.count("clear") > 1 or "between" in states:
                continue
        if not np.any(keep & (alpha > 0.01)):
            return colour, alpha
    return np.zeros((*size[::-1], 3), np.float32), np.zeros(size[::-1], np.float32)


def make_frame(
    rng: np.random.Generator,
    kind: str,
    *,
    teams: int,
    answers: Sequence[str | None] | None = None,
    size: tuple[int, int] = FRAME_SIZE,
) -> SyntheticFrame:
    """A frame of ``teams`` teams; ``answers[t - 1]`` is the letter team t holds up, or None.

    Without ``answers`` each team holds up a random letter (at least one team does). ``kind``
    (one of :data:`KINDS`) applies to the first raised card; the others are drawn plainly.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown frame kind {kind!r}; expected one of {', '.join(KINDS)}")
    if not layout.MIN_TEAMS <= teams <= layout.MAX_TEAMS:
        raise ValueError(f"teams must be {layout.MIN_TEAMS} to {layout.MAX_TEAMS}, got {teams}")
    for _ in range(200):
        letters = list(answers) if answers is not None else _random_answers(rng, teams)
        if len(letters) != teams:
            raise ValueError(f"answers must give one letter (or None) per team, got {letters}")
        frame = _render(rng, kind, teams, letters, size)
        if frame is not None:
            return frame
    raise RuntimeError(f"could not draw a {kind!r} frame whose truth is clear")  # pragma: no cover


def _random_answers(rng: np.random.Generator, teams: int) -> list[str | None]:
    letters: list[str | None] = [
        layout.LETTERS[int(rng.integers(4))] if rng.random() < 0.8 else None for _ in range(teams)
    ]
    if all(letter is None for letter in letters):
        letters[int(rng.integers(teams))] = layout.LETTERS[int(rng.integers(4))]
    return letters


def _render(
    rng: np.random.Generator, kind: str, teams: int, letters: Sequence[str | None],
    size: tuple[int, int],
) -> SyntheticFrame | None:  # fmt: skip
    """The frame, or None when its truth would be unclear (draw again)."""
    raised = [(t + 1, letter) for t, letter in enumerate(letters) if letter is not None]
    if not raised:
        image = room_background(rng, size, [])
        frame = scene.lens_and_sensor(rng, image, blur=0.5, motion=0, noise=2, jpeg=90)
        return SyntheticFrame(image=frame, cards=(), kind=kind)
    first = int(rng.integers(len(raised)))
    raised = [raised[first], *raised[:first], *raised[first + 1 :]]
    if kind in ("tiny", "blurred", "covered", "out_of_frame"):
        raised = raised[:1]  # the others' truth would hang on the same blur or size
    if kind == "two_cards":
        team, letter = raised[0]
        other = layout.LETTERS[(layout.LETTERS.index(letter) + 1 + int(rng.integers(3))) % 4]
        raised = [raised[0], (team, other), *raised[1:]]
    shown = _place(rng, kind, teams, raised, size)
    if len(shown) < (2 if kind == "two_cards" else 1) or shown[0].team != raised[0][0]:
        return None
    if kind == "two_cards" and shown[1].team != shown[0].team:
        return None

    people = []
    for item in shown:
        top = scene.project(item.homography, np.array([[layout.WIDTH / 2, 0.0]]))[0]
        people.append((float(top[0]), float(top[1]), _pixels_per_inch(item)))
    image = room_background(rng, size, people)
    strays = _stray_markers(rng, image, shown, size) if kind == "clutter" else set()
    spare_teams = {layout.team_and_letter(s)[0] for s in strays}
    draw_cards(rng, image, shown, size)

    marker_px = float(np.mean([_side(q) for q in _marker_quads(shown[0].homography)]))
    cover = np.zeros(size[::-1], np.float32)
    if kind in ("hand_corner", "covered"):
        colour, cover = _occluder(rng, kind, shown[0], shown[1:], size, marker_px)
        _composite(image, colour, cover)
    elif rng.random() < 0.3:  # a hand holding the card by its side, clear of its fiducials
        colour, alpha = hand(rng, size, scene.project(shown[0].homography,
                             np.array([[rng.choice([0.0, layout.WIDTH]), 5.5]]))[0],
                             marker_px * 0.5)  # fmt: skip
        cover = alpha
        _composite(image, colour, alpha)

    dim = kind == "dim"
    strength = 1.0 if kind == "lighting" else rng.uniform(0, 0.5)
    scene.lighting(rng, image, strength=strength, shadow=kind == "lighting" or rng.random() < 0.2,
                   cell=marker_px)  # fmt: skip
    blur = rng.uniform(0.2, 0.8)
    motion = 0.0
    bit = marker_px / 6
    if kind == "blur":
        blur = max(blur, rng.uniform(0.15, 0.3) * bit)
        motion = min(4.0, rng.uniform(0, 0.3) * bit)
    elif kind == "blurred":
        blur = rng.uniform(0.9, 1.5) * bit
    noise = rng.uniform(1, 4)
    if dim:
        image *= rng.uniform(0.25, 0.45)
        noise = rng.uniform(4, 8)
    jpeg = int(rng.integers(25, 46)) if kind == "jpeg" else int(rng.integers(70, 96))
    frame = scene.lens_and_sensor(rng, image, blur=blur, motion=motion, noise=noise, jpeg=jpeg)

    effective_blur = math.hypot(blur, motion / 2)
    truths = []
    for index, item in enumerate(shown):
        states, side = _fiducial_states(item, size, cover, effective_blur)
        clear = states.count("clear")
        if clear < 2 and clear + states.count("between") >= 2:
            return None
        readable = clear >= 2
        reason: Reason = "readable"
        if kind == "two_cards" and index < 2:
            if not readable or not _fiducial_ok(shown[1 - index], size, cover, effective_blur):
                return None  # both of the team's cards in clear view: no answer, by rule
            readable, reason = False, "two_cards"
        elif readable and item.team in spare_teams:
            readable, reason = False, "two_cards"  # a fiducial of another of its cards shows
        elif not readable:
            reason = _why(kind)
        truths.append(
            AnswerTruth(
                card_id=layout.card_id(item.team, item.letter),
                team=item.team,
                letter=item.letter,
                readable=readable,
                reason=reason,
                clear=clear,
                marker_pixels=round(side, 2),
            )
        )
    return SyntheticFrame(image=frame, cards=tuple(truths), kind=kind)


def _fiducial_ok(item: Shown, size: tuple[int, int], cover: np.ndarray, blur: float) -> bool:
    states, _ = _fiducial_states(item, size, cover, blur)
    return states.count("clear") >= 2


def _why(kind: str) -> Reason:
    return {
        "covered": "covered",
        "hand_corner": "covered",
        "out_of_frame": "out_of_frame",
        "edge": "out_of_frame",
        "tiny": "too_small",
        "blurred": "too_blurred",
    }.get(kind, "hidden")  # type: ignore[return-value]


def _side(points: np.ndarray) -> float:
    return float(np.mean(np.linalg.norm(points - np.roll(points, 1, axis=0), axis=1)))


def random_frame(
    rng: np.random.Generator,
    kind: str,
    *,
    teams: int | None = None,
    size: tuple[int, int] = FRAME_SIZE,
) -> SyntheticFrame:
    """A frame of ``kind`` for 2–6 teams (or ``teams``), each holding up a random letter."""
    count = int(rng.integers(layout.MIN_TEAMS, layout.MAX_TEAMS + 1)) if teams is None else teams
    return make_frame(rng, kind, teams=count, size=size)
