"""What staff may say: an activity's phrases, the session's players and the control words.

:class:`CommandGrammar` turns a :class:`~facilitator.models.Repertoire` and the players of a
session into the finite set of sentences the recognizer listens for, each with its meaning (a
:class:`~facilitator.models.Command`, or a control word such as "yes" or "undo"), and writes
them as a JSGF grammar. A behavior whose ``target`` is ``"user"`` is said with a player after
its phrase: "go to Mary", "go to player three". The grammar knows no activity; it only reads
the repertoire it is given. Nothing here imports pocketsphinx.
"""

import re
import unicodedata
from collections.abc import Iterable, Sequence
from typing import Literal

from pydantic import Field

from facilitator.errors import FacilitatorError
from facilitator.models import Command, FrozenModel, Repertoire, UserObservation

#: The control words: confirmation (yes/no) and the few staff need while teaching.
Control = Literal["yes", "no", "undo", "pause", "resume", "new_game"]

#: How each control word is said.
CONTROL_PHRASES: dict[Control, tuple[str, ...]] = {
    "yes": ("yes",),
    "no": ("no",),
    "undo": ("undo",),
    "pause": ("pause",),
    "resume": ("resume",),
    "new_game": ("new game",),
}

#: Number words for "player one" ... "player twenty" (seat + 1, as players are numbered).
NUMBER_WORDS = (
    "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven",
    "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen", "eighteen",
    "nineteen", "twenty",
)  # fmt: skip

_WORD = re.compile(r"^[a-z]+(?:'[a-z]+)?$")


class Meaning(FrozenModel):
    """What a sentence asks for: a command, or a control word (exactly one of them)."""

    command: Command | None = None
    control: Control | None = None


class Player(FrozenModel):
    """A player as staff name them: by name (or first name) and as "player N" (N = seat + 1)."""

    id: str
    name: str
    seat: int = Field(ge=0)

    @classmethod
    def from_user(cls, user: UserObservation) -> "Player":
        """The player behind an observed user."""
        return cls(id=user.id, name=user.name, seat=user.seat)


def words_of(text: str) -> tuple[str, ...]:
    """``text`` as grammar words: lower case, accents dropped, apostrophes kept inside words."""
    plain = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode().lower()
    plain = re.sub(r"[-_/.,;:!?\"()]+", " ", plain)
    return tuple(w.strip("'") for w in plain.split() if w.strip("'"))


