"""The Demonstrate screen: staff run a simulated game, command by command, and it is recorded.

Commands come by key (one per behavior; a behavior aimed at a player then asks which), by
typing a phrase with completion, or by voice (recognized in a worker thread and confirmed with
y/n, as in the paper). With guided teaching the screen proposes the next command from the
policy learned so far, and Enter accepts it.
"""

from typing import TYPE_CHECKING, ClassVar

from textual import events, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.content import Content
from textual.screen import Screen
from textual.suggester import SuggestFromList
from textual.widgets import Footer, Header, Input, Static
from textual.worker import get_current_worker

from facilitator.errors import FacilitatorError
from facilitator.models import Command
from facilitator.tui.commands import completions, parse
from facilitator.tui.demonstration import LogEntry
from facilitator.tui.guidance import learn_policy
from facilitator.tui.screens.dialogs import ConfirmDialog, suggested_target
from facilitator.tui.screens.voicing import VoiceCommands
from facilitator.tui.session import ActivitySession
from facilitator.tui.widgets.palette import BehaviorPalette
from facilitator.tui.widgets.panel import panel_for
from facilitator.tui.widgets.room import RoomView
from facilitator.tui.widgets.steplog import StepLog

if TYPE_CHECKING:
    from facilitator.models import Trajectory
    from facilitator.policy import Decision


def describe(command: Command, session: ActivitySession) -> str:
    """A command in words: its behavior's title and, if aimed, the player's name."""
    title = session.repertoire.get(command.behavior).title
    if command.target is None or session.demonstration is None:
        return title
    name = session.demonstration.observation.user(command.target).name
    return f"{title} → {name}"


