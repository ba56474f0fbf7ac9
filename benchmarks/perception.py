"""Benchmark of Bingo perception: the card reader on synthetic photos, the IR request detector.

Renders ``--photos`` camera photos (1280×720) across every distortion kind of
``facilitator_bingo.perception.photos`` — perspective, scale, rotation, blur, noise, uneven
light, JPEG, hands and objects, cards out of view, too small, too blurred, several cards, and
cards with a corner fiducial or two gone (cut off by the frame's edge, turned out of it, under
a hand or an object) — reads each with the card reader on one core, and prints:

- per-cell accuracy (marked or not) on the cards read,
- per-card user activity state accuracy on readable cards (target ≥ 99 %),
- the rate of a state other than occluded on unreadable cards (target 0),
- cards whose cells are all in view read exactly, by how many fiducials are whole (target
  ≥ 99 %, no wrong state), and the corner kinds on their own,
- milliseconds per frame on one core (target ≤ 20 ms), as CPU time of the reading thread and
  as wall-clock time, with the load average beside them (other work may share the machine).

Then ``--ir-frames`` IR frames (640×480) for 4 and 8 players: requests found, missed, false.

    python benchmarks/perception.py                # 500 photos, 300 IR frames per layout
    python benchmarks/perception.py --photos 64 --ir-frames 50   # a quick look
    python benchmarks/perception.py --kinds corners --photos 800 --ir-frames 0   # corners only
"""

import argparse
import os
import statistics
import sys
import time
from collections import Counter, defaultdict

import cv2
import numpy as np

from facilitator.models import OCCLUDED
from facilitator_bingo.perception.irframes import make_ir_frame
from facilitator_bingo.perception.photos import (
    CORNER_KINDS,
    CORNER_UNREADABLE_KINDS,
    KINDS,
    random_photo,
)
from facilitator_bingo.perception.reader import CardReader
from facilitator_bingo.perception.requests import TriangleDetector
from facilitator_bingo.perception.seats import SeatMap
from facilitator_bingo.perception.session import CardSession
from facilitator_bingo.rules import CARD_STATES
from facilitator_bingo.simulator import seat_location


def percent(part: float, whole: float) -> str:
    """``part / whole`` as a percentage with counts, or a dash when there is nothing."""
    return "—" if whole == 0 else f"{100 * part / whole:.2f} % ({part:g}/{whole:g})"


def cells_right(marked: tuple[int, ...], truth: tuple[int, ...], numbers: frozenset[int]) -> int:
    """How many of a card's 25 cells were read right (marker or none)."""
    return sum((n in marked) == (n in truth) for n in numbers)


#: ``--kinds corners``: the kinds with corner fiducials gone, readable and not.
CORNERS = (*CORNER_KINDS, *CORNER_UNREADABLE_KINDS)


