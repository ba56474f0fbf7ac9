"""Bingo's panel in the teaching app: the numbers called, the count a joke waits for, and
every player's card.

Under the calls, the quantity Bingo's usual rules count — numbers called since the last joke,
"7 of 15" — so that staff see when a joke is due. Each card shows its markers against the
calls: ``●`` a marker on a called number, ``✗`` a
marker on a number not called yet, ``○`` a called number left unmarked. Beside the card, what
the robot observes of it (its state, or *occluded*) stands apart from what only the simulator
knows (the true state, and a card held out of view). Imported only when the app starts, since
it needs Textual.
"""

from textual.app import ComposeResult
from textual.containers import Grid
from textual.content import Content
from textual.widget import Widget
from textual.widgets import Static

from facilitator.models import OCCLUDED, Observation, WorldState
from facilitator.tui.widgets.panel import ActivityPanel, RuleReadings
from facilitator_bingo import instructed, rules
from facilitator_bingo.world import BingoObservation, BingoWorld

CARD_WIDTH = 24
CARD_LINES = 10
MARKED, WRONG, MISSED = "●", "✗", "○"


def _state(state: str) -> str:
    return state.replace("_", " ")


def card_lines(card: rules.Card, marked: frozenset[int], called: frozenset[int]) -> list[Content]:
    """The 5×5 grid of ``card`` with a column header, one Content per line."""
    header = Content.styled("".join(f"{c:>3} " for c in rules.LETTERS), "bold")
    lines = [header]
    for row in card.rows:
        cells = []
        for number in row:
            if number in marked and number in called:
                cells.append(Content.styled(f"{number:>3}{MARKED}", "bold $text-success"))
            elif number in marked:
                cells.append(Content.styled(f"{number:>3}{WRONG}", "bold reverse $text-error"))
            elif number in called:
                cells.append(Content.styled(f"{number:>3}{MISSED}", "bold $text-warning"))
            else:
                cells.append(Content(f"{number:>3} "))
        lines.append(Content("").join(cells))
    return lines


class PlayerCard(Widget):
    """One player's card: what the robot sees of it, the markers, and apart the true state."""

    DEFAULT_CSS = f"""
    PlayerCard {{ width: {CARD_WIDTH}; height: {CARD_LINES}; margin-bottom: 1; }}
    """

    def __init__(self) -> None:
        super().__init__()
        self.lines: list[Content] = []

    def show(
        self,
        name: str,
        seen: str,
        card: rules.Card | None,
        marked: frozenset[int],
        called: frozenset[int],
        true_state: str | None,
        visible: bool,
        beside: bool,
    ) -> None:
        """Redraw the card (its size never changes, so no new layout is needed)."""
        title_style = "bold underline $text-primary" if beside else "bold"
        lines = [Content.styled(name[:CARD_WIDTH], title_style)]
        seen_style = "$foreground-muted" if seen == OCCLUDED else "bold $text-success"
        lines.append(Content.assemble("seen: ", (_state(seen), seen_style)))
        if card is not None:
            lines += card_lines(card, marked, called)
        if true_state is not None:
            truth = "italic $text-secondary"
            lines.append(Content.styled(f"true: {_state(true_state)}", truth))
            view = "in the robot's view" if visible else "hidden from the robot"
            lines.append(Content.styled(view, truth))
        self.lines = lines
        self.refresh()

    def render(self) -> Content:
        return Content("\n").join(self.lines)


class CalledNumbers(Widget):
    """The numbers called so far on one line, the latest last and highlighted."""

    DEFAULT_CSS = """
    CalledNumbers { height: 1; }
    """

    def __init__(self) -> None:
        super().__init__()
        self.called: tuple[int, ...] = ()

    def show(self, called: tuple[int, ...]) -> None:
        """Show ``called``."""
        if called != self.called:
            self.called = called
            self.refresh()

    def render(self) -> Content:
        if not self.called:
            return Content.styled("No number called yet", "$foreground-muted")
        head = Content.styled(f"Called {len(self.called)}: ", "bold")
        last = Content.styled(rules.call_name(self.called[-1]).replace(" ", ""), "bold reverse")
        room = self.content_size.width - head.cell_length - last.cell_length
        earlier: list[str] = []
        for number in reversed(self.called[:-1]):
            text = rules.call_name(number).replace(" ", "")
            if sum(len(e) + 1 for e in earlier) + len(text) + 3 > room:
                earlier.append("…")
                break
            earlier.append(text)
        return Content.assemble(head, " ".join(reversed(earlier)), " " if earlier else "", last)


