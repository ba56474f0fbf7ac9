"""Table I as a data table: situations, expected and executed behaviors, success, instances.

On a wide terminal the situation takes the paper's three columns (activity state, request,
user state) and behaviors go by their titles; on a narrow one (80 columns) the situation is
one column and behaviors go by their short names, so that every column fits.

Beside the activity's usual rules (``Usual``: how often the robot did what they expect), the
``As you`` column says how often it did what the teacher did in the same observed facts, of
the steps whose facts the teacher's games showed. The live table of the Watch screen puts it
first and marks a row only where the robot did not do what the teacher did: a teacher whose
style differs from the usual rules sees the robot following them, not a column of misses.
"""

from collections.abc import Iterable, Sequence

from rich.text import Text
from textual.widget import Widget
from textual.widgets import DataTable

from facilitator.models import Repertoire
from facilitator.tally import TableLine, TaughtTally

# The usual rules' success and instances first, so that a narrow terminal still shows them.
COLUMNS = (
    "Usual", "N", "As you", "Activity state", "Request", "User state", "Expected", "Executed",
)  # fmt: skip
NARROW_COLUMNS = ("Usual", "N", "As you", "Situation", "Expected", "Executed")
#: The compact table (live, beside the room) judges by the teacher first and puts the
#: situation in one column; on a narrow terminal it leaves out the expected behavior, which
#: the decisions beside it name on a miss.
COMPACT_COLUMNS = ("As you", "Usual", "N", "Situation", "Expected")
COMPACT_NARROW_COLUMNS = ("As you", "Usual", "N", "Situation")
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

    def show(
        self,
        lines: Sequence[TableLine],
        highlight_misses: bool = True,
        taught: TaughtTally | None = None,
    ) -> None:
        """Replace the rows with ``lines``; ``taught`` judges the same steps by the teacher.

        A row is marked where the robot did not do what the teacher did (without ``taught``:
        where it did not do what the usual rules expect).
        """
        columns = self.columns_now()
        set_columns(self, columns)
        where = situations(
            [(ln.activity_state, ln.assistance_request, ln.user_activity_state) for ln in lines]
        )
        for line, situation in zip(lines, where, strict=True):
            rate = f"{line.success_rate:.0%}" if line.instances else "—"
            as_you, missed = as_taught(line, taught)
            style = ""
            if highlight_misses and line.instances:
                if taught is not None:
                    style = "bold $text-error" if missed else ""
                elif line.success_rate < 1.0:
                    style = "bold $text-error"
            expected = self.title(line.expected_behavior)
            executed = self.title(line.executed_behavior) if line.instances else "—"
            count = str(line.instances)
            if columns == COLUMNS:
                cells: tuple[str, ...] = (
                    rate,
                    count,
                    as_you,
                    line.activity_state,
                    line.assistance_request,
                    line.user_activity_state.replace("_", " "),
                    expected,
                    executed,
                )
            elif columns == NARROW_COLUMNS:
                same = line.instances and line.executed_behavior == line.expected_behavior
                cells = (rate, count, as_you, situation, expected, "same" if same else executed)
            else:
                cells = (as_you, rate, count, situation, expected)[: len(columns)]
            self.add_row(*(themed(self, c, style) for c in cells))


def as_taught(line: TableLine, taught: TaughtTally | None) -> tuple[str, bool]:
    """The ``As you`` cell of a Table I line, and whether the robot did otherwise than the
    teacher on some step of it.

    ``12/12``: of the 12 steps whose facts the teacher's games showed, the robot did as they
    did on 12; ``new``: the teacher's games showed none of its steps; ``—``: no step, or no
    teacher to judge by.
    """
    if taught is None or not line.instances:
        return "—", False
    agreed, judged, _ = taught.of(line)
    if not judged:
        return "new", False
    return f"{agreed}/{judged}", agreed < judged
