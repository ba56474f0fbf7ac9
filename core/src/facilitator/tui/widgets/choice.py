"""Form controls whose state reads without colour: a tick box, and a choice among options.

Textual's checkbox draws an ``X`` whether it is ticked or not and tells the two apart by
colour alone, which a staff member can misread (and a monochrome terminal cannot show). Here a
ticked box shows ``✓`` and an empty one nothing; a choice marks the chosen option ``●`` and the
others ``○``.
"""

from collections.abc import Sequence
from typing import ClassVar

from textual.binding import Binding, BindingType
from textual.content import Content
from textual.message import Message
from textual.reactive import reactive
from textual.widget import Widget
from textual.widgets import Checkbox


class TickBox(Checkbox, inherit_bindings=False):
    """A checkbox showing ``✓`` when ticked and an empty box when not.

    Only Space ticks it, so that Enter still reaches the form (which starts the game).
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("space", "toggle_button", "Tick or untick", show=False)
    ]

    def render(self) -> Content:
        # The button is drawn from BUTTON_INNER on each render, so it follows the value.
        self.BUTTON_INNER = "✓" if self.value else " "
        return super().render()


class Choice(Widget, can_focus=True):
    """One of a few options, on one line; the arrow keys or Space move the choice."""

    DEFAULT_CSS = """
    Choice { height: 1; width: 1fr; }
    Choice:focus { background: $primary 30%; }
    """
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("left,up", "move(-1)", "Previous option", show=False),
        Binding("right,down,space", "move(1)", "Next option", show=False),
    ]

    index: reactive[int] = reactive(0)

    class Changed(Message):
        """The choice moved to another option."""

        def __init__(self, choice: "Choice", index: int) -> None:
            super().__init__()
            self.choice = choice
            self.index = index

        @property
        def control(self) -> "Choice":
            """The choice that changed."""
            return self.choice

    def __init__(self, options: Sequence[str], index: int = 0, **kwargs) -> None:
        super().__init__(**kwargs)
        self.options = tuple(options)
        self.set_reactive(Choice.index, index)

    def action_move(self, by: int) -> None:
        """Choose the next (``by`` = 1) or previous (-1) option, wrapping round."""
        self.index = (self.index + by) % len(self.options)

    def watch_index(self, index: int) -> None:
        self.post_message(self.Changed(self, index))

    def render(self) -> Content:
        parts = []
        for i, option in enumerate(self.options):
            if i == self.index:
                parts.append(Content.styled(f"● {option}", "bold"))
            else:
                parts.append(Content(f"○ {option}"))
        return Content("   ").join(parts)