class BingoPanel(ActivityPanel):
    """The called numbers and the players' cards, scrolled to the player the robot helps."""

    # The numbers called stay at the top however far the cards scroll; on a short terminal
    # (80×24) the legend gives its rows to the cards, so a whole card fits (the staff guide
    # and taller terminals keep the legend). Unscoped, so the rule can read the screen's size
    # class; every rule names the panel itself.
    SCOPED_CSS = False
    DEFAULT_CSS = f"""
    BingoPanel CalledNumbers {{ margin-bottom: 0; dock: top; }}
    BingoPanel #legend {{ height: 2; color: $foreground-muted; margin-bottom: 1; }}
    .-short BingoPanel #legend {{ display: none; }}
    BingoPanel Grid {{
        grid-size: 1; grid-gutter: 0 2; height: auto; grid-columns: {CARD_WIDTH};
        grid-rows: {CARD_LINES + 1};
    }}
    """

    def compose(self) -> ComposeResult:
        yield CalledNumbers()
        yield RuleReadings(instructed.TABLE, id="readings")
        yield Static(
            f"{MARKED} marked    {WRONG} not called\n{MISSED} called, not marked",
            id="legend",
        )
        yield Grid(id="cards")

    def on_resize(self) -> None:
        self._fit_columns()

    def _fit_columns(self) -> None:
        width = self.scrollable_content_region.width
        columns = max(1, (width + 2) // (CARD_WIDTH + 2))
        grid = self.query_one("#cards", Grid)
        if grid.styles.grid_size_columns != columns:
            grid.styles.grid_size_columns = columns

    def show(self, observation: Observation, world: WorldState | None) -> None:
        """Show the calls and every card after a step."""
        called = observation.called if isinstance(observation, BingoObservation) else ()
        self.query_one(CalledNumbers).show(called)
        if isinstance(observation, BingoObservation):
            self.query_one("#readings", RuleReadings).show(observation)
        grid = self.query_one("#cards", Grid)
        cards = list(grid.query(PlayerCard))
        if len(cards) != len(observation.users):
            grid.remove_children()
            cards = [PlayerCard() for _ in observation.users]
            grid.mount_all(cards)
            self.call_after_refresh(self._fit_columns)
        truth = world if isinstance(world, BingoWorld) else None
        calls = frozenset(called)
        focus = None
        for widget, user in zip(cards, observation.users, strict=True):
            true_user = truth.user(user.id) if truth is not None else None
            beside = observation.robot.at_user == user.id
            widget.show(
                name=f"{user.seat + 1} {user.name}",
                seen=user.activity_state,
                card=truth.cards[user.seat] if truth is not None else None,
                marked=frozenset(truth.marked[user.seat]) if truth is not None else frozenset(),
                called=calls,
                true_state=true_user.activity_state if true_user is not None else None,
                visible=true_user.visible if true_user is not None else True,
                beside=beside,
            )
            if beside:
                focus = widget
        # Beside a player: their card, brought into view after every step (the panel's layout
        # may have changed since the last one: a resumed game opens beside a player before the
        # screen knows its size); back at the front: the top of the panel, once.
        if focus is not None:
            self.call_after_refresh(self.scroll_to_widget, focus, animate=False)
        elif self._focused_card is not None:
            self.call_after_refresh(self.scroll_home, animate=False)
        self._focused_card = focus

    _focused_card: PlayerCard | None = None


def make_panel() -> BingoPanel:
    """The panel factory registered with the teaching app."""
    return BingoPanel()
