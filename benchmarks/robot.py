"""The robot side, measured in the hardware-in-the-loop room.

The policy Scenario 3 uses (learned from three scripted demonstrations) runs the robot stack
of a backend (``local`` by default) in the simulated room: the stack sees only rendered camera
and IR frames, and every step is scored against the room's ground truth. Measures:

- Table I over ``--games`` games with 4 players, and again with 6 players;
- per step, frame in → command issued (from the last camera frame the robot read to the
  command it then performed: reading, folding, deciding and recording), median and p95; and
  the step's whole work, from its first frame's arrival, less the waits for later frames;
- stop latency: a stop asked for in the middle of a drive, until the base has halted (the
  pose no longer changes), over ``--stops`` stops.

Targets: Table I at 100 %; frame in → command ≤ 100 ms (median); stop ≤ 200 ms. The exit code
is 0 either way: the figures are the result.

Run: ``python benchmarks/robot.py [--robot local] [--games 20] [--seed S] [--distractors N]
[--quick]``. ``--distractors`` draws that many other bright spots (reflections, a lamp) in
every IR frame, as a real room has.
"""

import argparse
import os
import statistics
import tempfile
import threading
import time
from pathlib import Path

from facilitator.experiments import scenario2_policies
from facilitator.plugins import default_host
from facilitator.robot import RobotSettings, run_session
from facilitator.supervision import Supervisor

TARGETS = {"frame_to_command_ms": 100.0, "stop_ms": 200.0}


def percentile(values: list[float], share: float) -> float:
    """The value below which ``share`` of ``values`` lie (nearest rank)."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(share * (len(ordered) - 1)))]


def robot(name: str, activity, players: int, folder: Path, supervisor: Supervisor, **options):
    """A robot of backend ``name`` in the simulated room, muted."""
    settings = RobotSettings(
        activity=activity, players=players, supervisor=supervisor, simulated_room=True,
        folder=folder, mute=True, options={k: str(v) for k, v in options.items()},
    )  # fmt: skip
    return default_host().robot_backend(name).factory(settings)


def table_one(
    name: str, activity, policy, *, games: int, players: int, folder: Path, seed: int,
    distractors: int,
) -> dict:  # fmt: skip
    """Scenario 3 on the robot stack: Table I against the room's truth, and step timings."""
    supervisor = Supervisor(announce=lambda line: None, attended=False)
    machine = robot(name, activity, players, folder, supervisor)
    # Other bright things in the IR image (reflections, a lamp): the room draws them if asked.
    machine.world.renderer.distractors = distractors
    start = time.perf_counter()
    system, report = run_session(
        activity, policy, machine, supervisor, games=games, players=players, seed=seed
    )
    seconds = time.perf_counter() - start
    machine.close()
    tally = system.tally
    latencies = [s * 1000 for s in machine.measures.frame_to_command]
    work = [s * 1000 for s in machine.measures.step_work]
    print(f"\n{games} games, {players} players: {tally.steps} steps in {seconds:.1f} s")
    for line in tally.lines():
        print(
            f"  {line.activity_state:<10} {line.assistance_request:<3} "
            f"{line.user_activity_state:<19} {line.expected_behavior:<18} "
            f"{line.success_rate:>7.1%} {line.instances:>5}"
        )
    print(f"  all steps: {tally.success_rate:.2%} as expected; looked again "
          f"{machine.measures.looks_again} times")  # fmt: skip
    return {
        "games": report.games,
        "players": players,
        "steps": tally.steps,
        "success_rate": tally.success_rate,
        "rows": [line.model_dump() for line in tally.lines()],
        "seconds": seconds,
        "frame_to_command_ms": latencies,
        "step_work_ms": work,
        "looks_again": machine.measures.looks_again,
    }


def stop_latency(name: str, activity, policy, *, stops: int, folder: Path) -> list[float]:
    """Milliseconds from a stop asked mid-drive to a halted base, one session per stop."""
    out = []
    for attempt in range(stops):
        supervisor = Supervisor(announce=lambda line: None, attended=False)
        machine = robot(name, activity, 4, folder / f"stop-{attempt}", supervisor)
        base = machine.drivers.navigator
        base.time_scale = 1.0
        thread = threading.Thread(
            target=run_session,
            args=(activity, policy, machine, supervisor),
            kwargs={"games": 1, "players": 4, "seed": attempt},
            daemon=True,
        )
        thread.start()
        deadline = time.monotonic() + 120
        while base.status() != "moving" and time.monotonic() < deadline:
            time.sleep(0.002)
        time.sleep(0.1)
        asked = time.perf_counter()
        supervisor.stop()
        last = base.pose()
        while True:  # halted once the pose holds for 20 ms
            time.sleep(0.02)
            now = base.pose()
            if now == last:
                break
            last = now
        out.append((time.perf_counter() - asked - 0.02) * 1000)
        thread.join(10)
        machine.close()
    return out


def main() -> None:
    """Measure and print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="local", help="robot backend (default local)")
    parser.add_argument("--activity", default="bingo")
    parser.add_argument("--games", type=int, default=20)
    parser.add_argument("--stops", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="seed of the first game")
    parser.add_argument(
        "--distractors", type=int, default=0, help="other bright spots in each IR frame"
    )
    parser.add_argument("--quick", action="store_true", help="3 games and 3 stops")
    args = parser.parse_args()
    games, stops = (3, 3) if args.quick else (args.games, args.stops)
    activity = default_host().activity(args.activity)
    policy = scenario2_policies(activity, seed=0, players=activity.default_players)[0][3]
    print(
        f"robot {args.robot!r}, games from seed {args.seed}, {args.distractors} IR distractors, "
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cpus"
    )
    with tempfile.TemporaryDirectory(dir=".") as tmp:
        folder = Path(tmp)
        common = {"folder": folder, "seed": args.seed, "distractors": args.distractors}
        four = table_one(args.robot, activity, policy, games=games, players=4, **common)
        six = table_one(args.robot, activity, policy, games=games, players=6, **common)
        stopped = stop_latency(args.robot, activity, policy, stops=stops, folder=folder)
    steps = four["frame_to_command_ms"] + six["frame_to_command_ms"]
    median, p95 = statistics.median(steps), percentile(steps, 0.95)
    target = TARGETS["frame_to_command_ms"]
    verdict = "met" if median <= target else "NOT met"
    print(
        f"\nframe in → command: median {median:.1f} ms, p95 {p95:.1f} ms, "
        f"max {max(steps):.1f} ms over {len(steps)} steps (target ≤ {target:g} ms: {verdict})"
    )
    work = four["step_work_ms"] + six["step_work_ms"]
    print(
        f"step work (all frames of a step read and folded, decided; waits for frames left out): "
        f"median {statistics.median(work):.1f} ms, p95 {percentile(work, 0.95):.1f} ms, "
        f"max {max(work):.1f} ms"
    )
    worst = max(stopped)
    print(f"stop latency: median {statistics.median(stopped):.1f} ms, max {worst:.1f} ms over "
          f"{len(stopped)} stops (target ≤ {TARGETS['stop_ms']:g} ms: "
          f"{'met' if worst <= TARGETS['stop_ms'] else 'NOT met'})")  # fmt: skip
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
