"""Table I as a data table: situations, expected and executed behaviors, success, instances.

On a wide terminal the situation takes the paper's three columns (activity state, request,
user state) and behaviors go by their titles; on a narrow one (80 columns) the situation is
one column and behaviors go by their short names, so that every column fits.
"""

from collections.abc import Iterable, Sequence

from rich.text import Text
from textual.widget import Widget
from textual.widgets import DataTable

from facilitator.models import Repertoire
from facilitator.tally import TableLine

# Success and instances first, so that a narrow terminal still shows them without scrolling.
COLUMNS = ("Success", "N", "Activity state", "Request", "User state", "Expected", "Executed")
NARROW_COLUMNS = ("Success", "N", "Situation", "Expected", "Executed")
#: The compact table (live, beside the room) puts the situation in one column; on a narrow
#: terminal it leaves out the expected behavior, which the decisions beside it name on a miss.
COMPACT_COLUMNS = ("Success", "N", "Situation", "Expected")
COMPACT_NARROW_COLUMNS = ("Success", "N", "Situation")
#: From this terminal width on, behaviors go by their titles; below it by their short names.
WIDE = 110
#: The paper's abbreviations of the assistance-request state (AR: assistance required, ANR:
#: not required), in words for staff.
REQUEST_WORDS = {"AR": "help asked for", "ANR": "no one asks"}


def themed(widget: Widget, text: str, style: str = "") -> Text:
    """``text`` as a Rich cell styled with theme variables (``"bold $text-error"``).

    Data tables measure Rich text, so cells are Rich; the variables are looked up in the
    current theme so the colours keep their contrast in light and dark themes alike.
    """
    variables = widget.app.theme_variables
    parts = [variables.get(p[1:], "") if p.startswith("$") else p for p in style.split()]
    return Text(text, style=" ".join(p for p in parts if p))


def is_wide(widget: Widget) -> bool:
    """True when the terminal is wide enough for the paper's full columns and titles."""
    return widget.app.size.width >= WIDE


def behavior_label(widget: Widget, titles: dict[str, str], behavior: str, limit: int = 36) -> str:
    """``behavior``'s title on a wide terminal, its name in words on a narrow one."""
    if not behavior:
        return "—"
    if is_wide(widget):
        return short(titles.get(behavior, behavior), limit)
    return behavior.replace("_", " ")


def short(text: str, limit: int = 32) -> str:
    """``text`` cut to ``limit`` characters with an ellipsis."""
    return text if len(text) <= limit else text[: limit - 1] + "…"


def situations(labels: Sequence[tuple[str, str, str]]) -> list[str]:
    """Each (activity state, request, user state) in one cell: ``Help AR incorrectly marked``.

    The user state is named only where the same activity state and request come with several
    (``Start ANR``, not ``Start ANR occluded``).
    """
    states: dict[tuple[str, str], set[str]] = {}
    for stage, request, user in labels:
        states.setdefault((stage, request), set()).add(user)
    out = []
    for stage, request, user in labels:
        several = len(states[(stage, request)]) > 1
        out.append(f"{stage} {request}" + (f" {user.replace('_', ' ')}" if several else ""))
    return out


def footnote(requests: Iterable[str]) -> str:
    """The paper's footnote for the request abbreviations among ``requests`` (or "")."""
    seen = set(requests)
    return " · ".join(f"{r}: {words}" for r, words in REQUEST_WORDS.items() if r in seen)


def set_columns(table: DataTable, columns: Sequence[str]) -> None:
    """Give ``table`` these columns (and no rows) unless it has them already."""
    if tuple(str(c.label) for c in table.ordered_columns) != tuple(columns):
        table.clear(columns=True)
        table.add_columns(*columns)
    else:
        table.clear()


class TallyTable(DataTable):
    """The paper's Table I, refreshed as steps are tallied."""

    def __init__(self, repertoire: Repertoire, *, compact: bool = False, **kwargs) -> None:
        super().__init__(cursor_type="row", zebra_stripes=True, **kwargs)
        self.titles = {b.name: b.title for b in repertoire.behaviors}
        self.compact = compact

    def columns_now(self) -> tuple[str, ...]:
        """The columns that fit the terminal as it is now."""
        if self.compact:
            return COMPACT_COLUMNS if is_wide(self) else COMPACT_NARROW_COLUMNS
        return COLUMNS if is_wide(self) else NARROW_COLUMNS

    def on_mount(self) -> None:
        self.add_columns(*self.columns_now())

    def title(self, behavior: str) -> str:
        """A behavior as the table names it: its title when there is room, else its name."""
        return behavior_label(self, self.titles, behavior)

    def show(self, lines: Sequence[TableLine], highlight_misses: bool = True) -> None:
        """Replace the rows with ``lines``."""
        columns = self.columns_now()
        set_columns(self, columns)
        where = situations(
            [(ln.activity_state, ln.assistance_request, ln.user_activity_state) for ln in lines]
        )
        for line, situation in zip(lines, where, strict=True):
            rate = f"{line.success_rate:.0%}" if line.instances else "—"
            style = ""
            if highlight_misses and line.instances and line.success_rate < 1.0:
                style = "bold $text-error"
            expected = self.title(line.expected_behavior)
            executed = self.title(line.executed_behavior) if line.instances else "—"
            if columns == COLUMNS:
                cells: tuple[str, ...] = (
                    rate,
                    str(line.instances),
                    line.activity_state,
                    line.assistance_request,
                    line.user_activity_state.replace("_", " "),
                    expected,
                    executed,
                )
            elif columns == NARROW_COLUMNS:
                same = line.instances and line.executed_behavior == line.expected_behavior
                cells = (
                    rate,
                    str(line.instances),
                    situation,
                    expected,
                    "same" if same else executed,
                )
            else:
                cells = (rate, str(line.instances), situation, expected)[: len(columns)]
            self.add_row(*(themed(self, c, style) for c in cells))
