"""How sure the recognizer is that an utterance is the sentence it decoded.

A grammar search always answers with *some* sentence, even for chatter or a cough, so the
answer is checked against evidence that does not assume the grammar:

- a free phone loop decoded over the same audio: how much better it explains the sound
  (per frame, and per frame of speech), how many phones it hears compared with the sentence's,
  and how far its phones are from the sentence's (edit distance);
- how the sentence lines up with the audio: speech swallowed by silence or noise inside or
  around the words, and words stretched or squeezed far beyond a phone's usual length;
- how loud the speech stands above the background, and how much of it is voiced (a cough or a
  knock has no pitch);
- word by word, how much better the phone loop explains each word's frames: a sentence that
  shares most of its words with a command ("go to the kitchen") fails on the word it does not.

A small neural network (one hidden layer) turns these into a probability. Its weights, in
``confidence.json`` beside this module, were fitted by ``python benchmarks/speech.py --fit``
on espeak-ng voices and sentences that the benchmark does not use.
"""

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydantic import Field, model_validator

from facilitator.errors import DataFileError
from facilitator.jsonio import read_json_model
from facilitator.models import FrozenModel

#: Decoder frames per second (10 ms frames).
FRAMES_PER_S = 100
#: Words of the grammar search's segmentation that are not words.
FILLERS = frozenset({"<s>", "</s>", "<sil>", "(NULL)", "[NOISE]", "++NOISE++", "[SPEECH]"})
#: Phones of the phone loop that are not speech.
NON_PHONES = frozenset({"SIL", "+NSN+", "+SPN+", "(NULL)", "<s>", "</s>", "<sil>"})
_LOG_BASE = math.log(1.0001)  # PocketSphinx's log base: scores come back as 1.0001**score

#: Names of the features, in the order of :meth:`Evidence.features`.
FEATURES = (
    "speech_in_inner_silence",
    "speech_in_outer_silence",
    "longest_phone_frames",
    "shortest_phone_frames",
    "mean_phone_frames",
    "worst_word_score",
    "mean_word_score",
    "words",
    "span_over_speech",
    "dynamic_range_db",
    "loop_gain_per_frame",
    "phone_distance",
    "phone_ratio",
    "loop_gain_per_speech_frame",
    "worst_word_loop_gain",
    "mean_word_loop_gain",
    "voiced_fraction",
)

MODEL_FILE = Path(__file__).with_name("confidence.json")


class ConfidenceModel(FrozenModel):
    """A fitted model over :data:`FEATURES`, and the thresholds chosen with it.

    The standardised features go through one hidden layer of rectified units (``hidden``, one
    row of weights per unit, and ``hidden_bias``) when there is one, then a logistic output
    (``weights``, ``bias``). The hidden layer lets the model weigh the evidence differently in
    noise, where every sentence fits the audio less well, than in a quiet room.

    ``threshold`` is the confidence a command or a spoken control word needs to be
    *proposed* (and "yes" or "no" to answer a proposal): staff confirm every proposal, so a
    wrong one costs a "no" while a right one rejected costs saying it again. Every array must
    have one entry per feature (or per hidden unit), as the file is checked when it is read.
    """

    features: tuple[str, ...]
    mean: tuple[float, ...]
    scale: tuple[float, ...]
    hidden: tuple[tuple[float, ...], ...] = ()
    hidden_bias: tuple[float, ...] = ()
    weights: tuple[float, ...]
    bias: float
    threshold: float = Field(ge=0, le=1)
    fitted_on: str = ""

    @model_validator(mode="after")
    def _shapes(self) -> "ConfidenceModel":
        n = len(self.features)
        if len(self.mean) != n or len(self.scale) != n:
            raise ValueError("mean and scale need one value per feature")
        if any(len(row) != n for row in self.hidden) or len(self.hidden_bias) != len(self.hidden):
            raise ValueError("every hidden unit needs one weight per feature and a bias")
        if len(self.weights) != (len(self.hidden) or n):
            raise ValueError("the output needs one weight per hidden unit (or feature)")
        return self

    def probability(self, values: np.ndarray) -> float:
        """The probability for one feature vector (0 when a feature is missing)."""
        if np.isnan(values).any():
            return 0.0
        z = (values - np.asarray(self.mean)) / np.asarray(self.scale)
        if self.hidden:
            z = np.maximum(0.0, np.asarray(self.hidden) @ z + np.asarray(self.hidden_bias))
        margin = float(np.dot(np.asarray(self.weights), z) + self.bias)
        return 1.0 / (1.0 + math.exp(-max(-50.0, min(50.0, margin))))


