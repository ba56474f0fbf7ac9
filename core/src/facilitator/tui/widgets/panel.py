"""Activity panels: the activity's own state beside the room (plugins supply their own).

A plugin registers a factory through the ``facilitator_register_panels`` hook; the factory
returns an :class:`ActivityPanel`. :class:`GenericPanel` serves activities that supply none:
it lists the fields the activity adds to the observation, and apart from them the fields only
the simulator's world state holds.

Every panel shows what the activity's usual rules count (:class:`RuleReadings`: "numbers
called since the last joke: 7 of 15"), so staff see what the robot will be judged on while
they teach: the generic panel from the activity's situation table, a plugin's panel by
composing a :class:`RuleReadings` of its own table.
"""

from collections.abc import Callable, Mapping
from typing import Any

from textual.containers import VerticalScroll
from textual.content import Content
from textual.widgets import Static

from facilitator.activity import Activity
from facilitator.models import Observation, WorldState
from facilitator.situations import Reading, SituationTable


class ActivityPanel(VerticalScroll):
    """Base class of an activity's panel: a scrollable area updated after every step."""

    DEFAULT_CSS = """
    ActivityPanel { height: 1fr; }
    """

    def show(self, observation: Observation, world: WorldState | None) -> None:
        """Show the state after a step; ``world`` is None when only observations exist."""
        raise NotImplementedError


def reading_lines(readings: tuple[Reading, ...]) -> list[Content]:
    """One line per reading: ``numbers called since the last joke: 15 of 15 · due``."""
    lines = []
    for r in readings:
        value = Content.styled(r.value, "bold $text-warning" if r.due else "bold")
        due = Content.styled(" · due", "bold $text-warning") if r.due else Content("")
        lines.append(Content.assemble(f"{r.label}: ", value, due))
    return lines


class RuleReadings(Static):
    """What the activity's usual rules count, updated with every observation.

    Empty (and taking no room) for a table that counts nothing.
    """

    DEFAULT_CSS = """
    RuleReadings { height: auto; color: $foreground; }
    """

    def __init__(
        self, table: "SituationTable[Any] | None", *, title: str = "", **kwargs: Any
    ) -> None:
        super().__init__(**kwargs)
        self.table = table
        self.title = title
        self.display = bool(table is not None and table.quantities)
        #: The readings shown last.
        self.readings: tuple[Reading, ...] = ()

    def show(self, observation: Observation) -> None:
        """Show the quantities' values in ``observation``."""
        if self.table is None or not self.table.quantities:
            return
        readings = self.table.readings(observation)
        if readings != self.readings:
            self.readings = readings
            head = [Content.styled(self.title, "bold")] if self.title else []
            self.update(Content("\n").join([*head, *reading_lines(readings)]))


def _value(value: object, limit: int = 200) -> str:
    text = ", ".join(map(str, value)) if isinstance(value, tuple | list) else str(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


class GenericPanel(ActivityPanel):
    """Every field an activity adds to the core models, observed and simulator-only apart,
    and what the activity's usual rules count."""

    def __init__(self, activity: Activity | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.table = activity.situations if activity is not None else None

    def compose(self):
        yield RuleReadings(self.table, title="What the usual rules count", id="readings")
        yield Static(id="observed")
        yield Static(id="truth")

    def show(self, observation: Observation, world: WorldState | None) -> None:
        """List the activity's own fields, the simulator-only ones apart."""
        self.query_one("#readings", RuleReadings).show(observation)
        seen = {k: v for k, v in observation if k not in Observation.model_fields}
        lines = [Content.styled("What the robot observes", "bold")]
        lines += [Content.assemble((f"{k}: ", "bold"), _value(v)) for k, v in seen.items()]
        if len(lines) == 1:
            lines.append(Content.styled("(nothing beyond the room)", "$foreground-muted"))
        self.query_one("#observed", Static).update(Content("\n").join(lines))
        truth = []
        if world is not None:
            only = {
                k: v
                for k, v in world
                if k not in WorldState.model_fields and (k not in seen or seen[k] != v)
            }
            truth = [Content.styled("Only the simulator knows", "bold $text-secondary")]
            truth += [
                Content.assemble((f"{k}: ", "bold $text-secondary"), (_value(v), "italic"))
                for k, v in only.items()
            ]
        self.query_one("#truth", Static).update(Content("\n").join(truth))


def panel_for(activity: Activity, factories: Mapping[str, Callable[[], object]]) -> ActivityPanel:
    """The activity's registered panel, or the generic one if it has none (or it fails)."""
    factory = factories.get(activity.name)
    if factory is not None:
        panel = factory()
        if isinstance(panel, ActivityPanel):
            return panel
    return GenericPanel(activity)
