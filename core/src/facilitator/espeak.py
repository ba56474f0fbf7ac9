"""espeak-ng through ctypes: speech samples and IPA pronunciations, with no system package.

The library and its voice data come from the ``espeakng-loader`` wheel (its own
``libespeak-ng.so`` and ``espeak-ng-data``). The library is loaded on the first call, not on
import, so ``import facilitator`` stays light. espeak-ng keeps one global state per process
and is not thread-safe: every call goes through one lock.

:func:`synthesize` gives 16-bit mono samples (the robot's voice, the speech tests' recordings);
:func:`phonemes` gives the IPA espeak-ng would speak (pronunciations for words the recognizer's
dictionary lacks). A bad voice or rate, or a library that cannot be loaded, is one
:class:`~facilitator.errors.FacilitatorError` line.

Speech depends a little on what the process said before: espeak-ng carries its pitch flutter
and glottal cycle over from one utterance to the next, and no call resets them. Its breath
noise (the voice variants that breathe, such as ``+f3``) comes from a generator it seeds with
the clock; the engine seeds it with :data:`NOISE_SEED` instead. So where the same text must
give the same samples (test recordings, benchmark corpora), speak each in a fresh process, as
espeak-ng's own command line does:
``python -m facilitator.espeak -v en-us -s 150 -w out.wav "tell a joke"`` (see :func:`main`).
"""

from __future__ import annotations

import argparse
import array
import contextlib
import ctypes
import os
import secrets
import sys
import threading
import wave
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from facilitator.errors import FacilitatorError

if TYPE_CHECKING:
    import numpy as np

#: The speaking rates espeak-ng supports, in words per minute.
MIN_RATE, MAX_RATE = 80, 450
#: The seed of espeak-ng's breath noise: a fresh process speaks a text the same way each time.
NOISE_SEED = 1

# From espeak-ng's speak_lib.h.
_AUDIO_OUTPUT_SYNCHRONOUS = 2
_INITIALIZE_DONT_EXIT = 0x8000  # report missing data instead of ending the process
_POS_CHARACTER = 1
_CHARS_UTF8 = 1
_END_PAUSE = 0x1000  # the pause after the last sentence, which the command line leaves
_PHONEMES_IPA = 0x02
_PARAMETER_RATE = 1
_EE_OK = 0
_BUFFER_MS = 200  # how much audio espeak-ng hands the callback at a time
_MAX_VOICES = 2000  # bounds walks over espeak-ng's NULL-terminated lists
_MAX_CLAUSES = 100_000  # bounds the walk over a text's clauses, should the pointer not move

_REINSTALL = "reinstall it with pip install --force-reinstall espeakng-loader"

_SynthCallback = ctypes.CFUNCTYPE(
    ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.c_void_p
)


class _VoiceInfo(ctypes.Structure):
    """espeak-ng's ``espeak_VOICE``: enough of it to see which voice was chosen."""

    _fields_ = [
        ("name", ctypes.c_char_p),
        ("languages", ctypes.c_void_p),
        ("identifier", ctypes.c_char_p),
        ("gender", ctypes.c_ubyte),
        ("age", ctypes.c_ubyte),
        ("variant", ctypes.c_ubyte),
        ("xx1", ctypes.c_ubyte),
        ("score", ctypes.c_int),
        ("spare", ctypes.c_void_p),
    ]


