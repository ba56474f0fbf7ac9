"""Speech identification benchmark: accuracy, false accepts, real-time factor and latency.

For every installed activity, builds a corpus with espeak-ng (the library bundled with
facilitator, each recording spoken by a fresh process as espeak-ng's command line would, so
the corpus is the same whatever order it is made in): every phrase of every behavior
(followed by a player of the session where the behavior takes one: names and "player N" in
turn) and every control word, each spoken by 6 voices at 3 rates; 123 sentences that are not
commands, each spoken by all 6 voices; and 45 non-speech sounds (coughs, claps, knocks).
Every recording gets 0.4 s of silence before and 0.8 s after, and is played clean and with
pink noise at 20 dB and 10 dB SNR (speech power measured over the frames within 30 dB of the
loudest). Each recording goes through the live path, :class:`~facilitator.speech.listening.Listener`
(PocketSphinx's endpointer, early end of utterance), in 30 ms blocks.

Figures:

- command accuracy: recordings of a command whose understood results are exactly that command;
- control-word accuracy, the same for yes/no/undo/pause/resume/new game;
- false accepts: recordings of other sentences (or sounds) with any understood result;
- real-time factor: decoding time over audio time (wall clock, and processor time);
- latency: from the true end of speech (the last 10 ms frame within 30 dB of the loudest)
  to the result: the audio the listener waited for plus the wall time of the block that
  produced the result.

``--fit`` instead decodes a separate corpus (other voices, rates and sentences) and fits the
confidence model, writing ``core/src/facilitator/speech/confidence.json``.

Usage: python benchmarks/speech.py [--quick] [--jobs N] [--cache DIR] [--json FILE] [--fit]
"""

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from speech_corpus import FIT_OUT_OF_GRAMMAR, OUT_OF_GRAMMAR, SOUNDS, sound

VOICES = ("en-us", "en-us+f3", "en+m3", "en-gb-x-rp+f4", "en-gb-scotland", "en-029+f3")
RATES = (130, 170, 210)
FIT_VOICES = ("en-us-nyc", "en+f4", "en-gb-x-gbcwmd", "en-us+m7", "en-gb-x-rp", "en-029")
FIT_RATES = (145, 185, 225)
CONDITIONS = (None, 20.0, 10.0)
LEAD_S, TRAIL_S = 0.4, 0.8
BLOCK = 480
RATE = 16000
SOUND_COUNT = 45


@dataclass(frozen=True)
class Item:
    """One recording: what is said (or played), by whom, and what it should mean."""

    activity: str
    kind: str  # "command", "control", "other" or "sound"
    text: str
    voice: str
    rate: int
    expected: str | None  # the meaning as "behavior target" / "control", None if nothing
    seed: int


def meaning_key(command, control) -> str | None:
    """A comparable string for a command or control word."""
    if command is not None:
        return f"{command.behavior} {command.target or ''}".strip()
    return f"control {control}" if control is not None else None


def session_players(activity):
    """The players of the activity's default session (seed 0), as the grammar sees them."""
    from facilitator.speech.grammar import players_of

    observation = activity.simulator().reset(seed=0, players=activity.default_players)
    return players_of(observation.users)


def build_items(fit: bool, quick: bool) -> list[Item]:
    """Every recording of the corpus, for every installed activity."""
    from facilitator.plugins import default_host
    from facilitator.speech.grammar import CONTROL_PHRASES, CommandGrammar

    voices, rates = (FIT_VOICES, FIT_RATES) if fit else (VOICES, RATES)
    others = FIT_OUT_OF_GRAMMAR if fit else OUT_OF_GRAMMAR
    items: list[Item] = []
    for name, activity in sorted(default_host().activities().items()):
        grammar = CommandGrammar(activity.repertoire(), session_players(activity))
        said: list[tuple[str, str, str]] = []  # kind, text, expected
        for behavior in activity.repertoire().behaviors:
            for phrase in behavior.phrases:
                kind = "command" if behavior.target == "none" else "command-user"
                said.append((kind, phrase, behavior.name))
        for control, phrases in CONTROL_PHRASES.items():
            for phrase in phrases:
                said.append(("control", phrase, f"control {control}"))
        seed = 0
        references = _references(grammar)
        for v, voice in enumerate(voices):
            for r, rate in enumerate(rates):
                for k, (kind, phrase, expected) in enumerate(said):
                    seed += 1
                    if kind == "command-user":
                        # Each voice and rate names a different player, in turn.
                        words, user = references[(v * len(rates) + r + k) % len(references)]
                        items.append(
                            Item(name, "command", f"{phrase} {words}", voice, rate,
                                 f"{expected} {user}", seed)
                        )  # fmt: skip
                    else:
                        items.append(Item(name, kind, phrase, voice, rate, expected, seed))
        for s, sentence in enumerate(others):
            for v, voice in enumerate(voices):
                seed += 1
                items.append(
                    Item(name, "other", sentence, voice, rates[(s + v) % len(rates)], None, seed)
                )
        for n in range(SOUND_COUNT):
            seed += 1
            kind = SOUNDS[n % len(SOUNDS)]
            items.append(Item(name, "sound", kind, "", 0, None, seed + (10_000 if fit else 0)))
    if quick:
        items = items[::7]
    return items


