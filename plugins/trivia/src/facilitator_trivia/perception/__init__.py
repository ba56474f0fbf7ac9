"""Trivia's perception: printable answer cards, the answer-card reader, the simulated room.

:class:`TriviaPerception` is what the Trivia activity's ``perception()`` returns. Importing
this package is cheap; OpenCV loads with the modules that use it. The fiducial detector, the
photo maker's lens, light and hands, the PDF and file helpers and the IR request detector are
Bingo's (``facilitator_bingo.perception``), so this package needs ``facilitator-bingo``.
"""

from facilitator_trivia.perception.hooks import TriviaPerception, team_user_id

__all__ = ["TriviaPerception", "team_user_id"]