class _Engine:
    """The loaded library, initialised for synchronous synthesis into a Python callback."""

    def __init__(self) -> None:
        library, data = _bundled_paths()
        try:
            self._lib = ctypes.CDLL(library)
        except OSError as exc:
            raise FacilitatorError(
                f"espeak-ng: cannot load {library} ({exc}); {_REINSTALL}"
            ) from None
        self._data = Path(data)
        self._declare()
        rate = self._lib.espeak_Initialize(
            _AUDIO_OUTPUT_SYNCHRONOUS, _BUFFER_MS, data.encode(), _INITIALIZE_DONT_EXIT
        )
        if rate <= 0:
            raise FacilitatorError(f"espeak-ng: no voice data in {data}; {_REINSTALL}")
        #: Samples per second of everything synthesised.
        self.sample_rate = int(rate)
        # espeak-ng seeds it from the clock when it starts, so without this a breathing voice
        # sounds a little different in every process (and a test heard on it can flip).
        self._lib.espeak_ng_SetRandSeed(NOISE_SEED)
        self._pcm = bytearray()
        self._cancelled: Callable[[], bool] | None = None
        # Kept on the instance: ctypes must not free the callback while the library holds it.
        self._callback = _SynthCallback(self._collect)
        self._lib.espeak_SetSynthCallback(self._callback)
        self._voice = ""

    def _declare(self) -> None:
        lib = self._lib
        lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
        lib.espeak_SetSynthCallback.argtypes = [_SynthCallback]
        lib.espeak_SetSynthCallback.restype = None
        lib.espeak_ng_SetRandSeed.argtypes = [ctypes.c_long]
        lib.espeak_ng_SetRandSeed.restype = ctypes.c_int
        lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
        lib.espeak_GetCurrentVoice.restype = ctypes.POINTER(_VoiceInfo)
        lib.espeak_ListVoices.argtypes = [ctypes.c_void_p]
        lib.espeak_ListVoices.restype = ctypes.POINTER(ctypes.POINTER(_VoiceInfo))
        lib.espeak_SetParameter.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int]
        lib.espeak_Synth.argtypes = [
            ctypes.c_char_p,
            ctypes.c_size_t,
            ctypes.c_uint,
            ctypes.c_int,
            ctypes.c_uint,
            ctypes.c_uint,
            ctypes.c_void_p,
            ctypes.c_void_p,
        ]
        lib.espeak_TextToPhonemes.argtypes = [
            ctypes.POINTER(ctypes.c_void_p),
            ctypes.c_int,
            ctypes.c_int,
        ]
        lib.espeak_TextToPhonemes.restype = ctypes.c_char_p

    def _collect(self, wav: Any, count: int, events: Any) -> int:
        if wav and count > 0:
            self._pcm += ctypes.string_at(wav, 2 * count)
        # 1 asks espeak-ng to stop: a long text is cut short as soon as nobody wants it.
        return 1 if self._cancelled is not None and self._cancelled() else 0

    def set_voice(self, name: str) -> None:
        """Use voice ``name`` (``language`` or ``language+variant``) from now on."""
        if name == self._voice:
            return
        language, _, variant = name.partition("+")
        variants = self._data / "voices" / "!v"
        # A bare variant name is accepted by espeak-ng but leaves it without a language.
        if not language or (variants / language).is_file():
            raise _unknown_voice(name, "no language given")
        if variant and not (variants / variant).is_file():
            raise _unknown_voice(name, f"no variant {variant!r}")
        # espeak-ng finds voices by file name ("en-us", "en"); a language it names only inside
        # a voice file ("en-gb") is looked up in the list of voices, as its command line does.
        found = self._file_speaking(language)
        suffix = f"+{variant}" if variant else ""
        for candidate in (name, f"{found}{suffix}" if found else None):
            if candidate and self._lib.espeak_SetVoiceByName(candidate.encode()) == _EE_OK:
                chosen = self._lib.espeak_GetCurrentVoice()
                if chosen and chosen.contents.languages:
                    self._voice = name
                    return
        self._voice = ""  # a failed attempt may have changed espeak-ng's voice: set it anew
        raise _unknown_voice(name, f"no language {language!r}")

    def _file_speaking(self, language: str) -> str | None:
        """The voice file that speaks ``language`` most readily, if any."""
        voices = self._lib.espeak_ListVoices(None)
        best: tuple[int, str] | None = None
        for i in range(_MAX_VOICES):
            if not voices[i]:
                break
            entry = voices[i].contents
            for priority, spoken in _languages(entry.languages):
                if spoken == language.lower() and (best is None or priority < best[0]):
                    best = (priority, entry.identifier.decode())
        return best[1] if best else None

    def synthesize(
        self,
        text: str,
        voice: str,
        rate: int,
        cancelled: Callable[[], bool] | None,
        end_pause: bool,
    ) -> bytearray:
        """``text`` spoken by ``voice`` at ``rate`` words per minute, as native 16-bit samples
        (call under the lock)."""
        self.set_voice(voice)
        self._lib.espeak_SetParameter(_PARAMETER_RATE, rate, 0)
        data = text.encode("utf-8")
        flags = _CHARS_UTF8 | (_END_PAUSE if end_pause else 0)
        self._pcm, self._cancelled = bytearray(), cancelled
        try:
            result = self._lib.espeak_Synth(
                data, len(data) + 1, 0, _POS_CHARACTER, 0, flags, None, None
            )
        finally:
            pcm, self._pcm, self._cancelled = self._pcm, bytearray(), None
        if result != _EE_OK:
            raise FacilitatorError(f"espeak-ng: synthesis failed (error {result})")
        return pcm

    def phonemes(self, text: str, voice: str) -> str:
        """``text`` in IPA as ``voice`` speaks it, clauses joined by spaces (under the lock)."""
        self.set_voice(voice)
        buffer = ctypes.create_string_buffer(text.encode("utf-8"))
        # espeak-ng translates one clause per call and moves the pointer on; NULL at the end.
        position = ctypes.c_void_p(ctypes.addressof(buffer))
        clauses: list[str] = []
        for _ in range(_MAX_CLAUSES):
            if not position.value:
                break
            ipa = self._lib.espeak_TextToPhonemes(
                ctypes.byref(position), _CHARS_UTF8, _PHONEMES_IPA
            )
            if ipa:
                clauses.append(ipa.decode("utf-8", "replace").strip())
        return " ".join(c for c in clauses if c)


