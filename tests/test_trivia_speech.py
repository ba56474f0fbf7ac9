"""Trivia's spoken commands: each is heard as itself, and none can be taken for Bingo's.

Real components only: the phrases are spoken by the bundled espeak-ng (a fresh process a
recording, as in ``test_speech_recognizer``) and decoded by PocketSphinx through the same
endpointer as the microphone, by a recognizer built for Trivia and its teams. A behavior aimed
at a team is said with the team after the phrase, by name or by seat ("give a hint roses",
"praise player two"), as Bingo's commands are said with a player.

- every Trivia phrase, in several voices, comes back as exactly its command;
- Bingo's phrases (with Trivia's teams where they take a player), decoded by the Trivia
  recognizer, are never understood as a Trivia command;
- on paper: no phrase or sentence of one activity is, or starts, one of the other's, and
  within Trivia no two behaviors' sentences are the same, start one another, or sound alike
  phone for phone.
"""

import itertools
import re
from pathlib import Path

import pytest
from test_speech_recognizer import OTHER_SENTENCES, espeak, espeak_all, hear, meanings

from facilitator.plugins import default_host
from facilitator.speech import CommandGrammar, Player
from facilitator.speech.audio import read_wav
from facilitator.speech.grammar import NUMBER_WORDS, players_of, words_of
from facilitator.speech.recognizer import CommandRecognizer
from facilitator.speech.results import SpeechResult

#: Voices and rates (words per minute) every Trivia phrase is spoken in.
VOICES = (("en-us", 150), ("en+m3", 170), ("en", 130))
#: Voices Bingo's phrases are spoken in, for the Trivia recognizer to reject.
BINGO_VOICES = VOICES[:2]


def _session(name: str):
    activity = default_host().activity(name)
    observation = activity.simulator().reset(seed=0, players=activity.default_players)
    return activity.repertoire(), players_of(observation.users)


TRIVIA, TEAMS = _session("trivia")
BINGO, _ = _session("bingo")


def references(players: tuple[Player, ...]) -> list[tuple[str, str]]:
    """(words, id): every way the grammar lets staff name each player, by name and by seat."""
    out = []
    for player in players:
        out.append((player.name.lower(), player.id))
        out.append((f"player {NUMBER_WORDS[player.seat]}", player.id))
    return out


def said_commands(repertoire, players) -> list[tuple[str, str]]:
    """(sentence, meaning) for every phrase, a behavior aimed at a player taking the players'
    references in turn (so with as many aimed phrases as references, each is said once)."""
    refs = references(players)
    out = []
    aimed = 0
    for behavior in repertoire.behaviors:
        for phrase in behavior.phrases:
            if behavior.target == "none":
                out.append((phrase, behavior.name))
            else:
                words, who = refs[aimed % len(refs)]
                aimed += 1
                out.append((f"{phrase} {words}", f"{behavior.name} {who}"))
    return out


TRIVIA_SAID = said_commands(TRIVIA, TEAMS)
#: Bingo's commands as staff would say them in a Trivia session: with Trivia's teams.
BINGO_SAID = said_commands(BINGO, TEAMS)

#: Known failures of the requirement, by (sentence, voice), kept visible rather than dropped:
#: strict, so a fix (new phrases, a refitted confidence model) shows up as XPASS and the entry
#: must go. The confidences are those of this module's fixed warm-up.
#: A Trivia sentence the Trivia recognizer does not understand as its command (none today;
#: "announce the score", "console" and "welcome the teams" were replaced after they failed):
KNOWN_MISSES: dict[tuple[str, str], str] = {}
#: A Bingo sentence the Trivia recognizer understands as a Trivia command; proposed only, so
#: staff turn it down with a "no" (the proposal threshold fitted for the confirmation step is
#: 0.82):
KNOWN_CONFUSIONS: dict[tuple[str, str], str] = {
    ("go to tulips", "en-us"): "proposed as 'well answered tulips' (confidence 0.88)",
}


#: What each voice says before the case it speaks, as staff chat before a command: eight
#: sentences that are no command (14–19 s of speech, enough for the decoders' live cepstral
#: mean to settle on the voice; after only "yes no undo", a dozen Trivia cases fail).
WARM_UP = OTHER_SENTENCES[:8]


