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

With ``--robot ros2`` the room and the base are a fake ROS 2 robot in a process of its own
(``facilitator ros2 fake``), reached only through ROS topics, and the robot speaks by topic
(unmuted: the fake logs what it is told to say). Table I runs with 4 players only (``--six``
adds the 6-player run, as long again). Beside the figures above it measures:

- per step, frame message in → speech message out: from the arrival of the last camera or IR
  frame message the robot read to its speech message being published, median and p95;
- stop → goal cancelled: a stop asked for in the middle of a drive (the fake driving in real
  time, ``speedup=1``), until the fake robot's goal status shows the goal CANCELED;
- start-up: from the backend's factory call (which starts the fake robot) to the first command
  message, over the stop runs and the Table I runs.

Targets: Table I at 100 %; frame in → command ≤ 100 ms (median); stop ≤ 200 ms; for ros2 the
same targets for the message figures. The exit code is 0 either way: the figures are the
result.

Run: ``python benchmarks/robot.py [--robot local|ros2] [--games 20] [--seed S]
[--distractors N] [--stops N] [--six] [--quick]``. ``--distractors`` draws that many other
bright spots (reflections, a lamp) in every IR frame, as a real room has; ``--quick`` is 3
games and 3 stops.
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
#: Seconds to wait for a drive to begin, and for a stop's effect to show.
DRIVE_WAIT = 120.0
STOP_WAIT = 5.0


