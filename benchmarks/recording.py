"""How fast demonstrations are recorded and read back, and how long check_activity takes.

Plays games of every installed activity with its instructed rules, then measures:

- append: the latency of ``TrajectoryWriter.append`` (one line, flushed and fsynced), which
  the teaching app pays after every command staff confirm;
- load: ``load_trajectory`` of whole games (the learner reads every demonstration);
- save: ``save_trajectory`` of a whole game (atomic write);
- check: ``check_activity`` with its default settings.

Run: ``python benchmarks/recording.py [--games N]``. Figures go to standard output.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from facilitator.activity import Activity
from facilitator.models import Command, Observation, TrajectoryHeader
from facilitator.plugins import default_host
from facilitator.recording import (
    TrajectoryWriter,
    load_trajectories,
    load_trajectory,
    save_trajectory,
)
from facilitator.testing import check_activity


def play(activity: Activity, seed: int) -> list[tuple[Observation, Command]]:
    """One game played by the instructed rules."""
    simulator = activity.simulator()
    observation = simulator.reset(seed=seed, players=activity.default_players)
    steps = []
    while not observation.done:
        command = activity.instructed(observation)
        steps.append((observation, command))
        observation = simulator.apply(command).observation
    return steps


def percentile(values: list[float], share: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(share * (len(ordered) - 1)))]


def bench(activity: Activity, games: int, folder: Path) -> None:
    played = [play(activity, seed) for seed in range(games)]
    steps = sum(len(game) for game in played)
    latencies: list[float] = []
    paths = []
    for seed, game in enumerate(played):
        path = folder / f"{activity.name}-{seed}.jsonl"
        header = TrajectoryHeader(
            activity=activity.name,
            plugin_version=activity.version,
            demonstrator="benchmark",
            seed=seed,
            players=activity.default_players,
        )
        with TrajectoryWriter.create(path, header) as writer:
            for observation, command in game:
                start = time.perf_counter()
                writer.append(observation, command)
                latencies.append(time.perf_counter() - start)
        paths.append(path)
    size = sum(p.stat().st_size for p in paths)
    print(f"{activity.name}: {games} games, {steps} steps, {size / steps:.0f} bytes per step")
    print(
        f"  append (fsync each): median {statistics.median(latencies) * 1e3:.2f} ms, "
        f"p99 {percentile(latencies, 0.99) * 1e3:.2f} ms, max {max(latencies) * 1e3:.2f} ms"
    )
    load_trajectory(paths[0])  # builds and caches the line adapter
    start = time.perf_counter()
    loaded = load_trajectories(paths)
    took = time.perf_counter() - start
    print(
        f"  load: {games} games in {took * 1e3:.0f} ms = {took / games * 1e3:.1f} ms per game, "
        f"{steps / took:,.0f} steps/s"
    )
    start = time.perf_counter()
    for i, trajectory in enumerate(loaded):
        save_trajectory(folder / f"copy-{activity.name}-{i}.jsonl", trajectory)
    took = time.perf_counter() - start
    print(f"  save (atomic, whole game): {took / games * 1e3:.1f} ms per game")
    start = time.perf_counter()
    check_activity(activity)
    print(f"  check_activity (seed 0, 3 games): {time.perf_counter() - start:.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=50, help="games per activity (50)")
    args = parser.parse_args()
    activities = default_host().activities()
    if not activities:
        raise SystemExit("no activity plugin is installed")
    with tempfile.TemporaryDirectory(dir=Path.cwd()) as folder:
        for activity in activities.values():
            bench(activity, args.games, Path(folder))


if __name__ == "__main__":
    main()
