"""The help screen (? or F1): every key of the app, of the screen below, and of the behaviors."""

from collections.abc import Iterable
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.content import Content
from textual.screen import ModalScreen, Screen
from textual.widgets import Static

from facilitator.tui.roomplan import legend

#: How keys are written in the help, from Textual's key names.
_KEY_NAMES = {
    "question_mark": "?", "slash": "/", "space": "Space", "enter": "Enter", "escape": "Esc",
    "backspace": "Backspace", "plus": "+", "minus": "-", "equals_sign": "=", "right": "→",
}  # fmt: skip


def key_label(keys: str) -> str:
    """``"backspace,ctrl+z"`` → ``"Backspace / ctrl+z"``; F-keys in capitals."""
    out = []
    for key in keys.split(","):
        key = key.strip()
        label = _KEY_NAMES.get(key, key)
        out.append(label.upper() if label.startswith("f") and label[1:].isdigit() else label)
    return " / ".join(out)


def binding_rows(bindings: Iterable[BindingType]) -> list[tuple[str, str]]:
    """(keys, what they do) for every binding with a description.

    The footer has room for a word or two (the description); the help says it in full (the
    binding's tooltip) where there is one. A binding given as a tuple is read as Textual does.
    """
    made = (b if isinstance(b, Binding) else Binding(*b) for b in bindings)
    return [(key_label(b.key), b.tooltip or b.description) for b in made if b.description]


class HelpScreen(ModalScreen[None]):
    """Every key in one place; Esc, ? or F1 closes it."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape,question_mark,f1,q", "dismiss", "Close")
    ]

    def __init__(self, sections: list[tuple[str, list[tuple[str, str]]]]) -> None:
        super().__init__(classes="dialog")
        self.sections = sections

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="box") as box:
            box.border_title = "Keys · Esc closes"
            for title, rows in self.sections:
                if not rows:
                    continue
                width = max(len(k) for k, _ in rows) + 2
                lines = [Content.styled(title, "bold underline")]
                lines += [
                    Content.assemble((k.ljust(width), "bold $text-primary"), d[:1].upper() + d[1:])
                    for k, d in rows
                ]
                yield Static(Content("\n").join(lines), classes="help-section")
            room = [Content.styled("The room", "bold underline")]
            room += [Content(f"  {line}") for line in legend(has_truth=True)]
            yield Static(Content("\n").join(room), classes="help-section")

    async def action_dismiss(self, result=None) -> None:
        """Close the help."""
        self.dismiss(None)


def sections_for(
    app_bindings: Iterable[BindingType], screen: Screen, behavior_keys: dict[str, str] | None
) -> list[tuple[str, list[tuple[str, str]]]]:
    """The help's sections for ``screen``: its keys, the behavior keys, the app's keys."""
    # HELP_KEYS lists what a screen's widgets do with keys that are not bindings of its own.
    rows = binding_rows(getattr(screen, "BINDINGS", [])) + list(getattr(screen, "HELP_KEYS", []))
    sections = [(screen.title or "This screen", rows)]
    if behavior_keys:
        sections.append(
            (
                "Behaviors (Demonstrate screen)",
                [(key, title) for title, key in behavior_keys.items()],
            )
        )
    sections.append(("Everywhere", binding_rows(app_bindings)))
    return sections
