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
- the same for a staff member whose own style differs from the instructed rules (a joke after
  every 20 numbers, not 15): teaching stops when the policy does what *that* teacher does on
  every step of the 20 simulated games, and the policy's agreement with the instructed rules
  is printed beside it.

Run: ``python benchmarks/tui.py [--seeds N] [--startups N] [--latency-games N]``. Figures go
to standard output.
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

from facilitator.demonstrators import ScriptedDemonstrator
from facilitator.interaction import InteractionSystem
from facilitator.learning import learn
from facilitator.plugins import default_host
from facilitator.recording import load_trajectories
from facilitator.tui.app import TeachingApp
from facilitator.tui.scripted import play_game
from facilitator.tui.session import StartOptions
from facilitator.tui.widgets.room import RoomView
from facilitator_bingo import instructed

EVALUATION_GAMES, EVALUATION_SEED, MAX_GAMES = 20, 1000, 8
#: The other teacher's rhythm: a joke after every 20 numbers (the instructed rules say 15).
OTHER_JOKE_EVERY = 20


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
    #: The last policy's share of steps on which it did what the instructed rules expect.
    instructed: float = 0.0


def fully_correct(bingo, data: Path, teacher: ScriptedDemonstrator) -> tuple[bool, float]:
    """Whether a policy learned from every demonstration so far does what ``teacher`` does on
    every step of 20 simulated games; and its share of steps as the instructed rules expect."""
    trajectories = load_trajectories([data / "bingo"])
    policy = learn(trajectories, bingo)
    system = InteractionSystem(bingo, policy)
    right = steps = 0
    for record in system.iter_simulate(
        games=EVALUATION_GAMES, players=bingo.default_players, seed=EVALUATION_SEED
    ):
        steps += 1
        right += teacher.right(record.observation) == record.command
    return right == steps, system.tally.success_rate


async def teach(seed: int, *, guided: bool, coverage: bool, joke_every: int = 15) -> Teaching:
    """Games by a scripted staff member until the learned policy does what they do."""
    bingo = default_host().activity("bingo")
    teacher = ScriptedDemonstrator(bingo, rules=instructed.table(joke_every))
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
                played = await play_game(
                    pilot, accept=guided, wait_for_learning=guided, decide=teacher.right
                )
                await pilot.press("y")  # save the game when the app offers it
            result.games += 1
            result.commands += played.commands
            result.keys += played.keys + 2  # and Enter to start, y to save
            result.accepted += played.accepted
            result.corrections += played.corrections
            result.correct, result.instructed = fully_correct(bingo, Path(data), teacher)
            if result.correct:
                break
    return result


def report_teaching(name: str, runs: list[Teaching], guided: bool) -> None:
    def mean(field: str) -> float:
        return statistics.mean(getattr(r, field) for r in runs)

    correct = sum(r.correct for r in runs)
    proposals = (
        f"{mean('accepted'):8.1f} {mean('corrections'):11.1f}  "
        f"max corrections {max(r.corrections for r in runs)}, "
        if guided
        else f"{'—':>8} {'—':>11}  "
    )
    print(
        f"{name:<44} {mean('games'):5.1f} {mean('commands'):8.1f} {mean('keys'):7.1f} "
        f"{proposals}as the teacher {correct}/{len(runs)}, "
        f"instructed rules {mean('instructed'):.1%}"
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
    print(f"\n# staff inputs to a policy that does what the teacher does ({seeds} seeds, means)")
    print(f"{'':<44} {'games':>5} {'commands':>8} {'keys':>7} {'accepted':>8} {'corrections':>11}")
    other = f"jokes every {OTHER_JOKE_EVERY}"
    for name, guided, coverage, every in (
        ("random games, no guidance (paper)", False, False, 15),
        ("random games, guided", True, False, 15),
        ("coverage games, no guidance", False, True, 15),
        ("coverage games, guided", True, True, 15),
        (f"{other}: random games, no guidance", False, False, OTHER_JOKE_EVERY),
        (f"{other}: random games, guided", True, False, OTHER_JOKE_EVERY),
        (f"{other}: coverage games, no guidance", False, True, OTHER_JOKE_EVERY),
        (f"{other}: coverage games, guided", True, True, OTHER_JOKE_EVERY),
    ):
        runs = [
            await teach(seed, guided=guided, coverage=coverage, joke_every=every)
            for seed in range(seeds)
        ]
        report_teaching(name, runs, guided)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="teaching runs per condition")
    parser.add_argument("--startups", type=int, default=5, help="start-ups to time")
    parser.add_argument("--latency-games", type=int, default=3, help="games for key latency")
    options = parser.parse_args()
    asyncio.run(main(options.seeds, options.startups, options.latency_games))
