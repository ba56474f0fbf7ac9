"""Speech identification benchmark: commands carried out after confirmation, chatter, speed.

For every installed activity, builds a corpus (:mod:`speech_corpus`): every phrase of every
behavior (followed by a player of the session where the behavior takes one: names and
"player N" in turn) and every control word, spoken by each voice at each of its rates; 123
sentences that are not commands, each spoken by every other voice in turn (every voice when
fitting); 45 non-speech sounds (coughs,
claps, knocks); and the real recordings Debian's ``pocketsphinx-testdata`` ships (none is a
command). The voices are espeak-ng's (bundled) and Festival's (Debian's festvox packages,
skipped with a line saying what to install when missing). Every recording gets 0.4 s of
silence before and 0.8 s after, and is played clean, with pink noise at 20 and 10 dB SNR, and
with white noise at 15 dB (a noise the confidence model never saw), speech power measured
over the frames within 30 dB of the loudest. Each recording goes through the live path,
:class:`~facilitator.speech.listening.Listener` (PocketSphinx's endpointer, early end of
utterance), in 30 ms blocks.

Three sets of voices never meet: the confidence model is fitted, and its threshold chosen,
on ``FIT_VOICES`` alone (``--fit``); the benchmark voices speak the accents the pronunciation
variants were derived from; the held-out voices speak others, or come from Festival.

Every utterance is decoded with no threshold and its confidence and evidence kept, so the
figures are those of the shipped model's threshold, and ``--fit`` can choose it. The figures
follow the teaching app's confirmation step (:class:`~facilitator.speech.ConfirmationFlow`):
every result goes through a real flow, and the staff member answers each proposal (of a
command, or of a spoken control word), "yes" when it is what they said and "no" otherwise.
So a wrong proposal is never carried out (it costs a "no"), and a right command not proposed
costs saying it again.

- carried out right: command recordings whose command was proposed (and so accepted); and
  when said once more: right at once, or right at the same sentence by the same voice at its
  next rate, after a first try that did nothing wrong;
- wrong actions: commands accepted that were not said (none, by the staff model) and control
  words acted on that were not said, anywhere in the corpus;
- "no"s and proposals per command said;
- chatter proposed: sentences (and sounds, and real recordings) with any proposal;
- control-word accuracy; a spoken "no" heard as "yes";
- real-time factor (wall clock and processor) and latency from the true end of speech (the
  last 10 ms frame within 30 dB of the loudest) to the result.

Usage: python benchmarks/speech.py [--quick] [--jobs N] [--cache DIR] [--json FILE]
       [--records FILE] [--fit]
       python benchmarks/speech.py --report RECORDS [--threshold T] [--json FILE]
       python benchmarks/speech.py --refit RECORDS
"""

import argparse
import hashlib
import json
import os
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from facilitator.jsonio import atomic_write_text

sys.path.insert(0, str(Path(__file__).parent))
import speech_corpus as corpus
from speech_corpus import FIT_OUT_OF_GRAMMAR, OUT_OF_GRAMMAR, SOUNDS, Voice, sound

#: (name, noise, SNR in dB): the benchmark's conditions; fitting uses the first three only.
CONDITIONS = (("clean", None, None), ("20 dB", "pink", 20.0), ("10 dB", "pink", 10.0),
              ("white 15 dB", "white", 15.0))  # fmt: skip
FIT_CONDITIONS = CONDITIONS[:3]
LEAD_S, TRAIL_S = 0.4, 0.8
BLOCK = 480
RATE = 16000
SOUND_COUNT = 45
#: Fitting: the share of the fitting corpus's chatter the threshold may let through in any
#: one condition (half the benchmark's target of 2 %, for voices never fitted on).
FIT_CHATTER = 0.01


@dataclass(frozen=True)
class Item:
    """One recording: what is said (or played), by whom, and what it should mean."""

    activity: str
    kind: str  # "command", "control", "other", "sound" or "recorded"
    text: str
    voice: str
    rate: int
    expected: str | None  # the meaning as "behavior target" / "control", None if nothing
    seed: int
    group: str = "benchmark"  # "benchmark", "held-out" or "fit"
    synthesizer: str = "espeak"
    speaker: str = ""
    path: str = ""  # a real recording's file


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


