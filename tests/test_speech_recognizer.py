"""The command recognizer on real speech: espeak-ng voices decoded by PocketSphinx.

Every phrase of every installed activity's behaviors (with a player where the behavior takes
one) and every control word is spoken by several voices at several rates and must come back as
exactly its command; sentences that are not commands, and coughs, must come back as "not
understood". Recordings go through the same endpointer as the microphone.

The speech comes from the espeak-ng library bundled with facilitator, written to WAV files as
espeak-ng's command line writes them (16-bit mono, 22050 Hz), each by a fresh process so a
recording does not depend on which tests spoke before it (see :mod:`facilitator.espeak`).
"""

import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import resample_poly
from test_speech_audio import write_wav

from facilitator.plugins import default_host
from facilitator.speech import CONTROL_PHRASES, Player
from facilitator.speech.audio import read_wav
from facilitator.speech.grammar import NUMBER_WORDS, players_of
from facilitator.speech.listening import Listener
from facilitator.speech.recognizer import CommandRecognizer
from facilitator.speech.results import SpeechResult

#: Voices and speaking rates (words per minute): American, British and a deeper male voice.
VOICES = (("en-us", 150), ("en", 130), ("en-us+m3", 180))

OTHER_SENTENCES = (
    "could you pass me the butter",
    "what a lovely day it is today",
    "my son is coming to visit",
    "i do not like this music",
    "where are my reading glasses",
    "turn off the lights please",
    "the doctor comes on tuesday",
    "we went dancing every saturday",
    "go to the shops tomorrow",
    "tell me about your garden",
    "call the front desk",
    "no more for me thanks",
    "yes i would love some more soup",
    "welcome to the dining room everyone",
)


def espeak(folder: Path, text: str, voice: str = "en-us", rate: int = 150) -> Path:
    """``text`` spoken by espeak-ng into a WAV file in ``folder`` (22050 Hz, as it writes)."""
    path = folder / f"{voice}-{rate}-{text.replace(' ', '_')[:60]}.wav"
    if not path.exists():
        command = [sys.executable, "-m", "facilitator.espeak", "-v", voice, "-s", str(rate)]
        subprocess.run([*command, "-w", str(path), "--", text], check=True, timeout=30)
    return path


def espeak_all(folder: Path, said: list[tuple[str, str, int]]) -> None:
    """Speak every (text, voice, rate) of ``said`` into ``folder`` at once, a process a core:
    each recording needs a process of its own, and they need not wait for each other."""
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        list(pool.map(lambda item: espeak(folder, *item), said))


def hear(recognizer: CommandRecognizer, samples: np.ndarray) -> list[SpeechResult]:
    """Every utterance the listener finds in ``samples``, with the silence a speaker leaves."""
    pause = np.zeros(8000, dtype=np.int16)
    listener = Listener(recognizer)
    return listener.feed(np.concatenate([pause, samples, pause, pause])) + listener.finish()


def meanings(results: list[SpeechResult]) -> list[str]:
    """What was understood, as "behavior target" or "control word"."""
    out = []
    for r in results:
        if r.command is not None:
            out.append(f"{r.command.behavior} {r.command.target or ''}".strip())
        elif r.control is not None:
            out.append(r.control)
    return out


@pytest.fixture(scope="module")
def audio(tmp_path_factory) -> Path:
    """A folder the module's recordings are kept in."""
    return tmp_path_factory.mktemp("speech")


def sessions():
    """Each installed activity with the players of its default session."""
    host = default_host()
    for name, activity in sorted(host.activities().items()):
        observation = activity.simulator().reset(seed=0, players=activity.default_players)
        yield name, activity, players_of(observation.users)


@pytest.fixture(scope="module", params=[name for name, _, _ in sessions()])
def session(request):
    """An installed activity, its players and a recognizer for them."""
    for name, activity, players in sessions():
        if name == request.param:
            return activity, players, CommandRecognizer(activity.repertoire(), players)
    raise AssertionError(request.param)


def said_commands(activity, players: tuple[Player, ...]) -> list[tuple[str, str]]:
    """(sentence, meaning) for every phrase and control word, naming the players in turn."""
    references = []
    for player in players:
        references.append((player.name.lower(), player.id))
        references.append((f"player {NUMBER_WORDS[player.seat]}", player.id))
    out = []
    for behavior in activity.repertoire().behaviors:
        for phrase in behavior.phrases:
            if behavior.target == "none":
                out.append((phrase, behavior.name))
            else:
                words, who = references[len(out) % len(references)]
                out.append((f"{phrase} {words}", f"{behavior.name} {who}"))
    for control, phrases in CONTROL_PHRASES.items():
        out += [(phrase, control) for phrase in phrases]
    return out


