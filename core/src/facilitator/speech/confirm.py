"""The paper's confirmation step: a recognized command is proposed, then a yes or no decides.

:class:`ConfirmationFlow` is the API the teaching app calls. It takes what staff say
(:meth:`~ConfirmationFlow.hear`, a :class:`~facilitator.speech.results.SpeechResult`) or type
(:meth:`~ConfirmationFlow.type`: "y", "no", or a command's words), or a button press
(:meth:`~ConfirmationFlow.answer`), and answers with one event saying what happened and what
to show. Nothing reaches the simulator until the event is :class:`Accepted`.

- A command is *proposed*; a new command while one is waiting replaces it.
- "yes" accepts the waiting command, "no" drops it; with nothing waiting they change nothing.
- "undo" withdraws a waiting command. Spoken with nothing waiting, "undo" (take back the last
  step), "pause", "resume" and "new game" are *asked* as a command is proposed, and passed
  on to the app only after a "yes": a word heard in chatter or noise, or one word heard as
  another ("resume" as "undo"), then costs a "no" instead of an action nobody wanted. Typed
  (or keyed), they are certain and passed on at once.
- Speech that is not understood leaves what waits waiting.

:func:`answer_as_staff` plays results through a flow as a staff member answers it (yes to the
command they said, no to every other proposal) and tallies what was carried out: how the
benchmark and the tests measure the whole step rather than the recognizer alone.
"""

from collections.abc import Iterable
from typing import Annotated, Literal

from pydantic import Field, TypeAdapter

from facilitator.models import Command, FrozenModel
from facilitator.speech.grammar import CommandGrammar, Control, words_of
from facilitator.speech.results import SpeechResult

_YES = {("y",), ("yes",)}
_NO = {("n",), ("no",)}


class Proposed(FrozenModel):
    """A command waits for yes or no; ``replaced`` is the one it took the place of."""

    kind: Literal["proposed"] = "proposed"
    command: Command
    heard: str
    confidence: float
    prompt: str
    replaced: Command | None = None


class Asked(FrozenModel):
    """A spoken control word waits for yes or no before it is passed on."""

    kind: Literal["asked"] = "asked"
    control: Control
    heard: str
    confidence: float
    prompt: str


class Accepted(FrozenModel):
    """The waiting command was confirmed: send it to the simulator."""

    kind: Literal["accepted"] = "accepted"
    command: Command
    prompt: str


class Dropped(FrozenModel):
    """The waiting command was turned down (or withdrawn with "undo")."""

    kind: Literal["dropped"] = "dropped"
    command: Command
    prompt: str


class Declined(FrozenModel):
    """The control word asked about was turned down (or withdrawn with "undo")."""

    kind: Literal["declined"] = "declined"
    control: Control
    prompt: str


class Passed(FrozenModel):
    """A control word for the app itself: undo the last step, pause, resume, new game."""

    kind: Literal["control"] = "control"
    control: Control
    prompt: str


class NotUnderstood(FrozenModel):
    """What was heard or typed is no command; a waiting command keeps waiting."""

    kind: Literal["not_understood"] = "not_understood"
    heard: str
    prompt: str


class NothingWaiting(FrozenModel):
    """A yes or no came while no command was waiting."""

    kind: Literal["nothing_waiting"] = "nothing_waiting"
    control: Control
    prompt: str


FlowEvent = Annotated[
    Proposed | Asked | Accepted | Dropped | Declined | Passed | NotUnderstood | NothingWaiting,
    Field(discriminator="kind"),
]
#: Reads and writes flow events as JSON (for logs and the app's tests).
FLOW_EVENT = TypeAdapter(FlowEvent)

#: What each control word that acts does, in staff's words (for the question and messages).
CONTROL_TITLES: dict[Control, str] = {
    "undo": "Undo the last step",
    "pause": "Pause",
    "resume": "Resume",
    "new_game": "Start a new game",
}


