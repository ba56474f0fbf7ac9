"""The behavior palette: each behavior's key, its phrases, and whether it needs a player."""

from textual.content import Content
from textual.widget import Widget

from facilitator.models import Repertoire

#: Below this width an entry shows its first phrase, from it on every phrase (``…``: a player
#: follows the phrase).
WIDE = 56


class BehaviorPalette(Widget):
    """Keys and phrases of an activity's behaviors; the proposed one is highlighted."""

    DEFAULT_CSS = """
    BehaviorPalette { height: auto; }
    """

    def __init__(self, repertoire: Repertoire, keys: dict[str, str], **kwargs) -> None:
        super().__init__(**kwargs)
        self.repertoire = repertoire
        self.keys = keys
        self.proposed: str | None = None

    def propose(self, behavior: str | None) -> None:
        """Highlight ``behavior`` (None: nothing)."""
        if behavior != self.proposed:
            self.proposed = behavior
            self.refresh()

    def _entry(self, name: str, wide: bool) -> Content:
        behavior = self.repertoire.get(name)
        who = " …" if behavior.target == "user" else ""
        phrases = behavior.phrases if wide else behavior.phrases[:1]
        said = [Content.assemble(phrase, (who, "bold")) for phrase in phrases]
        entry = Content.assemble(
            (f" {self.keys[name]} ", "bold reverse"), " ", Content(" / ").join(said)
        )
        if name == self.proposed:
            entry = entry.stylize("bold $text-success")
        return entry

    def _layout(self, width: int) -> tuple[bool, int]:
        """(every phrase?, number of columns) for ``width`` cells."""
        if width >= WIDE:
            return True, 1
        # " k " + " " + the phrase + " …" for a player, and a space between columns.
        longest = max(
            5 + len(b.phrases[0]) + (2 if b.target == "user" else 0)
            for b in self.repertoire.behaviors
        )
        return False, max(1, min(3, width // longest))

    def get_content_height(self, container, viewport, width: int) -> int:
        _, columns = self._layout(width)
        return -(-len(self.repertoire.behaviors) // columns)

    def render(self) -> Content:
        width = self.content_size.width
        wide, columns = self._layout(width)
        names = list(self.repertoire.names)
        rows = -(-len(names) // columns)
        cell = max(1, width // columns)
        lines = []
        for r in range(rows):
            parts = []
            for c in range(columns):
                i = c * rows + r
                if i < len(names):
                    entry = self._entry(names[i], wide).truncate(cell - 1, ellipsis=True)
                    parts.append(entry.pad_right(cell - entry.cell_length))
            lines.append(Content("").join(parts))
        return Content("\n").join(lines)
