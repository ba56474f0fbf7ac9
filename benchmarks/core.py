"""How fast the core learns, decides, facilitates and starts, against its speed targets.

Measures, for an installed activity (Bingo by default):

- learning: ``facilitator.learning.learn`` on 1, 3, 10 and 100 demonstrated games (scripted,
  instructed demonstrator), median of a few repeats;
- decision: one ``Policy.decide`` call, median and 99th percentile over every observation of
  20 games, with a policy learned from 3 games;
- facilitation: simulated games per second with that policy, and the whole of Scenario 3 with
  1000 games and 4 players (``facilitator.experiments.facilitate``);
- start-up: ``facilitator --help`` run as the installed console script in a fresh process,
  median of 10 runs.

Targets: learning from 100 demonstrations ≤ 1 s; a decision ≤ 50 µs (median); Scenario 3
with 1000 games ≤ 10 s; ``--help`` ≤ 0.3 s. Each figure is printed with its target and
whether it was met, judged on wall-clock time; CPU time and the load average are printed
beside it, since other work on the machine slows every figure. The exit code is 0 either
way: the figures are the result.

Run: ``python benchmarks/core.py [--activity bingo] [--quick]``.
"""

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from datetime import date
from pathlib import Path

from facilitator.activity import Activity
from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.experiments import facilitate
from facilitator.learning import learn
from facilitator.models import Trajectory
from facilitator.plugins import default_host

TARGETS = {
    "learn_100": 1.0,
    "decide_median": 50e-6,
    "scenario3_1000": 10.0,
    "help": 0.3,
}


def percentile(values: list[float], share: float) -> float:
    """The value below which ``share`` of ``values`` lie (nearest rank)."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(share * (len(ordered) - 1)))]


def timed(work: Callable[[], object], repeats: int) -> list[float]:
    """Wall-clock seconds of ``repeats`` runs of ``work``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return times


def load() -> str:
    """The 1, 5 and 15 minute load averages, or "unknown" where the platform has none."""
    try:
        return " ".join(f"{value:.2f}" for value in os.getloadavg())
    except (AttributeError, OSError):
        return "unknown"


def verdict(value: float, target: float) -> str:
    """``met`` or ``MISSED`` against an upper-bound target."""
    return "met" if value <= target else "MISSED"


def console_script() -> list[str]:
    """The installed ``facilitator`` console script of the running interpreter's environment.

    The script beside ``sys.executable`` is preferred to the first one on PATH, which may be
    a version-manager shim that adds its own start-up time.
    """
    beside = Path(sys.executable).with_name("facilitator")
    if beside.exists():
        return [str(beside)]
    found = shutil.which("facilitator")
    if found is None:
        raise SystemExit("the facilitator console script is not installed; pip install -e core")
    return [found]


def bench_learning(activity: Activity, games: list[Trajectory], quick: bool) -> dict[int, float]:
    """Median learning time for each number of demonstrations."""
    out = {}
    for count in (1, 3, 10, 100):
        repeats = 3 if count == 100 or quick else 5
        subset = games[:count]
        learn(subset, activity)  # warm caches (imports, pydantic schemas) outside the timing
        cpu = time.process_time()
        times = timed(lambda subset=subset: learn(subset, activity), repeats)
        cpu = (time.process_time() - cpu) / repeats
        steps = sum(len(t) for t in subset)
        out[count] = statistics.median(times)
        print(
            f"learn {count:>3} demonstrations ({steps:>5} steps): median {out[count]:.3f} s "
            f"(min {min(times):.3f}, max {max(times):.3f}, {repeats} runs; "
            f"{cpu:.3f} s of CPU each)"
        )
    return out


def bench_decision(activity: Activity, games: list[Trajectory]) -> tuple[float, float, int]:
    """Median and p99 of one decision over every observation of 20 games."""
    policy = learn(games[:3], activity)
    held = [
        demonstrate(activity, ScriptedDemonstrator(activity), seed=50_000 + g, players=4)
        for g in range(20)
    ]
    observations = [step.observation for game in held for step in game.steps]
    for observation in observations:  # one warm-up pass
        policy.decide(observation)
    clock = time.perf_counter_ns
    times = []
    for observation in observations:
        start = clock()
        policy.decide(observation)
        times.append((clock() - start) / 1e9)
    return statistics.median(times), percentile(times, 0.99), len(observations)


def bench_facilitation(activity: Activity, games: list[Trajectory], count: int) -> float:
    """Seconds for Scenario 3 with ``count`` games of 4 players, printed with games/s."""
    policy = learn(games[:3], activity)
    start, cpu = time.perf_counter(), time.process_time()
    steps, rate, _ = facilitate(activity, policy, games=count, players=4)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    print(
        f"facilitate {count} games, 4 players: {elapsed:.2f} s ({cpu:.2f} s of CPU), "
        f"{count / elapsed:.0f} games/s, {steps / elapsed:,.0f} steps/s "
        f"({steps} steps, {rate:.1%} as expected)"
    )
    return elapsed


def bench_help(runs: int) -> float:
    """Median seconds of ``facilitator --help`` in a fresh process."""
    command = [*console_script(), "--help"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPROFILEIMPORTTIME"}
    subprocess.run(command, check=True, capture_output=True, env=env)  # warm the disk cache
    times = timed(lambda: subprocess.run(command, check=True, capture_output=True, env=env), runs)
    print(
        f"{' '.join(command)}: median {statistics.median(times):.3f} s "
        f"(min {min(times):.3f}, max {max(times):.3f}, {runs} runs)"
    )
    return statistics.median(times)


def main() -> int:
    """Run every measurement and print the figures against the targets."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--activity", default="bingo", help="installed activity (bingo)")
    parser.add_argument(
        "--quick", action="store_true", help="fewer repeats and 100 facilitated games"
    )
    args = parser.parse_args()
    activity = default_host().activity(args.activity)
    print(
        f"# facilitator core benchmark, {date.today()}, Python {platform.python_version()}, "
        f"{os.cpu_count()} CPUs, {platform.platform()}, load {load()}"
    )
    demonstrator = ScriptedDemonstrator(activity, name="bench")
    games = [
        demonstrate(activity, demonstrator, seed=10_000 + g, players=activity.default_players)
        for g in range(100)
    ]
    learning = bench_learning(activity, games, args.quick)
    median, p99, count = bench_decision(activity, games)
    print(f"decide: median {median * 1e6:.1f} µs, p99 {p99 * 1e6:.1f} µs ({count} observations)")
    scenario3 = bench_facilitation(activity, games, 100 if args.quick else 1000)
    start_up = bench_help(10)
    # Other work on the machine slows every figure; the load average says how much there was.
    print(f"load at the end: {load()}")
    print()
    print("| figure | measured | target | |")
    print("| --- | --- | --- | --- |")
    rows = [
        ("learn from 100 demonstrations", learning[100], "learn_100", "{:.3f} s", 1.0),
        ("one decision, median", median, "decide_median", "{:.1f} µs", 1e6),
        ("Scenario 3, 1000 games, 4 players", scenario3, "scenario3_1000", "{:.2f} s", 1.0),
        ("facilitator --help", start_up, "help", "{:.3f} s", 1.0),
    ]
    for label, value, key, fmt, scale in rows:
        target = TARGETS[key]
        if key == "scenario3_1000" and args.quick:
            label, target = "Scenario 3, 100 games, 4 players (--quick)", target / 10
        shown, goal = fmt.format(value * scale), fmt.format(target * scale)
        print(f"| {label} | {shown} | ≤ {goal} | {verdict(value, target)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
