"""Modal dialogs: a yes/no question, the message history, and the player a behavior most likely
aims at."""

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.content import Content
from textual.screen import ModalScreen
from textual.widgets import Input, Static

from facilitator.models import Observation, UserObservation
from facilitator.tui.session import Message, MessageLog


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


def _line(message: Message) -> Content:
    style = "bold $text-error" if message.kind == "error" else ""
    at = Content.styled(f"{message.at:%H:%M:%S}  ", "$foreground-muted")
    return Content.assemble(at, (message.text, style))


class MessagesScreen(ModalScreen[None]):
    """The message history (ctrl+l): every message shown, newest last; typing filters it."""

    AUTO_FOCUS = "#filter"

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape,ctrl+l", "close", "Close")]

    def __init__(self, log: MessageLog) -> None:
        super().__init__(classes="dialog")
        self.log_of_messages = log

    def compose(self) -> ComposeResult:
        with Vertical(id="box") as box:
            box.border_title = "Messages · newest last · type to filter · Esc closes"
            yield Input(placeholder="filter: words the message holds", id="filter")
            with VerticalScroll(id="messages-scroll"):
                yield Static(id="messages")

    def on_mount(self) -> None:
        self._show("")

    def on_input_changed(self, event: Input.Changed) -> None:
        self._show(event.value)

    def _show(self, words: str) -> None:
        found = self.log_of_messages.matching(words)
        if found:
            text = Content("\n").join(_line(m) for m in found)
        elif self.log_of_messages.messages:
            text = Content.styled(f"No message holds {words.strip()!r}", "$foreground-muted")
        else:
            text = Content.styled("No message yet", "$foreground-muted")
        self.query_one("#messages", Static).update(text)
        self.query_one("#messages-scroll").scroll_end(animate=False)

    def action_close(self) -> None:
        """Close the history."""
        self.dismiss(None)


def suggested_target(observation: Observation) -> UserObservation:
    """The likeliest player for a behavior: the one beside the robot, else the longest waiting."""
    return observation.beside or (observation.requests or observation.users)[0]
