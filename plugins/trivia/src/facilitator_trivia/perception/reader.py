"""The answer-card reader: which team holds up which letter, from a camera frame.

A card's identity is in its four ArUco fiducials (see :mod:`.layout`), so reading a card is
finding its fiducials and making sure of them. A card is **read** — reported with its team,
its letter and the state ``answered`` — only when all of this holds:

- at least two of its fiducials are found (a lone marker is ignored, as by Bingo's reader: a
  stray pattern now and then decodes as a marker, and one ghost must not conjure up a card);
- no fiducial id of the card is seen twice, unless exactly one choice of them forms a card;
- one homography from the card's layout fits every corner of the markers found to within
  :data:`MAX_MISFIT` of a marker's side, keeps the card's handedness, and sees the card's paper
  as a convex quadrilateral: the markers sit where one flat card's would;
- its markers are at least :data:`MIN_MARKER_PIXELS` across, where bits decode reliably;
- no fiducial of another card of the same team is seen in the frame (even a lone one): a team
  showing two letters has not answered with one of them.

A card whose markers are found but that fails a check is reported ``occluded`` with the reason
and no letter. The reader never guesses: a letter is reported only from the fiducials that name
it, and a card it is not sure of is unreadable, never another letter.
"""

import functools
import itertools
import math
from dataclasses import dataclass
from typing import Final

import cv2
import numpy as np

from facilitator.models import OCCLUDED, Observation
from facilitator.perception import MaterialReading, StateReading, check_frame
from facilitator_bingo.perception.fiducials import make_detector
from facilitator_trivia.perception import layout
from facilitator_trivia.perception.manifest import CardsManifest

#: The user activity state of a team whose card was read.
ANSWERED: Final = "answered"
#: Largest corner misfit of the markers' homography, as a share of a marker's side.
MAX_MISFIT: Final = 0.25
#: Cards whose markers are smaller than this many pixels are looked at again, enlarged.
_CLOSER_BELOW: Final = 24.0
#: A frame whose brightest pixels (99th percentile) are darker than this is brightened first.
DIM: Final = 150
#: Markers smaller than this many pixels across (mean side) are too small to trust.
MIN_MARKER_PIXELS: Final = 9.0


class AnswerReading(MaterialReading):
    """One answer card as read: its id (``material_id``, ``tN-X``), its team and, when read,
    its letter.

    ``team`` (1-based) is known from the card's fiducials even when the card is unreadable;
    ``letter`` is None then, and nothing is claimed about the team's answer.
    """

    team: int
    letter: str | None = None


@dataclass(frozen=True)
class _Found:
    slot: int
    corners: dict[int, np.ndarray]
    problem: str | None


def _side(points: np.ndarray) -> float:
    """Mean side length of a marker's quadrilateral."""
    return float(np.mean(np.linalg.norm(points - np.roll(points, 1, axis=0), axis=1)))


def _fit(corners: dict[int, np.ndarray]) -> tuple[float, str | None]:
    """The misfit of one flat card through ``corners`` and, if they are not one, why not."""
    squares = layout.all_marker_squares()
    source = np.concatenate([squares[c] for c in sorted(corners)])
    target = np.concatenate([corners[c] for c in sorted(corners)]).astype(np.float64)
    homography, _ = cv2.findHomography(source, target, 0)
    if homography is None:
        return math.inf, "its fiducials do not form a card"
    fitted = cv2.perspectiveTransform(source.reshape(-1, 1, 2), homography).reshape(-1, 2)
    side = float(np.mean([_side(q) for q in corners.values()]))
    misfit = float(np.abs(fitted - target).max()) / max(side, 1e-9)
    if misfit > MAX_MISFIT:
        return misfit, "its fiducials do not sit as one flat card's"
    paper = cv2.perspectiveTransform(layout.paper().reshape(-1, 1, 2), homography).reshape(-1, 2)
    if not np.all(np.isfinite(paper)):
        return misfit, "its fiducials do not form a card"
    # Image and card axes both point right and down: a card seen from its front keeps its
    # corners' winding (a positive signed area) and is convex; a reflection or a fold is not.
    edges = np.roll(paper, -1, axis=0) - paper
    following = np.roll(edges, -1, axis=0)
    turns = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]
    if min(turns) <= 0:
        return misfit, "its fiducials do not form a card seen from the front"
    return misfit, None


