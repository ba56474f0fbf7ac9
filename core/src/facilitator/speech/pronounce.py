"""Pronunciations for the grammar's words, or one clear error naming the word and its source.

Every word comes from the acoustic model's pronunciation dictionary when it is there. A word
it lacks (an unusual resident's name, a plugin's made-up word) takes, in order: a
pronunciation given explicitly (``WORD=PHONES``, in the model's ARPAbet phones), then one
worked out by espeak-ng (the library bundled with facilitator, :mod:`facilitator.espeak`),
mapped from its IPA to the model's phones. Failing both, :func:`resolve` raises
:class:`~facilitator.errors.FacilitatorError` naming the word and the behavior or player that
uses it: a grammar word without a pronunciation could never be matched.
"""

from collections.abc import Callable, Mapping

from facilitator import espeak
from facilitator.errors import FacilitatorError

#: The phones of the US English acoustic model (CMU ARPAbet, without stress marks).
PHONES = frozenset(
    [
        "AA",
        "AE",
        "AH",
        "AO",
        "AW",
        "AY",
        "B",
        "CH",
        "D",
        "DH",
        "EH",
        "ER",
        "EY",
        "F",
        "G",
        "HH",
        "IH",
        "IY",
        "JH",
        "K",
        "L",
        "M",
        "N",
        "NG",
        "OW",
        "OY",
        "P",
        "R",
        "S",
        "SH",
        "T",
        "TH",
        "UH",
        "UW",
        "V",
        "W",
        "Y",
        "Z",
        "ZH",
    ]
)

# IPA as espeak-ng writes it for US English, longest symbols first when matched.
_IPA = {
    "aɪ": "AY", "aʊ": "AW", "eɪ": "EY", "oʊ": "OW", "əʊ": "OW", "ɔɪ": "OY", "tʃ": "CH",
    "dʒ": "JH", "ɑː": "AA", "ɑ": "AA", "ɒ": "AA", "a": "AE", "æ": "AE", "ɐ": "AH",
    "ʌ": "AH", "ə": "AH", "ɚ": "ER", "ɝ": "ER", "ɜ": "ER", "ɛ": "EH", "e": "EH", "ɪ": "IH",
    "ᵻ": "IH", "i": "IY", "ɔ": "AO", "o": "OW", "ʊ": "UH", "u": "UW", "b": "B", "d": "D",
    "ð": "DH", "f": "F", "ɡ": "G", "g": "G", "h": "HH", "j": "Y", "k": "K", "l": "L",
    "ɫ": "L", "m": "M", "n": "N", "ŋ": "NG", "p": "P", "ɹ": "R", "r": "R", "ɾ": "T",
    "s": "S", "ʃ": "SH", "t": "T", "θ": "TH", "v": "V", "w": "W", "ʍ": "W", "x": "K",
    "z": "Z", "ʒ": "ZH", "ʔ": "T", "ç": "HH",
}  # fmt: skip
_IGNORED = set("ˈˌːˑ\u200d\u0361\u0329\u032f-")


def check_phones(word: str, phones: str) -> str:
    """``phones`` normalised (upper case, single spaces) if the model knows every phone."""
    normal = " ".join(phones.upper().split())
    unknown = sorted(set(normal.split()) - PHONES)
    if not normal or unknown:
        raise FacilitatorError(
            f"pronunciation of {word!r}: unknown phones {' '.join(unknown) or '(none given)'}; "
            f"use ARPAbet phones such as {' '.join(sorted(PHONES)[:8])} …"
        )
    return normal


def ipa_to_phones(ipa: str) -> str | None:
    """ARPAbet phones for espeak-ng's IPA of one word, or None if a symbol has no match."""
    text = "".join(c for c in ipa if c not in _IGNORED and not c.isspace())
    phones: list[str] = []
    i = 0
    while i < len(text):
        for size in (2, 1):
            piece = text[i : i + size]
            if len(piece) == size and piece in _IPA:
                phones.append(_IPA[piece])
                i += size
                break
        else:
            return None
    return " ".join(phones) or None


def espeak_phones(word: str) -> str | None:
    """The pronunciation espeak-ng gives ``word`` (US English), or None if its IPA holds a
    sound the model's phones cannot express; a library that cannot load is one clear error."""
    return ipa_to_phones(espeak.phonemes(word, voice="en-us"))


def resolve(
    words: Mapping[str, str],
    lookup: Callable[[str], str | None],
    *,
    given: Mapping[str, str] | None = None,
    guess: Callable[[str], str | None] | None = espeak_phones,
) -> dict[str, str]:
    """Pronunciations for the words ``lookup`` (the model dictionary) does not know.

    ``words`` maps each grammar word to where it comes from (for the error message); ``given``
    holds explicit pronunciations, which win even over the dictionary.
    """
    given = {w.lower(): check_phones(w, p) for w, p in (given or {}).items()}
    extra: dict[str, str] = {}
    for word, source in words.items():
        if word in given:
            extra[word] = given[word]
        elif lookup(word) is None:
            phones = guess(word) if guess is not None else None
            if phones is None:
                raise FacilitatorError(
                    f"{source}: the word {word!r} is not in the pronunciation dictionary; "
                    f'give it one (e.g. --pronounce {word}="..." in ARPAbet phones)'
                )
            extra[word] = check_phones(word, phones)
    return extra
