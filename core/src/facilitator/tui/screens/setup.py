"""Session set-up: who demonstrates, how many players (and their names), which game, the seed."""

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Grid, Vertical
from textual.content import Content
from textual.screen import Screen
from textual.widgets import Button, Footer, Header, Input, Label, Static

from facilitator.errors import FacilitatorError
from facilitator.limits import MAX_PLAYERS, MAX_SEED
from facilitator.tui.demonstration import SessionSettings
from facilitator.tui.session import ActivitySession, new_seed
from facilitator.tui.widgets.choice import Choice, TickBox

#: The two kinds of game, in the order the set-up offers them.
GAMES = ("Random game", "Coverage game: every situation occurs")


def read_settings(
    demonstrator: str,
    players: str,
    names: str,
    coverage: bool,
    seed: str,
    *,
    most: int = MAX_PLAYERS,
) -> SessionSettings:
    """Checked settings from the form's text; one clear error naming the field otherwise.

    ``most`` is the most players the activity allows, as on the command line.
    """
    try:
        count = int(players)
    except ValueError:
        raise FacilitatorError(
            f"Players: {players.strip()!r} is not a number; type e.g. 4"
        ) from None
    if not 1 <= count <= most:
        raise FacilitatorError(f"Players: {count} is out of range; choose 1 to {most}")
    given = tuple(n.strip() for n in names.split(",") if n.strip())
    if given and len(given) != count:
        raise FacilitatorError(
            f"Names: {len(given)} names for {count} players; give one per player, or none"
        )
    if len(set(n.lower() for n in given)) != len(given):
        raise FacilitatorError("Names: two players share a name; make them different")
    try:
        number = int(seed)
    except ValueError:
        raise FacilitatorError(f"Seed: {seed.strip()!r} is not a whole number") from None
    if not 0 <= number <= MAX_SEED:
        raise FacilitatorError(f"Seed: must be 0 to {MAX_SEED}")
    return SessionSettings(
        demonstrator=demonstrator.strip() or "staff",
        players=count,
        names=given or None,
        coverage=coverage,
        seed=number,
    )


class SetupScreen(Screen[None]):
    """The form staff fill in before demonstrating a game."""

    AUTO_FOCUS = "#players"
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("ctrl+s", "start", "Start the game"),
        Binding("enter", "start", "Start the game", show=False),
        Binding("ctrl+r", "reseed", "New seed", tooltip="draw a new random seed"),
    ]
    #: Keys of the form's fields, for the help.
    HELP_KEYS: ClassVar[list[tuple[str, str]]] = [
        ("Tab / shift+Tab", "next / previous field"),
        ("← →", "random game or coverage game (on the Game line)"),
        ("Space", "tick or untick a box"),
    ]

    def __init__(self, session: ActivitySession) -> None:
        super().__init__()
        self.session = session
        self.initial = session.settings()

    def compose(self) -> ComposeResult:
        s = self.initial
        yield Header()
        with Vertical(id="form") as form:
            form.border_title = f"New {self.session.activity.title} game"
            with Grid(id="fields"):
                yield Label("Players")
                yield Input(str(s.players), id="players", type="integer")
                yield Label("Names")
                yield Input(
                    ", ".join(s.names or ()),
                    id="names",
                    placeholder="optional: Mary, John, … (one per player)",
                )
                yield Label("Game")
                yield Choice(GAMES, index=int(s.coverage), id="game")
                yield Label("Seed")
                yield Input(str(s.seed), id="seed", type="integer")
                yield Label("Your name")
                yield Input(s.demonstrator, id="demonstrator")
                yield Label("Guidance")
                yield TickBox(
                    "Propose commands from what the robot learned so far",
                    value=self.session.options.guided
                    if self.session.guided is None
                    else self.session.guided,
                    id="guided",
                )
            yield Static("", id="error")
            yield Button("Start the game", id="start", variant="primary")
            yield Static(
                Content.assemble(
                    ("Tab", "bold reverse"),
                    " next field  ",
                    ("← →", "bold reverse"),
                    " random or coverage  ",
                    ("Space", "bold reverse"),
                    " ticks a box\n",
                    ("Enter", "bold reverse"),
                    " starts the game  ",
                    ("ctrl+r", "bold reverse"),
                    " draws a new seed\n",
                    (
                        "The same seed replays the same game; a coverage game shows every "
                        "situation the robot must learn.",
                        "$foreground-muted",
                    ),
                ),
                id="hint",
            )
        # At 80 columns the keys of the form fill the footer; the palette is in the help.
        yield Footer(compact=True, show_command_palette=False)

    def on_mount(self) -> None:
        self.title = self.session.activity.title
        self.sub_title = "set up a game"

    def on_input_submitted(self) -> None:
        self.action_start()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "start":
            self.action_start()

    def action_reseed(self) -> None:
        """Draw a new random seed."""
        self.query_one("#seed", Input).value = str(new_seed())

    def action_start(self) -> None:
        """Check the form and start demonstrating."""
        try:
            settings = read_settings(
                self.query_one("#demonstrator", Input).value,
                self.query_one("#players", Input).value,
                self.query_one("#names", Input).value,
                self.query_one("#game", Choice).index == 1,
                self.query_one("#seed", Input).value,
                most=min(self.session.activity.max_players, MAX_PLAYERS),
            )
        except FacilitatorError as exc:
            self.query_one("#error", Static).update(Content.styled(str(exc), "bold $text-error"))
            return
        guided = self.query_one("#guided", TickBox).value
        self.app.start_demonstration(settings, guided)  # type: ignore[attr-defined]