#: Used until a model has been fitted: every sentence gets an even chance.
UNFITTED = ConfidenceModel(
    features=FEATURES,
    mean=(0.0,) * len(FEATURES),
    scale=(1.0,) * len(FEATURES),
    weights=(0.0,) * len(FEATURES),
    bias=0.0,
    threshold=0.5,
    fitted_on="not fitted",
)


@functools.cache
def load_model(path: Path = MODEL_FILE) -> ConfidenceModel:
    """The fitted model shipped with the package (:data:`UNFITTED` if there is none)."""
    if not path.exists():
        return UNFITTED
    try:
        model = read_json_model(path, ConfidenceModel, "confidence model")
    except DataFileError as exc:
        raise DataFileError(f"{path}: not a confidence model ({exc})") from None
    if model.features != FEATURES:
        raise DataFileError(
            f"{path}: fitted for other features; refit with python benchmarks/speech.py --fit"
        )
    return model


def _log(value: float) -> float:
    return math.log(value) if value > 0 else -1e9


def _raw(score: float) -> float:
    """A hypothesis score back in PocketSphinx's integer log units."""
    return math.log(score) / _LOG_BASE if score > 0 else -1e12


def edit_distance(a: list[str], b: list[str]) -> int:
    """Levenshtein distance between two phone sequences."""
    previous = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        current = [i] + [0] * len(b)
        for j, y in enumerate(b, 1):
            current[j] = min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (x != y))
        previous = current
    return previous[-1]


def frame_energies(audio: np.ndarray) -> np.ndarray:
    """Energy of each 10 ms frame, in dB."""
    size = 16000 // FRAMES_PER_S
    count = len(audio) // size
    frames = audio[: count * size].astype(np.float64).reshape(count, size)
    return 10 * np.log10(np.mean(frames**2, axis=1) + 1.0)