def _languages(address: int | None) -> list[tuple[int, str]]:
    """espeak-ng's list of (priority, language): a priority byte, the name, a NUL; 0 ends it."""
    out: list[tuple[int, str]] = []
    offset = 0
    while address and len(out) < _MAX_VOICES:
        priority = ctypes.string_at(address + offset, 1)[0]
        if priority == 0:
            break
        spoken = ctypes.string_at(address + offset + 1)
        out.append((priority, spoken.decode("utf-8", "replace").lower()))
        offset += len(spoken) + 2
    return out


def _bundled_paths() -> tuple[str, str]:
    try:
        import espeakng_loader  # type: ignore[import-untyped]
    except ImportError:
        raise FacilitatorError(
            "espeak-ng: the espeakng-loader package is missing (pip install espeakng-loader)"
        ) from None
    try:
        return espeakng_loader.get_library_path(), espeakng_loader.get_data_path()
    except RuntimeError as exc:
        raise FacilitatorError(f"espeak-ng: {exc}; {_REINSTALL}") from None


def _unknown_voice(name: str, why: str) -> FacilitatorError:
    return FacilitatorError(
        f"voice {name!r}: {why}; give an espeak-ng voice such as en-us, en-us+f3 or en+m3"
    )


_LOCK = threading.Lock()
_ENGINE: _Engine | None = None


def _engine() -> _Engine:
    """The one engine, made on first use (call under the lock)."""
    global _ENGINE
    if _ENGINE is None:
        _ENGINE = _Engine()
    return _ENGINE


def loaded() -> bool:
    """Whether the library has been loaded in this process."""
    return _ENGINE is not None


