"""Bingo's world state and observation: the core models plus what a Bingo game adds."""

from facilitator.models import Observation, WorldState
from facilitator_bingo.rules import Card


class BingoWorld(WorldState):
    """Ground truth of a Bingo game.

    ``cards[i]`` and ``marked[i]`` belong to ``users[i]``; ``marked`` lists the numbers that
    carry a marker, sorted.
    """

    cards: tuple[Card, ...]
    marked: tuple[tuple[int, ...], ...]
    called: tuple[int, ...] = ()
    greeted: bool = False
    calls_since_joke: int = 0
    jokes_told: int = 0
    winner: str | None = None
    farewell: bool = False


class BingoObservation(Observation):
    """What the robot knows of a Bingo game: its own calls and what its sensors show.

    ``winner`` is set once the robot has confirmed and celebrated a Bingo.
    """

    called: tuple[int, ...] = ()
    greeted: bool = False
    calls_since_joke: int = 0
    winner: str | None = None
