"""Commands as staff enter them: a key per behavior, and typed phrases with a player.

Keys are chosen from each behavior's name so they are easy to remember (``g`` greeting,
``c`` call number); typed commands use the behavior's own phrases, the same words the speech
recognizer listens for, followed by a player where the behavior takes one ("go to Mary",
"go to player 3", "encourage p2"). :func:`describe` writes a command back in those words
("Go to Mary", "Celebrate → Ruth"), so what staff read is what they say.
"""

import re
import string
from collections.abc import Sequence
from dataclasses import dataclass

from facilitator.errors import FacilitatorError
from facilitator.models import Behavior, Command, Observation, Repertoire, UserObservation

#: Words skipped when a key is picked from a behavior's name.
_SMALL_WORDS = {"a", "an", "the", "to", "of", "from", "and", "at", "on", "in"}
#: Last words of a label after which a player's name reads on ("Go to Mary"); after any other
#: label an arrow joins them ("Celebrate → Mary").
_LEADS_TO_A_NAME = {"to", "for", "at", "with", "over", "visit", "towards"}
_NUMBER_WORDS = {
    "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
    "nine": 9, "ten": 10, "eleven": 11, "twelve": 12,
}  # fmt: skip


def assign_keys(repertoire: Repertoire, reserved: Sequence[str] = ()) -> dict[str, str]:
    """A distinct lower-case key for each behavior (digits once the letters run out)."""
    taken = set(reserved)
    keys: dict[str, str] = {}
    for behavior in repertoire.behaviors:
        parts = [p for p in behavior.name.split("_") if p not in _SMALL_WORDS] or [behavior.name]
        title = re.sub(r"[^a-z ]", "", behavior.title.lower())
        candidates = [p[0] for p in parts] + list(behavior.name.replace("_", ""))
        candidates += list(title.replace(" ", "")) + list(string.ascii_lowercase + "123456789")
        key = next(c for c in candidates if c not in taken)
        taken.add(key)
        keys[behavior.name] = key
    return keys


@dataclass(frozen=True)
class Parsed:
    """A typed or spoken command: the behavior, and the target if one was said."""

    behavior: Behavior
    target: str | None

    @property
    def command(self) -> Command | None:
        """The full command, or None while a needed player is still missing."""
        if self.behavior.target == "user" and self.target is None:
            return None
        return Command(behavior=self.behavior.name, target=self.target)


def _words(text: str) -> list[str]:
    return re.sub(r"[^a-z0-9 ]", " ", text.lower()).split()


def find_user(words: Sequence[str], users: Sequence[UserObservation]) -> UserObservation:
    """The player named by ``words``: a name, an id, a seat number, or "player three"."""
    said = " ".join(words)
    for user in users:
        if said in {" ".join(_words(user.name)), user.id.lower()}:
            return user
    number = said.removeprefix("player ").strip()
    seat = _NUMBER_WORDS.get(number) or (int(number) if number.isdigit() else None)
    if seat is not None:
        for user in users:
            if user.seat == seat - 1:
                return user
    known = ", ".join(f"{u.name} ({u.seat + 1})" for u in users)
    raise FacilitatorError(f"no player {said!r}; say a name or a number: {known}")


def parse(text: str, repertoire: Repertoire, users: Sequence[UserObservation]) -> Parsed:
    """The command ``text`` names; one clear error line when it names none."""
    words = _words(text)
    if not words:
        raise FacilitatorError("type a behavior, e.g. " + repr(repertoire.behaviors[0].phrases[0]))
    best: tuple[int, Behavior] | None = None
    for behavior in repertoire.behaviors:
        names = (behavior.label, behavior.name.replace("_", " "), behavior.title)
        for phrase in (*behavior.phrases, *names):
            said = _words(phrase)
            if words[: len(said)] == said and (best is None or len(said) > best[0]):
                best = (len(said), behavior)
    if best is None:
        raise FacilitatorError(
            f"{text.strip()!r} names no behavior; start with a phrase from the palette"
        )
    length, behavior = best
    rest = words[length:]
    if behavior.target == "none":
        if rest:
            raise FacilitatorError(
                f"{behavior.label} is not aimed at a player; drop {' '.join(rest)!r}"
            )
        return Parsed(behavior, None)
    if not rest:
        return Parsed(behavior, None)
    return Parsed(behavior, find_user(rest, users).id)


def completions(repertoire: Repertoire, users: Sequence[UserObservation]) -> list[str]:
    """Everything a person may type, for completion: each phrase, with each player's name."""
    out: list[str] = []
    for behavior in repertoire.behaviors:
        for phrase in behavior.phrases:
            if behavior.target == "user":
                out += [f"{phrase} {user.name}" for user in users]
            else:
                out.append(phrase)
    return out


def aimed(label: str, name: str) -> str:
    """A label and the player it is aimed at, as staff would say it: "Go to Mary"."""
    words = label.lower().split()
    joint = " " if words and words[-1] in _LEADS_TO_A_NAME else " → "
    return f"{label}{joint}{name}"


def describe(command: Command, repertoire: Repertoire, observation: Observation | None) -> str:
    """``command`` in staff words: its behavior's label and, if aimed, the player's name."""
    label = repertoire.get(command.behavior).label
    if command.target is None:
        return label
    name = command.target
    if observation is not None and command.target in observation.user_ids:
        name = observation.user(command.target).name
    return aimed(label, name)
