"""The room view: robot and players drawn where they are, observed and true state apart."""

import time

from textual.content import Content
from textual.reactive import reactive
from textual.widget import Widget

from facilitator.models import Observation, WorldState
from facilitator.tui.roomplan import plan

#: Theme styles for the roles of :mod:`facilitator.tui.roomplan`; ``$text-*`` colours are the
#: theme's own readable-on-background shades, so both light and dark themes keep contrast.
ROLE_STYLES = {
    "robot": "bold $text-primary",
    "says": "italic",
    "name": "bold",
    "beside": "bold underline $text-primary",
    "request": "bold $text-warning",
    "muted": "$foreground-muted",
    "seen": "bold $text-success",
    "rule": "$text-secondary",
    "truth": "italic $text-secondary",
    "": "",
}


class RoomView(Widget):
    """The room drawn to fit the widget; call :meth:`show` after every step."""

    DEFAULT_CSS = """
    RoomView { height: 1fr; min-height: 10; }
    """

    step: reactive[int] = reactive(-1)

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.observation: Observation | None = None
        self.world: WorldState | None = None
        self.says = ""
        #: The step ``k`` last drawn and when (``time.perf_counter``), for latency figures.
        self.drawn_step = -1
        self.drawn_at = 0.0

    def show(self, observation: Observation, world: WorldState | None, says: str = "") -> None:
        """Draw ``observation`` (and the simulator's ``world``, if known)."""
        self.observation, self.world, self.says = observation, world, says
        self.refresh()

    def render(self) -> Content:
        if self.observation is None:
            return Content("")
        size = self.content_size
        lines = plan(self.observation, self.world, size.width, size.height, robot_says=self.says)
        self.drawn_step = self.observation.k
        self.drawn_at = time.perf_counter()
        return Content("\n").join(
            Content.assemble(*((text, ROLE_STYLES.get(role, "")) for text, role in line))
            for line in lines
        )
