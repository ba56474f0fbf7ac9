"""The robot's voice: espeak-ng speech synthesis, spoken aloud, written to WAV files, or muted.

:func:`synthesize` turns text into 16-bit mono samples in the robot's voice, through
:mod:`facilitator.espeak` (the espeak-ng library bundled in the ``espeakng-loader`` wheel, so
no system espeak-ng is needed; loaded on first use, one call at a time).

Three :class:`Voice` drivers share one interface: :class:`SoundCardVoice` plays through
``sounddevice`` (PortAudio), :class:`WavVoice` writes each utterance as a numbered WAV file
(for runs without a speaker and for checking what the robot said), and :class:`SilentVoice`
says nothing (``--mute``). ``stop()`` may be called from any thread and silences the voice
within a fraction of a second.
"""

import contextlib
import io
import math
import os
import re
import secrets
import threading
import time
import wave
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any, Protocol, runtime_checkable

import numpy as np

from facilitator import espeak
from facilitator.errors import DataFileError, FacilitatorError
from facilitator.jsonio import fsync_folder

#: The paper's robot speaks with a female voice: US English, espeak-ng's third female variant.
DEFAULT_VOICE = "en-us+f3"
#: Words per minute: a little slower than espeak-ng's 175, for older listeners.
DEFAULT_RATE = 150
#: The speaking rates espeak-ng supports, in words per minute.
MIN_RATE, MAX_RATE = espeak.MIN_RATE, espeak.MAX_RATE


def synthesize(
    text: str,
    *,
    voice: str = DEFAULT_VOICE,
    rate: int = DEFAULT_RATE,
    cancelled: Callable[[], bool] | None = None,
) -> tuple[np.ndarray, int]:
    """``text`` as speech: (16-bit mono samples, sample rate in Hz), in the robot's voice.

    ``voice`` is an espeak-ng voice, ``language`` or ``language+variant`` (``en-us+f3``);
    ``rate`` is in words per minute. Safe to call from several threads (they take turns).
    Text with nothing to say gives no samples. ``cancelled`` is asked after every 0.2 s of
    speech made; once it says True, synthesis ends and the speech so far is returned.
    """
    return espeak.synthesize(text, voice=voice, rate=rate, cancelled=cancelled)


@runtime_checkable
class Voice(Protocol):
    """What the robot says aloud."""

    def say(self, text: str, *, name: str = "") -> None:
        """Speak ``text``; returns once it has been spoken or :meth:`stop` cut it short.

        ``name`` says what the utterance is (a behavior's name), for drivers that keep it.
        """
        ...

    def stop(self) -> None:
        """Silence the voice within 200 ms, from any thread; what is waiting is dropped too."""
        ...


class _Interrupt:
    """Lets ``stop()`` in one thread end waits in others: each stop starts a new generation."""

    def __init__(self) -> None:
        self._changed = threading.Condition()
        self._generation = 0

    def ticket(self) -> int:
        """The current generation; a wait with it ends once :meth:`stop` is called."""
        with self._changed:
            return self._generation

    def stopped(self, ticket: int) -> bool:
        """Whether :meth:`stop` was called since ``ticket`` was taken."""
        # Read without the lock (an int is read whole): the audio thread asks this per block.
        return self._generation != ticket

    def wait(self, ticket: int, seconds: float) -> bool:
        """Wait up to ``seconds``; True if stopped meanwhile."""
        with self._changed:
            return self._changed.wait_for(lambda: self._generation != ticket, timeout=seconds)

    def stop(self) -> None:
        """End every wait of the current generation."""
        with self._changed:
            self._generation += 1
            self._changed.notify_all()


class SilentVoice:
    """A voice that says nothing, for running muted."""

    def say(self, text: str, *, name: str = "") -> None:
        """Say nothing, at once."""

    def stop(self) -> None:
        """Nothing to stop."""


#: A file name :class:`WavVoice` writes: number, then an optional name.
_WAV_NAME = re.compile(r"^(\d{4,})(?:-[a-z0-9_-]+)?\.wav$")
_MAX_TRIES = 1000  # numbers tried past files other writers created meanwhile


