"""Accent pronunciations: every grammar word is also listened for as other accents say it.

The variants come from espeak-ng's phonemes for American, British (received pronunciation,
southern, Lancashire), Scottish and Caribbean voices, mapped to the model's phones by a map
that knows those accents' sounds. Checked here: the map on the sounds those accents use, that
every word of every installed activity gets a pronunciation from every accent, that the
recognizer listens for all of them (and for none of espeak-ng's where staff gave their own),
and, with real PocketSphinx on espeak-ng's accented voices, that sentences the dictionary's
American pronunciations alone mishear ("John" in Scots heard as "George", a Caribbean "Mary"
as "player three") are heard right with the variants.
"""

import numpy as np
import pytest
from test_speech_recognizer import OTHER_SENTENCES, espeak, espeak_all, hear

from facilitator import espeak as espeak_ng
from facilitator.speech import CommandGrammar, Player
from facilitator.speech.audio import read_wav
from facilitator.speech.pronounce import ACCENTS, accent_phones, ipa_to_phones
from facilitator.speech.recognizer import CommandRecognizer, RecognizerSettings

PLAYERS = (
    Player(id="p1", name="Mary", seat=0),
    Player(id="p2", name="John", seat=1),
    Player(id="p3", name="Ruth", seat=2),
    Player(id="p4", name="George", seat=3),
)

#: (sentence, voice) that the dictionary's pronunciations alone mishear (decoded as another
#: sentence of the grammar), found on Bingo's grammar with the players above.
MISHEARD = (
    ("go to mary", "en-gb-scotland"),
    ("go to john", "en-gb-scotland"),
    ("celebrate john", "en-gb-scotland"),
    ("encourage john", "en-gb-scotland"),
    ("mark numbers john", "en-gb-scotland"),
    ("remove markers john", "en-gb-scotland"),
    ("go to mary", "en-029+f3"),
    ("encourage mary", "en-029+f3"),
    ("mark numbers mary", "en-029+f3"),
    ("remove markers mary", "en-029+f3"),
)
#: What each voice says first, as staff chat before a command: PocketSphinx's live cepstral
#: mean follows every utterance, so each case is heard after the same warm-up in its voice.
WARM_UP = OTHER_SENTENCES[:4]
RATE = 150


@pytest.mark.parametrize(
    ("ipa", "accent", "phones"),
    [
        ("dʒˈɒn", "en-gb-x-rp", "JH AO N"),  # the rounded British "o" of John is not AA
        ("dʒˈɔːdʒ", "en-gb-x-rp", "JH AO JH"),  # George without its r
        ("rˈʉːθ", "en-gb-scotland", "R UW TH"),  # a Scottish r and "oo"
        ("plˈeːɜ", "en-gb-scotland", "P L EY ER"),  # the long "e" of "face"
        ("kˈaːrd", "en-gb-scotland", "K AA R D"),
        ("lˈa:st", "en-gb-scotland", "L AE S T"),  # the ":" espeak-ng writes here is dropped
        ("mˈere", "en-gb-scotland", "M EY R IY"),  # a short "e": "face" stressed, "happy" not
        ("t̪ɹˈiː", "en-029", "T R IY"),  # the Caribbean "th" said as a stop
        ("kˈɑəd", "en-029", "K AA D"),
        ("bˈɛɾɚ", "en-us", "B EH T ER"),  # an American flap is a t
        ("vˈɛɾi", "en-gb-scotland", "V EH R IY"),  # elsewhere a tap is an r
        ("ɛŋkˈɜːɹɪdʒ", "en-us", "EH NG K ER IH JH"),  # no r after an r-coloured vowel
    ],
)
def test_the_map_knows_the_accents_sounds(ipa, accent, phones):
    assert ipa_to_phones(ipa, accent=accent) == phones


def every_word_has_every_accents_pronunciation(activity, players=None) -> None:
    """No accent's IPA for any of the activity's grammar words (with ``players``, or its
    default session's) holds a sound the map cannot place."""
    if players is None:
        observation = activity.simulator().reset(seed=0, players=activity.default_players)
        players = [Player.from_user(u) for u in observation.users]
    grammar = CommandGrammar(activity.repertoire(), players)
    assert grammar.words
    for word in grammar.words:
        for accent in ACCENTS:
            ipa = espeak_ng.phonemes(word, voice=accent)
            assert ipa_to_phones(ipa, accent=accent), (word, accent, ipa)


def test_every_word_of_bingo_has_every_accents_pronunciation(bingo):
    every_word_has_every_accents_pronunciation(bingo)