def synthesize(
    text: str,
    *,
    voice: str,
    rate: int,
    cancelled: Callable[[], bool] | None = None,
    end_pause: bool = False,
) -> tuple[np.ndarray, int]:
    """``text`` as speech: (16-bit mono samples, sample rate in Hz).

    ``voice`` is an espeak-ng voice, ``language`` or ``language+variant`` (``en-us+f3``);
    ``rate`` is in words per minute. Safe to call from several threads (they take turns).
    Text with nothing to say gives no samples. ``cancelled`` is asked after every 0.2 s of
    speech made; once it says True, synthesis ends and the speech so far is returned.
    ``end_pause`` adds the silence espeak-ng's command line leaves after the last sentence.
    """
    import numpy as np  # here, not at the top: ``python -m facilitator.espeak`` starts faster

    pcm, sample_rate = _speak(text, voice, rate, cancelled, end_pause)
    return np.frombuffer(pcm, dtype=np.int16), sample_rate


def _speak(
    text: str,
    voice: str,
    rate: int,
    cancelled: Callable[[], bool] | None,
    end_pause: bool,
) -> tuple[bytearray, int]:
    if isinstance(rate, bool) or not isinstance(rate, int) or not MIN_RATE <= rate <= MAX_RATE:
        raise FacilitatorError(
            f"speaking rate {rate} words per minute: give one from {MIN_RATE} to {MAX_RATE}"
        )
    with _LOCK:
        engine = _engine()
        if not text.strip():
            engine.set_voice(voice)  # a bad voice is reported even with nothing to say
            return bytearray(), engine.sample_rate
        return engine.synthesize(text, voice, rate, cancelled, end_pause), engine.sample_rate


def phonemes(text: str, *, voice: str = "en-us") -> str:
    """How ``voice`` pronounces ``text``, in IPA with stress marks (``siobhan`` → ``ʃɪvˈɔːn``).

    Words are separated by spaces, as espeak-ng's ``--ipa`` writes them; blank text gives "".
    """
    with _LOCK:
        engine = _engine()
        if not text.strip():
            engine.set_voice(voice)
            return ""
        return engine.phonemes(text, voice)


def write_wav(path: Path, text: str, *, voice: str, rate: int) -> Path:
    """``text`` spoken into ``path`` as espeak-ng's ``-w`` writes it: 16-bit mono PCM WAV at
    the library's rate (22050 Hz), ending with its pause. Like ``-w``, it replaces ``path``;
    the file appears whole, so a reader never sees half of it."""
    path = Path(path)
    pcm, sample_rate = _speak(text, voice, rate, None, True)
    if sys.byteorder == "big":  # WAV samples are little-endian
        swapped = array.array("h", bytes(pcm))
        swapped.byteswap()
        pcm = bytearray(swapped.tobytes())
    temp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    try:
        # Opened here, not by wave.open: it leaves a half-made writer behind when open fails.
        with open(temp, "xb") as handle, wave.open(handle, "wb") as out:
            out.setnchannels(1)
            out.setsampwidth(2)
            out.setframerate(sample_rate)
            out.writeframes(pcm)
        os.replace(temp, path)
    except OSError as exc:
        raise FacilitatorError(f"{path}: cannot write the speech ({exc.strerror or exc})") from None
    finally:
        with contextlib.suppress(OSError):
            temp.unlink()
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m facilitator.espeak -v VOICE -s RATE -w FILE TEXT``: the command line's
    options, for speech that depends on nothing said before; exit code 2 and one line on
    standard error for bad input."""
    parser = argparse.ArgumentParser(
        prog="python -m facilitator.espeak",
        description="Speak TEXT into a WAV file with the bundled espeak-ng.",
    )
    parser.add_argument("-v", dest="voice", default="en", help="voice, e.g. en-us or en-us+f3")
    parser.add_argument("-s", dest="rate", type=int, default=175, help="words per minute")
    parser.add_argument("-w", dest="wav", type=Path, required=True, help="WAV file to write")
    parser.add_argument("text", help="what to say")
    args = parser.parse_args(argv)
    try:
        write_wav(args.wav, args.text, voice=args.voice, rate=args.rate)
    except FacilitatorError as exc:
        print(f"python -m facilitator.espeak: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