class CommandGrammar:
    """The sentences of one activity for one set of players, and what each one means.

    ``sources`` names where every word comes from, so a word the pronunciation dictionary
    lacks is reported with the behavior, player or control word that uses it.
    """

    def __init__(self, repertoire: Repertoire, players: Iterable[Player] = ()) -> None:
        self.repertoire = repertoire
        self.players = tuple(sorted(players, key=lambda p: p.seat))
        self.sources: dict[str, str] = {}
        self._references = self._player_references()
        self.sentences: dict[tuple[str, ...], Meaning] = {}
        self._rules: list[tuple[str, list[tuple[str, ...]], bool]] = []
        self._add_behaviors()
        self._add_controls()
        self._prefixes = {s[:n] for s in self.sentences for n in range(1, len(s))}

    # --- building -------------------------------------------------------------------------

    def _note(self, words: Sequence[str], source: str) -> None:
        for word in words:
            if not _WORD.match(word):
                raise FacilitatorError(
                    f"{source}: the word {word!r} cannot be spoken in a grammar; use letters "
                    "only (write numbers as words)"
                )
            self.sources.setdefault(word, source)

    def _player_references(self) -> dict[tuple[str, ...], str]:
        seats = [p.seat for p in self.players]
        ids = [p.id for p in self.players]
        if len(set(seats)) != len(seats) or len(set(ids)) != len(ids):
            raise FacilitatorError("two players share a seat or an id; each needs their own")
        refs: dict[tuple[str, ...], list[str]] = {}
        for player in self.players:
            source = f"player {player.name!r} (id {player.id})"
            # "Singer 2" is said "singer two": numbers in a name are read as words.
            full = tuple(
                NUMBER_WORDS[int(w) - 1] if w.isdigit() and 1 <= int(w) <= len(NUMBER_WORDS) else w
                for w in words_of(player.name)
            )
            if not full:
                raise FacilitatorError(f"{source}: the name has no letters a grammar can use")
            self._note(full, source)
            said = {full, full[:1]}
            if player.seat < len(NUMBER_WORDS):
                said.add(("player", NUMBER_WORDS[player.seat]))
                self._note(("player", NUMBER_WORDS[player.seat]), source)
            for ref in said:
                refs.setdefault(ref, []).append(player.id)
        # A name two players share ("Mary" for Mary Smith and Mary Jones) names neither.
        return {ref: who[0] for ref, who in refs.items() if len(set(who)) == 1}

    def _add(self, words: tuple[str, ...], meaning: Meaning, source: str) -> None:
        if words in self.sentences:
            raise FacilitatorError(
                f"{source}: {' '.join(words)!r} would also mean {self._describe(words)}; "
                "give one of them another phrase"
            )
        self.sentences[words] = meaning

    def _describe(self, words: tuple[str, ...]) -> str:
        meaning = self.sentences[words]
        if meaning.command is not None:
            return f"behavior {meaning.command.behavior!r}"
        return f"the control word {meaning.control!r}"

    def _add_behaviors(self) -> None:
        for behavior in self.repertoire.behaviors:
            phrases: list[tuple[str, ...]] = []
            for phrase in behavior.phrases:
                source = f"behavior {behavior.name!r} (phrase {phrase!r})"
                words = words_of(phrase)
                self._note(words, source)
                phrases.append(words)
                if behavior.target == "none":
                    self._add(words, Meaning(command=Command(behavior=behavior.name)), source)
                    continue
                for ref, user_id in self._references.items():
                    command = Command(behavior=behavior.name, target=user_id)
                    self._add(words + ref, Meaning(command=command), source)
            # A behavior aimed at a player cannot be said while there are no players.
            if behavior.target == "none" or self._references:
                self._rules.append((f"b_{behavior.name}", phrases, behavior.target == "user"))

    def _add_controls(self) -> None:
        for control, phrases in CONTROL_PHRASES.items():
            for phrase in phrases:
                source = f"control word {control!r}"
                words = words_of(phrase)
                self._note(words, source)
                self._add(words, Meaning(control=control), source)

    # --- reading --------------------------------------------------------------------------

    @property
    def words(self) -> tuple[str, ...]:
        """Every word of the grammar, sorted."""
        return tuple(sorted(self.sources))

    def interpret(self, text: str) -> Meaning | None:
        """The meaning of a whole sentence, or None when it is not one of the grammar's."""
        return self.sentences.get(words_of(text))

    def extendable(self, text: str) -> bool:
        """True when ``text`` is the start of a longer sentence ("go to" of "go to the front")."""
        return words_of(text) in self._prefixes

    def jsgf(self, name: str = "facilitator") -> str:
        """The grammar in JSGF, top rule ``<utterance>``."""
        lines = ["#JSGF V1.0;", "", f"grammar {name};", ""]
        lines.append("public <utterance> = <command> | <control>;")
        lines.append("<command> = " + " | ".join(f"<{rule}>" for rule, _, _ in self._rules) + ";")
        for rule, phrases, aimed in self._rules:
            body = " | ".join(" ".join(p) for p in phrases)
            lines.append(f"<{rule}> = ({body}) <player>;" if aimed else f"<{rule}> = {body};")
        if self._references:
            refs = " | ".join(" ".join(r) for r in sorted(self._references))
            lines.append(f"<player> = {refs};")
        controls = " | ".join(" ".join(words_of(p)) for ps in CONTROL_PHRASES.values() for p in ps)
        lines.append(f"<control> = {controls};")
        return "\n".join(lines) + "\n"


def players_of(users: Iterable[UserObservation]) -> tuple[Player, ...]:
    """The players of a session, from the observed users."""
    return tuple(Player.from_user(u) for u in users)
