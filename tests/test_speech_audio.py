"""Audio input: WAV files at any common rate become 16 kHz mono, bad files get one clear line,
and a missing microphone or PortAudio library is reported without a traceback.

:data:`needs_portaudio` marks tests elsewhere that need a real PortAudio: the system library
``sounddevice`` loads is no Python package, so a machine set up with pip alone may lack it.
"""

import builtins
import wave
from pathlib import Path

import numpy as np
import pytest

from facilitator.errors import FacilitatorError
from facilitator.speech.audio import RATE, Resampler, load_sounddevice, read_wav, resample


def write_wav(path: Path, samples: np.ndarray, rate: int, *, width: int = 2, channels: int = 1):
    """``samples`` (frames × channels, or frames) written as PCM with ``width`` bytes a sample."""
    data = np.asarray(samples)
    if width == 2:
        raw = data.astype("<i2").tobytes()
    elif width == 1:
        raw = (data // 256 + 128).astype(np.uint8).tobytes()
    else:
        raw = b"".join(int(v).to_bytes(3, "little", signed=True) for v in data.ravel() * 256)
    with wave.open(str(path), "wb") as out:
        out.setnchannels(channels)
        out.setsampwidth(width)
        out.setframerate(rate)
        out.writeframes(raw)
    return path


def _portaudio_missing() -> bool:
    try:
        import sounddevice  # noqa: F401
    except OSError:  # how sounddevice says it found no PortAudio library
        return True
    return False


#: Marks a test that needs a real PortAudio; it is skipped where the library is not installed.
needs_portaudio = pytest.mark.skipif(
    _portaudio_missing(),
    reason="needs the PortAudio system library, which is not installed (libportaudio2 on "
    "Debian and Ubuntu); the tests with a stand-in device run without it",
)


def tone(freq: float, rate: int, seconds: float = 1.0, amplitude: float = 8000) -> np.ndarray:
    """A sine tone as 16-bit samples."""
    t = np.arange(int(rate * seconds)) / rate
    return np.round(amplitude * np.sin(2 * np.pi * freq * t)).astype(np.int16)


def peak_hz(samples: np.ndarray) -> float:
    """The strongest frequency of a 16 kHz signal."""
    spectrum = np.abs(np.fft.rfft(samples * np.hanning(len(samples))))
    return float(np.fft.rfftfreq(len(samples), 1 / RATE)[np.argmax(spectrum)])


@pytest.mark.parametrize("rate", [8000, 11025, 22050, 44100, 48000])
def test_a_wav_at_a_common_rate_comes_out_at_16_khz_with_its_pitch(tmp_path, rate):
    path = write_wav(tmp_path / "tone.wav", tone(1000, rate), rate)
    samples = read_wav(path)
    assert samples.dtype == np.int16
    assert abs(len(samples) - RATE) <= 2
    assert abs(peak_hz(samples) - 1000) < 5


def test_stereo_is_mixed_to_mono(tmp_path):
    left, right = tone(500, RATE), np.zeros(RATE, np.int16)
    path = write_wav(tmp_path / "st.wav", np.stack([left, right], axis=1), RATE, channels=2)
    samples = read_wav(path)
    assert len(samples) == RATE
    assert np.max(np.abs(samples)) == pytest.approx(4000, abs=2)


def test_a_tone_above_16_khz_nyquist_does_not_fold_back(tmp_path):
    path = write_wav(tmp_path / "high.wav", tone(11000, 44100), 44100)
    assert np.sqrt(np.mean(read_wav(path).astype(float) ** 2)) < 80  # from 5657 rms


def test_the_streaming_resampler_matches_the_whole_file_one():
    samples = tone(700, 44100, 0.5) + tone(2300, 44100, 0.5, 3000)
    stream = Resampler(44100)
    blocks = [stream.process(samples[i : i + 1323]) for i in range(0, len(samples), 1323)]
    streamed = np.concatenate([*blocks, stream.flush()])
    whole = resample(samples, 44100)
    assert abs(len(streamed) - len(whole)) <= 1
    n = min(len(streamed), len(whole))
    middle = slice(200, n - 200)  # the two filters differ only at the edges
    error = streamed[:n][middle].astype(float) - whole[:n][middle]
    assert np.sqrt(np.mean(error**2)) < 0.01 * np.sqrt(np.mean(whole[middle].astype(float) ** 2))


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda p: write_wav(p, tone(440, RATE), RATE, width=1), "8-bit samples"),
        (lambda p: write_wav(p, tone(440, RATE), RATE, width=3), "24-bit samples"),
        (lambda p: write_wav(p, tone(440, 12345), 12345), "12345 Hz is not a common one"),
        (lambda p: p.write_bytes(b"ID3 an mp3, not a wav"), "not a PCM WAV file"),
        (lambda p: p.mkdir(), "is a folder"),
        (lambda p: None, "no such file"),
    ],
)
def test_a_bad_recording_is_one_clear_line(tmp_path, make, expected):
    path = tmp_path / "in.wav"
    make(path)
    with pytest.raises(FacilitatorError) as caught:
        read_wav(path)
    assert expected in str(caught.value)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)


def sounddevice_fails(monkeypatch, raised: BaseException) -> None:
    """Importing ``sounddevice`` raises ``raised``, as without PortAudio or the package."""
    real_import = builtins.__import__

    def failing_import(name, *args, **kwargs):
        if name == "sounddevice":
            raise raised
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(__import__("sys").modules, "sounddevice", raising=False)
    monkeypatch.setattr(builtins, "__import__", failing_import)


@pytest.mark.parametrize(
    ("raised", "expected"),
    [(OSError("PortAudio library not found"), "apt-get install libportaudio2"),
     (ImportError("No module named 'sounddevice'"), "pip install sounddevice")],
)  # fmt: skip
def test_without_portaudio_or_sounddevice_the_microphone_is_one_clear_line(
    monkeypatch, raised, expected
):
    sounddevice_fails(monkeypatch, raised)
    with pytest.raises(FacilitatorError) as caught:
        load_sounddevice()
    assert expected in str(caught.value) and "--wav" in str(caught.value)
