"""Voice commands on the Demonstrate screen: listen in a worker, confirm with yes or no.

As in the paper, a recognized command is shown for staff to confirm before it is sent; the
speech package's :class:`~facilitator.speech.confirm.ConfirmationFlow` decides what each
utterance or answer does, and this mixin acts on its events. A heard command the activity
would ask about (it ends the game, or the room does not show its situation) says why in the
same yes/no question, so staff answer once.
"""

from typing import TYPE_CHECKING

from textual import work
from textual.content import Content
from textual.widgets import Static

from facilitator.errors import FacilitatorError
from facilitator.tui.screens.dialogs import ConfirmDialog
from facilitator.tui.voice import NoMicrophone

if TYPE_CHECKING:
    from textual.screen import Screen

    from facilitator.models import Command
    from facilitator.tui.demonstration import Demonstration
    from facilitator.tui.session import ActivitySession

    # To the type checker the mixin is the screen it is mixed into; at run time a plain class.
    _Host = Screen[None]
else:
    _Host = object


class VoiceCommands(_Host):
    """Mixin for the Demonstrate screen: Space listens, the flow's events become actions.

    The screen supplies ``session``, ``demo``, ``say``, ``give``, ``describe_command``,
    ``action_undo`` and ``action_new_game``.
    """

    if TYPE_CHECKING:
        session: ActivitySession
        demo: Demonstration

        def say(self, message: str, error: bool = False) -> None: ...
        def give(self, command: Command, *, confirmed: bool = False) -> bool: ...
        def describe_command(self, command: Command) -> str: ...
        def action_undo(self) -> None: ...
        def action_new_game(self) -> None: ...

    flow = None  # the speech confirmation flow, made on first use
    listening = False
    #: The heard command whose caution was already in its yes/no question.
    cautioned: "Command | None" = None

    def action_listen(self) -> None:
        """Listen for one spoken command (in a worker); a command is then confirmed y/n.

        Pressed again while listening, it stops listening.
        """
        voice = getattr(self.app, "voice", None)
        if voice is None:
            self.say("Voice is not available here; use the keys or type with /", error=True)
            return
        if self.listening:
            voice.stop()
            return
        self.listening = True
        indicator = self.query_one("#voice", Static)
        indicator.update(Content.styled(" ● listening… ", "bold reverse $text-error"))
        indicator.add_class("-listening")
        self._listen(voice, self.demo.observation.users)

    @work(thread=True, exclusive=True, group="voice")
    def _listen(self, voice, users) -> None:
        # Decoding holds the interpreter for long stretches; here it never blocks the screen.
        try:
            result = voice.listen(self.session.repertoire, users)
        except FacilitatorError as exc:
            self.app.call_from_thread(self._heard_error, exc)
            return
        self.app.call_from_thread(self._heard, result)

    def _heard_error(self, exc: FacilitatorError) -> None:
        self._stopped_listening()
        if isinstance(exc, NoMicrophone):  # the full reason is for whoever sets the computer up
            self.session.messages.add(f"microphone: {exc.detail}", "error")
        self.say(str(exc), error=True)

    def _heard(self, result) -> None:
        self._stopped_listening()
        self.voice_flow_event(self._flow().hear(result))

    def _stopped_listening(self) -> None:
        self.listening = False
        self.query_one("#voice", Static).remove_class("-listening")

    def _flow(self):
        """The propose → yes/no flow of the speech recognizer, for this game's players."""
        if self.flow is None:
            from facilitator.speech.confirm import ConfirmationFlow
            from facilitator.speech.grammar import CommandGrammar, players_of

            players = players_of(self.demo.observation.users)
            self.flow = ConfirmationFlow(CommandGrammar(self.session.repertoire, players))
        return self.flow

    def voice_flow_event(self, event) -> None:
        """Act on what the confirmation flow says: ask about a command or a control word, send
        it, drop it, or act on a control word confirmed (or typed)."""
        if event.kind == "proposed":
            caution = self.demo.caution(event.command)
            self.cautioned = event.command if caution is not None else None
            question = Content.assemble(
                "Heard ",
                (f"“{event.heard}”", "italic"),
                "\n→ ",
                (self.describe_command(event.command), "bold"),
                ("\n\n" + caution.reason) if caution is not None else "",
            )
            self.app.push_screen(
                ConfirmDialog(
                    caution.title if caution is not None else "Voice command",
                    question,
                    f"confidence {event.confidence:.0%} · send it? (Space: answer by voice)",
                    speak=True,
                ),
                self._confirmed,
            )
        elif event.kind == "asked":
            from facilitator.speech.confirm import CONTROL_TITLES

            self.app.push_screen(
                ConfirmDialog(
                    "Voice command",
                    Content.assemble(
                        "Heard ",
                        (f"“{event.heard}”", "italic"),
                        "\n→ ",
                        (CONTROL_TITLES[event.control], "bold"),
                    ),
                    f"confidence {event.confidence:.0%} · do it? (Space: answer by voice)",
                    speak=True,
                ),
                self._confirmed,
            )
        elif event.kind == "accepted":
            self.give(event.command, confirmed=event.command == self.cautioned)
            self.cautioned = None
        elif event.kind == "control":
            actions = {"undo": self.action_undo, "new_game": self.action_new_game}
            actions.get(event.control, lambda: self.say(event.prompt))()
        elif event.kind == "dropped":
            self.say(f"Dropped: {self.describe_command(event.command)}")
        elif event.kind == "declined":
            self.say(event.prompt)
        else:  # not understood, nothing waiting
            self.say(event.prompt, error=True)

    def _confirmed(self, answer: bool | None) -> None:
        if answer is None:  # staff chose to say yes or no
            self.action_listen()
        else:
            self.voice_flow_event(self._flow().answer(answer))
