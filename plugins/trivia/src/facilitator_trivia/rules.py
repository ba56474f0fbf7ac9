"""Pure Trivia rules: choosing a game's questions, judging answers and keeping the score.

Nothing here knows about the robot or randomness beyond a ``numpy`` generator passed in, so
the simulator and a robot running Trivia on its sensors judge and score alike.
"""

from collections.abc import Sequence
from typing import Final

import numpy as np

from facilitator_trivia.questions import LETTERS, Question

#: Questions in a game (fewer if the bank holds fewer).
ROUNDS: Final = 6
#: "More time" turns a team gets to answer before time is up.
ANSWER_TURNS: Final = 3

#: How a team's answer is judged after the reveal (the Table I column of the feedback rows).
RIGHT: Final = "right"
WRONG: Final = "wrong"


def choose_questions(
    rng: np.random.Generator, bank: Sequence[Question], rounds: int = ROUNDS
) -> tuple[Question, ...]:
    """``rounds`` different questions of ``bank`` in the order they are asked."""
    if not bank:
        raise ValueError("a game needs at least one question")
    picked = rng.choice(len(bank), size=min(rounds, len(bank)), replace=False)
    return tuple(bank[int(i)] for i in picked)


def judge(answer: str | None, correct: str) -> str:
    """RIGHT when ``answer`` is the ``correct`` letter; WRONG otherwise, no answer included."""
    return RIGHT if answer == correct else WRONG


def wrong_letter(correct: str, draw: float) -> str:
    """One of the three wrong letters, picked by a uniform ``draw`` in [0, 1)."""
    others = [letter for letter in LETTERS if letter != correct]
    return others[min(int(draw * len(others)), len(others) - 1)]


def award(scores: Sequence[int], answers: Sequence[str | None], correct: str) -> tuple[int, ...]:
    """The scores after a round: a point for each team whose answer is right."""
    return tuple(s + (judge(a, correct) == RIGHT) for s, a in zip(scores, answers, strict=True))


def leaders(names: Sequence[str], scores: Sequence[int]) -> tuple[str, ...]:
    """The names of the teams with the highest score, in seat order."""
    best = max(scores, default=0)
    return tuple(n for n, s in zip(names, scores, strict=True) if s == best)


def score_line(names: Sequence[str], scores: Sequence[int]) -> str:
    """The score as the robot says it: "Roses 2, Tulips 1 and Daisies 0"."""
    parts = [f"{n} {s}" for n, s in zip(names, scores, strict=True)]
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def leader_line(names: Sequence[str], scores: Sequence[int]) -> str:
    """Who leads, in words: "Roses lead" or "Roses and Tulips share the lead"."""
    top = leaders(names, scores)
    if len(top) == 1:
        return f"{top[0]} lead"
    return " and ".join((", ".join(top[:-1]), top[-1])) + " share the lead"
