"""Where everything sits on a printed Trivia answer card, and which fiducials it carries.

An answer card is a US Letter page held up in portrait: a big letter (A, B, C or D) in the
middle, the team's name and colour above it, and four ArUco fiducials in the corners. The unit
is the inch; the origin is the paper's top-left corner, x to the right and y down. Pure
geometry: no OpenCV, so manifests and tests can use it cheaply.

Card identity lives in the fiducials alone: the card of team ``t`` (1-based) and letter ``l``
has slot ``4 (t - 1) + l`` and carries ArUco ids ``ID_OFFSET + 4 slot + corner``. The printed
letter is for the players; the reader never needs to recognise it.
"""

import re
from typing import Final

import numpy as np

#: The answer letters, in slot order within a team.
LETTERS: Final = ("A", "B", "C", "D")
#: Teams a session may have.
MIN_TEAMS: Final = 2
MAX_TEAMS: Final = 6

#: The paper: US Letter, portrait.
WIDTH: Final = 8.5
HEIGHT: Final = 11.0
#: Side of a fiducial and the white paper between it and the paper's edge (its quiet zone
#: toward the letter is wider still).
MARKER: Final = 2.2
MARGIN: Final = 0.35

#: Fiducial corners in the order ArUco reports a marker's own corners.
CORNERS: Final = ("top_left", "top_right", "bottom_right", "bottom_left")
# The same dictionary and detector tuning as Bingo's cards. Trivia's ids start at 152, the top
# of the dictionary (24 cards × 4 = 96 ids, 152–247): Bingo numbers its cards from id 0, so the
# cards of the two games cannot be taken for each other unless a Bingo session has more than 37
# players.
ARUCO_DICTIONARY: Final = "DICT_4X4_250"
ID_OFFSET: Final = 152
MAX_CARDS: Final = MAX_TEAMS * len(LETTERS)

_CARD_ID = re.compile(r"^t([1-9][0-9]*)-([ABCD])$")


def card_id(team: int, letter: str) -> str:
    """The identifier of team ``team``'s (1-based) card ``letter``: ``t2-C``."""
    return f"t{team}-{letter}"


def parse_card_id(text: str) -> tuple[int, str] | None:
    """(team, letter) of a card id such as ``t2-C``; None for anything else."""
    match = _CARD_ID.match(text)
    if match is None or not 1 <= int(match.group(1)) <= MAX_TEAMS:
        return None
    return int(match.group(1)), match.group(2)


def slot(team: int, letter: str) -> int:
    """The card's slot, 0 to :data:`MAX_CARDS` − 1: four a team, in letter order."""
    if not 1 <= team <= MAX_TEAMS:
        raise ValueError(f"teams are numbered 1 to {MAX_TEAMS}, got {team}")
    if letter not in LETTERS:
        raise ValueError(f"answer letters are {', '.join(LETTERS)}, got {letter!r}")
    return 4 * (team - 1) + LETTERS.index(letter)


def team_and_letter(card_slot: int) -> tuple[int, str]:
    """Inverse of :func:`slot`."""
    if not 0 <= card_slot < MAX_CARDS:
        raise ValueError(f"card slots run from 0 to {MAX_CARDS - 1}, got {card_slot}")
    return card_slot // 4 + 1, LETTERS[card_slot % 4]


def marker_id(card_slot: int, corner: int) -> int:
    """The ArUco id printed at ``corner`` (index into :data:`CORNERS`) of the card in a slot."""
    return ID_OFFSET + 4 * card_slot + corner


def slot_and_corner(aruco_id: int) -> tuple[int, int] | None:
    """Inverse of :func:`marker_id`; None for an id no Trivia card carries."""
    index = aruco_id - ID_OFFSET
    if not 0 <= index < 4 * MAX_CARDS:
        return None
    return index // 4, index % 4


def marker_square(corner: int) -> np.ndarray:
    """The four corners (TL, TR, BR, BL) of the fiducial at ``corner``, in inches, (4, 2)."""
    name = CORNERS[corner]
    x0 = MARGIN if name in ("top_left", "bottom_left") else WIDTH - MARGIN - MARKER
    y0 = MARGIN if name in ("top_left", "top_right") else HEIGHT - MARGIN - MARKER
    return np.array(
        [[x0, y0], [x0 + MARKER, y0], [x0 + MARKER, y0 + MARKER], [x0, y0 + MARKER]],
        dtype=np.float64,
    )


def all_marker_squares() -> np.ndarray:
    """Corners of the four fiducials in :data:`CORNERS` order, shape (4, 4, 2)."""
    return np.stack([marker_square(c) for c in range(len(CORNERS))])


def paper() -> np.ndarray:
    """The paper's corners (TL, TR, BR, BL) in inches, shape (4, 2)."""
    return np.array([[0, 0], [WIDTH, 0], [WIDTH, HEIGHT], [0, HEIGHT]], dtype=np.float64)
