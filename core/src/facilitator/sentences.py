"""Features said as parts of a sentence: "when the robot has not greeted the players".

A feature's description completes "if …" ("the robot has greeted the players", "numbers
called since the last joke"). A rule needs it said as it is and as it is not, and a count
with its bounds, so that a rule reads as staff would say it: "When the robot is at the front
of the room, no player asks for assistance and there are at least 15 numbers called since
the last joke". The words stay the activity's own; only the negation and the numbers are
added, by the plain English rules below.
"""

import math
from typing import Final

from facilitator.features import FeatureSpec

#: Verbs after which "not" goes straight in ("has not greeted", "is not at the front").
_AUXILIARIES: Final = frozenset(
    {"is", "are", "was", "were", "has", "have", "had", "will", "would", "should", "must", "may"}
)
#: Words that open a phrase inside the subject ("the card beside the robot shows …").
_PREPOSITIONS: Final = frozenset(
    {"beside", "to", "of", "in", "at", "on", "for", "with", "from", "near", "by", "behind"}
)
#: Words that open a noun phrase.
_DETERMINERS: Final = frozenset(
    {"the", "a", "an", "their", "its", "his", "her", "this", "that", "our", "your", "my"}
)
#: Subjects that take the plural verb ("they ask", so "they do not ask").
_PLURAL_PRONOUNS: Final = frozenset({"they", "we", "you", "i"})


def _base(verb: str) -> str:
    """The base form of a verb in the third person: shows → show, watches → watch."""
    if verb.endswith("ies") and len(verb) > 3:
        return verb[:-3] + "y"
    if verb.endswith(("shes", "ches", "sses", "xes", "zes", "oes")):
        return verb[:-2]
    return verb[:-1] if verb.endswith("s") else verb


def _verb_at(words: list[str]) -> int | None:
    """Where the subject's verb is in ``words``: after the subject and its phrases."""
    if words[0].lower() in _PLURAL_PRONOUNS:
        return 1 if len(words) > 1 else None
    i = 1
    while i < len(words):
        word = words[i].lower()
        if word in _AUXILIARIES or word == "can":
            return i
        if word in _PREPOSITIONS:
            i += 1
            if i < len(words) and words[i].lower() in _DETERMINERS:
                i += 1
            i += 1  # the phrase's noun
            continue
        previous = words[i - 1].lower()
        if (
            word.endswith("s")
            and not word.endswith("ss")
            and "'" not in word
            and previous not in _DETERMINERS
        ):
            return i
        i += 1
    return None


def negate(description: str) -> str:
    """``description`` said as not so.

    "a player asks" → "no player asks"; "every verse has been sung" → "not every verse has
    been sung"; "the robot has greeted the players" → "the robot has not greeted the players";
    "the card beside the robot shows bingo" → "the card beside the robot does not show bingo";
    "they ask for assistance" → "they do not ask for assistance".
    """
    words = description.split()
    if not words:
        return "not so"
    first = words[0].lower()
    if first in ("a", "an"):
        return " ".join(["no", *words[1:]])
    if first in ("every", "each", "all"):
        return f"not {description}"
    at = _verb_at(words)
    if at is None:
        return f"it is not so that {description}"
    verb = words[at]
    if verb.lower() == "can":
        return " ".join([*words[:at], "cannot", *words[at + 1 :]])
    if verb.lower() in _AUXILIARIES:
        return " ".join([*words[: at + 1], "not", *words[at + 1 :]])
    if first in _PLURAL_PRONOUNS or not verb.endswith("s"):
        return " ".join([*words[:at], "do not", verb, *words[at + 1 :]])
    return " ".join([*words[:at], "does not", _base(verb), *words[at + 1 :]])


def amount(low: float | None, high: float | None) -> str:
    """Bounds on a count in words: ``> 14.5`` is "at least 15", ``<= 0.5`` "none"."""
    least = None if low is None else math.floor(low) + 1
    most = None if high is None else math.floor(high)
    if least is not None and most is not None:
        return f"exactly {least}" if least == most else f"{least} to {most}"
    if least is not None:
        return f"at least {least}"
    if most is not None:
        return "none" if most <= 0 else f"at most {most}"
    return "any number"


def count_clause(spec: FeatureSpec, low: float | None, high: float | None) -> str:
    """A count with its bounds: "there are at least 15 numbers called since the last joke".

    A description that opens with a determiner or a pronoun names the count itself ("their
    place in the queue"), so the bound follows it: "their place in the queue … is at most 1".
    """
    said = amount(low, high)
    first = spec.description.split()[0].lower() if spec.description else ""
    if first in _DETERMINERS or first in _PLURAL_PRONOUNS or first in ("every", "each"):
        return f"{spec.description} is {said}"
    if said == "none":
        return f"there are no {spec.description}"
    return f"there are {said} {spec.description}"


def number_clause(spec: FeatureSpec, low: float | None, high: float | None) -> str:
    """Any other number with its bounds: "the volume is more than 3 and at most 7"."""
    parts = []
    if low is not None:
        parts.append(f"more than {low:g}")
    if high is not None:
        parts.append(f"at most {high:g}")
    return f"{spec.description} is {' and '.join(parts) or 'anything'}"


def flag_clause(spec: FeatureSpec, holds: bool) -> str:
    """A flag as it is (``holds``) or as it is not."""
    return spec.description if holds else negate(spec.description)


def unknown_clause(spec: FeatureSpec, unknown: bool) -> str:
    """Whether the robot can tell a feature at all (a card beside it, while at the front)."""
    if spec.kind == "flag":
        return f"the robot {'cannot' if unknown else 'can'} tell whether {spec.description}"
    return f"the robot {'cannot' if unknown else 'can'} tell {spec.description}"


def listed(clauses: list[str]) -> str:
    """``a, b and c``."""
    if len(clauses) <= 1:
        return "".join(clauses)
    return f"{', '.join(clauses[:-1])} and {clauses[-1]}"


def sentence(text: str) -> str:
    """``text`` with a capital letter and a full stop."""
    text = text.strip()
    if not text:
        return text
    return text[0].upper() + text[1:] + ("" if text.endswith((".", "!", "?")) else ".")
