"""The help screen (? or F1): every key of the app, of the screen below, and of its behaviors.

Each section lists keys in one column and what they do in the next; a description too long
for the line wraps within its own column, never under the keys. Typing filters the list: only
the rows holding every word typed stay (a key, or a word of what it does).
"""

from collections.abc import Iterable, Sequence
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.content import Content
from textual.screen import ModalScreen, Screen
from textual.widget import Widget
from textual.widgets import Input, Static

from facilitator.models import Repertoire
from facilitator.tui.roomplan import legend

#: How keys are written in the help, from Textual's key names.
_KEY_NAMES = {
    "question_mark": "?", "slash": "/", "space": "Space", "enter": "Enter", "escape": "Esc",
    "backspace": "Backspace", "plus": "+", "minus": "-", "equals_sign": "=", "right": "→",
}  # fmt: skip

Rows = list[tuple[str, str]]


def key_label(keys: str) -> str:
    """``"backspace,ctrl+z"`` → ``"Backspace / ctrl+z"``; F-keys in capitals."""
    out = []
    for key in keys.split(","):
        key = key.strip()
        label = _KEY_NAMES.get(key, key)
        out.append(label.upper() if label.startswith("f") and label[1:].isdigit() else label)
    return " / ".join(out)


def binding_rows(bindings: Iterable[BindingType]) -> Rows:
    """(keys, what they do) for every binding with a description, each action once.

    The footer has room for a word or two (the description); the help says it in full (the
    binding's tooltip) where there is one. A binding given as a tuple is read as Textual does.
    A key shown as a range in the footer (``1–9``) is listed so.
    """
    made = (b if isinstance(b, Binding) else Binding(*b) for b in bindings)
    rows: Rows = []
    for b in made:
        row = (b.key_display or key_label(b.key), b.tooltip or b.description)
        if b.description and row not in rows:
            rows.append(row)
    return rows


def behavior_rows(repertoire: Repertoire, keys: dict[str, str]) -> Rows:
    """(key, what the behavior is and when) for each behavior, in staff words."""
    rows = []
    for b in repertoire.behaviors:
        who = ", then the player" if b.target == "user" else ""
        what = f" — {b.description}" if b.description else ""
        rows.append((keys[b.name], f"{b.label}{who}{what}"))
    return rows


class HelpSection(Widget):
    """A titled list of keys, descriptions wrapped in their own column; it can be filtered."""

    DEFAULT_CSS = """
    HelpSection { height: auto; }
    """

    def __init__(self, title: str, rows: Rows, **kwargs) -> None:
        super().__init__(**kwargs)
        self.heading = title
        self.rows = rows
        self.shown = rows
        self.key_width = max((len(k) for k, _ in rows), default=0) + 2

    def filter(self, words: Sequence[str]) -> bool:
        """Show only the rows holding every one of ``words``; True if any row is left."""
        self.shown = [
            (k, d) for k, d in self.rows if all(w in f"{k} {d}".lower() for w in words)
        ] if words else self.rows  # fmt: skip
        self.display = bool(self.shown)
        self.refresh(layout=True)
        return bool(self.shown)

    def _lines(self, width: int) -> list[Content]:
        lines = [Content.styled(self.heading, "bold underline")]
        room = max(10, width - self.key_width)
        pad = " " * self.key_width
        for keys, what in self.shown:
            text = Content(what[:1].upper() + what[1:]).wrap(room)
            head = Content.styled(keys.ljust(self.key_width), "bold $text-primary")
            lines.append(Content.assemble(head, text[0]))
            lines += [Content.assemble(pad, part) for part in text[1:]]
        return lines

    def get_content_height(self, container, viewport, width: int) -> int:
        return len(self._lines(width))

    def render(self) -> Content:
        return Content("\n").join(self._lines(self.content_size.width))


class HelpScreen(ModalScreen[None]):
    """Every key in one place; typing filters it, Esc or F1 closes it."""

    AUTO_FOCUS = "#filter"

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape,f1", "dismiss", "Close")]

    def __init__(self, sections: list[tuple[str, Rows]], *, room: bool = True) -> None:
        super().__init__(classes="dialog")
        self.sections = sections
        self.room = room

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="box") as box:
            box.border_title = "Keys · type to filter · Esc closes"
            yield Input(placeholder="filter: a key or a word, e.g. undo", id="filter")
            for title, rows in self.sections:
                if rows:
                    yield HelpSection(title, rows, classes="help-section")
            if self.room:
                room = [Content.styled("The room", "bold underline")]
                room += [Content(f"  {line}") for line in legend(has_truth=True)]
                yield Static(Content("\n").join(room), classes="help-section", id="room-legend")
            yield Static("", id="no-match")

    def on_input_changed(self, event: Input.Changed) -> None:
        # "?" typed first closes the help, as "?" opened it.
        if event.value == "?":
            self.dismiss(None)
            return
        words = event.value.lower().split()
        found = [section.filter(words) for section in self.query(HelpSection)]
        if self.room:
            self.query_one("#room-legend").display = not words
        hint = "" if any(found) else f"No key matches {event.value.strip()!r}"
        self.query_one("#no-match", Static).update(hint)

    async def action_dismiss(self, result=None) -> None:
        """Close the help."""
        self.dismiss(None)


def sections_for(
    app_bindings: Iterable[BindingType], screen: Screen, behaviors: Rows | None
) -> list[tuple[str, Rows]]:
    """The help's sections for ``screen``: its keys, its behaviors' keys, the app's keys."""
    # HELP_KEYS lists what a screen's widgets do with keys that are not bindings of its own.
    rows = binding_rows(getattr(screen, "BINDINGS", [])) + list(getattr(screen, "HELP_KEYS", []))
    sections = [(screen.title or "This screen", rows)]
    if behaviors:
        sections.append(("Behaviors", behaviors))
    sections.append(("Everywhere", binding_rows(app_bindings)))
    return sections