def _choose(slot: int, found: dict[int, list[np.ndarray]]) -> _Found:
    """The one card through ``found`` (a list of quads per corner), or why there is none."""
    if all(len(quads) == 1 for quads in found.values()):
        single = {c: quads[0] for c, quads in found.items()}
        return _Found(slot, single, _fit(single)[1])
    fits = []
    for combination in itertools.product(*(found[c] for c in sorted(found))):
        chosen = dict(zip(sorted(found), combination, strict=True))
        misfit, problem = _fit(chosen)
        if problem is None:
            fits.append((misfit, chosen))
    if len(fits) != 1:
        # None fits, or several do (the card's ids shown twice, as by a reflection or a copy):
        # which one the team holds up would be a guess.
        return _Found(slot, {c: q[0] for c, q in found.items()}, "its fiducials appear twice")
    return _Found(slot, fits[0][1], None)


def _evened(grey: np.ndarray) -> np.ndarray:
    """``grey``, brightened and smoothed a little if the room is dim.

    The detector's threshold offset is in grey levels, so a dim frame's white paper and black
    bits can lie closer than it; stretching brings them apart, and a light blur keeps the
    stretched sensor noise from breaking the bits.
    """
    bright = float(np.percentile(grey[::8, ::8], 99))
    if bright >= DIM:
        return grey
    gain = 220 / max(bright, 20.0)
    stretched = cv2.convertScaleAbs(grey, alpha=gain)
    return cv2.GaussianBlur(stretched, (0, 0), 0.8)


@functools.cache
def _board(card_slot: int) -> cv2.aruco.Board:
    """The four fiducials of the card in ``card_slot`` as an ArUco board, in inches."""
    points = [
        np.column_stack([layout.marker_square(c), np.zeros(4)]).astype(np.float32) for c in range(4)
    ]
    ids = np.array([layout.marker_id(card_slot, c) for c in range(4)], np.int32)
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, layout.ARUCO_DICTIONARY))
    return cv2.aruco.Board(points, dictionary, ids)