def available_voices(fit: bool) -> list[tuple[Voice, str]]:
    """(voice, group) for every voice of the run; Festival's are left out, with a line
    saying what to install, when Debian's packages are missing."""
    if fit:
        return [(v, "fit") for v in corpus.FIT_VOICES]
    chosen = [(v, "benchmark") for v in corpus.VOICES]
    missing = []
    for voice in corpus.HELD_OUT_VOICES:
        if voice.synthesizer == "festival" and not corpus.festival_available(voice):
            missing.append(voice.speaker)
            continue
        chosen.append((voice, "held-out"))
    if missing:
        print(f"skipping Festival voices {', '.join(missing)}: apt-get install "
              f"{corpus.FESTIVAL_PACKAGES}", file=sys.stderr)  # fmt: skip
    return chosen


def build_items(fit: bool, quick: bool) -> list[Item]:
    """Every recording of the corpus, for every installed activity."""
    from facilitator.plugins import default_host
    from facilitator.speech.grammar import CONTROL_PHRASES, CommandGrammar

    voices = available_voices(fit)
    others = FIT_OUT_OF_GRAMMAR if fit else OUT_OF_GRAMMAR
    real = () if fit else corpus.recordings()
    if not fit and not real:
        print(f"skipping real recordings: apt-get install {corpus.TESTDATA_PACKAGE}",
              file=sys.stderr)  # fmt: skip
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
        for v, (voice, group) in enumerate(voices):
            common = {"group": group, "synthesizer": voice.synthesizer, "speaker": voice.speaker}
            for r, rate in enumerate(voice.rates):
                for k, (kind, phrase, expected) in enumerate(said):
                    seed += 1
                    if kind == "command-user":
                        # Each voice and rate names a different player, in turn.
                        words, user = references[(v * len(voice.rates) + r + k) % len(references)]
                        items.append(
                            Item(name, "command", f"{phrase} {words}", voice.name, rate,
                                 f"{expected} {user}", seed, **common)
                        )  # fmt: skip
                    else:
                        items.append(
                            Item(name, kind, phrase, voice.name, rate, expected, seed, **common)
                        )
        for s, sentence in enumerate(others):
            for v, (voice, group) in enumerate(voices):
                seed += 1
                if not fit and (s + v) % 2:
                    continue  # each sentence by every other voice, in turn
                rate = voice.rates[(s + v) % len(voice.rates)]
                items.append(
                    Item(name, "other", sentence, voice.name, rate, None, seed, group=group,
                         synthesizer=voice.synthesizer, speaker=voice.speaker)
                )  # fmt: skip
        for n in range(SOUND_COUNT):
            seed += 1
            kind = SOUNDS[n % len(SOUNDS)]
            group = "fit" if fit else "benchmark"
            sound_seed = seed + (10_000 if fit else 0)
            items.append(Item(name, "sound", kind, "", 0, None, sound_seed, group=group))
        for recording in real:
            seed += 1
            items.append(
                Item(name, "recorded", recording.text, recording.group, 0, None, seed,
                     group="held-out", synthesizer="", path=str(recording.path))
            )  # fmt: skip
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
    """The item's clean audio at 16 kHz (synthesised once, cached by voice, rate and text)."""
    from facilitator.speech.audio import read_wav

    if item.kind == "sound":
        return sound(item.text, np.random.default_rng(item.seed))
    if item.kind == "recorded":
        return corpus.read_recording(corpus.Recording(Path(item.path), item.voice, item.text))
    said = f"{item.synthesizer}|{item.speaker}|{item.rate}|{item.text}"
    key = hashlib.sha1(said.encode()).hexdigest()[:16]
    path = cache / f"{key}.wav"
    if not path.exists():
        voice = Voice(item.voice, item.synthesizer, item.speaker, (item.rate,))
        corpus.synthesize(voice, item.rate, item.text, path)
    return read_wav(path).astype(np.float64)


def frame_db(audio: np.ndarray) -> np.ndarray:
    """Energy per 10 ms frame, in dB."""
    n = len(audio) // 160
    return 10 * np.log10(np.mean(audio[: n * 160].reshape(n, 160) ** 2, axis=1) + 1e-9)


