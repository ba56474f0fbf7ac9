"""The Trivia activity: the repertoire, simulator, extractor, question bank and Table I."""

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, ClassVar

from facilitator.activity import Activity
from facilitator.errors import FacilitatorError
from facilitator.models import Repertoire
from facilitator.options import ActivityOption
from facilitator.situations import SituationTable
from facilitator_trivia import __version__, instructed
from facilitator_trivia.behaviors import REPERTOIRE
from facilitator_trivia.extractor import TriviaExtractor
from facilitator_trivia.questions import Question, load_bank
from facilitator_trivia.simulator import TriviaSimulator
from facilitator_trivia.world import TriviaObservation

if TYPE_CHECKING:
    from facilitator_trivia.perception import TriviaPerception

#: Staff's own questions, instead of the environment's bank or the shipped one.
QUESTIONS = ActivityOption(
    name="questions",
    metavar="FILE",
    help="ask staff's own questions, from a CSV or JSON file (check one with 'facilitator "
    "trivia-questions FILE'; default: the file FACILITATOR_TRIVIA_QUESTIONS names, else the "
    "questions shipped with Trivia)",
)


class TriviaActivity(Activity[TriviaObservation]):
    """Team trivia as Tangy hosts it: questions A–D, hints on request, score and fun facts.

    ``bank`` fixes the questions; by default each simulator reads the bank the environment
    names (``FACILITATOR_TRIVIA_QUESTIONS``) or the shipped one, when its game starts.
    """

    name: ClassVar[str] = "trivia"
    title: ClassVar[str] = "Trivia"
    summary: ClassVar[str] = (
        "The robot hosts a team quiz: it asks multiple-choice questions, gives hints to teams "
        "that press their button, reveals the answers, keeps the score and tells fun facts."
    )
    observation_type: ClassVar[type[TriviaObservation]] = TriviaObservation
    default_players: ClassVar[int] = 4
    #: As many teams as there are printed card sets (and speakable team names).
    max_players: ClassVar[int] = 6
    #: Table I, from which the instructed rules, situation labels and rows follow.
    situations: ClassVar[SituationTable[TriviaObservation]] = instructed.TABLE

    def options(self) -> tuple[ActivityOption, ...]:
        """``--questions FILE``: staff's own question bank for the games a command sets up."""
        return (QUESTIONS,)

    def with_options(self, values: Mapping[str, str]) -> "TriviaActivity":
        """Trivia asking from the bank ``--questions`` names, checked now, row by row."""
        unknown = sorted(set(values) - {QUESTIONS.name})
        if unknown:
            raise FacilitatorError(f"Trivia takes no option {unknown[0]!r}")
        if QUESTIONS.name not in values:
            return self
        return TriviaActivity(load_bank(values[QUESTIONS.name]))

    def __init__(self, bank: Sequence[Question] | None = None) -> None:
        """Trivia asking from ``bank``, or from the environment's bank when None."""
        self._bank = tuple(bank) if bank is not None else None

    @property
    def version(self) -> str:
        """The facilitator-trivia distribution version."""
        return __version__

    def repertoire(self) -> Repertoire:
        """Trivia's fifteen behaviors."""
        return REPERTOIRE

    def simulator(self) -> TriviaSimulator:
        """A fresh Trivia simulator."""
        return TriviaSimulator(self._bank)

    def extractor(self) -> TriviaExtractor:
        """Trivia's state extractor."""
        return TriviaExtractor()

    def perception(self) -> "TriviaPerception":
        """Printable answer cards, the answer-card reader and the IR help-request detector."""
        from facilitator_trivia.perception import TriviaPerception

        return TriviaPerception()
