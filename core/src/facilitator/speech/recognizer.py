"""The command recognizer: PocketSphinx decoding an activity's grammar, with rejection.

:class:`CommandRecognizer` builds a grammar from a repertoire and the session's players,
gives every word a pronunciation, and decodes utterances with two PocketSphinx searches over
the same audio: the grammar (what staff may say) and a free phone loop (any sound at all).
How much better the phone loop explains the audio than the best sentence does, together with
how that sentence lines up with the audio, gives the confidence; below
:attr:`RecognizerSettings.min_confidence` the utterance is "not understood" rather than the
nearest command.

Known PocketSphinx 5 traps handled here: the acoustic model is ``get_model_path("en-us/en-us")``;
a grammar search must be activated after ``add_jsgf_string``; a grammar word missing from the
dictionary raises ``ValueError`` (so every word is resolved first, see
:mod:`facilitator.speech.pronounce`); ``AudioFile`` is never used (it installs a SIGINT
handler and fails off the main thread); and audio is fed in short blocks, since
``process_raw`` holds the GIL while it runs.
"""

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
from pydantic import Field

from facilitator.errors import FacilitatorError
from facilitator.models import FrozenModel, Repertoire
from facilitator.speech import confidence
from facilitator.speech.enrol import decoder_options
from facilitator.speech.grammar import CommandGrammar, Player
from facilitator.speech.pronounce import ACCENTS, accent_phones, espeak_phones, resolve
from facilitator.speech.results import SpeechResult

#: Samples per block handed to PocketSphinx (0.1 s): short, so other threads get the GIL.
BLOCK = 1600
_SEARCH = "commands"
_LOOP = "phones"


class RecognizerSettings(FrozenModel):
    """How the recognizer decodes, rejects and finds the ends of utterances.

    ``min_confidence`` (what a command or a control word needs to be proposed, and "yes" or
    "no" to answer a proposal) defaults to the threshold fitted with the confidence model. A
    live utterance ends before the endpointer hears silence only when its sentence is a command
    understood with at least ``early_confidence`` (a sentence that merely *starts* like one,
    "yes please, a little more soup", must not end early as "yes").
    ``noise_floor`` is the standard deviation (in 16-bit sample units, about -61 dBFS) of
    the faint noise added to every input: digital silence (synthesised or edited audio)
    makes the model's noise estimate collapse and the first word vanish into silence.
    """

    beam: float = Field(default=1e-100, gt=0, lt=1)
    word_beam: float = Field(default=1e-80, gt=0, lt=1)
    gaussians: int = Field(default=8, ge=1, le=64)
    noise_floor: float = Field(default=60.0, ge=0)
    min_confidence: float | None = Field(default=None, ge=0, le=1)
    endpointer_window: float = Field(default=0.3, gt=0)
    endpointer_ratio: float = Field(default=0.9, gt=0, lt=1)
    loop_beam: float = Field(default=1e-20, gt=0, lt=1)
    loop_downsample: int = Field(default=2, ge=1, le=4)
    hold_ms: float = Field(default=100.0, ge=0)
    early_confidence: float = Field(default=0.95, ge=0, le=1)
    max_utterance_s: float = Field(default=12.0, gt=0)


def _model_paths() -> tuple[str, str, str]:
    from pocketsphinx import get_model_path  # type: ignore[import-untyped]  # no types shipped

    return (
        get_model_path("en-us/en-us"),
        get_model_path("en-us/cmudict-en-us.dict"),
        get_model_path("en-us/en-us-phone.lm.bin"),
    )