def percentile(values: list[float], share: float) -> float:
    """The value below which ``share`` of ``values`` lie (nearest rank)."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(share * (len(ordered) - 1)))]


def spread(values: list[float], unit: str) -> str:
    """Median, p95 and max of ``values``, or a note that there are none."""
    if not values:
        return "none measured"
    return (
        f"median {statistics.median(values):.1f} {unit}, p95 {percentile(values, 0.95):.1f} "
        f"{unit}, max {max(values):.1f} {unit} over {len(values)}"
    )


def robot(name: str, activity, players: int, folder: Path, supervisor: Supervisor, **options):
    """A robot of backend ``name`` in the simulated room: muted, but for ros2, which speaks by
    topic (its speech messages are what it measures)."""
    settings = RobotSettings(
        activity=activity, players=players, supervisor=supervisor, simulated_room=True,
        folder=folder, mute=name != "ros2", options={k: str(v) for k, v in options.items()},
    )  # fmt: skip
    return default_host().robot_backend(name).factory(settings)


def table_one(
    name: str, activity, policy, *, games: int, players: int, folder: Path, seed: int,
    distractors: int,
) -> dict:  # fmt: skip
    """Scenario 3 on the robot stack: Table I against the room's truth, and step timings."""
    said: list[str] = []  # what the supervisor announced: why a session paused or stopped
    supervisor = Supervisor(announce=said.append, attended=False)
    ros = name == "ros2"
    # Other bright things in the IR image (reflections, a lamp): the room draws them if asked.
    # The ros2 room lives in the fake robot's process, which takes them as an option (an
    # option must be positive: none is the fake's default).
    options = {"distractors": distractors} if ros and distractors else {}
    machine = robot(name, activity, players, folder / f"table-{players}", supervisor, **options)
    try:
        if not ros:
            machine.world.renderer.distractors = distractors
        start = time.perf_counter()
        system, report = run_session(
            activity, policy, machine, supervisor, games=games, players=players, seed=seed
        )
        seconds = time.perf_counter() - start
    finally:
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
    if report.stopped or report.games < games:
        print(f"  stopped after {report.games} of {games} games")
    told = [line for line in said if not line.startswith("unsure:")]  # unsure: many, expected
    for line in told[:20]:
        print(f"  supervisor: {line}")
    result = {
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
    if ros:
        result["message_ms"] = [s * 1000 for s in machine.message_latencies]
        result["startup_s"] = machine.startup
        startup = "none" if machine.startup is None else f"{machine.startup:.2f} s"
        print(f"  start-up to the first command message: {startup}")
    return result


def stop_latency(name: str, activity, policy, *, stops: int, folder: Path) -> dict:
    """A stop asked mid-drive, one session per stop: milliseconds until the base has halted
    (local), or until the fake robot reports the goal cancelled (ros2)."""
    ros = name == "ros2"
    out: list[float] = []
    startups: list[float] = []
    missed = 0
    for attempt in range(stops):
        supervisor = Supervisor(announce=lambda line: None, attended=False)
        # The ros2 fake drives in real time, so that a drive lasts long enough to interrupt.
        options = {"speedup": 1} if ros else {}
        machine = robot(name, activity, 4, folder / f"stop-{attempt}", supervisor, **options)
        try:
            base = machine.drivers.navigator
            if not ros:
                base.time_scale = 1.0
            thread = threading.Thread(
                target=run_session,
                args=(activity, policy, machine, supervisor),
                kwargs={"games": 1, "players": 4, "seed": attempt},
                daemon=True,
            )
            thread.start()
            deadline = time.monotonic() + DRIVE_WAIT
            while base.status() != "moving" and time.monotonic() < deadline:
                time.sleep(0.002)
            halted = None
            if base.status() != "moving":
                print(f"  stop {attempt}: no drive began within {DRIVE_WAIT:g} s")
                supervisor.stop()  # nothing to stop: the session ends
            else:
                time.sleep(0.1)
                halted = _cancelled(base, supervisor) if ros else _halted(base, supervisor)
                if halted is None:
                    what = "no CANCELED status" if ros else "the pose did not hold"
                    print(f"  stop {attempt}: {what} within {STOP_WAIT:g} s of the stop")
            thread.join(10)
        finally:
            machine.close()
        if halted is None:
            missed += 1
        else:
            out.append(halted)
        if ros and (halted is None or halted > TARGETS["stop_ms"]):
            # A late or missing cancel: what the fake robot was told, for the reader to judge.
            log = folder / f"stop-{attempt}" / "fake-robot.log"
            lines = log.read_text(encoding="utf-8").splitlines() if log.exists() else []
            moves = [line for line in lines if line.startswith(("goal:", "cancelled", "arrived:"))]
            print(f"  stop {attempt}: the fake robot's log ends {moves[-3:]}")
        if ros and machine.startup is not None:
            startups.append(machine.startup)
    print(f"\n{stops} stops: " + ", ".join(f"{ms:.1f}" for ms in out) + " ms")
    return {"stop_ms": out, "missed": missed, "startup_s": startups}


def _halted(base, supervisor: Supervisor) -> float | None:
    """Stop the session; milliseconds until the simulated base's pose holds for 20 ms."""
    asked = time.perf_counter()
    supervisor.stop()
    last = base.pose()
    deadline = time.monotonic() + STOP_WAIT
    while time.monotonic() < deadline:
        time.sleep(0.02)
        now = base.pose()
        if now == last:
            return (time.perf_counter() - asked - 0.02) * 1000
        last = now
    return None


def _cancelled(navigator, supervisor: Supervisor) -> float | None:
    """Stop the session; milliseconds until the navigator heard the goal CANCELED."""
    supervisor.stop()
    deadline = time.monotonic() + STOP_WAIT
    while not navigator.cancel_latencies and time.monotonic() < deadline:
        time.sleep(0.001)
    return navigator.cancel_latencies[0] * 1000 if navigator.cancel_latencies else None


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
    parser.add_argument(
        "--six", action="store_true", help="ros2: Table I with 6 players too (local always)"
    )
    parser.add_argument("--quick", action="store_true", help="3 games and 3 stops")
    args = parser.parse_args()
    games, stops = (3, 3) if args.quick else (args.games, args.stops)
    ros = args.robot == "ros2"
    activity = default_host().activity(args.activity)
    policy = scenario2_policies(activity, seed=0, players=activity.default_players)[0][3]
    print(
        f"robot {args.robot!r}, games from seed {args.seed}, {args.distractors} IR distractors, "
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cpus"
    )
    began = time.perf_counter()
    with tempfile.TemporaryDirectory(dir=".") as tmp:
        folder = Path(tmp)
        common = {"folder": folder, "seed": args.seed, "distractors": args.distractors}
        runs = [table_one(args.robot, activity, policy, games=games, players=4, **common)]
        if not ros or args.six:
            runs.append(table_one(args.robot, activity, policy, games=games, players=6, **common))
        stopped = stop_latency(args.robot, activity, policy, stops=stops, folder=folder)
    steps = [ms for run in runs for ms in run["frame_to_command_ms"]]
    median, p95 = statistics.median(steps), percentile(steps, 0.95)
    target = TARGETS["frame_to_command_ms"]
    verdict = "met" if median <= target else "NOT met"
    print(
        f"\nframe in → command: median {median:.1f} ms, p95 {p95:.1f} ms, "
        f"max {max(steps):.1f} ms over {len(steps)} steps (target ≤ {target:g} ms: {verdict})"
    )
    work = [ms for run in runs for ms in run["step_work_ms"]]
    print(
        f"step work (all frames of a step read and folded, decided; waits for frames left out): "
        f"median {statistics.median(work):.1f} ms, p95 {percentile(work, 0.95):.1f} ms, "
        f"max {max(work):.1f} ms"
    )
    if ros:
        messages = [ms for run in runs for ms in run["message_ms"]]
        verdict = "met" if messages and statistics.median(messages) <= target else "NOT met"
        print(f"frame message in → speech message out: {spread(messages, 'ms')} steps "
              f"(target ≤ {target:g} ms median: {verdict})")  # fmt: skip
    halts = stopped["stop_ms"]
    what = "stop → goal cancelled" if ros else "stop latency"
    worst = max(halts, default=float("inf"))
    verdict = "met" if worst <= TARGETS["stop_ms"] else "NOT met"
    print(
        f"{what}: {spread(halts, 'ms')} stops, {stopped['missed']} missed "
        f"(target ≤ {TARGETS['stop_ms']:g} ms: {verdict})"
    )
    if ros:
        startups = stopped["startup_s"] + [r["startup_s"] for r in runs if r["startup_s"]]
        print(f"start-up to the first command message: {spread(startups, 's')} start-ups")
    print(
        f"load average after: {os.getloadavg()[0]:.2f}; {time.perf_counter() - began:.0f} s in all"
    )


if __name__ == "__main__":
    main()