class AnswerCardReader:
    """Reads the raised answer cards of one session's teams from camera frames.

    ``teams`` limits the cards looked for to those of teams 1 to ``teams``; a card of a team
    the session does not have is ignored, as is anything else in the frame.
    """

    def __init__(self, teams: int = layout.MAX_TEAMS) -> None:
        """A reader for the cards of ``teams`` teams."""
        if not 1 <= teams <= layout.MAX_TEAMS:
            raise ValueError(f"a reader takes 1 to {layout.MAX_TEAMS} teams, got {teams}")
        self.teams = teams
        self._detector = make_detector()

    @classmethod
    def from_manifest(cls, manifest: CardsManifest) -> "AnswerCardReader":
        """A reader for the cards a manifest lists."""
        return cls(manifest.teams)

    def read(self, frame: np.ndarray, observation: Observation | None = None) -> StateReading:
        """Every answer card found in ``frame`` (BGR uint8), by team and card id.

        ``observation`` is part of the core's reader protocol and plays no part here: a card's
        letter does not depend on the state of the game.
        """
        check_frame(frame)
        grey = _evened(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY))
        found, seen = self._find(grey)
        readings = [self._reading(card) for card in found]
        # A team showing two cards has not answered with either, even if only one is read. Any
        # fiducial of another of the team's cards counts here, a lone one too: it can only
        # withhold a letter, never give one.
        by_team: dict[int, set[str]] = {}
        for card_slot in seen:
            team, letter = layout.team_and_letter(card_slot)
            by_team.setdefault(team, set()).add(letter)
        out: list[AnswerReading] = []
        for reading in readings:
            shown = by_team.get(reading.team, set())
            if reading.readable and len(shown) > 1:
                letters = ", ".join(sorted(shown))
                reading = reading.model_copy(
                    update={
                        "user_activity_state": OCCLUDED,
                        "letter": None,
                        "reason": f"team {reading.team} shows several cards ({letters})",
                    }
                )
            out.append(reading)
        ordered = sorted(out, key=lambda r: (r.team, r.material_id))
        return StateReading(materials=tuple(ordered))

    def _find(self, grey: np.ndarray) -> tuple[list[_Found], set[int]]:
        """The cards found (two fiducials or more), and every slot any fiducial was seen of."""
        corners, ids, rejected = self._detector.detectMarkers(grey)
        if ids is None:
            return [], set()
        corners, ids = self._recover(grey, corners, ids, rejected)
        by_slot = self._group(corners, ids)
        for card_slot, found in list(by_slot.items()):
            if len(found) < 4:
                closer = self._look_closer(grey, card_slot, found)
                if len(closer) > len(found):
                    by_slot[card_slot] = closer
        cards = [
            _choose(card_slot, found)
            for card_slot, found in sorted(by_slot.items())
            if len(found) >= 2
        ]
        return cards, set(by_slot)

    def _group(self, corners, ids) -> dict[int, dict[int, list[np.ndarray]]]:
        """The markers found, by the session's card slot and corner."""
        by_slot: dict[int, dict[int, list[np.ndarray]]] = {}
        for quad, marker in zip(corners, ids.ravel(), strict=True):
            where = layout.slot_and_corner(int(marker))
            if where is None or where[0] >= 4 * self.teams:
                continue
            by_slot.setdefault(where[0], {}).setdefault(where[1], []).append(quad.reshape(4, 2))
        return by_slot

    def _look_closer(
        self, grey: np.ndarray, card_slot: int, found: dict[int, list[np.ndarray]]
    ) -> dict[int, list[np.ndarray]]:
        """The card's markers found again in an enlarged crop around where the card must be.

        Small markers (a card across the room) lose bits to noise and blur that twice as many
        pixels keep; enlarging only the card's neighbourhood costs little. Where the card lies
        comes from a marker already found.
        """
        quads = next(iter(found.values()))
        if _side(quads[0]) >= _CLOSER_BELOW:
            return found
        # The card lies within its diagonal of any of its markers, whatever the marker's corner
        # and the card's turn; a single marker's own pose is too rough to say more.
        reach = math.hypot(layout.WIDTH, layout.HEIGHT) / layout.MARKER * _side(quads[0])
        centre = quads[0].mean(axis=0)
        paper = np.array([centre - reach, centre + reach])
        height, width = grey.shape
        x0, y0 = np.clip(np.floor(paper.min(axis=0)), 0, [width, height]).astype(int)
        x1, y1 = np.clip(np.ceil(paper.max(axis=0)), 0, [width, height]).astype(int)
        if x1 - x0 < 8 or y1 - y0 < 8 or (x1 - x0) * (y1 - y0) > 0.3 * width * height:
            return found
        crop = cv2.resize(grey[y0:y1, x0:x1], None, fx=2, fy=2, interpolation=cv2.INTER_CUBIC)
        corners, ids, _ = self._detector.detectMarkers(crop)
        if ids is None:
            return found
        shifted = [q.reshape(4, 2) / 2 + [x0, y0] for q in corners]
        again = self._group(shifted, ids).get(card_slot, {})
        return again if len(again) > len(found) else found

    def _recover(self, grey, corners, ids, rejected):
        """Look again for the missing fiducials of cards seen in part.

        Where two or three of a card's markers were found, the card's layout says where the
        others must be; a candidate the first pass rejected (a noisy or blurred bit) is taken
        if it sits there and decodes with the card's id.
        """
        slots = [layout.slot_and_corner(int(i)) for i in ids.ravel()]
        counts: dict[int, int] = {}
        for where in slots:
            if where is not None and where[0] < 4 * self.teams:
                counts[where[0]] = counts.get(where[0], 0) + 1
        for card_slot, count in sorted(counts.items()):
            if 2 <= count < 4 and len(rejected):
                corners, ids, rejected, _ = self._detector.refineDetectedMarkers(
                    grey, _board(card_slot), corners, ids, rejected
                )
        return corners, ids

    def _reading(self, found: _Found) -> AnswerReading:
        team, letter = layout.team_and_letter(found.slot)
        name = layout.card_id(team, letter)
        problem = found.problem
        if problem is None:
            size = min(_side(q) for q in found.corners.values())
            if size < MIN_MARKER_PIXELS:
                problem = (
                    f"it is too small ({size:.0f} pixels a fiducial, "
                    f"{MIN_MARKER_PIXELS:.0f} needed)"
                )
        if problem is not None:
            return AnswerReading(
                material_id=name, user_activity_state=OCCLUDED, reason=problem, team=team
            )
        return AnswerReading(
            material_id=name, user_activity_state=ANSWERED, team=team, letter=letter
        )
