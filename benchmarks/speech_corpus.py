"""The speech benchmark's corpus: voices, recordings, sentences that are not commands, sounds.

- Voices (:data:`VOICES`, :data:`FIT_VOICES`, :data:`HELD_OUT_VOICES`): espeak-ng's (bundled)
  and, where Debian's packages are installed, Festival's diphone and HTS voices. The fitting
  voices are used for the confidence model alone; the benchmark voices for nothing but the
  benchmark; the held-out voices also speak accents no pronunciation variant was derived from
  (West Midlands, New York) or come from another synthesizer altogether.
- Real recordings (:func:`recordings`): the utterances Debian's ``pocketsphinx-testdata``
  ships. None of them is a command, so they measure what real speech that is not a command
  does (it must not be proposed).
- Two separate sets of sentences that are not commands: :data:`OUT_OF_GRAMMAR` is what the
  benchmark measures false accepts on; :data:`FIT_OUT_OF_GRAMMAR` is only for fitting the
  confidence model (``speech.py --fit``), so the benchmark's sentences are never seen in
  fitting. Both are what people say in a care home's activity room, and both hold near
  misses: sentences that share words with commands ("go to the kitchen", "she always tells
  the same joke").
- Non-speech sounds (:func:`sound`) and noise (:func:`noise`): pink and white.
"""

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

OUT_OF_GRAMMAR = (
    "could you pass me the salt please",
    "what time is lunch today",
    "i think it is going to rain this afternoon",
    "my daughter is visiting on sunday",
    "have you seen my glasses anywhere",
    "the tea is a little too hot",
    "i used to play this game with my sister",
    "can we open the window a bit",
    "it is very warm in here today",
    "did you watch the news last night",
    "i need to go to the washroom",
    "where did i put my cardigan",
    "the garden looks lovely this time of year",
    "my grandson just started university",
    "what are we having for dinner",
    "i would like another cup of coffee",
    "this chair is not very comfortable",
    "turn the television down please",
    "when is the doctor coming",
    "my knees are sore this morning",
    "i could not sleep last night",
    "that was a lovely song on the radio",
    "do you know what day it is",
    "the bus was late again",
    "i miss my old house sometimes",
    "could you help me with my shoes",
    "the nurse said i can walk outside later",
    "she makes the best apple pie",
    "let us sit by the fireplace",
    "i have not seen that film in years",
    "what a beautiful morning it is",
    "the flowers came from my son",
    "i think i left my book in the lounge",
    "is it time for my medication",
    "we should play cards after supper",
    "my hearing aid needs a new battery",
    "the music is a bit loud",
    "i remember when bread cost five cents",
    "could you read me the newspaper",
    "how is your family doing",
    "i want to call my daughter",
    "go to the kitchen and get some water",
    "tell me a story about your childhood",
    "call my son on the phone",
    "say that again please",
    "next week is my birthday",
    "mark my words it will snow tomorrow",
    "move the table over there",
    "bring me a blanket please",
    "keep the door open",
    "well that was a surprise",
    "welcome to the dining room",
    "goodbye for now see you tomorrow",
    "the front door is locked",
    "remove your coat it is warm inside",
    "celebrate your birthday with cake",
    "encourage them to drink more water",
    "i do not know the answer",
    "no thank you i am full",
    "yes i would love some more soup",
    "pause the music for a moment",
    "undo the buttons on my sleeve",
    "a new game of checkers",
    "number nine is my lucky number",
    "who won the hockey game last night",
    "my favourite colour is blue",
    "the cat is sleeping on the sofa",
    "please close the curtains",
    "i would like to go for a walk",
    "the soup needs more pepper",
    "it was nice to see you again",
    "excuse me can you help me",
    "where is the activity room",
    "my brother lived in toronto for years",
    "i used to work at the post office",
    "the snow is melting fast",
    "can i have a glass of milk",
    "we went fishing every summer",
    "that painting reminds me of home",
    "i think the clock is slow",
    "the lights are too bright",
    "have a good afternoon",
    "my feet are cold",
    "could you turn up the heat",
    "i am waiting for my ride",
    "the piano needs tuning",
    "what did the doctor say",
    "how much longer do we have",
    "i like the blue cards better",
    "the pen is out of ink",
    "who is sitting next to me",
    "i prefer the morning shift",
    "thank you for the lovely lunch",
    "please speak a little louder",
    "i cannot find my room key",
    "the elevator is broken again",
    "my sister sends her love",
    "let me finish my sandwich",
    "is there any more cake",
    "the birds are singing outside",
    "i would rather stay inside today",
    "what is the weather like outside",
    "the hallway smells like fresh bread",
    "i need a pencil and some paper",
    "could you fix my pillow",
    "my wife loved to dance",
    "he is a very kind young man",
    "the game starts at two o'clock",
    "where is everyone going",
    "i feel a bit tired",
    "the cookies are in the cupboard",
    "do you have the time",
    "my ring is too tight",
    "please wait for me",
    "the chairs are all taken",
    "let us take a picture together",
    "the card table is wobbly",
    "somebody left the tap running",
    "have you met the new resident",
    "i am so happy to be here",
    "that is a funny hat",
    "she always tells the same joke",
    "we had a lovely party last weekend",
)

