"""A log of the latest steps, newest at the bottom, drawn to fit its box.

It never scrolls or grows, so adding a step repaints the log alone, with no new layout of the
screen: the room view stays quick to update after each key. An entry may carry a key (the
step's index), so that the entry of a step taken back can be removed while notes stay.
"""

from collections import deque

from textual.content import Content
from textual.widget import Widget

#: Entries kept; the screen shows the last few that fit.
KEEP = 200
#: Cells a wrapped line's continuation is indented by, so each step still reads as one.
INDENT = 4


def wrap(line: Content, width: int) -> list[Content]:
    """``line`` on lines of ``width`` cells, continuation lines indented."""
    parts = line.wrap(width)
    if len(parts) == 1 or width <= 2 * INDENT:
        return parts
    rest = Content(" ").join(parts[1:]).wrap(width - INDENT)
    return [parts[0], *(Content.assemble(" " * INDENT, part) for part in rest)]


class StepLog(Widget):
    """The last entries that fit, each a few lines of text."""

    DEFAULT_CSS = """
    StepLog { height: 1fr; }
    """

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.entries: deque[Content] = deque(maxlen=KEEP)
        self._keys: deque[int | None] = deque(maxlen=KEEP)

    def add(self, entry: Content, key: int | None = None) -> None:
        """Append an entry (lines separated by newlines), under ``key`` if given."""
        self.entries.append(entry)
        self._keys.append(key)
        self.refresh()

    def forget(self, key: int) -> None:
        """Drop the entries added under ``key``."""
        kept = [(e, k) for e, k in zip(self.entries, self._keys, strict=True) if k != key]
        self.entries = deque((e for e, _ in kept), maxlen=KEEP)
        self._keys = deque((k for _, k in kept), maxlen=KEEP)
        self.refresh()

    def clear(self) -> None:
        """Forget every entry."""
        self.entries.clear()
        self._keys.clear()
        self.refresh()

    def render(self) -> Content:
        width, height = self.content_size.width, self.content_size.height
        if width <= 0 or height <= 0:
            return Content("")
        lines: list[Content] = []
        for entry in reversed(self.entries):
            wrapped = [part for line in entry.split("\n") for part in wrap(line, width)]
            lines = wrapped + lines
            if len(lines) >= height:
                break
        return Content("\n").join(lines[-height:])