class CommandRecognizer:
    """Recognizes an activity's spoken commands for one set of players.

    ``pronunciations`` gives phones (ARPAbet) for words the dictionary lacks or says wrongly;
    ``guess`` works out the rest (espeak-ng by default; None to require every word in the
    dictionary). Every word without a given pronunciation is also listened for as each of
    ``accents`` says it (espeak-ng voices, see :data:`~facilitator.speech.pronounce.ACCENTS`;
    ``()`` for the dictionary's pronunciations alone). ``voice`` is a staff member's voice
    profile folder (``facilitator enroll``, :mod:`~facilitator.speech.enrol`): both searches
    then use the model adapted to that voice. Call :meth:`set_players` when the session's
    players change.
    """

    def __init__(
        self,
        repertoire: Repertoire,
        players: Iterable[Player] = (),
        *,
        settings: RecognizerSettings | None = None,
        pronunciations: Mapping[str, str] | None = None,
        guess: Callable[[str], str | None] | None = espeak_phones,
        accents: Sequence[str] = ACCENTS,
        model: confidence.ConfidenceModel | None = None,
        voice: Path | None = None,
    ) -> None:
        from pocketsphinx import Decoder

        self.settings = settings or RecognizerSettings()
        #: The confidence model; the one shipped with the package unless another is given.
        self.model = model or confidence.load_model()
        self.repertoire = repertoire
        self._given = dict(pronunciations or {})
        self._guess = guess
        self._accents = tuple(accents)
        _, dictionary, phone_lm = _model_paths()
        #: The voice profile in use (None: the model as shipped).
        self.voice = voice
        common = {**decoder_options(voice), "dict": dictionary, "lm": None, "loglevel": "FATAL"}
        s = self.settings
        # bestpath re-scores the grammar's lattice and can return a path the grammar does not
        # allow ("go to the" for "go to the front"); the grammar search's own answer is right.
        self._decoder = Decoder(
            **common,
            bestpath=False,
            beam=s.beam,
            pbeam=s.beam,
            wbeam=s.word_beam,
            maxhmmpf=-1,
            topn=s.gaussians,
        )
        # The phone loop only weighs the sentence against "any sound": a narrow beam on every
        # second frame halves its cost and changes little in how well it explains the audio.
        self._loop = Decoder(**common, beam=s.loop_beam, pbeam=s.loop_beam, ds=s.loop_downsample)
        self._loop.add_allphone_file(_LOOP, phone_lm)
        self._loop.activate_search(_LOOP)
        self._added: dict[str, str] = {}
        #: Called with every result and the evidence behind its confidence (for fitting).
        self.observer: Callable[[SpeechResult, confidence.Evidence], None] | None = None
        self.grammar = CommandGrammar(repertoire)
        self.set_players(players)

    # --- grammar --------------------------------------------------------------------------

    def set_players(self, players: Iterable[Player]) -> None:
        """Listen for these players' names from now on."""
        grammar = CommandGrammar(self.repertoire, players)
        extra = resolve(grammar.sources, self._lookup, given=self._given, guess=self._guess)
        for word, phones in extra.items():
            if self._added.get(word) != phones:
                self._decoder.add_word(self._free_entry(word), phones, update=False)
                self._added[word] = phones
        given = {w.lower() for w in self._given}
        for word in grammar.words:
            # Every word, not only those an accent is known to mishear: a variant for "john"
            # alone pulls a British "George" over to it.
            if word in given:
                continue  # staff said how it sounds; espeak-ng's guesses would only compete
            known = self.pronunciations(word)
            for phones in accent_phones(word, self._accents):
                if phones not in known:
                    self._decoder.add_word(self._free_entry(word), phones, update=False)
                    known += (phones,)
        try:
            # add_word(update=False) defers rebuilding; adding the grammar rebuilds everything.
            self._decoder.add_jsgf_string(_SEARCH, grammar.jsgf())
        except ValueError as exc:  # a word the checks above missed; should not happen
            raise FacilitatorError(f"the speech grammar could not be built: {exc}") from None
        self._decoder.activate_search(_SEARCH)
        self.grammar = grammar

    def _free_entry(self, word: str) -> str:
        """``word``, or its first unused variant ``word(2)``, ``word(3)``… when the dictionary
        already has it: PocketSphinx refuses to replace an entry, but a grammar listens for
        every variant of its words, so a given pronunciation is heard beside the dictionary's."""
        entry, n = word, 1
        while self._decoder.lookup_word(entry) is not None:
            n += 1
            entry = f"{word}({n})"
        return entry

    def _lookup(self, word: str) -> str | None:
        return self._added.get(word) or self._decoder.lookup_word(word)

    def pronunciation(self, word: str) -> str | None:
        """The phones the recognizer expects for ``word`` (None if it does not know it)."""
        return self._lookup(word)

    def pronunciations(self, word: str) -> tuple[str, ...]:
        """Every pronunciation of ``word`` the grammar listens for: the dictionary's, a given
        or worked-out one, and the accents' variants."""
        out: list[str] = []
        entry, n = word, 1
        while (phones := self._decoder.lookup_word(entry)) is not None:
            out.append(phones)
            n += 1
            entry = f"{word}({n})"
        return tuple(out)

    # --- decoding -------------------------------------------------------------------------

    @property
    def min_confidence(self) -> float:
        """Below this confidence a sentence is "not understood" rather than proposed: a command
        and a control word alike, as every one is confirmed
        (:class:`~facilitator.speech.confirm.ConfirmationFlow`)."""
        chosen = self.settings.min_confidence
        return self.model.threshold if chosen is None else chosen

    def begin(self, *, start_s: float = 0.0, source: str | None = None) -> "Utterance":
        """Start an utterance; feed it audio and finish it (one at a time per recognizer)."""
        return Utterance(self, start_s=start_s, source=source)

    def decode(self, samples: np.ndarray, *, source: str | None = None) -> SpeechResult:
        """Decode ``samples`` (16 kHz, mono) as one utterance."""
        utterance = self.begin(source=source)
        utterance.feed(samples)
        return utterance.finish()

    def noise(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """The faint noise floor added to ``count`` samples (see ``noise_floor``)."""
        return rng.normal(0.0, self.settings.noise_floor, count)


class Utterance:
    """One utterance being decoded: both searches advance together as audio arrives."""

    def __init__(self, recognizer: CommandRecognizer, *, start_s: float, source: str | None):
        self._recognizer = recognizer
        self._decoder = recognizer._decoder
        self._loop = recognizer._loop
        self._rng = np.random.default_rng(0)
        self._audio: list[np.ndarray] = []
        self._cpu = 0.0
        self.start_s = start_s
        self.source = source
        #: Set by :meth:`finish`: where the last word ended (stream time) and what finishing cost.
        self.speech_end_s = start_s
        self.finish_ms = 0.0
        started = time.thread_time()
        self._decoder.start_utt()
        self._loop.start_utt()
        self._cpu += time.thread_time() - started

    @property
    def samples(self) -> int:
        """Samples fed so far."""
        return sum(len(a) for a in self._audio)

    def feed(self, samples: np.ndarray, *, add_floor: bool = True) -> None:
        """Decode more audio (16 kHz int16); ``add_floor=False`` if it already has it."""
        started = time.thread_time()
        audio = np.asarray(samples)
        if add_floor:
            audio = _with_floor(audio, self._recognizer.noise(len(audio), self._rng))
        self._audio.append(audio)
        for i in range(0, len(audio), BLOCK):
            block = audio[i : i + BLOCK].tobytes()
            self._decoder.process_raw(block)
            self._loop.process_raw(block)
        self._cpu += time.thread_time() - started

    def partial(self) -> str:
        """The best sentence so far (may be incomplete)."""
        hyp = self._decoder.hyp()
        return hyp.hypstr if hyp is not None else ""

    def confidence_so_far(self) -> float:
        """The confidence of the best sentence so far, without ending the utterance (0 when
        it is no sentence of the grammar)."""
        started = time.thread_time()
        text = self.partial()
        score = 0.0
        if text and self._recognizer.grammar.interpret(text) is not None:
            audio = np.concatenate(self._audio) if self._audio else np.zeros(0, np.int16)
            evidence = confidence.Evidence.gather(self._decoder, self._loop, audio)
            score = confidence.estimate(evidence, self._recognizer.model)
        self._cpu += time.thread_time() - started
        return score

    def finish(self) -> SpeechResult:
        """End the utterance and say what it was."""
        started = time.thread_time()
        self._decoder.end_utt()
        self._loop.end_utt()
        audio = np.concatenate(self._audio) if self._audio else np.zeros(0, np.int16)
        heard = self._decoder.hyp()
        text = heard.hypstr if heard is not None else ""
        meaning = self._recognizer.grammar.interpret(text) if text else None
        evidence = confidence.Evidence.gather(self._decoder, self._loop, audio)
        score = 0.0
        if meaning is not None:
            score = confidence.estimate(evidence, self._recognizer.model)
        understood = meaning is not None and score >= self._recognizer.min_confidence
        if evidence.last_word_end is not None:
            self.speech_end_s = self.start_s + evidence.last_word_end / confidence.FRAMES_PER_S
        self.finish_ms = (time.thread_time() - started) * 1000
        self._cpu += time.thread_time() - started
        result = SpeechResult(
            text=text,
            command=meaning.command if understood and meaning else None,
            control=meaning.control if understood and meaning else None,
            confidence=round(score, 4),
            decode_ms=round(self._cpu * 1000, 2),
            start_s=round(self.start_s, 3),
            end_s=round(self.start_s + len(audio) / 16000, 3),
            source=self.source,
        )
        if self._recognizer.observer is not None:
            self._recognizer.observer(result, evidence)
        return result


def _with_floor(audio: np.ndarray, noise: np.ndarray) -> np.ndarray:
    return np.clip(np.round(audio.astype(np.float64) + noise), -32768, 32767).astype(np.int16)


def recognizer_for(
    repertoire: Repertoire,
    players: Sequence[Player] = (),
    **options: object,
) -> CommandRecognizer:
    """A recognizer, with PocketSphinx's absence, or its refusal of a voice profile's files
    (``voice=``), reported as one clear error."""
    try:
        import pocketsphinx  # noqa: F401
    except ImportError:
        raise FacilitatorError(
            "speech needs the pocketsphinx package (pip install pocketsphinx)"
        ) from None
    voice = options.get("voice")
    try:
        return CommandRecognizer(repertoire, players, **options)  # type: ignore[arg-type]
    except RuntimeError as exc:  # PocketSphinx says only that it failed to initialise
        if not isinstance(voice, Path):
            raise
        raise FacilitatorError(
            f"voice profile {voice.name}: the speech recognizer cannot load it ({exc}); "
            f"enroll again: facilitator enroll ACTIVITY --name {voice.name} --force"
        ) from None