def mix(
    clean: np.ndarray, noise: str | None, snr: float | None, seed: int
) -> tuple[np.ndarray, float]:
    """The padded recording (with ``noise`` at ``snr`` dB) and the time speech ends in it."""
    energies = frame_db(clean)
    active = energies > energies.max() - 30
    end_s = LEAD_S + (np.nonzero(active)[0][-1] + 1) * 0.01
    padded = np.concatenate([np.zeros(int(LEAD_S * RATE)), clean, np.zeros(int(TRAIL_S * RATE))])
    if noise is not None and snr is not None:
        frames = clean[: len(energies) * 160].reshape(-1, 160)[active]
        power = float(np.mean(frames**2))
        level = np.sqrt(power / 10 ** (snr / 10))
        padded = padded + corpus.noise(noise, len(padded), np.random.default_rng(seed)) * level
    return np.clip(np.round(padded), -32768, 32767).astype(np.int16), end_s


# --- decoding ------------------------------------------------------------------------------


def run_items(job: tuple[list[Item], str | None, float | None, str, bool]) -> list[dict]:
    """Decode ``items`` in one condition through the listener; one record per item, with
    every result the listener gave (its meaning and confidence, whatever the threshold)."""
    from facilitator.plugins import default_host
    from facilitator.speech import confidence
    from facilitator.speech.listening import Listener
    from facilitator.speech.recognizer import CommandRecognizer, RecognizerSettings

    items, noise, snr, cache, fit = job
    recognizers = {}
    captured: list = []
    records = []
    # No threshold: the figures apply the model's threshold to the kept confidences (the
    # listener's early end depends on the confidence alone, not on the threshold).
    settings = RecognizerSettings(min_confidence=0.0)
    for item in items:
        if item.activity not in recognizers:
            activity = default_host().activity(item.activity)
            # Fitting needs only the evidence; the shipped model may be for other features.
            model = confidence.UNFITTED if fit else None
            recognizers[item.activity] = CommandRecognizer(
                activity.repertoire(), session_players(activity), settings=settings, model=model
            )
            recognizers[item.activity].observer = lambda r, e: captured.append((r, e))
        recognizer = recognizers[item.activity]
        clean = speak(item, Path(cache))
        audio, end_s = mix(clean, noise, snr, item.seed * 7 + int(snr or 0))
        listener = Listener(recognizer)
        results = []
        captured.clear()
        wall = 0.0
        blocks = [audio[i : i + BLOCK] for i in range(0, len(audio), BLOCK)]
        for block in [*blocks, None]:  # None: the end of the stream
            started = time.perf_counter()
            out = listener.feed(block) if block is not None else listener.finish()
            spent = time.perf_counter() - started
            wall += spent
            results += [(r, spent) for r in out]
        # The evidence of every result, so that --report and --refit can score it again.
        features = [e.features().tolist() for _, e in captured]
        record = {
            "activity": item.activity,
            "kind": item.kind,
            "voice": item.voice,
            "rate": item.rate,
            "group": item.group,
            "text": item.text,
            "expected": item.expected,
            "audio_s": len(audio) / RATE,
            "wall_s": wall,
            "cpu_ms": sum(r.decode_ms for r, _ in results),
            "results": [
                {
                    "text": r.text,
                    "meaning": meaning_key(r.command, r.control),
                    "confidence": r.confidence,
                    "latency_ms": (r.end_s - end_s) * 1000 + s * 1000,
                }
                for r, s in results
            ],
        }
        record["features"] = features
        records.append(record)
    return records


def decode_all(items: list[Item], jobs: int, cache: Path, conditions) -> dict:
    """Records per condition name."""
    out = {}
    for name, noise, snr in conditions:
        chunks = [items[i::jobs] for i in range(jobs)]
        work = [(chunk, noise, snr, str(cache), items[0].group == "fit") for chunk in chunks]
        if jobs == 1:
            records = run_items(work[0])
        else:
            with ProcessPoolExecutor(jobs) as pool:
                records = [r for part in pool.map(run_items, work) for r in part]
        out[name] = records
        print(f"  decoded {len(records)} recordings, {name}", file=sys.stderr, flush=True)
    return out