class ConfirmationFlow:
    """Propose → yes/no, for one teaching session.

    ``pending`` is the command waiting for yes or no, ``asking`` the control word waiting;
    at most one of them is set.
    """

    def __init__(self, grammar: CommandGrammar) -> None:
        self.grammar = grammar
        self.pending: Command | None = None
        self.asking: Control | None = None

    def describe(self, command: Command) -> str:
        """A command in staff's words: the behavior's title, and the player's name."""
        title = self.grammar.repertoire.get(command.behavior).title
        if command.target is None:
            return title
        names = {p.id: p.name for p in self.grammar.players}
        return f"{title} → {names.get(command.target, command.target)}"

    def hear(self, result: SpeechResult) -> FlowEvent:
        """What a spoken utterance does to the flow."""
        if result.command is not None:
            return self._propose(result.command, result.text, result.confidence)
        if result.control is not None:
            # "undo" withdraws what waits; every other control word is asked, and takes the
            # place of what waits as a new command would.
            if result.control in ("yes", "no") or (result.control == "undo" and self._waiting):
                return self._control(result.control)
            return self._ask(result.control, result.text, result.confidence)
        heard = result.text or "…"
        return NotUnderstood(heard=result.text, prompt=f"Not understood: “{heard}”; say it again")

    def type(self, text: str) -> FlowEvent:
        """What a typed line does: "y"/"yes", "n"/"no", or a command or control word."""
        words = words_of(text)
        if words in _YES:
            return self._control("yes")
        if words in _NO:
            return self._control("no")
        meaning = self.grammar.interpret(text)
        if meaning is None:
            return NotUnderstood(heard=text, prompt=f"Not a command: “{text.strip()}”")
        if meaning.command is not None:
            return self._propose(meaning.command, " ".join(words), 1.0)
        assert meaning.control is not None
        return self._control(meaning.control)

    def answer(self, yes: bool) -> FlowEvent:
        """A yes or no from a button or key."""
        return self._control("yes" if yes else "no")

    @property
    def _waiting(self) -> bool:
        return self.pending is not None or self.asking is not None

    def _propose(self, command: Command, heard: str, confidence: float) -> Proposed:
        replaced, self.pending, self.asking = self.pending, command, None
        prompt = f"Heard “{heard}” → {self.describe(command)}. Send it? (yes / no)"
        return Proposed(
            command=command, heard=heard, confidence=confidence, prompt=prompt, replaced=replaced
        )

    def _ask(self, control: Control, heard: str, confidence: float) -> Asked:
        self.pending, self.asking = None, control
        prompt = f"Heard “{heard}” → {CONTROL_TITLES[control]}? (yes / no)"
        return Asked(control=control, heard=heard, confidence=confidence, prompt=prompt)

    def _control(self, control: Control) -> FlowEvent:
        pending, asking = self.pending, self.asking
        if control in ("yes", "no", "undo") and self._waiting:
            self.pending = self.asking = None
            if asking is not None:
                if control == "yes":
                    return Passed(control=asking, prompt=CONTROL_TITLES[asking])
                return Declined(control=asking, prompt=f"Not done: {CONTROL_TITLES[asking]}")
            assert pending is not None
            if control == "yes":
                return Accepted(command=pending, prompt=f"Sent: {self.describe(pending)}")
            return Dropped(command=pending, prompt=f"Dropped: {self.describe(pending)}")
        if control in ("yes", "no"):
            return NothingWaiting(control=control, prompt=f"“{control}”: nothing is waiting")
        return Passed(control=control, prompt=CONTROL_TITLES[control])


class Outcome(FrozenModel):
    """What the flow did with one thing staff said (a command, a control word, or chatter).

    ``waiting`` is the proposal that waited when it was said (what a "yes" or "no" answers),
    ``carried_out`` the commands sent to the simulator, ``dropped`` those turned down or
    withdrawn, ``acted`` the control words passed on to the app (undo, pause, resume, new
    game), ``proposals`` how many commands were proposed and control words asked, and
    ``declined`` how many of them staff turned down with a "no".
    """

    said: Command | Control | None = None
    waiting: Command | None = None
    carried_out: tuple[Command, ...] = ()
    dropped: tuple[Command, ...] = ()
    acted: tuple[Control, ...] = ()
    proposals: int = 0
    declined: int = 0

    @property
    def right(self) -> bool:
        """True when what was said was done: the command carried out, the waiting command
        sent for a "yes" and dropped for a "no", or the control word acted on."""
        if isinstance(self.said, Command):
            return self.said in self.carried_out
        if self.said == "yes" and self.waiting is not None:
            return self.waiting in self.carried_out
        if self.said == "no" and self.waiting is not None:
            return self.waiting in self.dropped and self.waiting not in self.carried_out
        return self.said is not None and self.said in self.acted

    @property
    def wrong(self) -> int:
        """Commands carried out and control words acted on that were not asked for."""
        asked = self.said if isinstance(self.said, Command) else None
        if self.said == "yes":
            asked = self.waiting
        return sum(c != asked for c in self.carried_out) + sum(c != self.said for c in self.acted)


def answer_as_staff(
    flow: ConfirmationFlow,
    results: Iterable[SpeechResult],
    said: Command | Control | None,
    *,
    waiting: Command | None = None,
) -> Outcome:
    """Feed ``results`` (one utterance after another) to ``flow`` and answer every proposal
    (and every control word asked) at once as staff would: yes when it is ``said`` (the first
    time), no otherwise.

    ``waiting`` is proposed first, as the command a spoken "yes" or "no" answers.
    """
    if waiting is not None:
        flow.type(" ".join(_sentence_of(flow.grammar, waiting)))
    carried: list[Command] = []
    dropped: list[Command] = []
    acted: list[Control] = []
    proposals = declined = 0
    for result in results:
        event = flow.hear(result)
        if isinstance(event, Proposed | Asked):
            proposals += 1
            asked = event.command if isinstance(event, Proposed) else event.control
            wanted = asked == said and said not in (*carried, *acted)
            event = flow.answer(wanted)
            declined += not wanted
        if isinstance(event, Accepted):
            carried.append(event.command)
        elif isinstance(event, Dropped):
            dropped.append(event.command)
        elif isinstance(event, Passed):
            acted.append(event.control)
    return Outcome(
        said=said,
        waiting=waiting,
        carried_out=tuple(carried),
        dropped=tuple(dropped),
        acted=tuple(acted),
        proposals=proposals,
        declined=declined,
    )


def _sentence_of(grammar: CommandGrammar, command: Command) -> tuple[str, ...]:
    """A sentence of ``grammar`` that means ``command``."""
    for words, meaning in grammar.sentences.items():
        if meaning.command == command:
            return words
    raise ValueError(f"no sentence of the grammar means {command}")
