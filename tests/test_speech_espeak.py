"""The bundled espeak-ng: pronunciations in IPA, speech samples, and the WAV-writing command.

No system espeak-ng is used: the library and its voice data come from the espeakng-loader
wheel. Speech is checked here for its form (samples, rate, the end pause, the same bytes from
every fresh process); that it is understood is checked by the recognizer's tests.
"""

import os
import subprocess
import sys
import textwrap
import time
import wave
from pathlib import Path

import numpy as np
import pytest

from facilitator import espeak
from facilitator.errors import FacilitatorError
from facilitator.speech.pronounce import espeak_phones

#: Every voice the speech tests and the speech benchmark speak with.
USED_VOICES = (
    "en",
    "en-us",
    "en-us+f3",
    "en-us+m3",
    "en+m3",
    "en-gb+f3",
    "en-gb-x-rp+f4",
    "en-gb-scotland",
    "en-029+f3",
    "en-us-nyc",
    "en+f4",
    "en-gb-x-gbcwmd",
    "en-us+m7",
    "en-gb-x-rp",
    "en-029",
)


def run(code: str, **env: str) -> subprocess.CompletedProcess:
    """``code`` run by a fresh Python, with ``env`` added to the environment."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, **env},
    )


def test_phonemes_are_ipa_word_by_word():
    ipa = espeak.phonemes("tell a joke")
    assert len(ipa.split()) == 3 and "dʒ" in ipa.split()[2]
    assert "ˈ" in ipa  # stress marks, as the command line's --ipa writes them
    assert espeak.phonemes("  ") == ""


def test_a_name_the_dictionary_lacks_gets_model_phones_without_any_program():
    # No PATH: nothing could be found to run, so the guess comes from the library alone.
    done = run(
        """
        from facilitator.speech.pronounce import espeak_phones
        print(espeak_phones("siobhan"))
        """,
        PATH="",
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[0] in ("S", "SH")
    assert done.stdout.strip() == espeak_phones("siobhan")


@pytest.mark.parametrize("voice", USED_VOICES)
def test_every_voice_the_tests_and_benchmark_use_is_bundled(voice):
    samples, rate = espeak.synthesize("tell a joke", voice=voice, rate=150)
    assert rate == 22050 and samples.dtype == np.int16
    assert np.sqrt(np.mean(samples.astype(np.float64) ** 2)) > 500


def test_the_end_pause_is_silence_after_the_speech():
    plain, rate = espeak.synthesize("yes", voice="en-us", rate=150)
    paused, _ = espeak.synthesize("yes", voice="en-us", rate=150, end_pause=True)
    extra = len(paused) - len(plain)
    assert 0.1 * rate < extra < rate
    assert np.abs(paused[-extra // 2 :]).max() < 50


@pytest.mark.parametrize(
    ("call", "expected"),
    [
        (lambda: espeak.phonemes("hello", voice="xx-nowhere"), "no language 'xx-nowhere'"),
        (lambda: espeak.synthesize("hi", voice="en+nonsense", rate=150), "no variant"),
        (lambda: espeak.synthesize("hi", voice="en", rate=500), "speaking rate 500"),
    ],
)
def test_a_bad_voice_or_rate_is_one_line(call, expected):
    with pytest.raises(FacilitatorError) as caught:
        call()
    assert expected in str(caught.value) and "\n" not in str(caught.value)


def test_a_library_that_cannot_load_is_one_line(monkeypatch):
    import espeakng_loader

    monkeypatch.setattr(espeak, "_ENGINE", None)
    monkeypatch.setattr(espeakng_loader, "get_library_path", lambda: "/nowhere/libespeak-ng.so")
    with pytest.raises(FacilitatorError) as caught:
        espeak.phonemes("hello")
    message = str(caught.value)
    assert "cannot load /nowhere/libespeak-ng.so" in message and "\n" not in message
    assert "pip install --force-reinstall espeakng-loader" in message

    monkeypatch.setitem(sys.modules, "espeakng_loader", None)  # the package itself is missing
    with pytest.raises(FacilitatorError, match="pip install espeakng-loader"):
        espeak.synthesize("hello", voice="en", rate=150)


def test_importing_loads_no_library_until_it_is_used():
    if not Path("/proc/self/maps").exists():
        pytest.skip("needs /proc to see which libraries are loaded")
    done = run(
        """
        from pathlib import Path
        import facilitator.cli.main, facilitator.speech.pronounce
        from facilitator import espeak
        mapped = lambda: "libespeak-ng" in Path("/proc/self/maps").read_text()
        print(mapped(), espeak.loaded())
        espeak.phonemes("one"); first = espeak._ENGINE
        espeak.synthesize("two", voice="en", rate=150)
        print(mapped(), espeak.loaded(), espeak._ENGINE is first)
        """
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False", "True", "True", "True"]


def wav(path: Path) -> tuple[tuple[int, int, int], bytes]:
    """(channels, bytes a sample, rate) and the frames of a WAV file."""
    with wave.open(str(path), "rb") as f:
        return (f.getnchannels(), f.getsampwidth(), f.getframerate()), f.readframes(-1)


def test_the_command_writes_the_same_wav_every_time(tmp_path):
    paths = [tmp_path / "one.wav", tmp_path / "two.wav"]
    # A voice that breathes: its breath noise is drawn from a generator espeak-ng would seed
    # with the clock's seconds, so without the engine's fixed seed two processes a second
    # apart differ in most samples.
    for n, path in enumerate(paths):
        time.sleep(1.1 if n else 0)
        command = [sys.executable, "-m", "facilitator.espeak", "-v", "en-029+f3", "-s", "170"]
        subprocess.run([*command, "-w", str(path), "--", "tell a joke"], check=True, timeout=30)
    (form, first), (_, second) = wav(paths[0]), wav(paths[1])
    assert form == (1, 2, 22050)
    assert first == second  # a fresh process each: nothing said before changes the speech
    samples, _ = espeak.synthesize("tell a joke", voice="en-029+f3", rate=170, end_pause=True)
    assert abs(len(first) // 2 - len(samples)) < 0.02 * len(samples)


def test_the_command_reports_bad_input_in_one_line(tmp_path):
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "facilitator.espeak",
            "-v",
            "xx",
            "-w",
            str(tmp_path / "a.wav"),
            "hi",
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "voice 'xx'" in done.stderr and not (tmp_path / "a.wav").exists()