def _references(grammar) -> list[tuple[str, str]]:
    """Each way of naming a player ("mary", "player one"), with the player's id."""
    refs = {}
    for words, meaning in grammar.sentences.items():
        command = meaning.command
        if command is not None and command.target is not None:
            behavior = grammar.repertoire.get(command.behavior)
            for phrase in behavior.phrases:
                head = tuple(phrase.split())
                if words[: len(head)] == head:
                    refs[" ".join(words[len(head) :])] = command.target
    return sorted(refs.items())


# --- audio ---------------------------------------------------------------------------------


def speak(item: Item, cache: Path) -> np.ndarray:
    """The item's clean audio at 16 kHz (espeak-ng, cached by voice, rate and text)."""
    from facilitator.speech.audio import read_wav

    if item.kind == "sound":
        return sound(item.text, np.random.default_rng(item.seed))
    key = hashlib.sha1(f"{item.voice}|{item.rate}|{item.text}".encode()).hexdigest()[:16]
    path = cache / f"{key}.wav"
    if not path.exists():
        tmp = path.with_suffix(".tmp.wav")
        spoken = ["-v", item.voice, "-s", str(item.rate), "-w", str(tmp), "--", item.text]
        subprocess.run([sys.executable, "-m", "facilitator.espeak", *spoken], check=True)
        os.replace(tmp, path)
    return read_wav(path).astype(np.float64)


def frame_db(audio: np.ndarray) -> np.ndarray:
    """Energy per 10 ms frame, in dB."""
    n = len(audio) // 160
    return 10 * np.log10(np.mean(audio[: n * 160].reshape(n, 160) ** 2, axis=1) + 1e-9)


def pink(count: int, rng: np.random.Generator) -> np.ndarray:
    """Pink (1/f) noise with unit power."""
    spectrum = np.fft.rfft(rng.normal(size=count))
    freqs = np.arange(len(spectrum), dtype=np.float64)
    freqs[0] = 1.0
    noise = np.fft.irfft(spectrum / np.sqrt(freqs), count)
    return noise / np.std(noise)


def mix(clean: np.ndarray, snr: float | None, seed: int) -> tuple[np.ndarray, float]:
    """The padded recording (with noise at ``snr`` dB) and the time speech ends in it."""
    energies = frame_db(clean)
    active = energies > energies.max() - 30
    end_s = LEAD_S + (np.nonzero(active)[0][-1] + 1) * 0.01
    padded = np.concatenate([np.zeros(int(LEAD_S * RATE)), clean, np.zeros(int(TRAIL_S * RATE))])
    if snr is not None:
        frames = clean[: len(energies) * 160].reshape(-1, 160)[active]
        power = float(np.mean(frames**2))
        noise = pink(len(padded), np.random.default_rng(seed)) * np.sqrt(power / 10 ** (snr / 10))
        padded = padded + noise
    return np.clip(np.round(padded), -32768, 32767).astype(np.int16), end_s


# --- decoding ------------------------------------------------------------------------------


def run_items(job: tuple[list[Item], float | None, str, bool]) -> list[dict]:
    """Decode ``items`` in one condition through the listener; one record per item."""
    from facilitator.plugins import default_host
    from facilitator.speech import confidence
    from facilitator.speech.listening import Listener
    from facilitator.speech.recognizer import CommandRecognizer, RecognizerSettings

    items, snr, cache, fit = job
    recognizers = {}
    captured: list = []
    records = []
    for item in items:
        if item.activity not in recognizers:
            activity = default_host().activity(item.activity)
            # Fitting needs only the evidence; the shipped model may be for other features.
            settings = RecognizerSettings(min_confidence=0.0) if fit else None
            model = confidence.UNFITTED if fit else None
            recognizers[item.activity] = CommandRecognizer(
                activity.repertoire(), session_players(activity), settings=settings, model=model
            )
            recognizers[item.activity].observer = lambda r, e: captured.append((r, e))
        recognizer = recognizers[item.activity]
        audio, end_s = mix(speak(item, Path(cache)), snr, item.seed * 7 + int(snr or 0))
        listener = Listener(recognizer)
        results = []
        captured.clear()
        wall = 0.0
        for i in range(0, len(audio), BLOCK):
            started = time.perf_counter()
            out = listener.feed(audio[i : i + BLOCK])
            spent = time.perf_counter() - started
            wall += spent
            results += [(r, spent) for r in out]
        started = time.perf_counter()
        out = listener.finish()
        spent = time.perf_counter() - started
        wall += spent
        results += [(r, spent) for r in out]
        record = {
            "kind": item.kind,
            "voice": item.voice,
            "text": item.text,
            "expected": item.expected,
            "audio_s": len(audio) / RATE,
            "wall_s": wall,
            "cpu_ms": sum(r.decode_ms for r, _ in results),
            "heard": [r.text for r, _ in results],
            "understood": [meaning_key(r.command, r.control) for r, _ in results if r.understood],
            "latency_ms": [
                ((r.end_s - end_s) * 1000 + s * 1000) for r, s in results if r.understood
            ],
        }
        if fit:
            record["features"] = [
                (meaning_key(*_meaning(recognizer, r.text)), e.features().tolist())
                for r, e in captured
            ]
        records.append(record)
    return records