class WavVoice:
    """Writes each utterance to ``folder`` as a numbered 16-bit PCM WAV: ``0001-greeting.wav``.

    Numbers continue after the highest already in the folder, and an existing file is never
    replaced. Each file is written under a temporary name and then given its own, so a reader
    never sees half a file. :meth:`say` returns as soon as the file is written, unless
    ``realtime`` is set: then it also waits as long as the speech lasts (until :meth:`stop`),
    so a run keeps the timing it would have with a speaker.
    """

    def __init__(
        self,
        folder: Path,
        *,
        voice: str = DEFAULT_VOICE,
        rate: int = DEFAULT_RATE,
        realtime: bool = False,
    ) -> None:
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DataFileError(
                f"{self.folder}: cannot create the folder ({exc.strerror})"
            ) from None
        self.voice, self.rate, self.realtime = voice, rate, realtime
        #: The files written so far, in order.
        self.written: list[Path] = []
        self._next = 1 + max(_numbers_in(self.folder), default=0)
        self._lock = threading.Lock()
        self._interrupt = _Interrupt()

    def say(self, text: str, *, name: str = "") -> None:
        """Write ``text`` as speech to the next numbered file (nothing when it is blank)."""
        ticket = self._interrupt.ticket()
        samples, rate = synthesize(
            text,
            voice=self.voice,
            rate=self.rate,
            cancelled=lambda: self._interrupt.stopped(ticket),
        )
        if not len(samples) or self._interrupt.stopped(ticket):
            return  # stopped before it was said: nothing was said
        data = _wav_bytes(samples, rate)
        with self._lock:
            path = self._publish(data, _slug(name))
            self.written.append(path)
        if self.realtime:
            self._interrupt.wait(ticket, len(samples) / rate)

    def stop(self) -> None:
        """End the wait of a ``realtime`` utterance and drop what is still being made; files
        already written stay."""
        self._interrupt.stop()

    def _publish(self, data: bytes, slug: str) -> Path:
        temp = self.folder / f".speech.{secrets.token_hex(4)}.tmp"
        try:
            _write_synced(temp, data)
            for _ in range(_MAX_TRIES):
                path = self.folder / (
                    f"{self._next:04d}-{slug}.wav" if slug else f"{self._next:04d}.wav"
                )
                self._next += 1
                if _link_new(temp, path):
                    fsync_folder(self.folder)
                    return path
        except OSError as exc:
            raise DataFileError(
                f"{self.folder}: cannot write speech ({exc.strerror or exc})"
            ) from None
        finally:
            with contextlib.suppress(OSError):
                temp.unlink()
        raise DataFileError(f"{self.folder}: no free file number found; use an empty folder")


def _numbers_in(folder: Path) -> list[int]:
    found = (_WAV_NAME.match(entry.name) for entry in folder.iterdir())
    return [int(match.group(1)) for match in found if match]


def _slug(name: str) -> str:
    """``name`` as a file-name part: lower case, letters, digits, ``_`` and ``-``."""
    return re.sub(r"[^a-z0-9_]+", "-", name.lower()).strip("-")[:40].strip("-")


def _wav_bytes(samples: np.ndarray, rate: int) -> bytes:
    buffer = io.BytesIO()
    with wave.open(buffer, "wb") as wav:
        wav.setnchannels(1)
        wav.setsampwidth(2)
        wav.setframerate(rate)
        wav.writeframes(samples.astype("<i2").tobytes())
    return buffer.getvalue()


