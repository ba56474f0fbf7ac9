"""A session's printable answer cards: a PNG per card, the JSON manifest, one PDF of them all.

Each team gets four cards, A to D, each a full US Letter page at 300 dpi; ``cards.pdf`` holds
them all, one a page at true size, to print at 100 %. The fiducials depend only on team and
letter, so the cards of one session serve any other with as many teams or fewer; the seed is
printed in each card's footer and recorded in the manifest, and the same seed and teams give
byte-identical files.
"""

from pathlib import Path
from typing import Final

import numpy as np

from facilitator.errors import FacilitatorError
from facilitator_bingo.perception.files import make_folder, write_bytes_atomic, write_png
from facilitator_bingo.perception.pdf import pages_pdf
from facilitator_trivia.perception import layout
from facilitator_trivia.perception.manifest import (
    MANIFEST_NAME,
    AnswerCard,
    CardsManifest,
    Fiducial,
    save_manifest,
)
from facilitator_trivia.perception.render import DPI, card_pixels, render_card

#: The PDF of a session's cards, beside the PNGs and the manifest.
PDF_NAME: Final = "cards.pdf"


def check_teams(teams: int) -> None:
    """One clear error unless ``teams`` is a team count Trivia's cards can number."""
    if not layout.MIN_TEAMS <= teams <= layout.MAX_TEAMS:
        raise FacilitatorError(
            f"Trivia is played by {layout.MIN_TEAMS} to {layout.MAX_TEAMS} teams, got {teams}"
        )


def cards_manifest(*, seed: int, teams: int, dpi: int = DPI) -> CardsManifest:
    """The manifest of the cards :func:`render_materials` writes for ``seed`` and ``teams``."""
    check_teams(teams)
    cards = []
    for team in range(1, teams + 1):
        for letter in layout.LETTERS:
            card_slot = layout.slot(team, letter)
            fiducials = [
                Fiducial.model_validate(
                    {
                        "corner": name,
                        "id": layout.marker_id(card_slot, corner),
                        "points": [
                            (round(float(x) * dpi, 2), round(float(y) * dpi, 2))
                            for x, y in layout.marker_square(corner)
                        ],
                    }
                )
                for corner, name in enumerate(layout.CORNERS)
            ]
            name = layout.card_id(team, letter)
            cards.append(
                AnswerCard.model_validate(
                    {
                        "card_id": name,
                        "team": team,
                        "letter": letter,
                        "image": f"{name}.png",
                        "fiducials": fiducials,
                    }
                )
            )
    width, height = card_pixels(dpi)
    return CardsManifest(
        seed=seed, teams=teams, dpi=dpi, width=width, height=height, cards=tuple(cards)
    )


def render_materials(folder: Path, *, seed: int, players: int, dpi: int = DPI) -> tuple[Path, ...]:
    """Write the answer cards of ``players`` teams into ``folder``; returns the files written.

    ``t1-A.png`` … ``tN-D.png``, then ``cards.json`` (the manifest) and ``cards.pdf``. The PDF
    prints the cards at true size whatever ``dpi``; fewer dots make quicker, coarser files.
    """
    if seed < 0:
        raise FacilitatorError(f"--seed must be 0 or more, got {seed}")
    if not 50 <= dpi <= 600:
        raise FacilitatorError(f"dpi must be between 50 and 600, got {dpi}")
    manifest = cards_manifest(seed=seed, teams=players, dpi=dpi)
    folder = make_folder(folder)
    written: list[Path] = []
    images: list[np.ndarray] = []
    for card in manifest.cards:
        image = render_card(card.team, card.letter, seed=seed, ppi=dpi)
        path = folder / card.image
        write_png(path, image, dpi)
        written.append(path)
        images.append(image)
    save_manifest(manifest, folder / MANIFEST_NAME)
    pdf = folder / PDF_NAME
    write_bytes_atomic(pdf, pages_pdf(images, dpi, f"Trivia answer cards, session {seed}"))
    return (*written, folder / MANIFEST_NAME, pdf)
