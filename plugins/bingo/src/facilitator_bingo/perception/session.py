"""The printed cards a reader knows: a folder of manifests, or the cards dealt from a seed.

Cards are looked up by session slot (the ids on their fiducials); each card's template, its
drawing at the straightened view's scale, is made once and kept.
"""

from pathlib import Path

import cv2
import numpy as np

from facilitator_bingo.perception import cells, layout
from facilitator_bingo.perception.manifest import CardManifest, load_manifests
from facilitator_bingo.perception.render import render_card
from facilitator_bingo.rules import Card, session_cards

_SUPERSAMPLE = 4


class CardSession:
    """The cards of one session, by slot."""

    def __init__(self, seed: int, manifests: tuple[CardManifest, ...] | None = None) -> None:
        """Cards from ``manifests`` when given (they name their seed), else dealt from ``seed``."""
        self.seed = manifests[0].seed if manifests else seed
        self._cards: dict[int, Card] = {m.slot: m.card for m in manifests or ()}
        self._fixed = manifests is not None
        self._templates: dict[int, cells.GridTemplate] = {}

    @classmethod
    def from_folder(cls, folder: Path) -> "CardSession":
        """The cards whose manifests ``facilitator materials`` wrote into ``folder``."""
        return cls(0, load_manifests(Path(folder)))

    @property
    def slots(self) -> set[int] | None:
        """The slots of a folder's cards, or None when any dealt slot is known."""
        return set(self._cards) if self._fixed else None

    def card(self, slot: int) -> Card | None:
        """The card in ``slot``, or None if this session has no such card."""
        if slot not in self._cards:
            if self._fixed or not 0 <= slot < layout.MAX_CARDS:
                return None
            # The first cards of a session do not depend on how many are dealt.
            self._cards[slot] = session_cards(self.seed, slot + 1)[slot]
        return self._cards[slot]

    def template(self, slot: int) -> cells.GridTemplate:
        """The grid of the card in ``slot`` as the straightened view should show it."""
        if slot not in self._templates:
            card = self.card(slot)
            if card is None:
                raise KeyError(f"no card in slot {slot}")
            self._templates[slot] = cells.GridTemplate(_grid_drawing(card, slot, self.seed))
        return self._templates[slot]


def _grid_drawing(card: Card, slot: int, seed: int) -> np.ndarray:
    """The card drawn finely, cut to the straightened view's extent and scaled down to it."""
    fine = cells.CELL * _SUPERSAMPLE
    drawn = render_card(card, slot=slot, seed=seed, cell_pixels=fine, text=False)
    start = round((-layout.ORIGIN - cells.MARGIN) * fine)
    side = cells.VIEW * _SUPERSAMPLE
    grey = cv2.cvtColor(drawn[start : start + side, start : start + side], cv2.COLOR_BGR2GRAY)
    small = cv2.resize(grey, (cells.VIEW, cells.VIEW), interpolation=cv2.INTER_AREA)
    return small.astype(np.float32) / 255