# --- the confirmation flow -----------------------------------------------------------------


class Staff:
    """The confirmation step as the teaching app runs it, for one activity: real
    :class:`~facilitator.speech.ConfirmationFlow`, and a staff member who accepts a proposal
    of the command they said and turns down every other one."""

    def __init__(self, activity: str) -> None:
        from facilitator.plugins import default_host
        from facilitator.speech.grammar import CommandGrammar

        host = default_host().activity(activity)
        self.grammar = CommandGrammar(host.repertoire(), session_players(host))
        #: The proposal a spoken "yes" or "no" answers.
        self.waiting = next(m.command for m in self.grammar.sentences.values() if m.command)

    def outcome(self, record: dict, threshold: float) -> dict:
        """What one recording did: carried out right, "no"s said, proposals, wrong actions."""
        from facilitator.models import Command
        from facilitator.speech import ConfirmationFlow
        from facilitator.speech.confirm import answer_as_staff
        from facilitator.speech.results import SpeechResult

        results = []
        for result in understood(record, threshold):
            meaning = self.grammar.interpret(result["text"])
            assert meaning is not None
            results.append(SpeechResult(
                text=result["text"], command=meaning.command, control=meaning.control,
                confidence=result["confidence"], decode_ms=0.0,
            ))  # fmt: skip
        expected = record["expected"] or ""
        said: Command | str | None = None
        if expected.startswith("control "):
            said = expected.removeprefix("control ")
        elif expected:
            behavior, _, target = expected.partition(" ")
            said = Command(behavior=behavior, target=target or None)
        # A "yes" or "no" answers a proposal: one waits when it is said.
        waiting = self.waiting if said in ("yes", "no") else None
        flow = ConfirmationFlow(self.grammar)
        outcome = answer_as_staff(flow, results, said, waiting=waiting)  # type: ignore[arg-type]
        return {
            "right": int(outcome.right),
            "nos": outcome.declined,
            "proposals": outcome.proposals,
            "wrong": outcome.wrong,
        }


def understood(record: dict, threshold: float) -> list[dict]:
    """The record's results that mean something and reach ``threshold``."""
    return [
        r for r in record["results"]
        if r["meaning"] is not None and r["confidence"] >= threshold
    ]  # fmt: skip


def rescore(by_condition: dict, model) -> None:
    """Every result's confidence under ``model``, from the evidence the record kept."""
    for records in by_condition.values():
        for record in records:
            for result, values in zip(record["results"], record["features"], strict=True):
                result["confidence"] = model.probability(np.asarray(values, dtype=float))


def repeats(records: list[dict]) -> dict[int, dict]:
    """For each command recording (by ``id``), the same sentence by the same voice at its
    next rate (after the fastest, the slowest): what a staff member says when a command is
    not understood the first time."""
    same: dict[tuple, list[dict]] = {}
    for r in records:
        if r["kind"] == "command":
            same.setdefault((r["activity"], r["voice"], r["text"]), []).append(r)
    partner = {}
    for group in same.values():
        group.sort(key=lambda r: r.get("rate", 0))
        if len(group) > 1:
            partner.update((id(r), group[(n + 1) % len(group)]) for n, r in enumerate(group))
    return partner