class DemonstrateScreen(VoiceCommands, Screen[None]):
    """Demonstrate a game: the room, the activity's panel, the palette, the log of steps."""

    # No widget takes the keys: they go to the screen, where each behavior has its own.
    AUTO_FOCUS = ""
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "enter",
            "accept",
            "Accept",
            tooltip="accept the proposed command; while asked which player, the one suggested",
        ),
        Binding(
            "space",
            "listen",
            "Speak",
            tooltip="speak a command (the robot listens; press again to stop listening)",
        ),
        Binding(
            "slash",
            "type",
            "Type",
            show=False,
            tooltip="type a command: → takes the completion, Enter gives it",
        ),
        Binding("backspace,ctrl+z", "undo", "Undo", tooltip="undo the last step"),
        Binding("ctrl+s", "save", "Save", tooltip="save the game once it has ended"),
        Binding(
            "ctrl+n",
            "new_game",
            "New game",
            show=False,
            tooltip="set up a new game (an unfinished one can be resumed later)",
        ),
        Binding(
            "escape",
            "leave_input",
            "Back to keys",
            show=False,
            tooltip="cancel the choice of a player; leave the typing line",
        ),
    ]
    #: Keys the help lists that are not bindings: the player's number, the dialogs' answers.
    HELP_KEYS: ClassVar[list[tuple[str, str]]] = [
        ("1 … 9", "the player's number, when a behavior asks which player"),
        ("y / n", "answer a question (send a heard command, save the game, resume)"),
        ("Tab", "move to the activity's panel, to scroll it with ↑ ↓ (Esc comes back)"),
    ]

    def __init__(self, session: ActivitySession) -> None:
        super().__init__()
        self.session = session
        assert session.demonstration is not None
        self.demo = session.demonstration
        self.keys = {key: name for name, key in session.keys.items()}
        self.proposal: Decision | None = None
        self._generation = 0
        self._message: Content | None = None
        # The folder's other demonstrations, loaded once for live learning.
        self._others: list[Trajectory] | None = None
        self._offers: bool | None = None
        #: A behavior aimed at a player, waiting for the player's number.
        self.pending: str | None = None

    # --- layout -----------------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        s = self.session
        yield Header()
        with Horizontal(id="top"):
            room = RoomView(id="room")
            room.border_title = "Room · what the robot observes"
            yield room
            panel = panel_for(s.activity, s.panel_factories)
            panel.id = "panel"
            panel.border_title = s.activity.title
            yield panel
        with Horizontal(id="bottom"):
            with Vertical(id="palette-box") as box:
                box.border_title = "Behaviors · press a key"
                yield BehaviorPalette(s.repertoire, s.keys, id="palette")
            log = StepLog(id="log")
            log.border_title = "Steps"
            yield log
        with Horizontal(id="status"):
            yield Static(id="proposal")
            yield Static(id="voice")
        users = self.demo.observation.users
        yield Input(
            placeholder="/ to type a command, e.g. " + repr(completions(s.repertoire, users)[0]),
            suggester=SuggestFromList(completions(s.repertoire, users), case_sensitive=False),
            id="typed",
        )
        yield Footer(compact=True)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        # The footer offers Save only once the game is over.
        if action == "save":
            return self.demo.done and not self.demo.finished
        return True

    def _refresh_footer(self) -> None:
        # Rebuilding the footer costs a restyle, so only when what it offers changes.
        offers = self.demo.done and not self.demo.finished
        if offers != self._offers:
            self._offers = offers
            self.refresh_bindings()

    def on_mount(self) -> None:
        self.title = f"{self.session.activity.title} · Demonstrate"
        self._rewrite_log()
        self._refresh_view()
        self._update_proposal()
        if self.session.guidance.enabled and self.demo.steps:
            self._relearn()

    # --- giving commands --------------------------------------------------------------------

    def on_key(self, event: events.Key) -> None:
        if isinstance(self.focused, Input):
            return
        char = event.character or ""
        if self.pending is not None and char.isdigit():
            event.stop()
            self._pick_target(int(char))
            return
        name = self.keys.get(char)
        if name is not None:
            event.stop()
            self.choose(name)

    def choose(self, behavior: str) -> None:
        """Give ``behavior``; ask for its player first if it is aimed at one."""
        if self.demo.done:
            self.say("The game has ended: ctrl+s saves it, Backspace undoes the last step", True)
            return
        self.pending = None
        if self.session.repertoire.get(behavior).target == "user":
            self.pending = behavior
            self._show_message()
        else:
            self.give(Command(behavior=behavior))

    def _pick_target(self, seat: int) -> None:
        behavior = self.pending
        for user in self.demo.observation.users:
            if user.seat == seat - 1 and behavior is not None:
                self.pending = None
                self.give(Command(behavior=behavior, target=user.id))
                return
        self.say(f"No player {seat}; press 1 to {len(self.demo.observation.users)}", error=True)

    def give(self, command: Command) -> bool:
        """Record and perform ``command``; an impossible one leaves the game as it was."""
        proposal = self.proposal
        try:
            self.demo.give(command)
        except FacilitatorError as exc:
            self.say(str(exc), error=True)
            return False
        outcome = self.session.guidance.record(command, proposal)
        self._message = None
        if outcome == "corrected":
            self.say(f"Correction noted: {describe(command, self.session)}")
        self._append_log(self.demo.log[-1])
        self._after_step()
        if self.demo.done:
            self._offer_end()
        return True

    def _after_step(self) -> None:
        self.proposal = None
        self._refresh_view()
        self._update_proposal()
        if self.session.guidance.enabled:
            self._relearn()

    def action_accept(self) -> None:
        """Give the proposed command (or, while asking for a player, aim at the suggested one)."""
        if self.pending is not None:
            self._pick_target(suggested_target(self.demo.observation).seat + 1)
            return
        if self.proposal is None:
            self.say("No proposal yet: give the command with its key", error=True)
            return
        self.give(self.proposal.command)

    def action_undo(self) -> None:
        """Take back the last step."""
        try:
            step = self.demo.undo()
        except FacilitatorError as exc:
            self.say(str(exc), error=True)
            return
        self.session.guidance.undo()
        self._rewrite_log()
        self._after_step()
        self.say(f"Undone: step {step.index + 1}, {describe(step.command, self.session)}")

    def action_type(self) -> None:
        """Move to the command line to type a command."""
        self.query_one("#typed", Input).focus()

    def action_leave_input(self) -> None:
        """Back to giving commands by key; cancels a command still waiting for its player."""
        if self.pending is not None:
            self.pending = None
            self.say("Cancelled")
        self.set_focus(None)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.input.value = ""
        self.set_focus(None)
        if not event.value.strip():
            return
        try:
            parsed = parse(event.value, self.session.repertoire, self.demo.observation.users)
        except FacilitatorError as exc:
            self.say(str(exc), error=True)
            return
        command = parsed.command
        if command is None:
            self.choose(parsed.behavior.name)
        else:
            self.give(command)

    # --- guided teaching --------------------------------------------------------------------

    def _relearn(self) -> None:
        self._generation += 1
        self._learn(self._generation, self.demo.trajectory)

    @work(thread=True, exclusive=True, group="learn")
    def _learn(self, generation: int, current) -> None:
        if self._others is None:
            self._others = self.session.other_demonstrations()
        try:
            policy = learn_policy(self.session.activity, [*self._others, current])
        except FacilitatorError as exc:
            self.app.call_from_thread(self.say, f"Could not learn: {exc}", True)
            return
        if not get_current_worker().is_cancelled:
            self.app.call_from_thread(self._learned, generation, policy)

    def _learned(self, generation: int, policy) -> None:
        if generation != self._generation or policy is None:
            return
        self.session.guidance.policy = policy
        self._update_proposal()

    def _update_proposal(self) -> None:
        guidance = self.session.guidance
        self.proposal = guidance.propose(self.demo.observation)
        palette = self.query_one("#palette", BehaviorPalette)
        palette.propose(self.proposal.command.behavior if self.proposal else None)
        self.query_one("#palette-box").border_subtitle = (
            guidance.summary() if guidance.enabled else ""
        )
        self._refresh_footer()
        self._show_message()

    # --- the end of the game ----------------------------------------------------------------

    def _offer_end(self) -> None:
        steps = len(self.demo.steps)
        self.app.push_screen(
            ConfirmDialog(
                "The game has ended",
                f"The game ended after {steps} steps. Save this demonstration?",
                "n: not yet (Backspace undoes the last step; ctrl+s saves later)",
            ),
            lambda yes: self.action_save() if yes else self.say("Not saved yet: ctrl+s saves"),
        )

    def action_save(self) -> None:
        """Save the finished game as a complete demonstration."""
        if not self.demo.done:
            self.say("The game is not over yet; every step is already recorded", error=True)
            return
        try:
            trajectory = self.demo.finish()
        except FacilitatorError as exc:
            self.say(str(exc), error=True)
            return
        # Short enough for an 80-column status line; the Teach screen lists the file.
        self.say(f"Saved: {len(trajectory)} steps. F3 teaches the robot from it · ctrl+n new game")
        self._others = None

    def action_new_game(self) -> None:
        """Set up another game; this one stays resumable if unfinished."""
        self.app.new_game()  # type: ignore[attr-defined]

    # --- drawing ----------------------------------------------------------------------------

    def describe_command(self, command: Command) -> str:
        """``command`` in words, with the player's name."""
        return describe(command, self.session)

    def say(self, message: str, error: bool = False) -> None:
        """Show a one-line message in the status bar until the next step.

        A message too long for the line is also shown whole in a notification.
        """
        self._message = Content.styled(message, "bold $text-error" if error else "bold")
        self._show_message()
        if len(message) > self.query_one("#proposal", Static).size.width:
            self.app.notify(message, severity="error" if error else "information", timeout=8)

    def _show_message(self) -> None:
        target = self.query_one("#proposal", Static)
        self._refresh_footer()
        if self.pending is not None:
            users = self.demo.observation.users
            suggested = suggested_target(self.demo.observation)
            title = self.session.repertoire.get(self.pending).title
            target.update(
                Content.assemble(
                    (f"{title}: which player? ", "bold $text-primary"),
                    (f"1–{len(users)}", "bold reverse"),
                    " · ",
                    ("Enter", "bold reverse"),
                    f" {suggested.seat + 1} {suggested.name} · ",
                    ("Esc", "bold reverse"),
                    " cancel",
                ),
                layout=False,
            )
            return
        if self._message is not None:
            target.update(self._message, layout=False)
            return
        if self.proposal is None:
            hint = "Game over: ctrl+s saves it" if self.demo.done else "Give a command by its key"
            target.update(Content.styled(hint, "$foreground-muted"), layout=False)
            return
        p = self.proposal
        style = "bold $text-warning" if p.unsure else "bold $text-success"
        why = " (unsure: new situation)" if p.unseen else " (unsure)" if p.unsure else ""
        target.update(
            Content.assemble(
                "Proposed: ",
                (describe(p.command, self.session), style),
                (why, style),
                "  ",
                ("Enter", "bold reverse"),
                " accepts",
            ),
            layout=False,
        )

    def _refresh_view(self) -> None:
        demo = self.demo
        last = demo.observation.robot.last_command
        says = describe(last, self.session) if last else ""
        self.query_one("#room", RoomView).show(demo.observation, demo.world, says)
        self.query_one("#panel").show(demo.observation, demo.world)  # type: ignore[attr-defined]
        game = "coverage" if demo.settings.coverage else "random"
        sub_title = f"seed {demo.settings.seed} · {game} game" + (
            " · saved" if demo.finished else ""
        )
        if self.sub_title != sub_title:  # the header lays itself out again on each change
            self.sub_title = sub_title
        self.query_one("#log", StepLog).border_title = f"Steps · {len(demo.steps)}"
        self._refresh_footer()

    def _append_log(self, entry: LogEntry) -> None:
        parts = [
            Content.assemble(
                (f"{entry.index + 1:>3} ", "bold"), (describe(entry.command, self.session), "bold")
            )
        ]
        for event in entry.events:
            style = "italic" if event.kind == "speech" else "$foreground-muted"
            parts.append(Content.styled("    " + event.text, style))
        self.query_one("#log", StepLog).add(Content("\n").join(parts))

    def _rewrite_log(self) -> None:
        self.query_one("#log", StepLog).clear()
        for entry in self.demo.log[-200:]:
            self._append_log(entry)
