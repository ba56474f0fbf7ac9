"""Pronunciations for the grammar's words, or one clear error naming the word and its source.

Every word comes from the acoustic model's pronunciation dictionary when it is there. A word
it lacks (an unusual resident's name, a plugin's made-up word) takes, in order: a
pronunciation given explicitly (``WORD=PHONES``, in the model's ARPAbet phones), then one
worked out by espeak-ng (the library bundled with facilitator, :mod:`facilitator.espeak`),
mapped from its IPA to the model's phones. Failing both, :func:`resolve` raises
:class:`~facilitator.errors.FacilitatorError` naming the word and the behavior or player that
uses it: a grammar word without a pronunciation could never be matched.
"""

from collections.abc import Callable, Mapping, Sequence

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

#: The accents every grammar word is also listened for in: espeak-ng voices whose phonemes
#: give each word its variants (American, British received pronunciation, southern British,
#: Lancashire, Scottish and Caribbean English). The benchmark keeps other accents (West
#: Midlands, New York) out of this list, to measure accents nobody derived a variant from.
ACCENTS = ("en-us", "en-gb-x-rp", "en", "en-gb-x-gbclan", "en-gb-scotland", "en-029")
#: Accents in which espeak-ng writes a flapped t or d ("better") as a tap; elsewhere a tap
#: is an r.
_FLAPPING = frozenset({"en-us", "en-us-nyc"})

# IPA as espeak-ng's English voices write it, matched longest symbol first. Long vowels and
# centring diphthongs are matched whole, before the length mark is dropped: Scottish and
# Lancashire "eː" is the vowel of "face", not of "bed"; the British "ɒ" of "John" is rounded
# (AO), unlike the American "ɑː" (AA) the model was trained on; a Caribbean "t̪" is the "th"
# it stands for, said as a stop.
_IPA = {
    "aɪ": "AY", "ɑɪ": "AY", "ʌɪ": "AY", "əɪ": "AY", "aʊ": "AW", "æʊ": "AW", "ʌʊ": "AW",
    "eɪ": "EY", "ɛɪ": "EY", "eː": "EY", "oʊ": "OW", "əʊ": "OW", "oː": "OW", "əu": "UW",
    "ɔɪ": "OY", "oɪ": "OY", "tʃ": "CH", "dʒ": "JH", "ɑː": "AA", "aː": "AA", "aa": "AA",
    "ɑə": "AA", "ɔː": "AO", "ɔə": "AO", "oə": "AO", "eə": "EH", "ɛə": "EH", "ɪə": "IY AH",
    "ʊə": "UH AH", "ɜː": "ER", "əː": "ER", "iː": "IY", "uː": "UW", "ʉː": "UW", "ɑ": "AA",
    "ɒ": "AO", "a": "AE", "æ": "AE", "ɐ": "AH", "ʌ": "AH", "ə": "AH", "ɚ": "ER", "ɝ": "ER",
    "ɜ": "ER", "ɛ": "EH", "e": "IY", "ɪ": "IH", "ᵻ": "IH", "i": "IY", "ɔ": "AO", "o": "OW",
    "ʊ": "UH", "u": "UW", "ʉ": "UW", "b": "B", "d": "D", "ð": "DH", "f": "F", "ɡ": "G",
    "g": "G", "ɣ": "G", "h": "HH", "j": "Y", "k": "K", "l": "L", "ɫ": "L", "ɬ": "L",
    "m": "M", "n": "N", "ŋ": "NG", "ɲ": "N Y", "p": "P", "ɹ": "R", "r": "R", "ʁ": "R",
    "ʀ": "R", "s": "S", "ʃ": "SH", "t": "T", "θ": "TH", "v": "V", "w": "W", "ʍ": "W",
    "x": "K", "z": "Z", "ʒ": "ZH", "ʔ": "T", "ç": "HH",
}  # fmt: skip
# Stress, ties, syllable and dental marks say nothing the model's phones can; a length mark
# left after the whole symbols above lengthens a vowel the phones cannot lengthen.
_IGNORED = set("ˈˌːˑ:\u200d\u0361\u0329\u032f\u032a-")
_LONGEST = max(len(k) for k in _IPA)
_VOWELS = frozenset(p for p in PHONES if p[0] in "AEIOU")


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


def ipa_to_phones(ipa: str, *, accent: str = "en-us") -> str | None:
    """ARPAbet phones for espeak-ng's IPA of one word as ``accent`` says it, or None if a
    symbol has no match."""
    text = "".join(c for c in ipa if c not in "\u200d\u0361" and not c.isspace())
    table = {**_IPA, "ɾ": "T" if accent in _FLAPPING else "R"}
    phones: list[str] = []
    stressed = False  # a stress mark stands before the syllable: its next vowel is stressed
    i = 0
    while i < len(text):
        if text[i] in "ˈˌ":
            stressed, i = True, i + 1
            continue
        for size in range(_LONGEST, 0, -1):
            piece = text[i : i + size]
            if len(piece) == size and piece in table:
                said = table[piece].split()
                if said[0] in _VOWELS:
                    # A short "e" (Scottish "mary", mˈere) is the vowel of "face" when stressed
                    # and of "happy" when not.
                    said = ["EY"] if piece == "e" and stressed else said
                    stressed = False
                phones += said
                i += size
                break
        else:
            if text[i] not in _IGNORED:
                return None
            i += 1
    # An r after an r-coloured vowel ("encourage", ɛŋkˈɜːɹɪdʒ) is already in the vowel.
    phones = [p for n, p in enumerate(phones) if not (p == "R" and n and phones[n - 1] == "ER")]
    return " ".join(phones) or None


def espeak_phones(word: str) -> str | None:
    """The pronunciation espeak-ng gives ``word`` (US English), or None if its IPA holds a
    sound the model's phones cannot express; a library that cannot load is one clear error."""
    return ipa_to_phones(espeak.phonemes(word, voice="en-us"))


def accent_phones(word: str, accents: Sequence[str] = ACCENTS) -> tuple[str, ...]:
    """``word`` as each of ``accents`` says it, in the model's phones: distinct, in the order
    of ``accents``, leaving out an accent whose IPA holds a sound the phones cannot express."""
    out: list[str] = []
    for accent in accents:
        phones = ipa_to_phones(espeak.phonemes(word, voice=accent), accent=accent)
        if phones is not None and phones not in out:
            out.append(phones)
    return tuple(out)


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
