"""``facilitator run ACTIVITY --policy P --robot NAME``: the learned policy runs the robot.

Each step the robot reads its cameras, folds the readings into its own memory of the game,
decides, performs the behavior and waits for it to finish. Staff supervise from the terminal
(see :mod:`facilitator.console`). With ``--room sim`` the robot stack runs in the
hardware-in-the-loop room: the simulator plays the players and renders the cameras' frames,
and each step is scored against its ground truth. Every game is recorded as a trajectory.
"""

import argparse
from pathlib import Path

from facilitator.cli.activity_options import own_options
from facilitator.cli.common import (
    add_activity,
    file_path,
    positive_number,
    seed_number,
    whole_number,
)

#: The installed activities' own options (Trivia's ``--questions``) this command offers.
ACTIVITY_OPTIONS = own_options


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "run",
        help="let a learned policy run the robot, from its own sensors",
        description="Run a learned policy on a robot backend (see 'facilitator robots'). "
        "Staff supervise from the terminal: p pause, r resume, s stop, or type a command for "
        "the robot to do next.",
    )
    add_activity(parser)
    parser.add_argument("--policy", type=file_path, required=True, help="policy JSON file")
    parser.add_argument("--robot", required=True, metavar="NAME", help="robot backend, e.g. local")
    parser.add_argument(
        "--room", default=None, metavar="sim|FILE",
        help="'sim' for the simulated test room, or the room file of seat positions "
        "(written by 'facilitator room')",
    )  # fmt: skip
    parser.add_argument(
        "--games", type=positive_number, default=1, help="games to play (default 1)"
    )
    parser.add_argument("--players", type=whole_number, help="players (activity default)")
    parser.add_argument("--seed", type=seed_number, default=0, help="session seed (default 0)")
    parser.add_argument("--json", type=file_path, metavar="FILE", help="write Table I as JSON")
    parser.add_argument(
        "--record", type=file_path, metavar="FILE",
        help="trajectory of the session (game 2 goes to FILE-2.jsonl, …; default: the "
        "activity's data folder)",
    )  # fmt: skip
    parser.add_argument(
        "--confirm-unsure", action="store_true",
        help="wait for staff before a behavior the policy is unsure of",
    )  # fmt: skip
    parser.add_argument("--mute", action="store_true", help="the robot's voice says nothing")
    parser.add_argument(
        "--no-drive", action="store_true",
        help="navigation completes at once (the robot is not moved)",
    )  # fmt: skip
    parser.add_argument("--camera", metavar="SPEC", help="camera: device number, video or folder")
    parser.add_argument("--ir-camera", metavar="SPEC", help="IR camera: device, video or folder")
    parser.add_argument(
        "--seats", type=file_path, metavar="FILE",
        help="the IR camera's seat map (JSON) or a calibration IR frame (default: the layout)",
    )  # fmt: skip
    parser.add_argument(
        "--option", action="append", default=[], metavar="KEY=VALUE",
        help="a backend setting, e.g. --option nav_timeout=30 (may be repeated)",
    )  # fmt: skip
    parser.add_argument("--force", action="store_true", help="replace existing output files")
    return parser


def _options(pairs: list[str]) -> dict[str, str]:
    from facilitator.errors import FacilitatorError

    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise FacilitatorError(f"--option {pair!r}: write KEY=VALUE, e.g. nav_timeout=30")
        out[key.strip()] = value.strip()
    return out


def _record_paths(base: Path, games: int) -> list[Path]:
    if games == 1:
        return [base]
    suffix = base.suffix or ".jsonl"
    return [
        base if g == 0 else base.with_name(f"{base.stem}-{g + 1}{suffix}") for g in range(games)
    ]


