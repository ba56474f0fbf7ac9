"""The chosen demonstrations judged situation by situation, as a data table with notes.

The first column says in how many of the situation's demonstrated steps the robot does what
the teacher did (each recorded observation given to the policy again); then the situation,
what the activity's usual rules expect there and how often the teacher did that. Under the
table, the notes say what to do next, or list the steps where the robot does otherwise.
"""

from collections.abc import Sequence

from textual.content import Content
from textual.widgets import DataTable

from facilitator.models import Command, Repertoire
from facilitator.tui.coverage import Judged, agreement
from facilitator.tui.widgets.tally import behavior_label, is_wide, set_columns, situations, themed

#: Judged by the teacher first: in how many steps of the situation the robot does what you
#: did; then what the activity's usual rules expect there, and how often you did that.
COLUMNS = (
    "As you", "Steps", "Activity state", "Request", "User state", "Usual rule", "You as usual",
)  # fmt: skip
#: On a narrow terminal the situation takes one column, so that the usual rule fits.
NARROW_COLUMNS = ("As you", "Steps", "Situation", "Usual rule", "Usual")
#: Steps where the robot does not do what you did, listed under the table.
MISSES_SHOWN = 3


def as_taught(line: Judged) -> str:
    """``18 of 18``: the robot does what you did in 18 of the 18 steps; ``not yet``: no step
    showed the situation; ``—``: nothing learned yet."""
    if not line.steps:
        return "not yet"
    if line.as_taught is None:
        return "—"
    return f"{line.as_taught} of {line.steps}"


class JudgedTable(DataTable):
    """Situations of the chosen demonstrations: does the robot do what you did?"""

    def __init__(self, repertoire: Repertoire, **kwargs) -> None:
        super().__init__(cursor_type="row", zebra_stripes=True, **kwargs)
        self.titles = {b.name: b.title for b in repertoire.behaviors}
        #: What the notes under the table say, after :meth:`show`.
        self.notes = Content("")

    def show(self, lines: Sequence[Judged], games: Sequence[str], learned: bool) -> None:
        """Replace the rows with ``lines``; ``games`` names the demonstrations misses refer to."""
        wide = is_wide(self)
        set_columns(self, COLUMNS if wide else NARROW_COLUMNS)
        labels = [
            (c.label.activity_state, c.label.assistance_request, c.label.user_activity_state)
            for c in lines
        ]
        for line, (stage, request, user), together in zip(
            lines, labels, situations(labels), strict=True
        ):
            style = ""
            if not line.steps:
                style = "bold $text-warning"
            elif line.as_taught is not None and line.as_taught < line.steps:
                style = "bold $text-error"
            usual = behavior_label(self, self.titles, line.usual) if line.usual else ""
            where = (stage, request, user.replace("_", " ")) if wide else (together,)
            cells = (
                as_taught(line),
                str(line.steps),
                *where,
                usual or "(no usual rule)",
                f"{line.as_usual} of {line.steps}" if line.steps and line.usual else "—",
            )
            self.add_row(*(themed(self, c, style) for c in cells))
        self.notes = self._notes(lines, games, learned)

    def _notes(self, lines: Sequence[Judged], games: Sequence[str], learned: bool) -> Content:
        """What to do next, or the steps where the robot does otherwise than you did."""
        total = agreement(lines)
        if not total.steps:
            return Content.styled("Choose a game with Space to see it here.", "bold")
        if not learned:
            return Content.styled(
                "Press l to learn: each step of these games is then given to the robot and "
                "its choice compared with yours.",
                "bold",
            )
        if total.all_as_taught:
            return Content.styled(
                f"The robot does what you did in all {total.steps} steps of these games.",
                "bold $text-success",
            )
        misses = [(line, miss) for line in lines for miss in line.misses]
        out = [
            Content.styled(
                f"The robot does what you did in {total.as_taught} of {total.steps} steps; "
                "not in these:",
                "bold $text-error",
            )
        ]
        for line, miss in misses[:MISSES_SHOWN]:
            stage = f"{line.label.activity_state} {line.label.assistance_request}"
            out.append(
                Content(
                    f"{games[miss.game]} step {miss.step + 1} ({stage}): you "
                    f"{self.said(miss.taught)}, the robot {self.said(miss.robot)}"
                )
            )
        if len(misses) > MISSES_SHOWN:
            out[-1] = Content.assemble(out[-1], f" · and {len(misses) - MISSES_SHOWN} more")
        return Content("\n").join(out)

    def said(self, command: Command) -> str:
        """A command in words: the behavior's title (and that it is aimed at a player)."""
        title = self.titles.get(command.behavior, command.behavior)
        return title if command.target is None else f"{title} (a player)"