def test_every_word_of_trivia_has_every_accents_pronunciation(trivia):
    every_word_has_every_accents_pronunciation(trivia)


def test_every_word_of_the_sing_along_has_every_accents_pronunciation(singalong):
    # Its simulator names players "Singer 1", which no grammar can say: named players here.
    every_word_has_every_accents_pronunciation(singalong, PLAYERS)


@pytest.fixture(scope="module")
def bingo_repertoire(bingo):
    return bingo.repertoire()


@pytest.fixture(scope="module")
def recognizers(bingo_repertoire):
    """Bingo's recognizer with the accents' variants, and one with the dictionary's alone;
    no thresholds, so what is compared is the sentence decoded."""
    settings = RecognizerSettings(min_confidence=0.0)
    return (
        CommandRecognizer(bingo_repertoire, PLAYERS, settings=settings),
        CommandRecognizer(bingo_repertoire, PLAYERS, settings=settings, accents=()),
    )


def test_the_recognizer_listens_for_every_word_in_every_accent(recognizers):
    with_accents, plain = recognizers
    for word in with_accents.grammar.words:
        heard = with_accents.pronunciations(word)
        assert set(accent_phones(word)) <= set(heard), word
        assert set(plain.pronunciations(word)) <= set(heard), word
    # "John" and "George" both: a variant for one alone pulls the other over to it.
    assert "JH AO N" in with_accents.pronunciations("john")
    assert "JH AO JH" in with_accents.pronunciations("george")
    assert "JH AO JH" not in plain.pronunciations("george")


def test_a_given_pronunciation_is_not_joined_by_espeaks_guesses(bingo_repertoire):
    """Staff's own pronunciation is heard beside the dictionary's, and no accent's."""
    players = (Player(id="a", name="Siobhan", seat=0),)
    given = {"siobhan": "SH AH V AO N"}
    recognizer = CommandRecognizer(bingo_repertoire, players, pronunciations=given)
    plain = CommandRecognizer(bingo_repertoire, players, pronunciations=given, accents=())
    heard = recognizer.pronunciations("siobhan")
    assert "SH AH V AO N" in heard and heard == plain.pronunciations("siobhan")
    assert set(accent_phones("siobhan")) - set(heard)  # espeak-ng's guesses were left out


@pytest.fixture(scope="module")
def misheard(tmp_path_factory):
    folder = tmp_path_factory.mktemp("accents")
    voices = sorted({voice for _, voice in MISHEARD})
    said = [(s, v, RATE) for s, v in MISHEARD] + [(s, v, RATE) for s in WARM_UP for v in voices]
    espeak_all(folder, said)
    return folder


class Warmed:
    """A recognizer that hears each case after :data:`WARM_UP` in the case's voice."""

    def __init__(self, recognizer: CommandRecognizer, folder) -> None:
        self.recognizer, self.folder = recognizer, folder
        decoders = (recognizer._decoder, recognizer._loop)
        start = [d.get_cmn() for d in decoders]
        self._means = {}
        for voice in sorted({voice for _, voice in MISHEARD}):
            for d, mean in zip(decoders, start, strict=True):
                d.set_cmn(mean)
            for sentence in WARM_UP:
                hear(recognizer, read_wav(espeak(folder, sentence, voice, RATE)))
            self._means[voice] = [d.get_cmn(True) for d in decoders]

    def heard(self, sentence: str, voice: str) -> list[str]:
        """The sentences decoded from ``sentence`` said by ``voice``."""
        decoders = (self.recognizer._decoder, self.recognizer._loop)
        for d, mean in zip(decoders, self._means[voice], strict=True):
            d.set_cmn(mean)
        samples = read_wav(espeak(self.folder, sentence, voice, RATE))
        return [r.text for r in hear(self.recognizer, np.asarray(samples))]


def test_accented_sentences_the_dictionary_mishears_are_heard_right_with_the_variants(
    recognizers, misheard
):
    with_accents, plain = (Warmed(r, misheard) for r in recognizers)
    wrong_without, wrong_with = [], []
    for sentence, voice in MISHEARD:
        if (heard := plain.heard(sentence, voice)) != [sentence]:
            wrong_without.append((sentence, voice, heard))
        if (heard := with_accents.heard(sentence, voice)) != [sentence]:
            wrong_with.append((sentence, voice, heard))
    assert not wrong_with, wrong_with
    # The cases are accent cases: the dictionary's pronunciations alone get them wrong.
    assert len(wrong_without) == len(MISHEARD), wrong_without
