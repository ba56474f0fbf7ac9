"""The teaching app: pick an activity, demonstrate games, teach the robot, watch it facilitate.

The app itself only switches between screens and keeps the :class:`ActivitySession` they
share; each screen lives in :mod:`facilitator.tui.screens`. It also keeps the history of
every message shown (ctrl+l), offers every behavior and action in the command palette
(ctrl+p), with the voice profiles staff can listen with, and asks before ctrl+c quits.
"""

import gc
from collections.abc import Iterator
from functools import partial
from pathlib import Path
from typing import ClassVar

from textual import work
from textual.app import App
from textual.binding import Binding, BindingType
from textual.notifications import SeverityLevel
from textual.screen import ModalScreen, Screen

from facilitator.errors import FacilitatorError
from facilitator.plugins import PluginHost, default_host
from facilitator.tui.contrast import readable
from facilitator.tui.coverage import help_rows
from facilitator.tui.datafolder import ActivityFolder, Recording
from facilitator.tui.demonstration import SessionSettings
from facilitator.tui.screens.commandpalette import PaletteCommand, TeachingCommands
from facilitator.tui.screens.demonstrate import DemonstrateScreen
from facilitator.tui.screens.dialogs import ConfirmDialog, MessagesScreen
from facilitator.tui.screens.help import HelpScreen, behavior_rows, sections_for
from facilitator.tui.screens.picker import PickerScreen
from facilitator.tui.screens.setup import SetupScreen
from facilitator.tui.screens.teach import TeachScreen
from facilitator.tui.screens.watch import WatchScreen
from facilitator.tui.session import ActivitySession, MessageLog, StartOptions
from facilitator.tui.voice import VoiceInput


def _freeze_heap() -> None:
    """Collect once now, then keep the survivors out of later collections.

    A full collection walks every object made at start-up (Textual, pydantic, the plugin) and
    would stall a key press by about 0.1 s; frozen, they are skipped.
    """
    gc.collect()
    gc.freeze()


