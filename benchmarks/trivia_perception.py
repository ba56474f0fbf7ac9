"""Benchmark of Trivia perception: the answer-card reader on synthetic camera frames.

Renders ``--frames`` 1280×720 frames of 2–6 teams holding up answer cards, across every kind
of ``facilitator_trivia.perception.photos`` (plain, perspective 35–55°, far, near, blur, dim
light, uneven light, JPEG, a hand over a corner, a card at the edge of the frame, stray
fiducials; and mostly unreadable: a hand or object over the card, out of frame, too small, too
blurred, a team showing two cards), reads each with ``AnswerCardReader`` on one core and prints:

- read accuracy: readable cards read as answered with their letter (target ≥ 99 %),
- wrong letters: a letter reported for a team that is not the one card it clearly shows — a
  card not in the frame, or one of a team showing two (target 0: never guess),
- unreadable rate: readable cards reported occluded or not found,
- the same per frame kind, and milliseconds per frame (median, p95) as CPU time of the reading
  thread. Generating the frames is not timed;
- a stress run: every frame again, degraded past what the photo maker's truth models (two of:
  heavy blur, heavy noise, JPEG quality 5–25, a third of the resolution, a tenth of the light),
  where only wrong letters are counted (target 0) and how many cards are still read.

The reader's thresholds were set on seeds 1–3; the default seeds 2027 and 4242 were not used
for tuning.

    python benchmarks/trivia_perception.py                    # 480 frames, seeds 2027 and 4242
    python benchmarks/trivia_perception.py --frames 96 --seeds 5  # a quick look
"""

import argparse
import os
import statistics
import sys
import time
from collections import Counter, defaultdict

import cv2
import numpy as np

from facilitator_trivia.perception.photos import KINDS, random_frame
from facilitator_trivia.perception.reader import AnswerCardReader


def percent(part: float, whole: float) -> str:
    """``part / whole`` as a percentage with counts, or a dash when there is nothing."""
    return "—" if whole == 0 else f"{100 * part / whole:.2f} % ({part:g}/{whole:g})"


def degrade(rng: np.random.Generator, image: np.ndarray) -> np.ndarray:
    """``image`` made worse in two random ways, beyond anything the truth of a frame covers."""
    out = image.astype(np.float32)
    for way in rng.choice(5, size=2, replace=False):
        if way == 0:
            out = cv2.GaussianBlur(out, (0, 0), rng.uniform(1, 4))
        elif way == 1:
            out = out + rng.normal(0, rng.uniform(8, 30), out.shape).astype(np.float32)
        elif way == 2:
            small = np.clip(out, 0, 255).astype(np.uint8)
            quality = int(rng.integers(5, 26))
            out = cv2.imdecode(cv2.imencode(".jpg", small, [cv2.IMWRITE_JPEG_QUALITY, quality])[1],
                               cv2.IMREAD_COLOR).astype(np.float32)  # fmt: skip
        elif way == 3:
            height, width = out.shape[:2]
            factor = rng.uniform(0.3, 0.6)
            small = cv2.resize(out, None, fx=factor, fy=factor, interpolation=cv2.INTER_AREA)
            out = cv2.resize(small, (width, height), interpolation=cv2.INTER_LINEAR)
        else:
            out = out * rng.uniform(0.1, 0.25)
    return np.clip(out, 0, 255).astype(np.uint8)


def wrong_letters(frame, reading) -> tuple[int, int]:
    """(letters a team does not hold up at all, letters of a team holding up two cards).

    The second kind is a team raising two cards of which the reader saw only one, in whole
    or in part: it names a letter the team does show, but the team has not answered.
    """
    teams = Counter(t.team for t in frame.cards)
    wrong = partial = 0
    for card in reading.materials:
        truth = frame.truth(card.material_id)
        if not card.readable:
            continue
        if truth is None or card.letter != truth.letter:
            wrong += 1
        elif teams[truth.team] > 1:
            partial += 1
    return wrong, partial


