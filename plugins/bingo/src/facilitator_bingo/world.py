"""Bingo's world state and observation: the core models plus what a Bingo game adds."""

from typing import Annotated, Self

from pydantic import Field, model_validator

from facilitator.models import OCCLUDED, Observation, WorldState
from facilitator_bingo.rules import CARD_STATES, HIGHEST, Card

#: A number the robot can call.
Number = Annotated[int, Field(ge=1, le=HIGHEST)]
#: What the robot can observe of a card.
OBSERVED_STATES = (*CARD_STATES, OCCLUDED)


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

    ``winner`` is set once the robot has confirmed and celebrated a Bingo. An observation read
    from a file is checked against the game's rules: numbers called once each from 1 to 75,
    a card state Bingo knows for every player, a winner who is one of them.
    """

    called: tuple[Number, ...] = Field(default=(), max_length=HIGHEST)
    greeted: bool = False
    # At most every number is called since the last joke.
    calls_since_joke: int = Field(default=0, ge=0, le=HIGHEST)
    winner: str | None = None

    @model_validator(mode="after")
    def _a_possible_game(self) -> Self:
        if len(set(self.called)) != len(self.called):
            twice = next(n for n in self.called if self.called.count(n) > 1)
            raise ValueError(f"called: {twice} is called twice; each number is called once")
        for index, user in enumerate(self.users):
            if user.activity_state not in OBSERVED_STATES:
                raise ValueError(
                    f"users[{index}].activity_state: {user.activity_state!r} is not a Bingo "
                    f"card state ({', '.join(OBSERVED_STATES)})"
                )
        if self.winner is not None and self.winner not in self.user_ids:
            raise ValueError(f"winner: {self.winner!r} is not one of the players")
        return self