FIT_OUT_OF_GRAMMAR = (
    "would you like some more tea",
    "the sun is shining on the porch",
    "i left my purse in the car",
    "he always sits by the window",
    "have you finished your crossword",
    "my granddaughter plays the violin",
    "the radio was playing jazz all morning",
    "can you pass the sugar please",
    "i think we are out of napkins",
    "the soup tastes a little salty",
    "my son lives in vancouver now",
    "what a lovely dress you are wearing",
    "the mail came late today",
    "i used to drive a truck for a living",
    "she knits scarves for the whole family",
    "we grew tomatoes in the backyard",
    "is the library open this afternoon",
    "my back is a bit stiff today",
    "the hallway clock stopped again",
    "they are painting the dining hall next week",
    "i had porridge for breakfast",
    "who is the new nurse on our floor",
    "the wind is really strong today",
    "my glasses are on the table",
    "let me tell you about my wedding day",
    "he was a pilot during the war",
    "please hand me the remote control",
    "the blinds are stuck halfway",
    "i love the smell of fresh coffee",
    "can someone open this jar for me",
    "we watched the parade on television",
    "my cousin is coming from ottawa",
    "the birds come to the feeder every morning",
    "i need new slippers these are worn out",
    "the movie tonight is a western",
    "she used to teach grade school",
    "that chair squeaks when you sit down",
    "how long have you lived here",
    "i prefer my eggs scrambled",
    "the lamp in my room flickers",
    "my hands get cold in the evening",
    "did anybody see where the cat went",
    "i remember the first television we owned",
    "they serve fish on fridays",
    "the singing group comes on thursday",
    "my husband loved to fish on the lake",
    "could you turn on the fan",
    "the carpet in the lobby is new",
    "we took the train across the country",
    "my favourite song is moon river",
    "this sweater is very warm",
    "the doctor changed my pills",
    "i would like to write a letter",
    "they closed the shop on the corner",
    "it smells like rain outside",
    "the puzzle is missing a piece",
    "my neighbour grows beautiful roses",
    "please bring me a glass of juice",
    "the pharmacy delivers on mondays",
    "i always wanted to see paris",
    "the bench in the garden is wet",
    "who left these keys here",
    "my daughter phoned this morning",
    "the cake was delicious yesterday",
    "shall we sit in the sunroom",
    "i can hear the children outside",
    "the floor is slippery be careful",
    "my watch needs a new strap",
    "i never learned to swim",
    "the bread is a little stale",
    "we should ask about the bus trip",
    "my sister lives two doors down",
    "the cushions need fluffing",
    "i fell asleep during the film",
    "that man looks familiar to me",
    "the tea cups are in the cabinet",
    "oh my goodness look at the time",
    "i got a postcard from my niece",
    "the nurse will be here at three",
    "call the nurse please",
    "go to bed early tonight",
    "say thank you to her",
    "tell me the time please",
    "next time bring your coat",
    "keep the change",
    "remove the plates please",
    "bring the car around",
    "welcome home dear",
    "the joke was very funny",
    "move over a little",
    "well done on your test",
    "new shoes always hurt my feet",
    "no more cake for me",
    "yes please just a little",
    "pause for a second and listen",
)