def bench(count: int, seed: int) -> tuple[bool, dict[str, str]]:
    """Render and read ``count`` frames; print the figures; (every target met, summary)."""
    rng = np.random.default_rng(seed)
    print(f"rendering {count} frames, seed {seed} …", file=sys.stderr)
    frames = [random_frame(rng, KINDS[i % len(KINDS)]) for i in range(count)]
    reader = AnswerCardReader()
    for frame in frames[:3]:  # warm OpenCV's first calls
        reader.read(frame.image)

    cpu: list[float] = []
    tally: Counter[str] = Counter()
    by_kind: dict[str, Counter[str]] = defaultdict(Counter)
    reasons: Counter[str] = Counter()
    for frame in frames:
        start = time.thread_time()
        reading = reader.read(frame.image)
        cpu.append(1000 * (time.thread_time() - start))
        kind = by_kind[frame.kind]
        shown_by_team = Counter(t.team for t in frame.cards)
        truths = {t.card_id: t for t in frame.cards}
        for card in reading.materials:
            truth = truths.get(card.material_id)
            if not card.readable:
                continue
            if truth is None or shown_by_team[truth.team] > 1 or card.letter != truth.letter:
                tally["wrong letter"] += 1
                kind["wrong letter"] += 1
            elif not truth.readable:
                tally["read beyond truth"] += 1
        for truth in frame.cards:
            got = reading.material(truth.card_id)
            if truth.readable:
                tally["readable"] += 1
                kind["readable"] += 1
                if got is not None and got.readable and got.letter == truth.letter:
                    tally["read"] += 1
                    kind["read"] += 1
                else:
                    reasons[got.reason if got is not None else "not found"] += 1
            else:
                tally["unreadable"] += 1
                kind["unreadable"] += 1
                kind["unreadable right"] += got is None or not got.readable

    accuracy = tally["read"] / max(tally["readable"], 1)
    missed = tally["readable"] - tally["read"]
    median, p95 = statistics.median(cpu), float(np.percentile(cpu, 95))
    readable, unreadable = tally["readable"], tally["unreadable"]
    each = count // len(KINDS)
    print(f"\n## Seed {seed}: {count} frames ({each}+ of each of {len(KINDS)} kinds), "
          f"{readable} readable cards, {unreadable} unreadable\n")  # fmt: skip
    print("| figure | target | result |")
    print("| --- | --- | --- |")
    print(
        f"| read accuracy, readable cards | ≥ 99 % | {percent(tally['read'], tally['readable'])} |"
    )
    print(f"| wrong letter (any card) | 0 | {tally['wrong letter']} |")
    print(f"| readable cards reported unreadable or not found | | "
          f"{percent(missed, tally['readable'])} |")  # fmt: skip
    print(f"| unreadable cards read anyway (right letter) | | {tally['read beyond truth']} |")
    print(f"| ms per frame, CPU, median / p95 / max | ≤ 20 ms median | {median:.2f} / {p95:.2f} / "
          f"{max(cpu):.2f} |")  # fmt: skip
    print("\n| kind | readable cards read | unreadable reported so | wrong letter |")
    print("| --- | --- | --- | --- |")
    for name in KINDS:
        k = by_kind[name]
        unread = percent(k["unreadable right"], k["unreadable"])
        print(f"| {name} | {percent(k['read'], k['readable'])} | {unread} | "
              f"{k['wrong letter']} |")  # fmt: skip
    if reasons:
        print("\nwhy readable cards were not read:")
        for reason, n in reasons.most_common():
            print(f"  {n} × {reason}")
    stress_rng = np.random.default_rng([seed, 1])
    stress = Counter()
    for frame in frames:
        reading = reader.read(degrade(stress_rng, frame.image))
        wrong, partial = wrong_letters(frame, reading)
        stress["wrong"] += wrong
        stress["partial"] += partial
        stress["read"] += sum(
            bool(got and got.readable and got.letter == t.letter)
            for t in frame.cards
            if t.readable and (got := reading.material(t.card_id)) is not None
        )
        stress["cards"] += sum(t.readable for t in frame.cards)
    print(f"\nstress (every frame degraded twice over): letters not held up {stress['wrong']} "
          f"(target 0); one card read of a team holding up two {stress['partial']}; "
          f"readable cards still read {percent(stress['read'], stress['cards'])}")  # fmt: skip
    summary = {
        "accuracy": percent(tally["read"], tally["readable"]),
        "wrong": str(tally["wrong letter"]),
        "unreadable": percent(missed, tally["readable"]),
        "ms": f"{median:.2f} / {p95:.2f}",
    }
    met = accuracy >= 0.99 and tally["wrong letter"] == 0 and stress["wrong"] == 0
    return met and median <= 20, summary


def main() -> int:
    """Run the benchmark for each seed; exit status 1 if a target is missed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=240, help="frames per seed")
    parser.add_argument("--seeds", type=int, nargs="+", default=[2027, 4242])
    args = parser.parse_args()
    cv2.setNumThreads(1)  # one core
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"OpenCV {cv2.__version__}, Python {sys.version.split()[0]}, {os.cpu_count()} CPUs, "
          f"load average {load:.2f}")  # fmt: skip
    ok = True
    for seed in args.seeds:
        met, _ = bench(args.frames, seed)
        ok &= met
    print("\nall targets met" if ok else "\nsome target missed")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