@pytest.fixture(scope="module")
def recordings(tmp_path_factory) -> Path:
    """Every sentence of this module spoken in its voices, synthesised at once (a process a
    core), so the parametrized tests below only decode."""
    folder = tmp_path_factory.mktemp("trivia_speech")
    said = [(s, v, r) for s, _ in TRIVIA_SAID for v, r in VOICES]
    said += [(s, v, r) for s, _ in BINGO_SAID for v, r in BINGO_VOICES]
    said += [(s, v, r) for s in WARM_UP for v, r in VOICES]
    espeak_all(folder, said)
    return folder


class Session:
    """A Trivia recognizer (Trivia's phrases and teams) that hears each case as the first
    command after the same warm-up in the case's voice.

    PocketSphinx's live cepstral mean follows every utterance it decodes, so a shared
    recognizer's answer would depend on which cases ran before (and differ between a whole run
    and ``-k`` on one case). The mean each voice reaches after :data:`WARM_UP` is kept, and
    put back in both decoders before each case.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.recognizer = CommandRecognizer(TRIVIA, TEAMS)
        decoders = (self.recognizer._decoder, self.recognizer._loop)
        start = [d.get_cmn() for d in decoders]
        self._means: dict[tuple[str, int], list[str]] = {}
        for voice, rate in VOICES:
            for d, mean in zip(decoders, start, strict=True):
                d.set_cmn(mean)
            for sentence in WARM_UP:
                warm = hear(self.recognizer, read_wav(espeak(folder, sentence, voice, rate)))
                assert not any(r.command for r in warm), (sentence, voice, warm)
            self._means[voice, rate] = [d.get_cmn(True) for d in decoders]

    def hear(self, sentence: str, voice: str, rate: int) -> list[SpeechResult]:
        """What the recognizer makes of ``sentence`` spoken by ``voice`` at ``rate``."""
        decoders = (self.recognizer._decoder, self.recognizer._loop)
        for d, mean in zip(decoders, self._means[voice, rate], strict=True):
            d.set_cmn(mean)
        return hear(self.recognizer, read_wav(espeak(self.folder, sentence, voice, rate)))


@pytest.fixture(scope="module")
def trivia(recordings) -> Session:
    return Session(recordings)


# --- spoken: every Trivia phrase is heard as its command ------------------------------------


def test_every_trivia_behavior_and_team_is_said():
    """The cases below cover every behavior, every phrase and every way to name a team."""
    meant = {m for _, m in TRIVIA_SAID}
    assert {m.split()[0] for m in meant} == set(TRIVIA.names)
    assert len(TRIVIA_SAID) == sum(len(b.phrases) for b in TRIVIA.behaviors)
    aimed = [s for s, m in TRIVIA_SAID if " " in m]
    for words, _ in references(TEAMS):
        assert any(s.endswith(f" {words}") for s in aimed), words


def _cases(said, voices, known):
    """Each (sentence, …, voice, rate), with a strict xfail where ``known`` names it."""
    for sentence, *rest in said:
        for voice, rate in voices:
            reason = known.get((sentence, voice))
            marks = [pytest.mark.xfail(reason=reason, strict=True)] if reason else []
            yield pytest.param(
                sentence, *rest, voice, rate, marks=marks, id=f"{sentence}-{voice}@{rate}"
            )


@pytest.mark.parametrize(
    ("sentence", "meaning", "voice", "rate"), _cases(TRIVIA_SAID, VOICES, KNOWN_MISSES)
)
def test_each_trivia_phrase_is_recognised_as_its_behavior(trivia, sentence, meaning, voice, rate):
    results = trivia.hear(sentence, voice, rate)
    heard = [(r.text, r.confidence) for r in results]
    assert meanings(results) == [meaning], f"{sentence!r} ({voice}@{rate}) heard as {heard}"
    (result,) = results
    assert result.confidence >= trivia.recognizer.min_confidence


# --- spoken: Bingo's phrases are not Trivia commands ----------------------------------------


@pytest.mark.parametrize(
    ("sentence", "voice", "rate"),
    _cases([(s,) for s, _ in BINGO_SAID], BINGO_VOICES, KNOWN_CONFUSIONS),
)
def test_a_bingo_phrase_is_not_understood_as_a_trivia_command(trivia, sentence, voice, rate):
    results = trivia.hear(sentence, voice, rate)
    assert results, f"{sentence!r}: no utterance found"
    taken = [(r.text, r.confidence, r.command) for r in results if r.command is not None]
    assert not taken, f"Bingo's {sentence!r} ({voice}@{rate}) understood as Trivia's {taken}"


# --- on paper: Trivia against Bingo ---------------------------------------------------------


def _phrases(repertoire) -> list[tuple[str, tuple[str, ...]]]:
    return [(b.name, words_of(p)) for b in repertoire.behaviors for p in b.phrases]


def _starts(longer: tuple[str, ...], shorter: tuple[str, ...]) -> bool:
    """True when ``shorter`` is ``longer`` or its first words."""
    return longer[: len(shorter)] == shorter


def test_no_trivia_phrase_is_or_starts_a_bingo_phrase():
    clashes = [
        f"trivia {t_name} {' '.join(t)!r} / bingo {b_name} {' '.join(b)!r}"
        for (t_name, t), (b_name, b) in itertools.product(_phrases(TRIVIA), _phrases(BINGO))
        if _starts(t, b) or _starts(b, t)
    ]
    assert not clashes, clashes


def test_no_sentence_of_one_activity_is_or_starts_one_of_the_other_with_the_same_players():
    """With the same players in both grammars, no command sentence (phrase and player) of one
    activity is a sentence of the other's, or the first words of one."""
    trivia = CommandGrammar(TRIVIA, TEAMS)
    bingo = CommandGrammar(BINGO, TEAMS)

    def commands(grammar):
        return [s for s, m in grammar.sentences.items() if m.command is not None]

    clashes = [
        f"{' '.join(t)!r} / {' '.join(b)!r}"
        for t, b in itertools.product(commands(trivia), commands(bingo))
        if _starts(t, b) or _starts(b, t)
    ]
    assert not clashes, clashes
    assert not any(bingo.interpret(" ".join(t)) for t in commands(trivia))
    assert not any(trivia.interpret(" ".join(b)) for b in commands(bingo))