def run(args: argparse.Namespace) -> int:
    """Run the session and print Table I."""
    import sys

    from facilitator.cli.common import activity, players, write_json
    from facilitator.cli.facilitate import print_table_one
    from facilitator.console import HELP, Console
    from facilitator.interaction import StepRecord
    from facilitator.plugins import default_host
    from facilitator.policy import Policy
    from facilitator.recording import TrajectoryWriter
    from facilitator.robot import RobotSettings, run_session, session_header
    from facilitator.supervision import Supervisor

    chosen = activity(args.activity, args)
    count = players(args.players, chosen)
    games = args.games
    backend = default_host().robot_backend(args.robot)
    policy = Policy.load(args.policy, chosen)
    simulated = args.room == "sim"
    room = None if simulated or args.room is None else Path(args.room)
    record = args.record or _default_record(chosen.name)
    paths = _record_paths(record, games)
    _check_outputs([*paths, *([args.json] if args.json else [])], force=args.force)

    def announce(message: str) -> None:
        print(f"robot: {message}", file=sys.stderr, flush=True)

    # Staff at a terminal (or answering unsure decisions) supervise; otherwise nobody can
    # resume a pause, so a pause ends the session instead of waiting for ever.
    interactive = sys.stdin.isatty() or args.confirm_unsure
    supervisor = Supervisor(announce=announce, attended=interactive)
    console = Console(supervisor, chosen.repertoire(), sys.stdin, announce=announce)
    settings = RobotSettings(
        activity=chosen, players=count, supervisor=supervisor, seed=args.seed, room=room,
        simulated_room=simulated, folder=record.with_name(record.stem + "-robot"),
        mute=args.mute, drive=not args.no_drive, camera=args.camera, ir_camera=args.ir_camera,
        seats=args.seats,
        ask=console.ask if interactive else None, options=_options(args.option),
    )  # fmt: skip
    robot = backend.factory(settings)
    _stop_on_interrupt(supervisor)
    if interactive:
        announce(HELP)
        console.start()

    def writer(game: int) -> TrajectoryWriter:
        header = session_header(chosen, robot=backend.name, seed=args.seed + game, players=count)
        return TrajectoryWriter.create(paths[game], header, overwrite=args.force)

    def seen(record: StepRecord) -> None:
        console.watch(record.turn.outcome.observation)

    try:
        system, report = run_session(
            chosen, policy, robot, supervisor, games=games, players=count, seed=args.seed,
            record=writer, confirm=console.confirm if args.confirm_unsure else None,
            on_step=seen,
        )  # fmt: skip
    finally:
        robot.close()
    tally = system.tally
    titles = {b.name: b.title for b in chosen.repertoire().behaviors}
    truth = "the room's ground truth" if simulated else "the robot's own observations"
    print_table_one(
        tally.lines(), titles,
        f"{report.games} games on robot {backend.name!r}, {count} players, {tally.steps} "
        f"steps: {tally.success_rate:.1%} as expected (scored against {truth})",
    )  # fmt: skip
    print(
        f"overrides {report.overrides}, unsure decisions {report.unsure}; recorded to "
        + ", ".join(str(p) for p in report.recordings)
    )
    if report.capped:
        print(f"{report.capped} game(s) stopped at the step cap: the policy loops", file=sys.stderr)
    if args.json:
        write_json(
            args.json,
            {
                "robot": backend.name,
                "games": report.games,
                "players": count,
                "steps": tally.steps,
                "success_rate": tally.success_rate,
                "overrides": report.overrides,
                "unsure": report.unsure,
                "stopped": report.stopped,
                "rows": [r.model_dump() for r in tally.lines()],
            },
            force=args.force,
        )
    if report.stopped:
        print("the session was stopped by staff", file=sys.stderr)
        return 1
    return 0


def _stop_on_interrupt(supervisor) -> None:
    """Ctrl+C stops the robot like 's': the loop unwinds, Table I so far is printed."""
    import signal
    import threading

    def interrupted(signum, frame) -> None:
        # Stop from another thread: the handler may run while this one holds a driver's lock.
        threading.Thread(target=supervisor.stop, name="stop", daemon=True).start()

    signal.signal(signal.SIGINT, interrupted)


def _check_outputs(paths: list[Path], *, force: bool) -> None:
    """Refuse, before the robot moves, outputs that exist (without --force) or are no files."""
    from facilitator.cli.common import check_output

    for path in paths:
        check_output(path, force=force)


def _default_record(activity: str) -> Path:
    from facilitator.models.trajectory import utc_now
    from facilitator.tui.datafolder import default_data_root

    stamp = utc_now().strftime("%Y%m%d-%H%M%S")
    return default_data_root() / activity / "robot" / f"run-{stamp}.jsonl"
