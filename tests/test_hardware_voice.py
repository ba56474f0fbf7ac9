"""The robot's voice: real espeak-ng speech from the bundled library, heard by the recognizer.

Speech is checked as speech: its length suits the text, it is not silent, and PocketSphinx
(the project's own command recognizer) understands the commands it says. The WAV voice is
checked for valid, numbered files that never replace another. The sound-card voice plays into
a real PortAudio device where ALSA can make one without a sound card: its ``file`` plugin
records what is played, so the test hears what the robot said. Tests of the sound card are
skipped where the PortAudio library is not installed.
"""

import json
import os
import subprocess
import sys
import textwrap
import threading
import time
import wave
from pathlib import Path

import numpy as np
import pytest
from test_speech_audio import needs_portaudio, sounddevice_fails
from test_speech_recognizer import hear, meanings

from facilitator.errors import FacilitatorError
from facilitator.speech.audio import read_wav, resample
from facilitator.speech.grammar import players_of
from facilitator.speech.recognizer import CommandRecognizer
from facilitator_hardware.voice import (
    DEFAULT_RATE,
    SilentVoice,
    SoundCardVoice,
    Voice,
    WavVoice,
    synthesize,
)

COMMANDS = (
    ("tell a joke", "joke"),
    ("say goodbye", "valediction"),
    ("go to the front", "navigate_to_front"),
)


def rms(samples: np.ndarray) -> float:
    """Root mean square level in 16-bit sample units."""
    return float(np.sqrt(np.mean(samples.astype(np.float64) ** 2)))


@pytest.fixture(scope="module")
def recognizer(bingo) -> CommandRecognizer:
    """The Bingo command recognizer for the default session's players."""
    activity = bingo
    observation = activity.simulator().reset(seed=0, players=activity.default_players)
    return CommandRecognizer(activity.repertoire(), players_of(observation.users))


# --- synthesis -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ["tell a joke", "Hello everyone, welcome to Bingo! Let's have some fun together."],
)
def test_synthesis_is_speech_as_long_as_the_text(text):
    samples, rate = synthesize(text)
    assert samples.dtype == np.int16 and samples.ndim == 1
    assert rate in (16000, 22050, 44100)
    seconds = len(samples) / rate
    expected = len(text.split()) * 60 / DEFAULT_RATE  # words at the speaking rate
    assert 0.5 * expected < seconds < 2.5 * expected + 0.5, (seconds, expected)
    assert rms(samples) > 500  # about -36 dBFS: a voice, not silence or a click
    # Speech comes in syllables: the level rises and falls, unlike a tone or noise.
    frames = samples[: len(samples) // 441 * 441].reshape(-1, 441).astype(np.float64)
    levels = np.sqrt(np.mean(frames**2, axis=1))
    assert levels.max() > 8 * np.percentile(levels, 10)


def test_different_texts_voices_and_rates_give_different_speech():
    joke, _ = synthesize("tell a joke")
    bye, _ = synthesize("say goodbye to everyone in the room")
    male, _ = synthesize("tell a joke", voice="en-us+m3")
    fast, _ = synthesize("tell a joke", rate=300)
    assert len(bye) > len(joke)
    assert len(fast) < 0.8 * len(joke)
    shortest = min(len(joke), len(male))
    assert not np.array_equal(joke[:shortest], male[:shortest])


def test_blank_text_gives_no_samples():
    samples, rate = synthesize("   ")
    assert len(samples) == 0 and rate > 0


@pytest.mark.parametrize(
    ("voice", "rate", "expected"),
    [
        ("xx-nowhere", DEFAULT_RATE, "no language 'xx-nowhere'"),
        ("en-us+nonsense", DEFAULT_RATE, "no variant 'nonsense'"),
        ("f3", DEFAULT_RATE, "no language given"),
        ("en-us", 20, "speaking rate 20"),
        ("en-us", 150.5, "speaking rate 150.5"),
    ],
)
def test_bad_voice_or_rate_is_one_clear_line(voice, rate, expected):
    with pytest.raises(FacilitatorError) as caught:
        synthesize("hello", voice=voice, rate=rate)
    message = str(caught.value)
    assert expected in message and "\n" not in message


def test_a_language_named_inside_a_voice_file_is_found():
    samples, _ = synthesize("hello", voice="en-gb+f3")
    assert rms(samples) > 500


def test_synthesis_from_several_threads_takes_turns():
    texts = [f"the next number is {n}" for n in (7, 23, 48, 61)]
    results: dict[str, np.ndarray] = {}

    def speak(text: str) -> None:
        for _ in range(3):
            results[text] = synthesize(text)[0]

    threads = [threading.Thread(target=speak, args=(t,)) for t in texts]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=20)
    assert not any(t.is_alive() for t in threads)
    for text in texts:  # each whole and its own: no samples of another text mixed in
        alone = synthesize(text)[0]
        assert abs(len(results[text]) - len(alone)) < 0.02 * len(alone)
        assert rms(results[text]) > 500