def _meaning(recognizer, text: str):
    meaning = recognizer.grammar.interpret(text) if text else None
    return (meaning.command, meaning.control) if meaning else (None, None)


def decode_all(items: list[Item], jobs: int, cache: Path, fit: bool) -> dict:
    """Records per condition name."""
    out = {}
    for snr in CONDITIONS:
        chunks = [items[i::jobs] for i in range(jobs)]
        work = [(chunk, snr, str(cache), fit) for chunk in chunks]
        if jobs == 1:
            records = run_items(work[0])
        else:
            with ProcessPoolExecutor(jobs) as pool:
                records = [r for part in pool.map(run_items, work) for r in part]
        out["clean" if snr is None else f"{snr:g} dB"] = records
        print(f"  decoded {len(records)} recordings, {_name(snr)}", file=sys.stderr, flush=True)
    return out


def _name(snr: float | None) -> str:
    return "clean" if snr is None else f"{snr:g} dB SNR"


# --- figures -------------------------------------------------------------------------------


def summarize(by_condition: dict) -> dict:
    """The benchmark's figures per condition."""
    summary = {}
    for condition, records in by_condition.items():

        def rate(kind: str, ok, records=records) -> tuple[float, int]:
            chosen = [r for r in records if r["kind"] == kind]
            return (sum(ok(r) for r in chosen) / max(1, len(chosen)), len(chosen))

        exact = lambda r: r["understood"] == [r["expected"]]  # noqa: E731
        accepted = lambda r: bool(r["understood"])  # noqa: E731
        latencies = [r["latency_ms"][0] for r in records if r["kind"] in ("command", "control")
                     and exact(r)]  # fmt: skip
        audio = sum(r["audio_s"] for r in records)
        summary[condition] = {
            "command_accuracy": rate("command", exact),
            "control_accuracy": rate("control", exact),
            "false_accepts_sentences": rate("other", accepted),
            "false_accepts_sounds": rate("sound", accepted),
            "rtf_wall": sum(r["wall_s"] for r in records) / audio,
            "rtf_cpu": sum(r["cpu_ms"] for r in records) / 1000 / audio,
            "latency_median_ms": float(np.median(latencies)) if latencies else None,
            "latency_p95_ms": float(np.percentile(latencies, 95)) if latencies else None,
            "audio_s": audio,
            "command_accuracy_by_voice": {
                voice: rate("command", exact, [r for r in records if r["voice"] == voice])
                for voice in sorted({r["voice"] for r in records if r["kind"] == "command"})
            },
        }
    return summary


def print_summary(summary: dict) -> None:
    """The figures as a table on standard output."""
    rows = [
        ("command accuracy", "command_accuracy", "≥ 97% clean, ≥ 90% at 10 dB"),
        ("control-word accuracy", "control_accuracy", ""),
        ("false accepts, other sentences", "false_accepts_sentences", "≤ 2%"),
        ("false accepts, non-speech sounds", "false_accepts_sounds", ""),
    ]
    conditions = list(summary)
    print(f"{'figure':36s}" + "".join(f"{c:>18s}" for c in conditions) + "   target")
    for label, key, target in rows:
        cells = "".join(
            f"{100 * summary[c][key][0]:>11.1f}% ({summary[c][key][1]:>4d})" for c in conditions
        )
        print(f"{label:36s}{cells}   {target}")
    for label, key, target, fmt in (
        ("real-time factor (wall clock)", "rtf_wall", "≤ 0.05", "{:.3f}"),
        ("real-time factor (processor)", "rtf_cpu", "", "{:.3f}"),
        ("latency, median (ms)", "latency_median_ms", "≤ 200 ms", "{:.0f}"),
        ("latency, 95th percentile (ms)", "latency_p95_ms", "", "{:.0f}"),
        ("audio decoded (s)", "audio_s", "", "{:.0f}"),
    ):
        cells = "".join(
            f"{(fmt.format(summary[c][key]) if summary[c][key] is not None else '-'):>18s}"
            for c in conditions
        )
        print(f"{label:36s}{cells}   {target}")
    print("\ncommand accuracy by voice")
    for voice in summary[conditions[0]]["command_accuracy_by_voice"]:
        cells = "".join(
            f"{100 * summary[c]['command_accuracy_by_voice'][voice][0]:>17.1f}%" for c in conditions
        )
        print(f"  {voice:34s}{cells}")