def bench_cards(count: int, seed: int, kinds: tuple[str, ...] = KINDS) -> bool:
    """Render and read ``count`` photos; print the figures; True if every target is met."""
    rng = np.random.default_rng(seed)
    print(f"rendering {count} photos …", file=sys.stderr)
    photos = [random_photo(rng, kinds[i % len(kinds)], seed=seed) for i in range(count)]
    session = CardSession(seed)
    reader = CardReader(session)
    for photo in photos[:3]:  # warm caches (templates, OpenCV's first calls)
        reader.read(photo.image, called=photo.called)

    cpu, wall = [], []
    tally: Counter[str] = Counter()
    by_kind: dict[str, Counter[str]] = defaultdict(Counter)
    by_state: dict[str, Counter[str]] = defaultdict(Counter)
    by_whole: dict[int, Counter[str]] = defaultdict(Counter)  # readable cards, by fiducials
    reasons: Counter[str] = Counter()
    kind_ms: dict[str, list[float]] = defaultdict(list)
    for photo in photos:
        start_cpu, start_wall = time.thread_time(), time.perf_counter()
        reading = reader.read(photo.image, called=photo.called)
        cpu.append(time.thread_time() - start_cpu)
        wall.append(time.perf_counter() - start_wall)
        kind_ms[photo.kind].append(1000 * cpu[-1])
        seen = {card.material_id: card for card in reading.materials}
        truths = {t.card_id for t in photo.cards}
        tally["ghost cards"] += len(set(seen) - truths)
        for truth in photo.cards:
            got = seen.get(truth.card_id)
            state = got.user_activity_state if got is not None else OCCLUDED
            kind = by_kind[photo.kind]
            kind["cards"] += 1
            kind["right"] += state == truth.expected
            exact = got is not None and got.marked == truth.marked and state == truth.state
            kind["exact"] += truth.readable and exact
            if truth.readable:
                whole = by_whole[truth.fiducials]
                whole["cards"] += 1
                whole["exact"] += exact
                whole["occluded"] += state == OCCLUDED
                whole["wrong"] += state not in (OCCLUDED, truth.state)
                kind["readable"] += 1
                tally["readable"] += 1
                tally["state right"] += state == truth.state
                by_state[truth.state]["cards"] += 1
                by_state[truth.state]["right"] += state == truth.state
                if state == OCCLUDED:
                    tally["readable reported occluded"] += 1
                    reasons[got.reason if got is not None else "not found"] += 1
                else:
                    tally["read"] += 1
                    numbers = session.card(truth.slot).numbers
                    tally["cells right"] += cells_right(got.marked or (), truth.marked, numbers)
                    tally["wrong state"] += state != truth.state
            else:
                tally["unreadable"] += 1
                tally["unreadable given a state"] += state != OCCLUDED
                kind["unreadable given a state"] += state != OCCLUDED

    print("\n## Card reader\n")
    print(f"photos: {count} ({count // len(kinds)}+ of each of {len(kinds)} kinds), seed {seed}")
    print(f"cards: {tally['readable']} readable, {tally['unreadable']} unreadable\n")
    print("| figure | target | result |")
    print("| --- | --- | --- |")
    state_accuracy = tally["state right"] / max(tally["readable"], 1)
    print(
        f"| per-cell accuracy, cards read | | {percent(tally['cells right'], 25 * tally['read'])} |"
    )
    print(f"| per-card state accuracy, readable cards | ≥ 99 % | "
          f"{percent(tally['state right'], tally['readable'])} |")  # fmt: skip
    print(f"| readable cards reported occluded | | "
          f"{percent(tally['readable reported occluded'], tally['readable'])} |")  # fmt: skip
    print(f"| wrong state on a readable card | | {tally['wrong state']} |")
    print(f"| a state where occluded was right | 0 | "
          f"{percent(tally['unreadable given a state'], tally['unreadable'])} |")  # fmt: skip
    print(f"| cards reported that were not in the photo | 0 | {tally['ghost cards']} |")
    ms_cpu = [1000 * t for t in cpu]
    ms_wall = [1000 * t for t in wall]
    median_cpu = statistics.median(ms_cpu)
    print(f"| ms per 1280×720 frame, CPU, median | ≤ 20 ms | {median_cpu:.2f} ms |")
    print(f"| ms per frame, CPU, p95 / max | | {np.percentile(ms_cpu, 95):.2f} / "
          f"{max(ms_cpu):.2f} ms |")  # fmt: skip
    print(f"| ms per frame, wall clock, median / p95 | | {statistics.median(ms_wall):.2f} / "
          f"{np.percentile(ms_wall, 95):.2f} ms |")  # fmt: skip

    print("\n| user activity state (readable cards) | accuracy |")
    print("| --- | --- |")
    for state in CARD_STATES:
        print(f"| {state} | {percent(by_state[state]['right'], by_state[state]['cards'])} |")
    print(
        "\n| photo kind | cards right (state, or occluded if unreadable) | ms, CPU, median / max |"
    )
    print("| --- | --- | --- |")
    for kind in kinds:
        ms = kind_ms[kind]
        right = percent(by_kind[kind]["right"], by_kind[kind]["cards"])
        print(f"| {kind} | {right} | {statistics.median(ms):.1f} / {max(ms):.1f} |")
    in_view = print_in_view(by_whole)
    print_corners(by_kind, kinds)
    if reasons:
        print("\nwhy readable cards were reported occluded:")
        for reason, n in reasons.most_common():
            print(f"  {n} × {reason}")
    return (
        state_accuracy >= 0.99
        and in_view >= 0.99
        and tally["unreadable given a state"] == 0
        and tally["wrong state"] == 0
        and median_cpu <= 20
        and tally["ghost cards"] == 0
    )


