"""The Bingo activity: the repertoire, simulator, extractor, Table I and robot memory."""

from typing import TYPE_CHECKING, ClassVar

from facilitator.activity import Activity, StateLabel, TableRow
from facilitator.models import Command, Repertoire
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

    def instructed(self, observation: BingoObservation) -> Command:
        """Table I's expected behavior for ``observation``."""
        return instructed.instructed(observation)

    def label(self, observation: BingoObservation) -> StateLabel:
        """Table I's situation for ``observation``."""
        return instructed.label(observation)

    def table_rows(self) -> tuple[TableRow, ...]:
        """Table I's eleven rows."""
        return instructed.TABLE_ROWS

    def perception(self) -> "BingoPerception":
        """Printable cards, the card reader and the IR help-request detector."""
        from facilitator_bingo.perception import BingoPerception

        return BingoPerception()

    def robot_memory(self) -> BingoMemory:
        """The robot's own calls, greeting, jokes, winner and position on real sensors."""
        return BingoMemory()