def test_a_long_synthesis_ends_when_cancelled():
    asked = []

    def cancelled() -> bool:
        asked.append(True)
        return len(asked) >= 5  # after five blocks of 0.2 s

    samples, rate = synthesize(
        " ".join(["The next number is forty two."] * 40), cancelled=cancelled
    )
    assert len(asked) == 5
    assert 0.8 <= len(samples) / rate <= 1.2


def test_the_library_loads_on_first_use_and_importing_stays_light():
    if not Path("/proc/self/maps").exists():
        pytest.skip("needs /proc to see which libraries are loaded")
    code = textwrap.dedent(
        """
        import sys
        from pathlib import Path
        from facilitator import espeak
        import facilitator_hardware.voice as voice
        loaded = lambda: Path("/proc/self/maps").read_text().count("libespeak-ng")
        print(loaded() > 0, espeak.loaded(), "sounddevice" in sys.modules)
        voice.synthesize("one"); first = espeak._ENGINE
        voice.synthesize("two")
        print(loaded() > 0, espeak.loaded(), espeak._ENGINE is first)
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False", "False", "True", "True", "True"]


# --- voices --------------------------------------------------------------------------------


def test_the_voices_share_the_interface(tmp_path):
    for voice in (SilentVoice(), WavVoice(tmp_path)):
        assert isinstance(voice, Voice)
        voice.say("hello", name="greeting")
        voice.stop()


def test_wav_voice_writes_numbered_valid_wav_files(tmp_path):
    voice = WavVoice(tmp_path / "voice")
    voice.say("Hello everyone, welcome to Bingo!", name="greeting")
    voice.say("tell a joke", name="Joke: the cat!")
    voice.say("  ", name="nothing")  # nothing to say: no file
    voice.say("the next number is seven")
    names = sorted(p.name for p in (tmp_path / "voice").iterdir())
    assert names == ["0001-greeting.wav", "0002-joke-the-cat.wav", "0003.wav"]
    assert [p.name for p in voice.written] == names
    for path in voice.written:
        with wave.open(str(path), "rb") as wav:
            assert (wav.getnchannels(), wav.getsampwidth()) == (1, 2)
            seconds = wav.getnframes() / wav.getframerate()
            samples = np.frombuffer(wav.readframes(wav.getnframes()), dtype="<i2")
        assert 0.4 < seconds < 5 and rms(samples) > 500


def test_wav_voice_continues_numbering_and_never_replaces_a_file(tmp_path):
    (tmp_path / "0007-old.wav").write_bytes(b"kept")
    (tmp_path / "notes.txt").write_text("not speech")
    voice = WavVoice(tmp_path)
    # Another writer takes the next number after the voice has looked at the folder.
    (tmp_path / "0008-other.wav").write_bytes(b"also kept")
    (tmp_path / "0008.wav").write_bytes(b"kept too")
    voice.say("yes")
    assert [p.name for p in voice.written] == ["0009.wav"]
    assert (tmp_path / "0007-old.wav").read_bytes() == b"kept"
    assert (tmp_path / "0008.wav").read_bytes() == b"kept too"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_wav_voice_in_real_time_waits_for_the_speech_and_stops_at_once(tmp_path):
    voice = WavVoice(tmp_path, realtime=True)
    started = time.monotonic()
    voice.say("yes")
    assert time.monotonic() - started >= len(read_wav(voice.written[0])) / 16000 - 0.01

    speaking = threading.Thread(target=voice.say, args=("Hello everyone, welcome to Bingo!",))
    speaking.start()
    time.sleep(0.3)
    stopped = time.monotonic()
    voice.stop()
    speaking.join(timeout=2)
    assert not speaking.is_alive() and time.monotonic() - stopped < 0.2
    assert len(voice.written) == 2  # what was said stays written


def test_wav_voice_folder_that_cannot_be_made_is_one_clear_line(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(FacilitatorError, match="cannot create the folder"):
        WavVoice(tmp_path / "file" / "voice")


@pytest.mark.parametrize(("sentence", "behavior"), COMMANDS)
def test_the_recognizer_understands_what_the_wav_voice_says(
    tmp_path, recognizer, sentence, behavior
):
    voice = WavVoice(tmp_path)
    voice.say(sentence, name="command")
    assert meanings(hear(recognizer, read_wav(voice.written[0]))) == [behavior]


def test_speech_that_is_no_command_is_not_understood(recognizer):
    samples, rate = synthesize("what a lovely day it is today")
    assert meanings(hear(recognizer, resample(samples, rate))) == []


# --- the sound card ------------------------------------------------------------------------


@needs_portaudio
def test_a_missing_output_device_is_one_clear_line():
    with pytest.raises(FacilitatorError) as caught:
        SoundCardVoice("no-such-speaker")
    message = str(caught.value)
    assert message.startswith("no sound output: device 'no-such-speaker'")
    assert "--mute" in message and "\n" not in message


@needs_portaudio
def test_no_default_output_device_is_one_clear_line():
    import sounddevice

    try:
        sounddevice.query_devices(kind="output")
    except sounddevice.PortAudioError:
        with pytest.raises(FacilitatorError, match=r"^no sound output: no output device found"):
            SoundCardVoice()
    else:
        pytest.skip("this machine has a sound card")


@pytest.mark.parametrize(
    ("raised", "expected"),
    [(OSError("PortAudio library not found"), "apt-get install libportaudio2"),
     (ImportError("No module named 'sounddevice'"), "pip install sounddevice")],
)  # fmt: skip
def test_without_portaudio_or_sounddevice_the_voice_is_one_clear_line(
    monkeypatch, raised, expected
):
    sounddevice_fails(monkeypatch, raised)
    with pytest.raises(FacilitatorError) as caught:
        SoundCardVoice()
    message = str(caught.value)
    assert expected in message and "--mute" in message and "\n" not in message


# Runs in its own process: PortAudio reads ALSA's configuration once, when it starts.
PLAYER = textwrap.dedent(
    """
    import json, os, sys, threading, time
    from facilitator_hardware.voice import SoundCardVoice, synthesize

    played = sys.argv[1]
    voice = SoundCardVoice("recorder")
    assert voice.name == "recorder", voice.name
    voice.say("tell a joke", name="joke")
    os.rename(played, played + ".joke")

    text = " ".join(["The next number is forty two."] * 40)
    speaking = threading.Thread(target=voice.say, args=(text,))
    speaking.start()
    for _ in range(2000):  # until the device has played something (at most 2 s)
        if os.path.exists(played) and os.path.getsize(played) > 0:
            break
        time.sleep(0.001)
    stopped = time.monotonic()
    voice.stop()
    speaking.join(timeout=5)
    print(json.dumps({
        "rate": voice._device_rate,
        "stop_s": time.monotonic() - stopped,
        "alive": speaking.is_alive(),
        "played": os.path.getsize(played) // 2 if os.path.exists(played) else 0,
        "long": len(synthesize(text)[0]),
    }))
    """
)


@pytest.fixture(scope="module")
def played(tmp_path_factory) -> tuple[dict, Path]:
    """What a sound-card voice played into ALSA's recording device, run in a subprocess."""
    if not sys.platform.startswith("linux"):
        pytest.skip("ALSA's recording device exists on Linux only")
    home = tmp_path_factory.mktemp("alsa")
    raw = home / "played.raw"
    config = f'pcm.recorder {{\n type file\n slave.pcm "null"\n file "{raw}"\n format "raw"\n}}\n'
    (home / ".asoundrc").write_text(config)
    env = {**os.environ, "HOME": str(home)}
    done = subprocess.run(
        [sys.executable, "-c", PLAYER, str(raw)],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    if done.returncode != 0 and "no sound output" in done.stderr:
        pytest.skip(f"PortAudio here cannot open ALSA's file device: {done.stderr.strip()[-200:]}")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    return report, raw


@needs_portaudio
def test_the_sound_card_voice_plays_speech_the_recognizer_understands(played, recognizer):
    report, raw = played
    recorded = np.fromfile(raw.with_name(raw.name + ".joke"), dtype="<i2")
    said, rate = synthesize("tell a joke")
    assert rate == report["rate"]
    assert 0.9 * len(said) < len(recorded) < 1.1 * len(said) + rate // 10  # plus a last block
    assert meanings(hear(recognizer, resample(recorded, rate))) == ["joke"]


@needs_portaudio
def test_stop_from_another_thread_interrupts_the_sound_card_voice(played):
    report, _ = played
    assert not report["alive"] and report["stop_s"] < 0.2
    assert 0 < report["played"] < report["long"] / 2, report