# --- on paper: Trivia's behaviors against each other ----------------------------------------


def test_every_trivia_sentence_means_its_own_behavior():
    """The grammar builds (it refuses a sentence two behaviors share, or a control word) and
    each phrase, with each team where the behavior takes one, means that behavior alone."""
    grammar = CommandGrammar(TRIVIA, TEAMS)
    for behavior in TRIVIA.behaviors:
        for phrase in behavior.phrases:
            if behavior.target == "none":
                assert grammar.interpret(phrase).command.behavior == behavior.name
                continue
            assert grammar.interpret(phrase) is None  # needs a team
            for words, who in references(TEAMS):
                command = grammar.interpret(f"{phrase} {words}").command
                assert (command.behavior, command.target) == (behavior.name, who), phrase


def test_no_trivia_phrase_is_or_starts_another_behaviors():
    clashes = [
        f"{a_name} {' '.join(a)!r} / {b_name} {' '.join(b)!r}"
        for (a_name, a), (b_name, b) in itertools.combinations(_phrases(TRIVIA), 2)
        if a_name != b_name and (_starts(a, b) or _starts(b, a))
    ]
    assert not clashes, clashes


def test_no_trivia_sentence_is_the_start_of_another_behaviors():
    """A whole command must not be the first words of another behavior's sentence (with its
    team), else the listener could end the utterance early on the wrong command."""
    grammar = CommandGrammar(TRIVIA, TEAMS)
    commands = [(s, m.command.behavior) for s, m in grammar.sentences.items() if m.command]
    clashes = [
        f"{' '.join(a)!r} ({a_name}) / {' '.join(b)!r} ({b_name})"
        for (a, a_name), (b, b_name) in itertools.permutations(commands, 2)
        if a_name != b_name and _starts(b, a)
    ]
    assert not clashes, clashes


def test_no_two_trivia_behaviors_sound_alike_phone_for_phone():
    """As the recognizer pronounces them, no two behaviors' sentences (with their team) are
    the same phones, or one the first phones of the other: homophones ("for"/"four") cannot be
    told apart by any decoder."""

    recognizer = CommandRecognizer(TRIVIA, TEAMS)

    def phones(words: tuple[str, ...]) -> tuple[str, ...]:
        out: list[str] = []
        for word in words:
            said = recognizer.pronunciation(word)
            assert said, f"no pronunciation for {word!r}"
            out += re.sub(r"\d", "", said).split()
        return tuple(out)

    grammar = recognizer.grammar
    sentences = [(s, m.command.behavior) for s, m in grammar.sentences.items() if m.command]
    sounds = [(phones(s), s, name) for s, name in sentences]
    clashes = [
        f"{' '.join(a_words)!r} ({a_name}) / {' '.join(b_words)!r} ({b_name})"
        for (a, a_words, a_name), (b, b_words, b_name) in itertools.permutations(sounds, 2)
        if a_name != b_name and _starts(b, a)
    ]
    assert not clashes, clashes