def summarize(by_condition: dict, threshold: float, groups=None) -> dict:
    """The benchmark's figures per condition, over the records of ``groups`` (all if None)."""
    staff: dict[str, Staff] = {}
    summary = {}
    for condition, all_records in by_condition.items():
        records = [r for r in all_records if groups is None or r["group"] in groups]
        for r in records:
            if r["activity"] not in staff:
                staff[r["activity"]] = Staff(r["activity"])
            r["_flow"] = staff[r["activity"]].outcome(r, threshold)
        partner = repeats(records)

        def with_repeat(r, partner=partner) -> bool:  # right at once, or at the repeat
            if r["_flow"]["right"]:
                return True
            again = partner.get(id(r))
            return again is not None and r["_flow"]["wrong"] == 0 and again["_flow"]["right"]

        def share(kind: str, ok, chosen=records) -> tuple[float, int]:
            picked = [r for r in chosen if r["kind"] == kind]
            return (sum(ok(r) for r in picked) / max(1, len(picked)), len(picked))

        def per(kind: str, key: str, records=records) -> float:
            picked = [r for r in records if r["kind"] == kind]
            return sum(r["_flow"][key] for r in picked) / max(1, len(picked))

        def exact(r, threshold=threshold) -> bool:
            return [u["meaning"] for u in understood(r, threshold)] == [r["expected"]]

        def heard(r) -> bool:  # the sentence decoded, whatever its confidence
            return exact(r, 0.0)

        def proposed(r) -> bool:
            return r["_flow"]["proposals"] > 0

        def no_heard_as_yes(r) -> bool:
            return r["expected"] == "control no" and any(
                u["meaning"] == "control yes" for u in understood(r, threshold)
            )

        def stray_yes(r) -> bool:
            return r["expected"] != "control yes" and any(
                u["meaning"] == "control yes" for u in understood(r, threshold)
            )

        latencies = [
            u["latency_ms"]
            for r in records
            if r["kind"] in ("command", "control") and exact(r)
            for u in understood(r, threshold)[:1]
        ]
        audio = sum(r["audio_s"] for r in records) or 1.0
        voices = sorted({r["voice"] for r in records if r["kind"] == "command"})
        summary[condition] = {
            "carried_out_right": share("command", lambda r: r["_flow"]["right"]),
            "with_one_repeat": share("command", with_repeat),
            "proposed_exactly": share("command", exact),
            "heard_right": share("command", heard),
            "nos_per_command": per("command", "nos"),
            "proposals_per_command": per("command", "proposals"),
            "wrong_actions": sum(r["_flow"]["wrong"] for r in records),
            "control_accuracy": share("control", exact),
            "no_heard_as_yes": sum(no_heard_as_yes(r) for r in records),
            "stray_yes": sum(stray_yes(r) for r in records),
            "chatter_proposed": share("other", proposed),
            "sounds_proposed": share("sound", proposed),
            "recorded_proposed": share("recorded", proposed),
            "rtf_wall": sum(r["wall_s"] for r in records) / audio,
            "rtf_cpu": sum(r["cpu_ms"] for r in records) / 1000 / audio,
            "latency_median_ms": float(np.median(latencies)) if latencies else None,
            "latency_p95_ms": float(np.percentile(latencies, 95)) if latencies else None,
            "audio_s": audio,
            "by_voice": {
                voice: {
                    "carried_out_right": share(
                        "command", lambda r: r["_flow"]["right"],
                        [r for r in records if r["voice"] == voice],
                    ),
                    "chatter_proposed": share(
                        "other", proposed, [r for r in records if r["voice"] == voice]
                    ),
                }
                for voice in voices
            },
        }  # fmt: skip
        for r in records:
            del r["_flow"]
    return summary