class TeachingApp(App[None]):
    """Staff demonstrate, teach and watch an installed activity."""

    CSS_PATH = "app.tcss"
    TITLE = "facilitator"
    # The palette lists the app's own commands only: behaviors, actions, screens.
    COMMANDS: ClassVar[set] = {TeachingCommands}
    COMMAND_PALETTE_BINDING = "ctrl+p"
    # Textual annotates these ``ClassVar[...] | None``, which type checkers read as instance
    # variables; they are class variables.
    HORIZONTAL_BREAKPOINTS: ClassVar[list[tuple[int, str]]] = [(0, "-narrow"), (110, "-wide")]  # type: ignore[misc]
    VERTICAL_BREAKPOINTS: ClassVar[list[tuple[int, str]]] = [(0, "-short"), (32, "-tall")]  # type: ignore[misc]
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("f1,question_mark", "help", "Help", tooltip="this list of keys"),
        Binding("f2", "show('demonstrate')", "Demonstrate", tooltip="Demonstrate: play a game"),
        Binding("f3", "show('teach')", "Teach", tooltip="Teach: learn from the games"),
        Binding("f4", "show('watch')", "Watch", tooltip="Watch: the robot on its own"),
        Binding(
            "ctrl+l",
            "messages",
            "Messages",
            show=False,
            tooltip="every message shown so far, newest last (type to filter)",
        ),
        Binding(
            "ctrl+p",
            "command_palette",
            "Commands",
            show=False,
            tooltip="find a behavior or an action by name (the command palette)",
        ),
        Binding("ctrl+q", "quit", "Quit", tooltip="quit (an unfinished game stays resumable)"),
    ]

    def __init__(
        self,
        activity: str | None = None,
        *,
        data_root: Path,
        options: StartOptions | None = None,
        voice: object | None = None,
        host: PluginHost | None = None,
    ) -> None:
        super().__init__()
        self.activity_name = activity
        self.data_root = Path(data_root)
        self.options = options or StartOptions()
        #: Listens for one spoken command; None when no voice input is available.
        self.voice = voice
        self.host = host or default_host()
        self.session: ActivitySession | None = None
        #: Every message shown, by any screen or notification: the history ctrl+l opens.
        self.messages = MessageLog()

    def get_css_variables(self) -> dict[str, str]:
        """The theme's variables, with text colours made readable on its background."""
        # Text colours with at least 4.5:1 contrast in light and dark themes alike.
        self.theme_variables = readable(super().get_css_variables())
        return self.theme_variables

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action != "show":
            return True
        # The screens of an activity are offered once an activity is open, and the footer
        # leaves out the key of the screen already shown.
        name = str(parameters[0]) if parameters else ""
        here = self.is_screen_installed(name) and self.get_screen(name) is self.screen
        return self.session is not None and not here

    def notify(
        self,
        message: str,
        *,
        title: str = "",
        severity: SeverityLevel = "information",
        timeout: float | None = None,
        markup: bool = True,
    ) -> None:
        """Show a notification, and keep it in the message history."""
        self.messages.add(message, "error" if severity == "error" else "note")
        super().notify(message, title=title, severity=severity, timeout=timeout, markup=markup)

    def on_mount(self) -> None:
        if self.activity_name is not None:
            self.open_activity(self.activity_name)
        else:
            self.push_screen(PickerScreen(self.host.activities()))

    # --- opening an activity ----------------------------------------------------------------

    def open_activity(self, name: str) -> None:
        """Make ``name`` the activity being taught; offer to resume an unfinished game."""
        activity = self.host.activity(name)
        folder = ActivityFolder(self.data_root, activity)
        session = ActivitySession(
            activity, folder, self.options, self.host.panels(), messages=self.messages
        )
        try:
            session.policy = folder.load_policy()
        except FacilitatorError as exc:
            self.notify(f"{exc}; learn the policy again in the Teach screen", severity="error")
        self.session = session
        for screen_name, screen in (("teach", TeachScreen), ("watch", WatchScreen)):
            if self.is_screen_installed(screen_name):
                self.uninstall_screen(screen_name)
            self.install_screen(screen(session), screen_name)
        unfinished = folder.unfinished()
        if unfinished:
            self._offer_resume(unfinished[-1])
        else:
            self.new_game()

    def _offer_resume(self, recording: Recording) -> None:
        """Show the unfinished game where it stopped, and ask whether to carry on with it."""
        assert self.session is not None
        header = recording.header
        assert header is not None
        try:
            self.session.resume(recording.path)
        except FacilitatorError as exc:
            self.notify(str(exc), severity="error", timeout=10)
            self.new_game()
            return
        self._show_demonstration(self.session)
        game = "coverage" if header.coverage else "random"
        self.push_screen(
            ConfirmDialog(
                "Unfinished demonstration",
                f"A {game} game by {header.demonstrator} (seed {header.seed}) stopped after "
                f"{recording.steps} steps, as shown behind. Resume it from step "
                f"{recording.steps + 1}?",
                f"{recording.path.name} · n sets up a new game; the file stays in the data folder",
            ),
            lambda yes: None if yes else self._decline_resume(),
        )

    def _decline_resume(self) -> None:
        assert self.session is not None
        self.session.close()
        self.session.demonstration = None
        self.new_game()

    def new_game(self) -> None:
        """Go to the set-up of a new game."""
        assert self.session is not None
        self._replace_top(SetupScreen(self.session))

    def start_demonstration(self, settings: SessionSettings, guided: bool) -> None:
        """Begin demonstrating a game set up with ``settings``."""
        assert self.session is not None
        self.session.start(settings, guided)
        self._show_demonstration(self.session)

    def _show_demonstration(self, session: ActivitySession) -> None:
        if self.is_screen_installed("demonstrate"):
            old = self.get_screen("demonstrate")
            if old not in self.screen_stack:
                self.uninstall_screen("demonstrate")
                old.remove()
        if not self.is_screen_installed("demonstrate"):
            self.install_screen(DemonstrateScreen(session), "demonstrate")
        self._replace_top("demonstrate")
        self.call_after_refresh(_freeze_heap)

    def _replace_top(self, screen, callback=None) -> None:
        """Show ``screen`` instead of the current one; a dialog (with ``callback``) goes on top."""
        main_on_top = len(self.screen_stack) > 1 and not isinstance(self.screen, ModalScreen)
        if callback is not None or not main_on_top:
            self.push_screen(screen, callback)
        else:
            self.switch_screen(screen)

    # --- moving around ----------------------------------------------------------------------

    def action_show(self, name: str) -> None:
        """Go to the Demonstrate, Teach or Watch screen."""
        if self.session is None or isinstance(self.screen, ModalScreen):
            return
        playing = self.session.demonstration is not None
        if name == "demonstrate" and not (playing and self.is_screen_installed("demonstrate")):
            if not isinstance(self.screen, SetupScreen):
                self.new_game()
            return
        self._replace_top(name)

    def action_help(self) -> None:
        """Show every key of the screen shown (its behaviors' on the Demonstrate screen)."""
        if isinstance(self.screen, HelpScreen):
            return
        behaviors = None
        if self.session is not None and isinstance(self.screen, DemonstrateScreen):
            behaviors = behavior_rows(self.session.repertoire, self.session.keys)
        room = isinstance(self.screen, DemonstrateScreen | WatchScreen)
        sections = sections_for(self.BINDINGS, self.screen, behaviors)
        if self.session is not None and room:
            # What the robot is judged on, next to the keys that teach it.
            rules = help_rows(self.session.activity)
            if rules:
                sections.insert(-1, ("The usual rules, checked in this order", rules))
        self.push_screen(HelpScreen(sections, room=room))

    def action_messages(self) -> None:
        """Show every message so far."""
        if not isinstance(self.screen, MessagesScreen):
            self.push_screen(MessagesScreen(self.messages))

    def action_help_quit(self) -> None:
        """Ctrl+C: ask, then quit (nothing is lost: every step is already on disk)."""
        if isinstance(self.screen, ConfirmDialog) and self.screen.title_text == "Quit?":
            return
        self.push_screen(
            ConfirmDialog(
                "Quit?",
                "Quit the teaching app?",
                "Every step is already on disk: an unfinished game can be resumed next time.",
            ),
            lambda yes: self.exit() if yes else None,
        )

    def palette_commands(self, screen: Screen) -> Iterator[PaletteCommand]:
        """The app's own commands for the palette opened over ``screen``: the other screens,
        the help, the messages."""
        if self.session is not None:
            for name, what in (
                ("demonstrate", "play a game"),
                ("teach", "learn from the games"),
                ("watch", "the robot on its own"),
            ):
                if not (self.is_screen_installed(name) and self.get_screen(name) is screen):
                    run = partial(self.action_show, name)
                    yield PaletteCommand(f"Go to {name.capitalize()}", what, run)
        yield from self._voice_commands()
        yield PaletteCommand("Keys", "F1 · every key, in words", self.action_help)
        yield PaletteCommand("Messages", "ctrl+l · every message shown", self.action_messages)
        yield PaletteCommand("Quit", "ctrl+q · an unfinished game stays resumable", self.exit)

    # --- the voice profile ------------------------------------------------------------------

    def _voice_commands(self) -> Iterator[PaletteCommand]:
        """A command per voice profile kept in the voices folder, and one for the standard
        model; listed unasked once there is a profile to choose."""
        voice = self.voice
        if not isinstance(voice, VoiceInput):
            return
        names = voice.profiles()
        choices: list[tuple[str, str, Path | None]] = [
            (name, f"listen with {name}'s voice profile", voice.voices / name) for name in names
        ]
        choices.append(("standard model", "listen with the model as shipped", None))
        for name, what, profile in choices:
            in_use = " · in use" if profile == voice.profile else ""
            run = partial(self.choose_voice, profile)
            yield PaletteCommand(f"Voice: {name}", what + in_use, run, discover=bool(names))

    def choose_voice(self, profile: Path | None) -> None:
        """Listen with the voice ``profile`` folder (None: the standard model) from the next
        spoken command on; one that cannot be loaded is a message, and the one in use stays."""
        session = self.session
        demo = session.demonstration if session is not None else None
        repertoire = session.repertoire if session is not None else None
        users = demo.observation.users if demo is not None else ()
        self._use_voice(profile, repertoire, users)

    @work(thread=True, group="voice-profile")
    def _use_voice(self, profile: Path | None, repertoire, users) -> None:
        # Building the recognizer takes a moment, and waits for a listening under way to end.
        voice = self.voice
        assert isinstance(voice, VoiceInput)
        try:
            voice.use(profile, repertoire, users)
        except FacilitatorError as exc:
            message = f"{exc}; still listening with {_heard_with(voice)}"
            self.call_from_thread(self.notify, message, severity="error", markup=False)
            return
        self.call_from_thread(self._voice_changed)

    def _voice_changed(self) -> None:
        assert isinstance(self.voice, VoiceInput)
        if self.is_screen_installed("demonstrate"):
            screen = self.get_screen("demonstrate")
            if isinstance(screen, DemonstrateScreen) and screen.is_mounted:
                screen.show_voice()
        self.notify(f"Listening with {_heard_with(self.voice)}", markup=False)

    def on_unmount(self) -> None:
        # Closing leaves an unfinished game resumable: every step is already on disk.
        if self.session is not None:
            self.session.close()


def _heard_with(voice: VoiceInput) -> str:
    """The model ``voice`` listens with, in staff words."""
    if voice.profile is None:
        return "the standard model"
    return f"{voice.profile_name}'s voice profile"
