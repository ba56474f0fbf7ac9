"""The Demonstrate screen's status line: what Enter does now, key first, then the latest message.

What the keys do comes first and is never cut, so a proposal stays in view whatever message
follows it; a message too long for the line is cut with an ellipsis and a pointer to the
message history (ctrl+l), which keeps it whole.
"""

from textual.content import Content
from textual.widget import Widget

#: How a key is drawn: reversed, like the keys on the set-up screen and in the dialogs.
KEY = "bold reverse"
#: Where a cut message can be read whole.
HISTORY_HINT = " ctrl+l"


def key(name: str) -> tuple[str, str]:
    """A key as the status line draws it."""
    return (f" {name} ", KEY)


class StatusLine(Widget):
    """One line: the mode's keys, then the latest message (an error in the error colour)."""

    DEFAULT_CSS = """
    StatusLine { height: 1; width: 1fr; }
    """

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.keys = Content("")
        self.message: tuple[str, bool] | None = None

    def _show(self, keys: Content, message: tuple[str, bool] | None) -> None:
        if (keys, message) != (self.keys, self.message):
            self.keys, self.message = keys, message
            self.refresh()

    def proposing(
        self, said: str, why: str, unsure: bool, message: tuple[str, bool] | None
    ) -> None:
        """Enter gives the proposed command ``said``; ``why`` says where it comes from."""
        style = "bold $text-warning" if unsure else "bold $text-success"
        note = "$text-warning" if unsure else "$foreground-muted"
        keys = Content.assemble(
            key("Enter"), " ", (said, style), (f" · {why}" if why else "", note)
        )
        self._show(keys, message)

    def asking(
        self, label: str, players: int, suggested: str, message: tuple[str, bool] | None
    ) -> None:
        """A behavior waits for its player: their number, Enter for ``suggested``, Esc.

        With a message (a number out of range), the question keeps only the numbers, so the
        message has the room to say what was wrong.
        """
        question = Content.assemble(
            (f"{label}: which player? ", "bold $text-primary"), key(f"1–{players}")
        )
        if message is None:
            question = Content.assemble(
                question, " ", key("Enter"), f" {suggested} ", key("Esc"), " cancel"
            )
        self._show(question, message)

    def ended(self, message: tuple[str, bool] | None) -> None:
        """The game is over and not saved yet."""
        keys = Content.assemble(
            ("Game over: ", "bold"), key("ctrl+s"), " save it ", key("Backspace"), " undo"
        )
        self._show(keys, message)

    def saved(self, message: tuple[str, bool] | None) -> None:
        """The game is saved."""
        keys = Content.assemble(
            ("Saved: ", "bold $text-success"), key("F3"), " teach the robot ", key("ctrl+n"),
            " new game",
        )  # fmt: skip
        self._show(keys, message)

    def idle(self, guided: bool, message: tuple[str, bool] | None) -> None:
        """Nothing proposed: the command is given by its key."""
        hint = "Nothing proposed yet: press" if guided else "Press"
        keys = Content.assemble(
            (f"{hint} a behavior's key, or ", "$foreground-muted"),
            key("/"),
            (" to type · ", "$foreground-muted"),
            key("F1"),
            " every key",
        )
        # With nothing proposed there is nothing to keep in view: a message takes the line.
        self._show(Content("") if message else keys, message)

    def render(self) -> Content:
        line = self.keys
        if self.message is None:
            return line
        text, error = self.message
        said = Content.styled(text, "bold $text-error" if error else "bold")
        joint = Content.styled(" │ " if line.cell_length else "", "$foreground-muted")
        room = self.content_size.width - line.cell_length - joint.cell_length
        if said.cell_length > room:
            hint = Content.styled(HISTORY_HINT, "$foreground-muted")
            said = Content.assemble(
                said.truncate(max(1, room - hint.cell_length), ellipsis=True), hint
            )
        return Content.assemble(line, joint, said)
