"""Table I as a data table: situations, expected and executed behaviors, success, instances."""

from collections.abc import Sequence

from rich.text import Text
from textual.widget import Widget
from textual.widgets import DataTable

from facilitator.interaction import TableLine
from facilitator.models import Repertoire

# Success and instances first, so that a narrow terminal still shows them without scrolling.
COLUMNS = ("Success", "N", "Activity state", "Request", "User state", "Expected", "Executed")
#: The compact table (live, beside the room) puts the situation in one column.
COMPACT_COLUMNS = ("Success", "N", "Situation", "Expected")
#: From this terminal width on, behaviors go by their titles; below it by their short names.
WIDE = 110


def themed(widget: Widget, text: str, style: str = "") -> Text:
    """``text`` as a Rich cell styled with theme variables (``"bold $text-error"``).

    Data tables measure Rich text, so cells are Rich; the variables are looked up in the
    current theme so the colours keep their contrast in light and dark themes alike.
    """
    variables = widget.app.theme_variables
    parts = [variables.get(p[1:], "") if p.startswith("$") else p for p in style.split()]
    return Text(text, style=" ".join(p for p in parts if p))


def behavior_label(widget: Widget, titles: dict[str, str], behavior: str, limit: int = 36) -> str:
    """``behavior``'s title on a wide terminal, its name in words on a narrow one."""
    if not behavior:
        return "—"
    if widget.app.size.width >= WIDE:
        return short(titles.get(behavior, behavior), limit)
    return behavior.replace("_", " ")


def short(text: str, limit: int = 32) -> str:
    """``text`` cut to ``limit`` characters with an ellipsis."""
    return text if len(text) <= limit else text[: limit - 1] + "…"


class TallyTable(DataTable):
    """The paper's Table I, refreshed as steps are tallied."""

    def __init__(self, repertoire: Repertoire, *, compact: bool = False, **kwargs) -> None:
        super().__init__(cursor_type="row", zebra_stripes=True, **kwargs)
        self.titles = {b.name: b.title for b in repertoire.behaviors}
        self.compact = compact

    def on_mount(self) -> None:
        self.add_columns(*(COMPACT_COLUMNS if self.compact else COLUMNS))

    def title(self, behavior: str) -> str:
        """A behavior as the table names it: its title when there is room, else its name."""
        return behavior_label(self, self.titles, behavior)

    def show(self, lines: Sequence[TableLine], highlight_misses: bool = True) -> None:
        """Replace the rows with ``lines``."""
        self.clear()
        # The compact table names a user state only where a stage has several of them.
        states: dict[tuple[str, str], set[str]] = {}
        for line in lines:
            key = (line.activity_state, line.assistance_request)
            states.setdefault(key, set()).add(line.user_activity_state)
        for line in lines:
            rate = f"{line.success_rate:.0%}" if line.instances else "—"
            style = ""
            if highlight_misses and line.instances and line.success_rate < 1.0:
                style = "bold $text-error"
            user_state = line.user_activity_state.replace("_", " ")
            if self.compact:
                situation = f"{line.activity_state} {line.assistance_request}"
                if len(states[(line.activity_state, line.assistance_request)]) > 1:
                    situation += f" {user_state}"
                cells = (rate, str(line.instances), situation, self.title(line.expected_behavior))
            else:
                cells = (
                    rate,
                    str(line.instances),
                    line.activity_state,
                    line.assistance_request,
                    user_state,
                    self.title(line.expected_behavior),
                    self.title(line.executed_behavior) if line.instances else "—",
                )
            self.add_row(*(themed(self, c, style) for c in cells))
