"""Finding utterances in a stream of audio, so staff just speak: no button to hold.

:class:`Listener` runs PocketSphinx's endpointer over the audio to find where speech starts,
then feeds the recognizer every block as it arrives, so decoding keeps up with the speaker.
An utterance ends when the endpointer hears enough silence, or sooner, when the decoder's
best sentence is a whole command that nothing longer could extend, has not changed for
``hold_ms``, the speaker has stopped (no speech for the voice-activity detector, or a level
back near the background heard before the utterance, which keeps working in steady noise),
and the command is understood with at least ``early_confidence`` (staff should not wait a
third of a second after every "yes"; a sentence that only starts like a command goes on).
Push-to-talk is the same recognizer without the endpointer: :meth:`CommandRecognizer.decode`
on what was recorded while the key was held.
"""

import math
from collections import deque

import numpy as np

from facilitator.speech.recognizer import CommandRecognizer, Utterance
from facilitator.speech.results import SpeechResult

RATE = 16000
#: A frame less than this far (dB) above the background counts as the speaker having stopped.
ABOVE_BACKGROUND_DB = 3.0


class Listener:
    """Splits a stream into utterances and decodes each one; feed it blocks of any size.

    ``source`` names the stream in the results. Results carry ``latency_ms``: the time from
    the end of the last word (as the decoder placed it) to the decision, in stream time, plus
    the processor time the decision took.
    """

    def __init__(self, recognizer: CommandRecognizer, *, source: str | None = None) -> None:
        from pocketsphinx import Endpointer, Vad  # type: ignore[import-untyped]  # untyped

        self.recognizer = recognizer
        settings = recognizer.settings
        self.source = source
        self._endpointer = Endpointer(
            window=settings.endpointer_window, ratio=settings.endpointer_ratio
        )
        self._vad = Vad(Vad.STRICT)
        self._frame = self._endpointer.frame_bytes // 2
        self._frame_s = self._frame / RATE
        window = math.ceil(settings.endpointer_window / self._frame_s)
        self._history: deque[np.ndarray] = deque(maxlen=window + 2)
        self._quiet_needed = max(1, math.ceil(settings.hold_ms / 1000 / self._frame_s))
        self._pending = np.zeros(0, dtype=np.int16)
        self._rng = np.random.default_rng(0)
        self._position = 0  # samples taken so far
        self._utterance: Utterance | None = None
        self._draining = False
        self._stable = ("", 0.0)
        self._quiet = 0
        self._background = -math.inf
        self._doubted = False

    @property
    def time_s(self) -> float:
        """Stream time of the audio taken so far, in seconds."""
        return self._position / RATE

    def feed(self, samples: np.ndarray) -> list[SpeechResult]:
        """Take more audio (16 kHz int16); returns the utterances that ended in it."""
        audio = np.concatenate([self._pending, np.asarray(samples, dtype=np.int16)])
        whole = len(audio) - len(audio) % self._frame
        self._pending = audio[whole:]
        results: list[SpeechResult] = []
        for i in range(0, whole, self._frame):
            result = self._step(audio[i : i + self._frame])
            if result is not None:
                results.append(result)
        return results

    def finish(self) -> list[SpeechResult]:
        """End of the stream: the utterance still open, if any."""
        if self._utterance is None:
            return []
        if len(self._pending):
            self._utterance.feed(self._pending)
            self._position += len(self._pending)
            self._pending = np.zeros(0, dtype=np.int16)
        return [self._end()]

    def _step(self, raw: np.ndarray) -> SpeechResult | None:
        recognizer = self.recognizer
        frame = np.clip(
            np.round(raw + recognizer.noise(len(raw), self._rng)), -32768, 32767
        ).astype(np.int16)
        self._position += len(frame)
        self._endpointer.process(frame.tobytes())
        speaking = self._endpointer.in_speech
        self._history.append(frame)
        if self._draining:
            self._draining = speaking
            return None
        if self._utterance is None:
            if speaking:
                self._open()
            return None
        self._utterance.feed(frame, add_floor=False)
        self._quiet = 0 if self._voiced(frame) else self._quiet + 1
        if not speaking:
            return self._end()
        too_long = self._utterance.samples / RATE > recognizer.settings.max_utterance_s
        if too_long:
            self._draining = True
            return self._end()
        if self._complete():
            if self._utterance.confidence_so_far() >= recognizer.settings.early_confidence:
                self._draining = True
                return self._end()
            # Not sure enough to stop here: listen on until the endpointer hears silence.
            self._doubted = True
        return None

    def _voiced(self, frame: np.ndarray) -> bool:
        """True while the speaker is still speaking: the voice-activity detector hears speech
        and the frame stands :data:`ABOVE_BACKGROUND_DB` above the background heard before the
        utterance (in steady noise the detector hears speech everywhere)."""
        if not self._vad.is_speech(frame.tobytes()):
            return False
        return _level(frame) > self._background + ABOVE_BACKGROUND_DB

    def _open(self) -> None:
        # The endpointer decides a window after speech began: start from the kept frames.
        start = self.time_s - len(self._history) * self._frame_s
        self._utterance = self.recognizer.begin(start_s=max(0.0, start), source=self.source)
        for frame in self._history:
            self._utterance.feed(frame, add_floor=False)
        self._stable = ("", self.time_s)
        self._quiet = 0
        self._doubted = False  # a sentence was not sure enough to end on: wait for silence
        # The quietest kept frames are the background the speaker started from.
        levels = sorted(_level(f) for f in self._history)
        self._background = float(np.mean(levels[: max(1, len(levels) // 3)]))

    def _complete(self) -> bool:
        """True when the best sentence is a whole, final command and the speaker has stopped."""
        assert self._utterance is not None
        text = self._utterance.partial()
        if text != self._stable[0]:
            self._stable = (text, self.time_s)
            return False
        grammar = self.recognizer.grammar
        held = (self.time_s - self._stable[1]) * 1000 >= self.recognizer.settings.hold_ms
        return (
            held
            and not self._doubted
            and self._quiet >= self._quiet_needed
            and grammar.interpret(text) is not None
            and not grammar.extendable(text)
        )

    def _end(self) -> SpeechResult:
        assert self._utterance is not None
        utterance, self._utterance = self._utterance, None
        result = utterance.finish()
        waited = max(0.0, self.time_s - utterance.speech_end_s) * 1000
        return result.model_copy(update={"latency_ms": round(waited + utterance.finish_ms, 2)})


def _level(frame: np.ndarray) -> float:
    """A frame's energy in dB."""
    return 10 * math.log10(float(np.mean(frame.astype(np.float64) ** 2)) + 1.0)
