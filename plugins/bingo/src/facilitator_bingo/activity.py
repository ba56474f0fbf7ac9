"""The Bingo activity: the repertoire, simulator, extractor, Table I and robot memory."""

from typing import TYPE_CHECKING, ClassVar

from facilitator.activity import Activity
from facilitator.models import Repertoire
from facilitator.situations import SituationTable
from facilitator_bingo import __version__, instructed
from facilitator_bingo.behaviors import REPERTOIRE
from facilitator_bingo.extractor import BingoExtractor
from facilitator_bingo.memory import BingoMemory
from facilitator_bingo.simulator import BingoSimulator
from facilitator_bingo.world import BingoObservation

if TYPE_CHECKING:
    from facilitator_bingo.perception import BingoPerception


class BingoActivity(Activity[BingoObservation]):
    """Bingo as in the paper: the robot calls numbers, helps players, jokes and celebrates."""

    name: ClassVar[str] = "bingo"
    title: ClassVar[str] = "Bingo"
    summary: ClassVar[str] = (
        "The robot calls numbers, helps players who press their button, tells jokes and "
        "celebrates the winner."
    )
    observation_type: ClassVar[type[BingoObservation]] = BingoObservation
    default_players: ClassVar[int] = 4
    #: Table I, from which the instructed rules, situation labels and rows follow.
    situations: ClassVar[SituationTable[BingoObservation]] = instructed.TABLE

    @property
    def version(self) -> str:
        """The facilitator-bingo distribution version."""
        return __version__

    def repertoire(self) -> Repertoire:
        """The eleven behaviors of Table I."""
        return REPERTOIRE

    def simulator(self) -> BingoSimulator:
        """A fresh Bingo simulator."""
        return BingoSimulator()

    def extractor(self) -> BingoExtractor:
        """Bingo's state extractor."""
        return BingoExtractor()

    def perception(self) -> "BingoPerception":
        """Printable cards, the card reader and the IR help-request detector."""
        from facilitator_bingo.perception import BingoPerception

        return BingoPerception()

    def robot_memory(self) -> BingoMemory:
        """The robot's own calls, greeting, jokes, winner and position on real sensors."""
        return BingoMemory()