def print_in_view(by_whole: dict[int, Counter[str]]) -> float:
    """The table of cards whose cells are all in view, by whole fiducials; the share exact."""
    print("\n| cards with every cell in view: fiducials whole | cards | read exactly | "
          "reported occluded | wrong state |")  # fmt: skip
    print("| --- | --- | --- | --- | --- |")
    total: Counter[str] = Counter()
    for whole in sorted(by_whole, reverse=True):
        row = by_whole[whole]
        total.update(row)
        print(f"| {whole} of 4 | {row['cards']} | {percent(row['exact'], row['cards'])} | "
              f"{row['occluded']} | {row['wrong']} |")  # fmt: skip
    print(f"| all (target ≥ 99 %, 0 wrong) | {total['cards']} | "
          f"**{percent(total['exact'], total['cards'])}** | {total['occluded']} | "
          f"**{total['wrong']}** |")  # fmt: skip
    return total["exact"] / max(total["cards"], 1)


def print_corners(by_kind: dict[str, Counter[str]], kinds: tuple[str, ...]) -> None:
    """The kinds with corner fiducials gone on their own: read exactly, or not given a state."""
    shown = [kind for kind in CORNERS if kind in kinds]
    if not shown:
        return
    print("\n| corners gone: photo kind | readable cards read exactly | "
          "unreadable cards given a state |")  # fmt: skip
    print("| --- | --- | --- |")
    for kind in shown:
        row = by_kind[kind]
        unreadable = row["cards"] - row["readable"]
        print(f"| {kind} | {percent(row['exact'], row['readable'])} | "
              f"{percent(row['unreadable given a state'], unreadable)} |")  # fmt: skip


def bench_requests(count: int, seed: int) -> bool:
    """Detect requests in ``count`` IR frames for 4 and for 8 players; print the figures."""
    print("\n## Help-request detector\n")
    print("| players | frames | frames exactly right | requests missed | false requests | "
          "ms per frame, CPU, median |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- |")
    perfect = True
    for players in (4, 8):
        rng = np.random.default_rng([seed, players])
        seats = SeatMap.from_room([seat_location(s, players) for s in range(players)])
        detector = TriangleDetector(seats)
        right = missed = false = asked = 0
        cpu = []
        for _ in range(count):
            pressed = {s for s in range(players) if rng.random() < 0.35}
            frame = make_ir_frame(rng, seats, pressed)
            start = time.thread_time()
            found = detector.detect(frame.image).seats
            cpu.append(1000 * (time.thread_time() - start))
            right += found == frame.pressed
            missed += len(frame.pressed - found)
            false += len(found - frame.pressed)
            asked += len(frame.pressed)
        perfect &= false == 0
        print(f"| {players} | {count} | {percent(right, count)} | {percent(missed, asked)} | "
              f"{false} | {statistics.median(cpu):.2f} ms |")  # fmt: skip
    return perfect


def main() -> int:
    """Run both benchmarks; exit status 1 if a target is missed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photos", type=int, default=500)
    parser.add_argument("--ir-frames", type=int, default=300)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument(
        "--kinds",
        default="all",
        help="photo kinds: all, corners (corner fiducials gone), or a comma-separated list",
    )
    args = parser.parse_args()
    if args.kinds == "all":
        kinds: tuple[str, ...] = KINDS
    elif args.kinds == "corners":
        kinds = CORNERS
    else:
        kinds = tuple(args.kinds.split(","))
        if unknown := [kind for kind in kinds if kind not in KINDS]:
            parser.error(f"--kinds: unknown {', '.join(unknown)}; expected {', '.join(KINDS)}")
    cv2.setNumThreads(1)  # one core, as the target says
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"OpenCV {cv2.__version__}, Python {sys.version.split()[0]}, {os.cpu_count()} CPUs, "
          f"load average {load:.2f}")  # fmt: skip
    cards_ok = bench_cards(args.photos, args.seed, kinds)
    requests_ok = bench_requests(args.ir_frames, args.seed) if args.ir_frames > 0 else True
    print("\nall targets met" if cards_ok and requests_ok else "\nsome target missed")
    return 0 if cards_ok and requests_ok else 1


if __name__ == "__main__":
    sys.exit(main())
