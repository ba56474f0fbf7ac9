"""Voice input for the teaching app: one spoken command per press of Space.

:class:`VoiceInput` hears one utterance at a time with the speech package's recognizer (a
PocketSphinx grammar built from the activity's phrases and the session's player names), from
the microphone, found by the endpointer so staff just speak, or from WAV recordings given with
``--wav`` (one per press). It blocks while it listens: the Demonstrate screen calls it from a
worker thread. Without a microphone, PortAudio or pocketsphinx it raises one clear
:class:`~facilitator.errors.FacilitatorError`, and the keys keep working; a microphone that
cannot be used is :class:`NoMicrophone`, whose message is short and in staff words, the
technical reason kept apart for the message history.

It listens with a staff member's voice profile (``facilitator enroll``,
:mod:`facilitator.speech.enrol`) or the model as shipped, and :meth:`VoiceInput.use` changes
the profile while the app runs.
"""

import threading
import time
from collections import deque
from collections.abc import Mapping, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING

from facilitator.errors import FacilitatorError
from facilitator.models import Repertoire, UserObservation

if TYPE_CHECKING:  # the speech package loads pocketsphinx; it is imported on first use
    from facilitator.speech.recognizer import CommandRecognizer
    from facilitator.speech.results import SpeechResult

#: How long the microphone waits for speech before giving up.
SILENCE_S = 10.0


class NoMicrophone(FacilitatorError):
    """No microphone can be used on this computer; ``detail`` says why, in full."""

    def __init__(self, detail: str) -> None:
        super().__init__("No microphone here: use the keys, or type with /")
        self.detail = detail


#: What the indicator calls the model as shipped, used without a profile.
STANDARD = "standard"


class VoiceInput:
    """Hears one command at a time, from the microphone or from ``wavs`` in turn.

    ``profile`` is the voice profile folder to listen with (None: the wheel's model);
    ``voices`` is where profiles are kept, for choosing another (default
    ``$XDG_DATA_HOME/facilitator/voices``).
    """

    def __init__(
        self,
        wavs: Sequence[Path] | None = None,
        *,
        device: int | str | None = None,
        pronunciations: Mapping[str, str] | None = None,
        profile: Path | None = None,
        voices: Path | None = None,
    ):
        self.wavs = deque(Path(w) for w in wavs or ())
        self.pronunciations = dict(pronunciations or {})
        self.from_files = bool(self.wavs)
        self.device = device
        #: The voice profile the next listening uses; None for the wheel's model.
        self.profile = Path(profile) if profile is not None else None
        self._voices = Path(voices) if voices is not None else None
        self._recognizer: CommandRecognizer | None = None
        self._players: tuple = ()
        # Held while listening (in a worker) and while the recognizer is replaced.
        self._lock = threading.Lock()
        self._stop = threading.Event()

    @property
    def voices(self) -> Path:
        """Where voice profiles are kept."""
        from facilitator.speech.enrol import voices_root

        return self._voices if self._voices is not None else voices_root()

    @property
    def profile_name(self) -> str:
        """The profile in use by name, or :data:`STANDARD` for the wheel's model."""
        return self.profile.name if self.profile is not None else STANDARD

    def profiles(self) -> list[str]:
        """The names of the profiles that can be chosen."""
        from facilitator.speech.enrol import profile_names

        return profile_names(self.voices)

    def use(
        self,
        profile: Path | None,
        repertoire: Repertoire | None = None,
        users: Sequence[UserObservation] = (),
    ) -> None:
        """Listen with ``profile`` (None: the wheel's model) from the next utterance on.

        The profile is checked and, given the ``repertoire``, the recognizer is built with it
        now, so that a profile that cannot be loaded is one error and the one in use stays.
        It waits for a listening under way to end: call it from a worker thread.
        """
        from facilitator.speech.enrol import read_profile
        from facilitator.speech.grammar import players_of
        from facilitator.speech.recognizer import recognizer_for

        if profile is not None:
            read_profile(profile)
        with self._lock:
            if repertoire is not None:
                players = players_of(users)
                recognizer = recognizer_for(
                    repertoire, players, voice=profile, pronunciations=self.pronunciations
                )
                self._recognizer, self._players = recognizer, players
            else:
                self._recognizer = None  # built with the profile on the next listening
            self.profile = profile

    def stop(self) -> None:
        """Stop listening (from any thread); :meth:`listen` then hears nothing."""
        self._stop.set()

    def listen(self, repertoire: Repertoire, users: Sequence[UserObservation]) -> "SpeechResult":
        """The next utterance, decoded for ``repertoire`` and these players."""
        with self._lock:
            self._stop.clear()
            recognizer = self._recognizer_for(repertoire, users)
            if self.from_files:
                return self._from_file(recognizer)
            return self._from_microphone(recognizer)

    def _recognizer_for(self, repertoire: Repertoire, users: Sequence[UserObservation]):
        from facilitator.speech.grammar import players_of
        from facilitator.speech.recognizer import recognizer_for

        players = players_of(users)
        old = self._recognizer
        if old is None or old.repertoire != repertoire or old.voice != self.profile:
            self._recognizer = recognizer_for(
                repertoire, players, voice=self.profile, pronunciations=self.pronunciations
            )
        elif players != self._players:
            old.set_players(players)
        self._players = players
        return self._recognizer

    def _from_file(self, recognizer) -> "SpeechResult":
        from facilitator.speech.audio import read_wav
        from facilitator.speech.listening import Listener

        if not self.wavs:
            raise FacilitatorError("no recording left to listen to (--wav); use the keys")
        path = self.wavs.popleft()
        listener = Listener(recognizer, source=str(path))
        results = listener.feed(read_wav(path)) + listener.finish()
        return _first(results, str(path))

    def _from_microphone(self, recognizer) -> "SpeechResult":
        from facilitator.speech.audio import Microphone
        from facilitator.speech.listening import Listener

        listener = Listener(recognizer, source="microphone")
        # Past this, any utterance begun in time would have ended (they are cut at a maximum).
        deadline = time.monotonic() + SILENCE_S + recognizer.settings.max_utterance_s
        with ExitStack() as stack:
            try:
                microphone = stack.enter_context(Microphone(self.device))
            except FacilitatorError as exc:
                raise NoMicrophone(str(exc)) from None
            for block in microphone.blocks():
                results = listener.feed(block)
                if results:
                    microphone.stop()
                    return _first(results, "microphone")
                if self._stop.is_set():
                    microphone.stop()
                    raise FacilitatorError("stopped listening")
                if time.monotonic() > deadline:
                    microphone.stop()
                    raise FacilitatorError(
                        f"heard no command for {SILENCE_S:.0f} s; press Space and speak again"
                    )
        raise FacilitatorError("the microphone stopped; press Space to listen again")


def _first(results: list["SpeechResult"], source: str) -> "SpeechResult":
    """The first understood utterance, else the first one heard, else an empty "not understood"."""
    from facilitator.speech.results import SpeechResult

    for result in results:
        if result.understood:
            return result
    if results:
        return results[0]
    return SpeechResult(text="", confidence=0.0, decode_ms=0.0, source=source)


def voice_input(
    wavs: Sequence[Path] | None = None,
    *,
    device: int | str | None = None,
    pronunciations: Mapping[str, str] | None = None,
    profile: Path | None = None,
    voices: Path | None = None,
) -> VoiceInput:
    """The app's voice input: the recordings given, else the microphone (checked on first use),
    heard with the voice ``profile`` folder (None: the wheel's model)."""
    return VoiceInput(
        wavs, device=device, pronunciations=pronunciations, profile=profile, voices=voices
    )
