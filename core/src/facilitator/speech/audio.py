"""Audio in: 16-bit PCM WAV files at any common rate, and the live microphone.

Everything leaves this module as mono 16-bit samples at 16 kHz, the rate of the acoustic
model. :func:`read_wav` resamples a whole file at once (polyphase filtering); a live stream, and
a long recording read block by block with :meth:`WavFile.blocks` so that it never lies whole in
memory, go through :class:`Resampler`, a windowed-sinc filter that keeps its state between
blocks. :class:`Microphone`
reads the default input device through ``sounddevice``; PortAudio calls back in its own
thread and the blocks are handed over through a queue, so whoever decodes them (a worker
thread) never blocks the audio.
"""

import contextlib
import math
import os
import queue
import stat
import threading
import wave
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from facilitator.errors import FacilitatorError

#: The sample rate of the acoustic model.
RATE = 16000
#: Rates a WAV file may have: telephone to studio.
COMMON_RATES = (8000, 11025, 16000, 22050, 24000, 32000, 44100, 48000, 88200, 96000)
#: Half the length of the interpolation filter, in output samples.
_HALF_TAPS = 16
#: Shape of the filter's Kaiser window, and how finely the filter is tabulated per sample.
_KAISER_BETA = 8.0
_TABLE_STEPS = 512
#: Frames of a recording read at a time: a fraction of a second, whatever the file's length.
BLOCK_FRAMES: Final = 8192


class Resampler:
    """Converts a stream of samples from ``rate`` to 16 kHz, block by block.

    The output at time t is a Kaiser-windowed sinc interpolation of the input around t, with
    its cut-off just under the lower of the two Nyquist frequencies so nothing folds back.
    Input is kept until every output sample that depends on it has been made.
    """

    def __init__(self, rate: int) -> None:
        if rate <= 0:
            raise ValueError(f"sample rate must be positive, got {rate}")
        self.rate = rate
        self._step = rate / RATE  # input samples per output sample
        self._cutoff = 0.92 * min(1.0, RATE / rate)  # cycles per input sample x 2
        self._half = math.ceil(_HALF_TAPS * max(1.0, self._step))
        self._taps = np.arange(-self._half, self._half + 1)
        grid = np.arange(-(self._half + 1) * _TABLE_STEPS, (self._half + 1) * _TABLE_STEPS + 2)
        offsets = grid / _TABLE_STEPS
        inside = np.clip(1.0 - (offsets / (self._half + 1)) ** 2, 0.0, 1.0)
        window = np.i0(_KAISER_BETA * np.sqrt(inside)) / np.i0(_KAISER_BETA)
        self._table = self._cutoff * np.sinc(self._cutoff * offsets) * window
        self._buffer = np.zeros(0, dtype=np.float64)
        self._origin = 0  # global index of _buffer[0]
        self._next = 0  # index of the next output sample
        self._ended = False

    def _kernel(self, offsets: np.ndarray) -> np.ndarray:
        # Linear interpolation in a finely tabulated kernel: far cheaper than evaluating it.
        position = (offsets + self._half + 1) * _TABLE_STEPS
        low = np.floor(position).astype(np.int64)
        frac = position - low
        return self._table[low] * (1.0 - frac) + self._table[low + 1] * frac

    def process(self, samples: np.ndarray) -> np.ndarray:
        """Feed input samples; returns every 16 kHz sample that can be made so far."""
        if self.rate == RATE:
            return _to_int16(np.asarray(samples, dtype=np.float64))
        self._buffer = np.concatenate([self._buffer, np.asarray(samples, dtype=np.float64)])
        return self._drain(final=False)

    def flush(self) -> np.ndarray:
        """The samples still owed at the end of the stream (the input is taken as silent after)."""
        if self.rate == RATE or self._ended:
            return np.zeros(0, dtype=np.int16)
        self._ended = True
        return self._drain(final=True)

    def _drain(self, *, final: bool) -> np.ndarray:
        end = self._origin + len(self._buffer)  # one past the last input sample
        if final:  # every output whose centre lies within the input
            last = math.ceil(end / self._step) - 1
        else:  # every output whose whole window the input already covers
            last = math.floor((end - 1 - self._half) / self._step)
        count = max(0, last - self._next + 1)
        if count == 0:
            return np.zeros(0, dtype=np.int16)
        times = (self._next + np.arange(count)) * self._step
        index = np.floor(times).astype(np.int64)[:, None] + self._taps[None, :]
        local = index - self._origin
        valid = (local >= 0) & (local < len(self._buffer))
        values = np.where(valid, self._buffer[np.clip(local, 0, len(self._buffer) - 1)], 0.0)
        out = np.sum(values * self._kernel(index - times[:, None]), axis=1)
        self._next += count
        # Keep only the input that later outputs still need.
        keep_from = math.floor(self._next * self._step) - self._half
        drop = max(0, min(len(self._buffer), keep_from - self._origin))
        self._buffer = self._buffer[drop:]
        self._origin += drop
        return _to_int16(out)