# --- fitting the confidence model -------------------------------------------------------------


def fit(by_condition: dict) -> None:
    """Fit the confidence model on the decoded fitting corpus and write it into the package."""
    from sklearn.neural_network import MLPClassifier

    from facilitator.jsonio import atomic_write_text
    from facilitator.speech import confidence

    rows, labels = [], []
    for records in by_condition.values():
        for record in records:
            for said, values in record["features"]:
                if said is None or any(v != v for v in values):  # no sentence, or no words
                    continue
                spoken = record["kind"] in ("command", "control")
                if spoken and said != record["expected"]:
                    # A command heard as another one: the confirmation step catches it, and
                    # teaching the model to reject it would reject the right ones said alike.
                    continue
                rows.append(values)
                labels.append(spoken)
    x, y = np.array(rows), np.array(labels)
    mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-9
    # One hidden layer, strongly regularised. Fitted on the quick fitting corpus, with the
    # threshold below, it understood 92.3% of the quick benchmark's clean commands (1.8% false
    # accepts) where a logistic model understood 85.9% (0%), and 82.1% against 66.7% at 10 dB.
    model = MLPClassifier(hidden_layer_sizes=(16,), alpha=1.0, max_iter=3000, random_state=0)
    model.fit((x - mean) / scale, y)
    p = model.predict_proba((x - mean) / scale)[:, 1]
    negatives = np.sort(p[~y])
    # The lowest threshold that lets through at most 1% of what should be rejected.
    threshold = float(negatives[int(np.ceil(0.99 * len(negatives))) - 1]) if len(negatives) else 0.5
    fitted = confidence.ConfidenceModel(
        features=confidence.FEATURES,
        mean=tuple(float(v) for v in mean),
        scale=tuple(float(v) for v in scale),
        hidden=tuple(tuple(float(v) for v in row) for row in model.coefs_[0].T),
        hidden_bias=tuple(float(v) for v in model.intercepts_[0]),
        weights=tuple(float(v) for v in model.coefs_[1][:, 0]),
        bias=float(model.intercepts_[1][0]),
        threshold=round(threshold, 4),
        fitted_on=(
            f"{len(y)} decoded utterances ({int(y.sum())} right, {int((~y).sum())} to reject): "
            f"voices {', '.join(FIT_VOICES)} at {', '.join(map(str, FIT_RATES))} wpm, "
            "clean and at 20 and 10 dB SNR"
        ),
    )
    atomic_write_text(confidence.MODEL_FILE, fitted.model_dump_json(indent=2) + "\n")
    kept = float(np.mean(p[y] >= threshold))
    print(f"fitted on {len(y)} utterances; threshold {threshold:.4f} keeps {kept:.1%} of the "
          f"right ones; wrote {confidence.MODEL_FILE}")  # fmt: skip


def main() -> int:
    """Build the corpus, decode it, print (or fit)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="every 7th recording only")
    parser.add_argument("--jobs", type=int, default=1, help="processes to decode with")
    parser.add_argument("--cache", type=Path, help="keep the espeak-ng recordings here")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    parser.add_argument("--fit", action="store_true", help="fit the confidence model instead")
    args = parser.parse_args()
    from facilitator import espeak
    from facilitator.errors import FacilitatorError

    try:
        espeak.phonemes("ready")  # loads the bundled library: one line now if it cannot
    except FacilitatorError as exc:
        print(f"speech benchmark: {exc}")
        return 2
    load = os.getloadavg()[0]
    items = build_items(args.fit, args.quick)
    print(f"{len(items)} recordings per condition; load average {load:.2f} on "
          f"{os.cpu_count()} cores", file=sys.stderr)  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        cache = args.cache or Path(tmp)
        cache.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        by_condition = decode_all(items, max(1, args.jobs), cache, args.fit)
        took = time.perf_counter() - started
    if args.fit:
        fit(by_condition)
        return 0
    summary = summarize(by_condition)
    print_summary(summary)
    print(f"\n{len(items)} recordings x {len(CONDITIONS)} conditions in {took:.0f} s; load "
          f"average {load:.2f} at the start, {os.getloadavg()[0]:.2f} at the end")  # fmt: skip
    if args.json:
        args.json.write_text(json.dumps(summary, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
