"""The Demonstrate screen: staff run a simulated game, command by command, and it is recorded.

Commands come by key (one per behavior; a behavior aimed at a player then asks which), by
typing a phrase with completion, by voice (recognized in a worker thread and confirmed with
y/n, as in the paper), or from the command palette (ctrl+p). With guided teaching the screen
proposes the next command from the policy learned so far, and Enter accepts it.

The line under the boxes always shows what Enter does now, key first ("Enter  Go to Ruth"),
then the latest message; notes about the game (a correction, an undo, a save) go into the
log of steps, and every message into the app's message history. A command that would end
the game, or that the activity's rules give only in a situation the room does not show, is
asked about first. The footer offers the keys of the mode the screen is in.
"""

from typing import TYPE_CHECKING, ClassVar

from textual import events
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.content import Content
from textual.screen import Screen
from textual.suggester import SuggestFromList
from textual.widgets import Footer, Header, Input, Static

from facilitator.errors import FacilitatorError
from facilitator.models import Command
from facilitator.tui.commands import completions, describe, parse
from facilitator.tui.demonstration import Caution, LogEntry
from facilitator.tui.screens.dialogs import ConfirmDialog, suggested_target
from facilitator.tui.screens.guiding import GuidedTeaching
from facilitator.tui.screens.voicing import VoiceCommands
from facilitator.tui.session import ActivitySession
from facilitator.tui.widgets.palette import BehaviorPalette
from facilitator.tui.widgets.panel import panel_for
from facilitator.tui.widgets.room import RoomView
from facilitator.tui.widgets.status import StatusLine
from facilitator.tui.widgets.steplog import StepLog

if TYPE_CHECKING:
    from facilitator.policy import Decision


