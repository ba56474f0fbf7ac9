"""``facilitator teach [ACTIVITY]``: the teaching app, where staff demonstrate, teach and watch."""

import argparse
import sys
from pathlib import Path

from facilitator.cli.common import add_pronounce, pronunciations


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "teach",
        help="demonstrate, teach and watch an activity in the teaching app",
        description="Open the teaching app. Without ACTIVITY, choose one of the installed "
        "activities. The options fill in the game set-up, which can still be changed on screen.",
    )
    parser.add_argument("activity", nargs="?", metavar="ACTIVITY", help="e.g. bingo")
    parser.add_argument(
        "--data",
        type=Path,
        metavar="DIR",
        help="data folder for demonstrations and policies (default: $XDG_DATA_HOME/facilitator "
        "or ~/.local/share/facilitator)",
    )
    parser.add_argument("--players", type=int, help="number of players")
    parser.add_argument(
        "--names", help="player names, comma-separated, e.g. 'Mary,John,Ruth,George'"
    )
    parser.add_argument("--seed", type=int, help="the game's seed (the same seed replays a game)")
    parser.add_argument(
        "--coverage", action="store_true", help="a coverage game: every situation occurs"
    )
    parser.add_argument("--demonstrator", default="staff", help="your name, kept with each game")
    parser.add_argument(
        "--no-guidance",
        action="store_true",
        help="do not propose commands from what the robot learned so far",
    )
    parser.add_argument(
        "--wav",
        type=Path,
        nargs="+",
        metavar="FILE",
        help="take spoken commands from these recordings (one per press of Space) instead of "
        "the microphone",
    )
    parser.add_argument(
        "--device", metavar="MICROPHONE", help="the microphone to listen to (a name or a number)"
    )
    add_pronounce(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Check the options, then run the app until staff quit."""
    from facilitator.errors import FacilitatorError
    from facilitator.plugins import default_host
    from facilitator.tui.datafolder import default_data_root
    from facilitator.tui.session import StartOptions

    host = default_host()
    if args.activity is not None:
        host.activity(args.activity)  # an unknown activity is one clear line, before any screen
    elif not host.activities():
        raise FacilitatorError("no activity is installed; install an activity plugin first")
    if args.players is not None and not 1 <= args.players <= 12:
        raise FacilitatorError(f"--players must be between 1 and 12, got {args.players}")
    if args.seed is not None and args.seed < 0:
        raise FacilitatorError(f"--seed must be 0 or more, got {args.seed}")
    names = tuple(n.strip() for n in args.names.split(",") if n.strip()) if args.names else None
    if names and args.players is not None and len(names) != args.players:
        raise FacilitatorError(
            f"--names gives {len(names)} names for --players {args.players}; give one per player"
        )
    given = pronunciations(args.pronounce)
    for wav in args.wav or ():
        if not wav.is_file():
            raise FacilitatorError(f"{wav}: no such recording; give the path of a WAV file")
    root = args.data if args.data is not None else default_data_root()
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FacilitatorError(
            f"{root}: cannot create the data folder ({exc.strerror or exc}); choose another "
            "with --data DIR"
        ) from None
    if not (sys.stdin.isatty() and sys.stdout.isatty()):
        raise FacilitatorError("the teaching app needs a terminal; run it in one")
    options = StartOptions(
        demonstrator=args.demonstrator,
        players=args.players,
        names=names,
        coverage=args.coverage,
        seed=args.seed,
        guided=not args.no_guidance,
    )
    from facilitator.tui.app import TeachingApp
    from facilitator.tui.voice import voice_input

    device = int(args.device) if args.device and args.device.isdigit() else args.device
    app = TeachingApp(
        args.activity,
        data_root=root,
        options=options,
        voice=voice_input(args.wav, device=device, pronunciations=given),
        host=host,
    )
    app.run()
    return 0
