"""Bingo's perception: printable cards, the card reader, help requests from IR frames.

:class:`BingoPerception` is what the Bingo activity's ``perception()`` returns. Importing this
package is cheap; OpenCV loads with the modules that use it.
"""

from facilitator_bingo.perception.hooks import BingoPerception, card_slot

__all__ = ["BingoPerception", "card_slot"]
