"""The teaching app's speed and how many staff inputs it takes to teach Bingo.

Measures, with the real app driven through Textual's Pilot (and a real terminal for start-up):

- key → room: the time from a key press to the room view drawing the new state, over every
  step of whole games given by keys (the room's ``drawn_at`` is stamped when it renders);
- start-up: ``facilitator teach bingo`` started under a pseudo-terminal, until the set-up
  screen's text reaches the terminal (the time a person waits for the first screen);
- staff inputs to a fully correct Bingo policy, with and without guided teaching: a scripted
  staff member plays games by keys (pressing Enter to accept a right proposal, otherwise the
  behavior's key and the player's number); after each game, a policy learned from every
  demonstration so far is checked on 20 simulated games (the paper's Scenario 3), until it is
  right on every step. Random games stand for the paper's randomly generated ones; coverage
  games show every situation in one game.

Run: ``python benchmarks/tui.py [--seeds N] [--startups N]``. Figures go to standard output.
"""

import argparse
import asyncio
import os
import pty
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from facilitator.interaction import InteractionSystem
from facilitator.learning import learn
from facilitator.plugins import default_host
from facilitator.recording import load_trajectories
from facilitator.tui.app import TeachingApp
from facilitator.tui.scripted import play_game
from facilitator.tui.session import StartOptions
from facilitator.tui.widgets.room import RoomView

EVALUATION_GAMES, EVALUATION_SEED, MAX_GAMES = 20, 1000, 8


def percentile(values: list[float], share: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(share * (len(ordered) - 1)))]


# --- key press to room view --------------------------------------------------------------------


async def key_latencies(games: int, size: tuple[int, int]) -> list[float]:
    """Milliseconds from each key press to the room drawn anew, over ``games`` games."""
    bingo = default_host().activity("bingo")
    latencies: list[float] = []
    with tempfile.TemporaryDirectory(dir=".") as data:
        for seed in range(games):
            app = TeachingApp(
                "bingo", data_root=Path(data), options=StartOptions(seed=seed, guided=False)
            )
            async with app.run_test(size=size) as pilot:
                await pilot.press("enter")
                room = app.screen.query_one(RoomView)
                demo = app.session.demonstration
                while not demo.done:
                    command = bingo.instructed(demo.observation)
                    if command.target is not None:  # the first key only asks for the player
                        await pilot.press(app.session.keys[command.behavior])
                        keys = [str(demo.observation.user(command.target).seat + 1)]
                    else:
                        keys = [app.session.keys[command.behavior]]
                    step = demo.observation.k
                    started = time.perf_counter()
                    await pilot.press(*keys)
                    while room.drawn_step == step:
                        await asyncio.sleep(0.001)
                    latencies.append((room.drawn_at - started) * 1000)
                await pilot.press("y")  # save the game, so the next start offers no resume
    return latencies


# --- start-up ------------------------------------------------------------------------------------


def startup_seconds(runs: int) -> list[float]:
    """Seconds from starting ``facilitator teach bingo`` to its first screen in a terminal."""
    import fcntl
    import termios

    times = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory(dir=".") as data:
            master, slave = pty.openpty()
            fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
            started = time.perf_counter()
            process = subprocess.Popen(
                [sys.executable, "-m", "facilitator.cli.main", "teach", "bingo", "--data", data],
                stdin=slave,
                stdout=slave,
                stderr=slave,
                start_new_session=True,
                env={**os.environ, "TERM": "xterm-256color"},
            )
            os.close(slave)
            seen = b""
            while b"Players" not in seen:
                seen += os.read(master, 65536)
            times.append(time.perf_counter() - started)
            os.write(master, b"\x11")  # ctrl+q
            process.wait(timeout=10)
            os.close(master)
    return times


# --- staff inputs to a correct policy --------------------------------------------------------


@dataclass
class Teaching:
    games: int = 0
    commands: int = 0
    keys: int = 0
    accepted: int = 0
    corrections: int = 0
    correct: bool = False


def fully_correct(bingo, data: Path) -> bool:
    """A policy learned from every demonstration so far runs 20 games exactly as instructed."""
    trajectories = load_trajectories([data / "bingo"])
    policy = learn(trajectories, bingo)
    tally = InteractionSystem(bingo, policy).simulate(
        games=EVALUATION_GAMES, players=bingo.default_players, seed=EVALUATION_SEED
    )
    return tally.success_rate == 1.0


async def teach(seed: int, *, guided: bool, coverage: bool) -> Teaching:
    """Games by a scripted staff member until the learned policy is fully correct."""
    bingo = default_host().activity("bingo")
    result = Teaching()
    with tempfile.TemporaryDirectory(dir=".") as data:
        for game in range(MAX_GAMES):
            app = TeachingApp(
                "bingo",
                data_root=Path(data),
                options=StartOptions(seed=seed * 100 + game, coverage=coverage, guided=guided),
            )
            async with app.run_test(size=(80, 24)) as pilot:
                await pilot.press("enter")
                played = await play_game(pilot, accept=guided)
                await pilot.press("y")  # save the game when the app offers it
            result.games += 1
            result.commands += played.commands
            result.keys += played.keys + 2  # and Enter to start, y to save
            result.accepted += played.accepted
            result.corrections += played.corrections
            if fully_correct(bingo, Path(data)):
                result.correct = True
                break
    return result


def report_teaching(name: str, runs: list[Teaching]) -> None:
    def mean(field: str) -> float:
        return statistics.mean(getattr(r, field) for r in runs)

    correct = sum(r.correct for r in runs)
    print(
        f"{name:<34} {mean('games'):5.1f} {mean('commands'):8.1f} {mean('keys'):7.1f} "
        f"{mean('accepted'):8.1f} {mean('corrections'):11.1f}  "
        f"max corrections {max(r.corrections for r in runs)}, correct {correct}/{len(runs)}"
    )


async def main(seeds: int, startups: int, latency_games: int) -> None:
    print("# key press → room view (Pilot, whole games by keys)")
    for size in ((80, 24), (120, 40)):
        values = await key_latencies(latency_games, size)
        print(
            f"{size[0]}x{size[1]}: {len(values)} keys, median {statistics.median(values):.1f} ms, "
            f"p90 {percentile(values, 0.9):.1f} ms, max {max(values):.1f} ms"
        )
    print("\n# start-up to the first screen (a real terminal)")
    times = startup_seconds(startups)
    print(
        f"{startups} starts: median {statistics.median(times):.2f} s, "
        f"min {min(times):.2f} s, max {max(times):.2f} s"
    )
    print(f"\n# staff inputs to a fully correct Bingo policy ({seeds} seeds, means)")
    print(f"{'':<34} {'games':>5} {'commands':>8} {'keys':>7} {'accepted':>8} {'corrections':>11}")
    for name, guided, coverage in (
        ("random games, no guidance (paper)", False, False),
        ("random games, guided", True, False),
        ("coverage games, no guidance", False, True),
        ("coverage games, guided", True, True),
    ):
        runs = [await teach(seed, guided=guided, coverage=coverage) for seed in range(seeds)]
        report_teaching(name, runs)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="teaching runs per condition")
    parser.add_argument("--startups", type=int, default=5, help="start-ups to time")
    parser.add_argument("--latency-games", type=int, default=3, help="games for key latency")
    options = parser.parse_args()
    asyncio.run(main(options.seeds, options.startups, options.latency_games))
