"""Modal dialogs (a yes/no question) and the player a behavior most likely aims at."""

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.content import Content
from textual.screen import ModalScreen
from textual.widgets import Static

from facilitator.models import Observation, UserObservation


class ConfirmDialog(ModalScreen[bool | None]):
    """A question answered with y (yes) or n (no); Escape means no.

    With ``speak``, Space closes it with None: the answer is to be spoken instead.
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("y", "answer(True)", "Yes"),
        Binding("n", "answer(False)", "No"),
        Binding("escape", "answer(False)", "No", show=False),
        Binding("space", "speak", "Say yes or no", show=False),
    ]

    def __init__(
        self,
        title: str,
        question: str | Content,
        detail: str | Content = "",
        *,
        speak: bool = False,
    ) -> None:
        super().__init__(classes="dialog")
        self.title_text = title
        self.question = question
        self.detail = detail
        self.speak = speak

    def compose(self) -> ComposeResult:
        with Vertical(id="box") as box:
            box.border_title = self.title_text
            yield Static(self.question, id="question")
            if self.detail:
                yield Static(self.detail, id="detail")
            yield Static(
                Content.assemble(("y", "bold reverse"), " yes    ", ("n", "bold reverse"), " no"),
                id="keys",
            )

    def action_answer(self, answer: bool) -> None:
        """Close the dialog with ``answer``."""
        self.dismiss(answer)

    def action_speak(self) -> None:
        """Close the dialog to hear the answer spoken (when the question allows it)."""
        if self.speak:
            self.dismiss(None)


def suggested_target(observation: Observation) -> UserObservation:
    """The likeliest player for a behavior: the one beside the robot, else the longest waiting."""
    return observation.beside or (observation.requests or observation.users)[0]