class DemonstrateScreen(GuidedTeaching, VoiceCommands, Screen[None]):
    """Demonstrate a game: the room, the activity's panel, the palette, the log of steps."""

    # No widget takes the keys: they go to the screen, where each behavior has its own.
    AUTO_FOCUS = ""
    # Several keys do one thing in one mode and another in the next; check_action picks the
    # binding of the mode, and the footer shows only those.
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "1",
            "pick(1)",
            "Player",
            key_display="1–9",
            tooltip="the player's number, when a behavior asks which player",
        ),
        Binding("enter", "accept", "Accept", tooltip="give the proposed command"),
        Binding(
            "enter",
            "pick_suggested",
            "Suggested player",
            tooltip="while asked which player, the one suggested",
        ),
        Binding("escape", "cancel", "Cancel", tooltip="cancel the choice of a player"),
        Binding("escape", "leave_input", "Back to keys", tooltip="leave the typing line"),
        Binding("enter", "nothing_to_accept", show=False),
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
        Binding("ctrl+s", "save", "Save", tooltip="save the game once it has ended"),
        Binding("backspace,ctrl+z", "undo", "Undo", tooltip="undo the last step"),
        Binding("ctrl+y", "redo", "Redo", tooltip="redo the step undone last"),
        # Where the keys above do nothing now, these say why instead of staying silent.
        Binding("ctrl+s", "unavailable('save')", show=False),
        Binding("backspace,ctrl+z", "unavailable('undo')", show=False),
        Binding("ctrl+y", "unavailable('redo')", show=False),
        # ctrl+n always sets up a new game; the footer offers it once the game is saved.
        Binding(
            "ctrl+n",
            "next_game",
            "New game",
            tooltip="set up a new game (an unfinished one can be resumed later)",
        ),
        Binding(
            "ctrl+n",
            "new_game",
            "New game",
            show=False,
            tooltip="set up a new game (an unfinished one can be resumed later)",
        ),
    ]
    #: Keys the help lists that are not bindings: the dialogs' answers, the panel.
    HELP_KEYS: ClassVar[list[tuple[str, str]]] = [
        ("y / n", "answer a question (end the game, send a heard command, save, resume)"),
        ("Tab", "move to the activity's panel, to scroll it with ↑ ↓ (Esc comes back)"),
    ]

    def __init__(self, session: ActivitySession) -> None:
        super().__init__()
        self.session = session
        assert session.demonstration is not None
        self.demo = session.demonstration
        self.keys = {key: name for name, key in session.keys.items()}
        self.proposal: Decision | None = None
        self._mode: tuple[object, ...] = ()
        #: The latest message (text, is it an error), shown after the keys until the next step.
        self._message: tuple[str, bool] | None = None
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
        # The typing line takes the status line's place while staff type (Enter then gives
        # the typed command, not the proposal), so the room keeps every row it can.
        users = self.demo.observation.users
        example = completions(s.repertoire, users)[0]
        with Horizontal(id="status"):
            yield StatusLine(id="proposal")
            yield Input(
                placeholder=f"type a command, e.g. {example!r} · → completes · Esc back to keys",
                suggester=SuggestFromList(completions(s.repertoire, users), case_sensitive=False),
                id="typed",
            )
            yield Static(id="voice")
            yield Static(id="voice-profile")
        yield Footer(compact=True)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        typing = isinstance(self.focused, Input)
        picking = self.pending is not None
        demo = self.demo
        keys = not typing and not picking  # the keys go to the screen, not a question
        enabled = {
            "accept": self.proposal is not None and keys,
            "nothing_to_accept": self.proposal is None and keys,
            "pick": picking,
            "pick_suggested": picking,
            "cancel": picking,
            "leave_input": typing and not picking,
            "save": demo.done and not demo.finished,
            "undo": bool(demo.steps) and not demo.finished and not picking,
            "redo": demo.redoable is not None and not picking,
            "next_game": demo.finished,
            "listen": keys and not demo.done,
        }
        if action == "unavailable":
            return not enabled[str(parameters[0])]
        return enabled.get(action, True)

    def action_unavailable(self, what: str) -> None:
        """Say why ``what`` (save, undo, redo) cannot be done now."""
        demo = self.demo
        if what != "save" and self.pending is not None:
            reason = "First choose the player (Esc cancels)"
        elif what == "save":
            reason = "The game is not over yet; every step is already recorded"
        elif demo.finished:
            reason = "The game is saved; it can no longer be changed (ctrl+n: a new game)"
        elif what == "undo":
            reason = "Nothing to undo yet"
        else:
            reason = "Nothing to redo: ctrl+y gives again a step that was undone"
        self.say(reason, error=True)

    def _refresh_footer(self) -> None:
        # Rebuilding the footer costs a restyle, so only when the mode changes.
        demo = self.demo
        mode = (
            self.pending is not None,
            isinstance(self.focused, Input),
            self.proposal is not None,
            demo.done,
            demo.finished,
            bool(demo.steps),
            demo.redoable is not None,
        )
        if mode != self._mode:
            self._mode = mode
            self.refresh_bindings()

    def on_descendant_focus(self) -> None:
        self.query_one("#status").set_class(isinstance(self.focused, Input), "-typing")
        self._refresh_footer()

    def on_descendant_blur(self) -> None:
        self.query_one("#status").set_class(isinstance(self.focused, Input), "-typing")
        self._refresh_footer()

    def on_mount(self) -> None:
        self.title = f"{self.session.activity.title} · Demonstrate"
        self._rewrite_log()
        if self.demo.resumed:
            self.note(
                f"Resumed: the {self.demo.resumed} steps above were played before; "
                f"the game carries on from step {self.demo.resumed + 1}"
            )
        self._refresh_view()
        # Once more when the screen knows its size: the panel's layout follows the size classes.
        self.call_after_refresh(self._refresh_view)
        self._update_proposal()
        self.show_voice()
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
        elif char.isprintable() and char and event.key not in self.app.active_bindings:
            event.stop()
            self.say(self._unknown_key(char), error=True)

    def _unknown_key(self, char: str) -> str:
        if char.isdigit():
            return (
                f"{char} is a player's number: first press the key of a behavior aimed at a "
                "player, then the number"
            )
        return (
            f"{char!r} is not a key here: the Behaviors box lists the keys, F1 every key, "
            "ctrl+q quits"
        )

    def choose(self, behavior: str) -> None:
        """Give ``behavior``; ask for its player first if it is aimed at one."""
        if self.demo.done:
            self.say("The game has ended: ctrl+s saves it, Backspace undoes the last step", True)
            return
        self.pending = None
        self._message = None
        if self.session.repertoire.get(behavior).target == "user":
            self.pending = behavior
            self._show_status()
        else:
            self.give(Command(behavior=behavior))

    def action_pick(self, seat: int) -> None:
        """Aim the behavior waiting for a player at the one in ``seat`` (counted from 1)."""
        self._pick_target(seat)

    def _pick_target(self, seat: int) -> None:
        behavior = self.pending
        for user in self.demo.observation.users:
            if user.seat == seat - 1 and behavior is not None:
                self.pending = None
                self.give(Command(behavior=behavior, target=user.id))
                return
        self.say(f"No player {seat}; press 1 to {len(self.demo.observation.users)}", error=True)

    def give(self, command: Command, *, confirmed: bool = False) -> bool:
        """Record and perform ``command``; an impossible one leaves the game as it was.

        A command the activity asks about (it would end the game, or the room does not show
        its situation) is only given once staff answer yes, unless ``confirmed`` already.
        """
        if not confirmed:
            caution = self.demo.caution(command)
            if caution is not None:
                self._ask_first(caution, command)
                return False
        proposal = self.proposal
        redo = command == self.demo.redoable
        try:
            self.demo.give(command)
        except FacilitatorError as exc:
            self.say(str(exc), error=True)
            return False
        outcome = self.session.record(command, proposal)
        self._message = None
        notes = []
        if outcome == "corrected" and proposal is not None:
            proposed = self.describe_command(proposal.command)
            notes.append(f"✎ correction: the robot proposed {proposed}")
        if redo:
            notes.append("↷ redone")
        self._append_log(self.demo.log[-1], notes)
        self._after_step()
        if self.demo.done:
            self._offer_end()
        return True

    def _ask_first(self, caution: Caution, command: Command) -> None:
        said = self.describe_command(command)
        self._show_status()  # no longer asking which player: the question below asks now

        def answered(yes: bool | None) -> None:
            if yes:
                self.give(command, confirmed=True)
            else:
                self.say(f"Not given: {said}")

        question = Content.assemble(caution.reason, "\n\n", (caution.question, "bold"))
        self.app.push_screen(
            ConfirmDialog(caution.title, question, "y gives it · n gives nothing"), answered
        )

    def _after_step(self) -> None:
        self.proposal = None
        self._refresh_view()
        self._update_proposal()
        if self.session.guidance.enabled:
            self._relearn()

    def action_accept(self) -> None:
        """Give the proposed command."""
        if self.proposal is not None:
            self.give(self.proposal.command)

    def action_nothing_to_accept(self) -> None:
        """Say why Enter does nothing now."""
        if self.demo.done:
            self.say("The game has ended: ctrl+s saves it, Backspace undoes the last step", True)
        else:
            self.say("Nothing proposed yet: give the command with its key", error=True)

    def action_pick_suggested(self) -> None:
        """While asked which player, aim at the one suggested."""
        if self.pending is not None:
            self._pick_target(suggested_target(self.demo.observation).seat + 1)

    def action_cancel(self) -> None:
        """Cancel the command still waiting for its player."""
        if self.pending is not None:
            self.pending = None
            self.say("Cancelled")

    def action_undo(self) -> None:
        """Take back the last step."""
        try:
            step = self.demo.undo()
        except FacilitatorError as exc:
            self.say(str(exc), error=True)
            return
        self.session.undo()
        self._message = None  # what was said about the step undone no longer holds
        log = self.query_one("#log", StepLog)
        log.forget(step.index)
        said = self.describe_command(step.command)
        self.note(f"↶ undone: step {step.index + 1}, {said} · ctrl+y redoes it")
        self._after_step()

    def action_redo(self) -> None:
        """Give again the step undone last."""
        command = self.demo.redoable
        if command is None:
            self.say("Nothing to redo: ctrl+y gives again a step that was undone", error=True)
            return
        self.give(command, confirmed=True)

    def action_type(self) -> None:
        """Move to the command line to type a command."""
        self.query_one("#typed", Input).focus()

    def action_leave_input(self) -> None:
        """Back to giving commands by key."""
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
        self.session.finished()
        self.note(f"✓ saved: {len(trajectory)} steps · F3 teaches the robot from it")
        self._others = None
        self._refresh_view()
        self._show_status()

    def action_new_game(self) -> None:
        """Set up another game; this one stays resumable if unfinished."""
        self.app.new_game()  # type: ignore[attr-defined]

    def action_next_game(self) -> None:
        """Set up the next game, once this one is saved."""
        self.action_new_game()

    # --- drawing ----------------------------------------------------------------------------

    def describe_command(self, command: Command) -> str:
        """``command`` in staff words, with the player's name."""
        return describe(command, self.session.repertoire, self.demo.observation)

    def show_voice(self) -> None:
        """Show the voice profile the robot listens with ("voice: standard" for the model as
        shipped) beside the listening indicator; nothing where there is no voice input."""
        name = getattr(getattr(self.app, "voice", None), "profile_name", None)
        label = self.query_one("#voice-profile", Static)
        label.display = name is not None
        if name is not None:
            label.update(Content.styled(f"voice: {name}", "$foreground-muted"))

    def say(self, message: str, error: bool = False) -> None:
        """Show a message after the proposal until the next step; keep it in the history."""
        self.session.messages.add(message, "error" if error else "note")
        self._message = (message, error)
        self._show_status()

    def note(self, text: str) -> None:
        """Add a note about the game to the log of steps (and to the message history)."""
        self.session.messages.add(text)
        self.query_one("#log", StepLog).add(Content.styled(text, "italic $text-secondary"))

    def _show_status(self) -> None:
        self._refresh_footer()
        status = self.query_one("#proposal", StatusLine)
        message = self._message
        demo = self.demo
        if self.pending is not None:
            suggested = suggested_target(demo.observation)
            status.asking(
                self.session.repertoire.get(self.pending).label,
                len(demo.observation.users),
                f"{suggested.seat + 1} {suggested.name}",
                message,
            )
        elif demo.finished:
            status.saved(message)
        elif demo.done:
            status.ended(message)
        elif self.proposal is not None:
            p = self.proposal
            # A proposal says where it comes from (as you did, learned, the usual rule).
            why = getattr(p, "reason", "") or ("unsure" if p.unsure else "")
            status.proposing(self.describe_command(p.command), why, p.unsure, message)
        else:
            status.idle(self.session.guidance.enabled, message)

    def _refresh_view(self) -> None:
        demo = self.demo
        last = demo.observation.robot.last_command
        says = self.describe_command(last) if last else ""
        self.query_one("#room", RoomView).show(demo.observation, demo.world, says)
        self.query_one("#panel").show(demo.observation, demo.world)  # type: ignore[attr-defined]
        game = "coverage" if demo.settings.coverage else "random"
        # Where it carried on is in the log of steps; the title has room for the word only.
        resumed = " · resumed" if demo.resumed else ""
        saved = " · saved" if demo.finished else ""
        sub_title = f"seed {demo.settings.seed} · {game} game{resumed}{saved}"
        if self.sub_title != sub_title:  # the header lays itself out again on each change
            self.sub_title = sub_title
        self.query_one("#log", StepLog).border_title = f"Steps · {len(demo.steps)}"
        self._refresh_footer()

    def _append_log(self, entry: LogEntry, notes: list[str] | None = None) -> None:
        said = self.describe_command(entry.command)
        parts = [Content.assemble((f"{entry.index + 1:>3} ", "bold"), (said, "bold"))]
        for event in entry.events:
            style = "italic" if event.kind == "speech" else "$foreground-muted"
            parts.append(Content.styled("    " + event.text, style))
        for text in notes or ():
            self.session.messages.add(f"step {entry.index + 1}: {text}")
            parts.append(Content.styled("    " + text, "italic $text-secondary"))
        self.query_one("#log", StepLog).add(Content("\n").join(parts), key=entry.index)

    def _rewrite_log(self) -> None:
        self.query_one("#log", StepLog).clear()
        for entry in self.demo.log[-200:]:
            self._append_log(entry)