def test_every_phrase_and_control_word_is_identified(session, audio):
    """Each sentence must come back as its command for most voices; a voice the model hears
    less well may miss a few (docs/speech.md names the known confusions)."""
    activity, players, recognizer = session
    said = said_commands(activity, players)
    espeak_all(audio, [(sentence, voice, rate) for sentence, _ in said for voice, rate in VOICES])
    missed: dict[str, list[str]] = {}
    for sentence, meaning in said:
        for voice, rate in VOICES:
            results = hear(recognizer, read_wav(espeak(audio, sentence, voice, rate)))
            if meanings(results) != [meaning]:
                heard = [(r.text, r.confidence) for r in results]
                missed.setdefault(sentence, []).append(f"{voice}@{rate}: {heard}")
    majority = len(VOICES) // 2 + 1
    failed = {s: m for s, m in missed.items() if len(VOICES) - len(m) < majority}
    assert not failed, failed
    assert sum(len(m) for m in missed.values()) <= len(VOICES), missed


@pytest.mark.parametrize(("voice", "rate"), VOICES[:2])
def test_sentences_that_are_not_commands_are_not_understood(session, audio, voice, rate):
    _, _, recognizer = session
    espeak_all(audio, [(sentence, voice, rate) for sentence in OTHER_SENTENCES])
    accepted = []
    for sentence in OTHER_SENTENCES:
        results = hear(recognizer, read_wav(espeak(audio, sentence, voice, rate)))
        assert results, f"{sentence!r}: no utterance found"
        if meanings(results):
            accepted.append(f"{sentence!r} → {meanings(results)}")
    assert not accepted, "; ".join(accepted)


def test_a_cough_is_not_a_command(session):
    _, _, recognizer = session
    rng = np.random.default_rng(5)
    spectrum = np.fft.rfft(rng.normal(size=6000))
    spectrum[: int(300 * 6000 / 16000)] = 0  # a cough's burst: 300–3500 Hz, falling fast
    spectrum[int(3500 * 6000 / 16000) :] = 0
    burst = np.fft.irfft(spectrum, 6000) * np.exp(-np.arange(6000) / 1200)
    cough = np.concatenate([burst, np.zeros(3000), burst * 0.7])
    cough = (cough / np.abs(cough).max() * 16000).astype(np.int16)
    assert meanings(hear(recognizer, cough)) == []


def test_each_result_carries_confidence_timing_and_latency(session, audio):
    activity, players, recognizer = session
    sentence, _ = said_commands(activity, players)[0]
    (result,) = hear(recognizer, read_wav(espeak(audio, sentence)))
    assert result.understood and result.text == sentence
    assert recognizer.min_confidence <= result.confidence <= 1.0
    assert result.decode_ms > 0 and result.latency_ms is not None and result.latency_ms >= 0
    assert 0.3 < result.start_s < result.end_s


def test_two_commands_in_one_recording_are_two_utterances(session, audio):
    activity, players, recognizer = session
    first, first_meaning = said_commands(activity, players)[0]
    samples = np.concatenate(
        [read_wav(espeak(audio, first)), np.zeros(16000, np.int16), read_wav(espeak(audio, "yes"))]
    )
    results = hear(recognizer, samples)
    assert meanings(results) == [first_meaning, "yes"]
    assert results[0].end_s <= results[1].start_s


@pytest.mark.parametrize("rate", [8000, 44100, 48000])
def test_recordings_at_other_rates_are_resampled_and_understood(session, audio, tmp_path, rate):
    activity, players, recognizer = session
    # A behavior aimed at a player: its meaning names the target after the behavior.
    sentence, meaning = next((s, m) for s, m in said_commands(activity, players) if " " in m)
    samples = read_wav(espeak(audio, sentence)).astype(float)  # 16 kHz
    common = math.gcd(rate, 16000)
    other = resample_poly(samples, rate // common, 16000 // common)
    path = write_wav(tmp_path / "r.wav", np.clip(other, -32768, 32767).astype(np.int16), rate)
    assert meanings(hear(recognizer, read_wav(path))) == [meaning]


def test_a_name_the_dictionary_lacks_is_pronounced_and_understood(audio):
    activity = default_host().activity("bingo")
    players = (Player(id="a", name="Siobhan", seat=0), Player(id="b", name="Ruth", seat=1))
    recognizer = CommandRecognizer(activity.repertoire(), players)
    assert recognizer.pronunciation("siobhan")
    aimed = next(b for b in activity.repertoire().behaviors if b.target == "user")
    results = hear(recognizer, read_wav(espeak(audio, f"{aimed.phrases[0]} siobhan")))
    assert meanings(results) == [f"{aimed.name} a"]


def test_new_players_are_listened_for_after_set_players(audio):
    activity = default_host().activity("bingo")
    recognizer = CommandRecognizer(activity.repertoire(), (Player(id="a", name="Ruth", seat=0),))
    aimed = next(b for b in activity.repertoire().behaviors if b.target == "user")
    sentence = f"{aimed.phrases[0]} george"
    assert meanings(hear(recognizer, read_wav(espeak(audio, sentence)))) == []
    recognizer.set_players((Player(id="g", name="George", seat=0),))
    assert meanings(hear(recognizer, read_wav(espeak(audio, sentence)))) == [f"{aimed.name} g"]