def _to_int16(values: np.ndarray) -> np.ndarray:
    return np.clip(np.round(values), -32768, 32767).astype(np.int16)


def resample(samples: np.ndarray, rate: int) -> np.ndarray:
    """A whole recording at ``rate`` as 16 kHz samples (polyphase filtering, all at once)."""
    if rate == RATE:
        return _to_int16(np.asarray(samples, dtype=np.float64))
    from scipy.signal import resample_poly  # type: ignore[import-untyped]  # SciPy has no stubs

    common = math.gcd(RATE, rate)
    return _to_int16(
        resample_poly(np.asarray(samples, dtype=np.float64), RATE // common, rate // common)
    )


@dataclass(frozen=True)
class WavFile:
    """A 16-bit PCM WAV file whose header was checked, to read whole or block by block."""

    path: Path
    rate: int
    channels: int

    def read(self) -> np.ndarray:
        """The whole recording as mono 16 kHz samples (polyphase resampling)."""
        with self._open() as wav:
            frames = self._read(wav, wav.getnframes())
        return resample(self._mono(frames), self.rate)

    def blocks(self, frames: int = BLOCK_FRAMES) -> Iterator[np.ndarray]:
        """The recording as mono 16 kHz blocks, read ``frames`` at a time.

        One :class:`Resampler` runs across the blocks, so the samples do not depend on where
        the blocks fall; memory stays that of a block however long the recording is.
        """
        converter = Resampler(self.rate)
        with self._open() as wav:
            while data := self._read(wav, frames):
                out = converter.process(self._mono(data))
                if len(out):
                    yield out
        tail = converter.flush()
        if len(tail):
            yield tail

    def _open(self) -> Any:
        try:
            return wave.open(str(self.path), "rb")
        except (OSError, wave.Error, EOFError) as exc:
            raise FacilitatorError(f"{self.path}: cannot read ({_why(exc)})") from None

    def _read(self, wav: Any, frames: int) -> bytes:
        try:
            data: bytes = wav.readframes(frames)
        except (OSError, wave.Error, EOFError) as exc:
            raise FacilitatorError(f"{self.path}: cannot read ({_why(exc)})") from None
        return data

    def _mono(self, data: bytes) -> np.ndarray:
        whole = len(data) - len(data) % (2 * self.channels)  # a cut-short last frame is dropped
        samples = np.frombuffer(data[:whole], dtype="<i2")
        if self.channels > 1:
            return samples.reshape(-1, self.channels).mean(axis=1)
        return samples


def _why(exc: BaseException) -> str:
    return str(exc.strerror) if isinstance(exc, OSError) and exc.strerror else str(exc)


def open_wav(path: Path) -> WavFile:
    """Check that ``path`` is a 16-bit PCM WAV file at a common rate; one clear error if not.

    Only the header is read; a FIFO or device is refused unopened, as reading it could wait
    for ever.
    """
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise FacilitatorError(f"{path}: no such file; give the path of a WAV recording") from None
    except OSError as exc:
        raise FacilitatorError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(mode):
        raise FacilitatorError(f"{path}: is a folder; give the path of a WAV recording")
    if not stat.S_ISREG(mode):
        raise FacilitatorError(f"{path}: is not a regular file; give the path of a WAV recording")
    try:
        with wave.open(str(path), "rb") as wav:
            width, channels, rate = wav.getsampwidth(), wav.getnchannels(), wav.getframerate()
    except IsADirectoryError:
        raise FacilitatorError(f"{path}: is a folder; give the path of a WAV recording") from None
    except (wave.Error, EOFError) as exc:
        raise FacilitatorError(
            f"{path}: not a PCM WAV file ({exc}); convert it, e.g. sox IN -b 16 OUT.wav"
        ) from None
    except OSError as exc:
        raise FacilitatorError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if width != 2:
        raise FacilitatorError(
            f"{path}: {8 * width}-bit samples; facilitator reads 16-bit PCM WAV "
            "(convert with, e.g., sox IN -b 16 OUT.wav)"
        )
    if rate not in COMMON_RATES:
        raise FacilitatorError(
            f"{path}: sample rate {rate} Hz is not a common one "
            f"({', '.join(map(str, COMMON_RATES))}); resample the recording"
        )
    return WavFile(path=path, rate=rate, channels=channels)


def read_wav(path: Path) -> np.ndarray:
    """A 16-bit PCM WAV file as mono 16 kHz samples; one clear error for anything else."""
    return open_wav(path).read()


def load_sounddevice():
    """``sounddevice``, or one clear error when PortAudio is missing (it raises OSError)."""
    try:
        import sounddevice  # type: ignore[import-untyped]  # sounddevice ships no types
    except OSError:
        raise FacilitatorError(
            "no microphone: the PortAudio library is not installed (apt-get install "
            "libportaudio2); use --wav FILE or type commands instead"
        ) from None
    except ImportError:
        raise FacilitatorError(
            "no microphone: the sounddevice package is not installed (pip install sounddevice); "
            "use --wav FILE or type commands instead"
        ) from None
    return sounddevice


class Microphone:
    """The default (or a named) input device, as a stream of 16 kHz blocks.

    Use as a context manager; :meth:`blocks` yields until :meth:`stop` is called (from any
    thread). PortAudio delivers audio in its own thread; blocks wait in a bounded queue so a
    slow consumer drops blocks (counted in ``dropped``) rather than stalling the device.
    """

    def __init__(self, device: int | str | None = None, *, block_ms: int = 30) -> None:
        self._sd = load_sounddevice()
        try:
            info = self._sd.query_devices(device, kind="input")
        except (ValueError, self._sd.PortAudioError) as exc:
            what = "no input device found" if device is None else f"device {device!r}: {exc}"
            raise FacilitatorError(
                f"no microphone: {what}; plug one in, pick another with --device, or use --wav FILE"
            ) from None
        self.name = str(info["name"])
        self.device = device
        self.rate = self._pick_rate(float(info["default_samplerate"]))
        self._block = max(1, round(self.rate * block_ms / 1000))
        self._queue: queue.Queue[np.ndarray | None] = queue.Queue(maxsize=200)
        self._stream: Any = None  # a sounddevice.InputStream once open (untyped library)
        self._stopped = threading.Event()
        self.dropped = 0

    def _pick_rate(self, default: float) -> int:
        try:
            self._sd.check_input_settings(
                device=self.device, samplerate=RATE, channels=1, dtype="int16"
            )
            return RATE
        except Exception:  # the device cannot record at 16 kHz: record at its own rate
            return round(default)

    def _callback(self, indata, frames, time, status) -> None:
        try:
            self._queue.put_nowait(indata[:, 0].copy())
        except queue.Full:
            self.dropped += 1

    def __enter__(self) -> "Microphone":
        try:
            self._stream = self._sd.InputStream(
                device=self.device,
                samplerate=self.rate,
                channels=1,
                dtype="int16",
                blocksize=self._block,
                callback=self._callback,
            )
            self._stream.start()
        except self._sd.PortAudioError as exc:
            raise FacilitatorError(f"cannot open the microphone {self.name!r}: {exc}") from None
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.stop()
        if self._stream is not None:
            self._stream.stop()
            self._stream.close()
            self._stream = None

    def stop(self) -> None:
        """End :meth:`blocks` (safe to call from any thread)."""
        self._stopped.set()
        with contextlib.suppress(queue.Full):
            self._queue.put_nowait(None)

    def blocks(self) -> Iterator[np.ndarray]:
        """16 kHz blocks of samples as they are recorded, until :meth:`stop`."""
        converter = Resampler(self.rate)
        while not self._stopped.is_set():
            block = self._queue.get()
            if block is None:
                break
            out = converter.process(block)
            if len(out):
                yield out