#: Kinds of non-speech sound the benchmark plays: a cough, hand claps, a knock on a table.
SOUNDS = ("cough", "claps", "knock")
RATE = 16000


def _band(noise: np.ndarray, low: float, high: float) -> np.ndarray:
    spectrum = np.fft.rfft(noise)
    freqs = np.fft.rfftfreq(len(noise), 1 / RATE)
    spectrum[(freqs < low) | (freqs > high)] = 0
    return np.fft.irfft(spectrum, len(noise))


def _burst(rng: np.random.Generator, seconds: float, low: float, high: float, decay: float):
    n = int(seconds * RATE)
    t = np.arange(n) / RATE
    envelope = np.minimum(1.0, t / 0.01) * np.exp(-t / decay)
    return _band(rng.normal(size=n), low, high) * envelope


def sound(kind: str, rng: np.random.Generator) -> np.ndarray:
    """A synthetic non-speech sound of ``kind`` at 16 kHz, peak around -6 dBFS."""
    parts: list[np.ndarray] = []
    if kind == "cough":
        for _ in range(int(rng.integers(1, 3))):
            parts.append(_burst(rng, rng.uniform(0.15, 0.35), 300, 3500, rng.uniform(0.05, 0.1)))
            parts.append(np.zeros(int(rng.uniform(0.1, 0.25) * RATE)))
    elif kind == "claps":
        for _ in range(int(rng.integers(3, 7))):
            parts.append(_burst(rng, 0.06, 800, 6000, 0.008))
            parts.append(np.zeros(int(rng.uniform(0.25, 0.45) * RATE)))
    elif kind == "knock":
        for _ in range(int(rng.integers(2, 5))):
            parts.append(_burst(rng, 0.05, 60, 900, 0.012))
            parts.append(np.zeros(int(rng.uniform(0.12, 0.2) * RATE)))
    else:
        raise ValueError(f"unknown sound {kind!r}")
    audio = np.concatenate(parts)
    return audio / (np.max(np.abs(audio)) + 1e-9) * 16000