def _write_synced(path: Path, data: bytes) -> None:
    # 0o666: the umask decides the permissions, as for any new file.
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    with open(fd, "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())


def _link_new(temp: Path, path: Path) -> bool:
    """Give ``temp``'s contents the name ``path`` unless something already has it."""
    try:
        # A hard link refuses an existing name atomically; a rename would replace it.
        os.link(temp, path)
    except FileExistsError:
        return False
    except OSError:  # file systems without hard links: copy under an exclusive create
        try:
            _write_synced(path, temp.read_bytes())
        except FileExistsError:
            return False
    return True


def _load_sounddevice() -> ModuleType:
    """``sounddevice``, or one clear error when it or PortAudio is missing."""
    try:
        import sounddevice  # type: ignore[import-untyped]
    except OSError:  # sounddevice raises OSError when it cannot find PortAudio
        raise FacilitatorError(
            "no sound output: the PortAudio library is not installed (apt-get install "
            "libportaudio2); run muted (--mute) or write the speech to WAV files instead"
        ) from None
    except ImportError:
        raise FacilitatorError(
            "no sound output: the sounddevice package is not installed (pip install "
            "sounddevice); run muted (--mute) or write the speech to WAV files instead"
        ) from None
    return sounddevice


#: How often a playing utterance checks for stop(), in seconds.
_POLL_S = 0.02
#: How much longer than the speech a device may take before it counts as stalled.
_STALL_S = 2.0


class SoundCardVoice:
    """Speaks through a sound card with ``sounddevice``: the default output or ``device``.

    The device is checked when the voice is made, so a missing speaker is reported before a
    run starts. Utterances from several threads take turns; :meth:`stop` aborts the one
    playing and drops those waiting.
    """

    def __init__(
        self,
        device: int | str | None = None,
        *,
        voice: str = DEFAULT_VOICE,
        rate: int = DEFAULT_RATE,
    ) -> None:
        self._sd = _load_sounddevice()
        try:
            info = self._sd.query_devices(device, kind="output")
        except (ValueError, self._sd.PortAudioError) as exc:
            what = "no output device found" if device is None else f"device {device!r}: {exc}"
            raise FacilitatorError(
                f"no sound output: {what}; plug in a speaker, pick another device, run muted "
                "(--mute) or write the speech to WAV files instead"
            ) from None
        self.device = device
        #: The output device's name, as PortAudio gives it.
        self.name = str(info["name"])
        self.voice, self.rate = voice, rate
        _, speech_rate = synthesize("", voice=voice, rate=rate)
        self._device_rate = self._pick_rate(speech_rate, float(info["default_samplerate"]))
        self._lock = threading.Lock()
        self._interrupt = _Interrupt()

    def _pick_rate(self, speech_rate: int, default: float) -> int:
        try:
            self._sd.check_output_settings(
                device=self.device, samplerate=speech_rate, channels=1, dtype="int16"
            )
            return speech_rate
        except (ValueError, self._sd.PortAudioError):  # not at espeak-ng's rate: resample
            return round(default)

    def say(self, text: str, *, name: str = "") -> None:
        """Speak ``text`` aloud; returns when it has been played or :meth:`stop` was called."""
        ticket = self._interrupt.ticket()
        samples, rate = synthesize(
            text,
            voice=self.voice,
            rate=self.rate,
            cancelled=lambda: self._interrupt.stopped(ticket),
        )
        if not len(samples):
            return
        if rate != self._device_rate:
            samples = _resample(samples, rate, self._device_rate)
        with self._lock:
            if not self._interrupt.stopped(ticket):
                self._play(samples, ticket)

    def stop(self) -> None:
        """Abort what is playing, from any thread."""
        self._interrupt.stop()

    def _play(self, samples: np.ndarray, ticket: int) -> None:
        done = threading.Event()
        stream = self._open(samples, done, ticket)
        duration = len(samples) / self._device_rate
        try:
            stream.start()
            deadline = time.monotonic() + duration + _STALL_S
            while not done.wait(_POLL_S):
                if self._interrupt.stopped(ticket):
                    stream.abort()
                    return
                if time.monotonic() > deadline:
                    stream.abort()
                    raise FacilitatorError(
                        f"sound output {self.name!r} stopped playing; check the speaker"
                    )
        except self._sd.PortAudioError as exc:
            raise FacilitatorError(f"cannot play on {self.name!r}: {exc}") from None
        finally:
            stream.close()

    def _open(self, samples: np.ndarray, done: threading.Event, ticket: int) -> Any:
        position = 0

        def feed(outdata: np.ndarray, frames: int, time_info: Any, status: Any) -> None:
            nonlocal position
            if self._interrupt.stopped(ticket):  # silence from the next block on
                raise self._sd.CallbackAbort
            chunk = samples[position : position + frames]
            outdata[: len(chunk), 0] = chunk
            outdata[len(chunk) :] = 0
            position += len(chunk)
            if len(chunk) < frames:
                raise self._sd.CallbackStop

        try:
            return self._sd.OutputStream(
                device=self.device,
                samplerate=self._device_rate,
                channels=1,
                dtype="int16",
                callback=feed,
                finished_callback=done.set,
            )
        except self._sd.PortAudioError as exc:
            raise FacilitatorError(f"cannot open the sound output {self.name!r}: {exc}") from None


def _resample(samples: np.ndarray, rate: int, target: int) -> np.ndarray:
    from scipy.signal import resample_poly  # type: ignore[import-untyped]

    common = math.gcd(rate, target)
    out = resample_poly(samples.astype(np.float64), target // common, rate // common)
    return np.clip(np.round(out), -32768, 32767).astype(np.int16)