def print_summary(summary: dict, title: str) -> None:
    """The figures as a table on standard output."""
    conditions = list(summary)
    print(f"\n{title}")
    print(f"{'figure':38s}" + "".join(f"{c:>17s}" for c in conditions) + "   target")
    shares = (
        ("carried out right after yes/no", "carried_out_right", "≥ 97% clean, ≥ 90% 10 dB"),
        ("... or when said once more", "with_one_repeat", ""),
        ("proposed exactly (one proposal)", "proposed_exactly", ""),
        ("decoded right, whatever the confidence", "heard_right", ""),
        ("control-word accuracy", "control_accuracy", ""),
        ("chatter proposed, sentences", "chatter_proposed", "≤ 2%"),
        ("chatter proposed, sounds", "sounds_proposed", ""),
        ("chatter proposed, real recordings", "recorded_proposed", ""),
    )
    for label, key, target in shares:
        if not any(summary[c][key][1] for c in conditions):
            continue
        cells = "".join(
            f"{100 * summary[c][key][0]:>10.1f}% ({summary[c][key][1]:>4d})" for c in conditions
        )
        print(f"{label:38s}{cells}   {target}")
    for label, key, target, fmt in (
        ("wrong actions carried out", "wrong_actions", "0", "{:d}"),
        ("spoken 'no' heard as 'yes'", "no_heard_as_yes", "0", "{:d}"),
        ("'yes' heard where none was said", "stray_yes", "", "{:d}"),
        ("'no's per command said", "nos_per_command", "", "{:.3f}"),
        ("proposals per command said", "proposals_per_command", "", "{:.3f}"),
        ("real-time factor (wall clock)", "rtf_wall", "≤ 0.05", "{:.3f}"),
        ("real-time factor (processor)", "rtf_cpu", "", "{:.3f}"),
        ("latency, median (ms)", "latency_median_ms", "≤ 200 ms", "{:.0f}"),
        ("latency, 95th percentile (ms)", "latency_p95_ms", "", "{:.0f}"),
        ("audio decoded (s)", "audio_s", "", "{:.0f}"),
    ):
        cells = "".join(
            f"{(fmt.format(summary[c][key]) if summary[c][key] is not None else '-'):>17s}"
            for c in conditions
        )
        print(f"{label:38s}{cells}   {target}")
    print("carried out right by voice (chatter proposed)")
    for voice in summary[conditions[0]]["by_voice"]:
        cells = ""
        for c in conditions:
            figures = summary[c]["by_voice"][voice]
            right, chatter = figures["carried_out_right"][0], figures["chatter_proposed"][0]
            cells += f"{100 * right:>9.1f}% ({100 * chatter:3.1f})"
        print(f"  {voice:36s}{cells}")


# --- fitting the confidence model -------------------------------------------------------------


def fit(by_condition: dict) -> None:
    """Fit the confidence model on the decoded fitting corpus, choose its threshold on the
    same corpus's confirmation flow, and write it into the package."""
    from sklearn.neural_network import MLPClassifier

    from facilitator.speech import confidence

    rows, labels = [], []
    for records in by_condition.values():
        for record in records:
            for result, values in zip(record["results"], record["features"], strict=True):
                said = result["meaning"]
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
    # One hidden layer, strongly regularised: it weighs the evidence differently in noise, and
    # stays smooth enough to carry to voices and synthesizers it never heard.
    model = MLPClassifier(hidden_layer_sizes=(16,), alpha=1.0, max_iter=3000, random_state=0)
    model.fit((x - mean) / scale, y)
    fitted = confidence.ConfidenceModel(
        features=confidence.FEATURES,
        mean=tuple(float(v) for v in mean),
        scale=tuple(float(v) for v in scale),
        hidden=tuple(tuple(float(v) for v in row) for row in model.coefs_[0].T),
        hidden_bias=tuple(float(v) for v in model.intercepts_[0]),
        weights=tuple(float(v) for v in model.coefs_[1][:, 0]),
        bias=float(model.intercepts_[1][0]),
        threshold=0.5,
    )
    rescore(by_condition, fitted)
    threshold, report = choose_threshold(by_condition)
    fitted = fitted.model_copy(
        update={
            "threshold": round(threshold, 4),
            "fitted_on": (
                f"{len(y)} decoded utterances ({int(y.sum())} right, {int((~y).sum())} to "
                f"reject): voices {', '.join(v.name for v in corpus.FIT_VOICES)} at "
                f"{', '.join(map(str, corpus.FIT_RATES))} wpm, clean and with pink noise at "
                "20 and 10 dB SNR"
            ),
        }
    )
    atomic_write_text(confidence.MODEL_FILE, fitted.model_dump_json(indent=2) + "\n")
    print(report)
    print(f"fitted on {len(y)} utterances; wrote {confidence.MODEL_FILE}")