@dataclass(frozen=True)
class Evidence:
    """What the two searches said about one utterance, and the utterance's loudness."""

    words: tuple[tuple[str, int, int, float], ...]  # word, first frame, last frame, log score
    word_phones: tuple[int, ...]  # how many phones each word has
    fillers: tuple[tuple[int, int], ...]
    sentence_phones: tuple[str, ...]
    loop_phones: tuple[str, ...]
    grammar_score: float
    loop_score: float
    frames: int
    energies: np.ndarray
    loop_segments: tuple[tuple[int, int, float], ...] = ()  # first frame, last frame, log score
    voicing: np.ndarray | None = None  # pitch strength of each 10 ms frame (0 to 1)

    @property
    def last_word_end(self) -> int | None:
        """Frame after the last word, or None when no word was placed."""
        return self.words[-1][2] + 1 if self.words else None

    @classmethod
    def gather(cls, decoder, loop, audio: np.ndarray) -> "Evidence":
        """Read both PocketSphinx searches after ``end_utt``."""
        hyp, loop_hyp = decoder.hyp(), loop.hyp()
        words: list[tuple[str, int, int, float]] = []
        fillers: list[tuple[int, int]] = []
        phones: list[str] = []
        counts: list[int] = []
        if hyp is not None:
            for seg in decoder.seg():
                if seg.word in FILLERS:
                    if seg.word != "(NULL)":
                        fillers.append((seg.start_frame, seg.end_frame))
                    continue
                words.append((seg.word, seg.start_frame, seg.end_frame, _log(seg.ascore)))
                said = (decoder.lookup_word(seg.word) or "").split()
                phones += said
                counts.append(len(said))
        loop_phones, loop_segments = [], []
        if loop_hyp is not None:
            # A downsampled loop scores every ds-th frame; scale to compare with the grammar's.
            ds = int(loop.config["ds"])
            for seg in loop.seg():
                if seg.word not in NON_PHONES:
                    loop_phones.append(seg.word)
                if seg.start_frame >= 0:
                    loop_segments.append((seg.start_frame, seg.end_frame, ds * _log(seg.ascore)))
        return cls(
            words=tuple(words),
            word_phones=tuple(counts),
            fillers=tuple(fillers),
            sentence_phones=tuple(phones),
            loop_phones=tuple(loop_phones),
            grammar_score=_raw(hyp.score) if hyp is not None else -1e12,
            loop_score=_raw(loop_hyp.score) if loop_hyp is not None else -1e12,
            frames=decoder.n_frames(),
            energies=frame_energies(audio),
            loop_segments=tuple(loop_segments),
            voicing=frame_voicing(audio),
        )

    def features(self) -> np.ndarray:
        """The values :data:`FEATURES` names; None-like cases get values far on the bad side."""
        if not self.words or not len(self.energies):
            return np.full(len(FEATURES), np.nan)
        energies = self.energies
        floor, peak = np.percentile(energies, 10), np.percentile(energies, 95)
        speech = energies > floor + 0.3 * (peak - floor)
        total = max(1, int(speech.sum()))
        first, last = self.words[0][1], self.words[-1][2]

        def heard(a: int, b: int) -> int:
            return int(speech[a : b + 1].sum())

        inner = sum(heard(a, b) for a, b in self.fillers if a >= first and b <= last)
        outer = sum(heard(a, b) for a, b in self.fillers if b < first or a > last)
        per_phone, per_frame = [], []
        for (_, a, b, score), phones in zip(self.words, self.word_phones, strict=True):
            per_phone.append((b - a + 1) / max(1, phones))
            per_frame.append(score / (b - a + 1))
        total_score = sum(w[3] for w in self.words) / sum(w[2] - w[1] + 1 for w in self.words)
        gain = self.grammar_score - self.loop_score
        sentence = list(self.sentence_phones)
        word_gains = word_loop_gains(self.words, self.loop_segments) or [-1e3]
        frames_of = [w[2] - w[1] + 1 for w in self.words]
        voicing = self.voicing if self.voicing is not None else np.zeros(len(energies))
        voiced = voicing[first : last + 1][speech[first : last + 1]]  # both are per 10 ms
        return np.array(
            [
                inner / total,
                outer / total,
                max(per_phone),
                min(per_phone),
                float(np.mean(per_phone)),
                min(per_frame) * 100,
                total_score * 100,
                len(self.words),
                (last - first + 1) / total,
                peak - floor,
                gain / max(1, self.frames),
                edit_distance(list(self.loop_phones), sentence) / max(1, len(sentence)),
                len(self.loop_phones) / max(1, len(sentence)),
                gain / total,
                min(word_gains),
                float(np.average(word_gains, weights=frames_of)),
                float(np.mean(voiced > 0.5)) if len(voiced) else 0.0,
            ]
        )


def frame_voicing(audio: np.ndarray) -> np.ndarray:
    """Pitch strength of each 10 ms frame: the highest normalised autocorrelation at a lag of
    a voice's pitch (60–400 Hz), over a 30 ms window."""
    hop, size = 16000 // FRAMES_PER_S, 480
    count = len(audio) // hop
    if count == 0:
        return np.zeros(0)
    padded = np.concatenate([audio.astype(np.float64), np.zeros(size)])
    index = np.arange(count)[:, None] * hop + np.arange(size)[None, :]
    windows = padded[index]
    windows -= windows.mean(axis=1, keepdims=True)
    spectrum = np.fft.rfft(windows, 2 * size, axis=1)
    correlation = np.fft.irfft(np.abs(spectrum) ** 2, axis=1)[:, :size]
    energy = correlation[:, :1] + 1e-9
    return np.clip(np.max(correlation[:, 40:267], axis=1) / energy[:, 0], 0.0, 1.0)


def word_loop_gains(
    words: tuple[tuple[str, int, int, float], ...], segments: tuple[tuple[int, int, float], ...]
) -> list[float]:
    """For each word, its score minus the phone loop's over the same frames, per frame."""
    gains = []
    for _, first, last, score in words:
        loop = 0.0
        for a, b, seg_score in segments:
            overlap = min(b, last) - max(a, first) + 1
            if overlap > 0:
                loop += seg_score * overlap / (b - a + 1)
        gains.append((score - loop) * 100 / (last - first + 1))
    return gains


def estimate(evidence: Evidence, model: ConfidenceModel | None = None) -> float:
    """The probability that the decoded sentence is what was said."""
    return (model or load_model()).probability(evidence.features())