def noise(kind: str, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` samples of ``kind`` ("pink": 1/f, or "white") noise with unit power."""
    white = rng.normal(size=count)
    if kind == "white":
        return white / np.std(white)
    if kind != "pink":
        raise ValueError(f"unknown noise {kind!r}")
    spectrum = np.fft.rfft(white)
    freqs = np.arange(len(spectrum), dtype=np.float64)
    freqs[0] = 1.0
    pinked = np.fft.irfft(spectrum / np.sqrt(freqs), count)
    return pinked / np.std(pinked)


# --- voices -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Voice:
    """A synthetic voice: ``name`` as reported, ``synthesizer`` ("espeak" or "festival") and
    the synthesizer's own name for it; ``rates`` are the speaking rates it is heard at."""

    name: str
    synthesizer: str
    speaker: str
    rates: tuple[int, ...]


def _espeak(name: str, rates: tuple[int, ...]) -> Voice:
    return Voice(name, "espeak", name, rates)


def _festival(speaker: str, rates: tuple[int, ...]) -> Voice:
    return Voice(f"festival:{speaker}", "festival", speaker, rates)


RATES = (130, 170, 210)
FIT_RATES = (145, 185, 225)
HELD_OUT_RATES = (150, 190)
#: What the benchmark measures on: espeak-ng voices whose accents the pronunciation variants
#: were derived from (other speakers of them), never used to fit anything.
VOICES = tuple(
    _espeak(v, RATES)
    for v in ("en-us", "en-us+f3", "en+m3", "en-gb-x-rp+f4", "en-gb-scotland", "en-029+f3")
)
#: What the confidence model is fitted on (and its thresholds chosen on), nothing else.
FIT_VOICES = tuple(
    _espeak(v, FIT_RATES)
    for v in ("en-us+m7", "en+f4", "en-gb-x-rp", "en-gb-x-gbclan", "en-gb-scotland+m4", "en-029")
)
#: Voices kept out of everything: accents no variant was derived from, and Festival's voices
#: (Debian's festvox packages, all American: a diphone voice, another, and an HTS voice).
HELD_OUT_VOICES = (
    _espeak("en-gb-x-gbcwmd", HELD_OUT_RATES),
    _espeak("en-us-nyc+m2", HELD_OUT_RATES),
    _festival("kal_diphone", HELD_OUT_RATES),
    _festival("ked_diphone", HELD_OUT_RATES),
    _festival("cmu_us_slt_arctic_hts", HELD_OUT_RATES),
)
FESTIVAL_PACKAGES = "festival festvox-kallpc16k festvox-kdlpc16k festvox-us-slt-hts"
_FESTIVAL_VOICES = Path("/usr/share/festival/voices")


def festival_available(voice: Voice) -> bool:
    """Whether Festival and ``voice`` are installed."""
    return shutil.which("text2wave") is not None and any(
        (_FESTIVAL_VOICES / language / voice.speaker).is_dir()
        for language in ("english", "us")
        if (_FESTIVAL_VOICES / language).is_dir()
    )


def synthesize(voice: Voice, rate: int, text: str, path: Path) -> None:
    """``text`` spoken by ``voice`` at about ``rate`` words per minute into the WAV ``path``,
    each in a fresh process (espeak-ng carries state between utterances of one process)."""
    tmp = path.with_suffix(".tmp.wav")
    if voice.synthesizer == "espeak":
        spoken = ["-v", voice.speaker, "-s", str(rate), "-w", str(tmp), "--", text]
        subprocess.run([sys.executable, "-m", "facilitator.espeak", *spoken], check=True)
    else:
        # Festival's natural rate is about 170 words per minute: diphone voices stretch their
        # durations, HTS voices take a speed factor.
        if voice.speaker.endswith("_hts"):
            factor = f'(list (list "-r" {rate / 170:.3f}))'
            speed = f"(set! hts_engine_params (append hts_engine_params {factor}))"
        else:
            speed = f"(Parameter.set 'Duration_Stretch {170 / rate:.3f})"
        command = ["text2wave", "-eval", f"(voice_{voice.speaker})", "-eval", speed, "-o", str(tmp)]
        subprocess.run(command, input=text.encode(), check=True, capture_output=True)
    os.replace(tmp, path)


# --- real recordings --------------------------------------------------------------------------

TESTDATA = Path("/usr/share/pocketsphinx/test/data")
TESTDATA_PACKAGE = "pocketsphinx-testdata"


@dataclass(frozen=True)
class Recording:
    """One real recording of Debian's ``pocketsphinx-testdata``: where it is, which set it
    belongs to and what is said in it."""

    path: Path
    group: str
    text: str


def recordings(root: Path = TESTDATA) -> tuple[Recording, ...]:
    """The real utterances of ``pocketsphinx-testdata`` (none if it is not installed): five
    playing cards read out, five sentences of an audiobook, and three short requests. None is
    a command of any activity."""
    out: list[Recording] = []
    for group in ("cards", "librivox"):
        listing = root / group / ("cards.transcription" if group == "cards" else "transcription")
        if not listing.is_file():
            continue
        for line in listing.read_text().splitlines():
            words, _, rest = line.rpartition("(")
            name = rest.rstrip(") ")
            text = words.replace("<s>", "").replace("</s>", "").strip()
            out.append(Recording(root / group / f"{name}.wav", f"recorded:{group}", text))
    for name, text in (
        ("goforward", "go forward ten meters"),
        ("something", "go somewhere and do something"),
        ("numbers", "numbers read out"),
    ):
        if (root / f"{name}.raw").is_file():
            out.append(Recording(root / f"{name}.raw", "recorded:requests", text))
    return tuple(out)


def read_recording(recording: Recording) -> np.ndarray:
    """A recording's samples at 16 kHz (the ``.raw`` files are headerless 16 kHz 16-bit)."""
    from facilitator.speech.audio import read_wav

    if recording.path.suffix == ".raw":
        return np.fromfile(recording.path, dtype="<i2").astype(np.float64)
    return read_wav(recording.path).astype(np.float64)