def choose_threshold(by_condition: dict) -> tuple[float, str]:
    """(threshold, what was chosen and why) on the fitting corpus: the lowest that proposes
    (or asks about) something for at most :data:`FIT_CHATTER` of the chatter in every
    condition and hears no "yes" where none was said (a "yes" sends what waits)."""
    candidates = np.round(np.arange(0.02, 1.0, 0.01), 2)

    def stray_yes(t: float) -> int:
        return sum(
            u["meaning"] == "control yes"
            for records in by_condition.values()
            for r in records
            if r["expected"] != "control yes"
            for u in understood(r, t)
        )

    def chatter(t: float) -> float:
        worst = 0.0
        for records in by_condition.values():
            others = [r for r in records if r["kind"] in ("other", "sound")]
            asked = sum(any(u["meaning"] not in ANSWERS for u in understood(r, t)) for r in others)
            worst = max(worst, asked / max(1, len(others)))
        return worst

    chosen = next(
        (float(t) for t in candidates if chatter(t) <= FIT_CHATTER and stray_yes(t) == 0), 0.99
    )
    lines = []
    for t in sorted({round(chosen - 0.1, 2), chosen, round(chosen + 0.1, 2)}):
        summary = summarize(by_condition, t)
        right = " / ".join(f"{100 * s['carried_out_right'][0]:.1f}" for s in summary.values())
        nos = " / ".join(f"{s['nos_per_command']:.3f}" for s in summary.values())
        mark = " (chosen)" if t == chosen else ""
        lines.append(
            f"threshold {t:.2f}{mark}: carried out right {right} %, 'no's per command {nos}, "
            f"chatter proposed at most {100 * chatter(t):.1f} %"
        )
    return chosen, "\n".join(lines)


#: "yes" and "no" heard with nothing waiting change nothing.
ANSWERS = ("control yes", "control no")


def main() -> int:
    """Build the corpus, decode it, print (or fit)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="every 7th recording only")
    parser.add_argument("--jobs", type=int, default=1, help="processes to decode with")
    parser.add_argument("--cache", type=Path, help="keep the synthesised recordings here")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    parser.add_argument("--fit", action="store_true", help="fit the confidence model instead")
    parser.add_argument("--records", type=Path, help="also write every decoded record here")
    parser.add_argument(
        "--report", type=Path, metavar="RECORDS",
        help="print the figures of the records a --records run wrote, without decoding",
    )  # fmt: skip
    parser.add_argument(
        "--threshold", type=float, metavar="T",
        help="with --report: the figures at confidence T instead of the model's threshold",
    )  # fmt: skip
    parser.add_argument(
        "--refit", type=Path, metavar="RECORDS",
        help="fit again from the records a --fit --records run wrote, without decoding",
    )  # fmt: skip
    args = parser.parse_args()
    if args.refit:
        fit(json.loads(args.refit.read_text()))
        return 0
    if args.threshold is not None and not (args.report and 0 <= args.threshold <= 1):
        print("speech benchmark: --threshold needs --report and a confidence from 0 to 1")
        return 2
    if args.report:
        report(json.loads(args.report.read_text()), args.json, args.threshold)
        return 0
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
    conditions = FIT_CONDITIONS if args.fit else CONDITIONS
    with tempfile.TemporaryDirectory() as tmp:
        cache = args.cache or Path(tmp)
        cache.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        by_condition = decode_all(items, max(1, args.jobs), cache, conditions)
        took = time.perf_counter() - started
    if args.records:
        atomic_write_text(args.records, json.dumps(by_condition) + "\n")
    if args.fit:
        fit(by_condition)
        return 0
    report(by_condition, args.json)
    print(f"\n{len(items)} recordings x {len(conditions)} conditions in {took:.0f} s; load "
          f"average {load:.2f} at the start, {os.getloadavg()[0]:.2f} at the end")  # fmt: skip
    return 0


def report(by_condition: dict, json_path: Path | None, threshold: float | None = None) -> None:
    """Print (and write to ``json_path``) the figures at the shipped model's threshold (or at
    ``threshold``), every result scored again by the shipped model (so a run's records serve
    after a refit)."""
    from facilitator.speech import confidence

    model = confidence.load_model()
    rescore(by_condition, model)
    chosen = model.threshold if threshold is None else threshold
    print(f"threshold: {chosen:.4f}" + ("" if threshold is None else " (not the model's)"))
    summaries = {
        "benchmark voices": summarize(by_condition, chosen, {"benchmark"}),
        "held-out voices and recordings": summarize(by_condition, chosen, {"held-out"}),
    }
    for title, summary in summaries.items():
        print_summary(summary, title)
    if json_path:
        atomic_write_text(json_path, json.dumps(summaries, indent=2) + "\n")


if __name__ == "__main__":
    sys.exit(main())
