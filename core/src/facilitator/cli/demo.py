"""``facilitator demo ACTIVITY --scripted -o FILE``: record a scripted demonstration.

Staff demonstrate in the teaching app (``facilitator teach``); this command records the
instructed scripted demonstrator instead, step by step, exactly as the app records staff.
"""

import argparse

from facilitator.cli.activity_options import own_options
from facilitator.cli.common import (
    add_activity,
    file_path,
    plain_text,
    seed_number,
    whole_number,
)

#: The installed activities' own options (Trivia's ``--questions``) this command offers.
ACTIVITY_OPTIONS = own_options


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser("demo", help="record a scripted demonstration of a game")
    add_activity(parser)
    parser.add_argument(
        "--scripted", action="store_true", help="the scripted demonstrator gives the commands"
    )
    parser.add_argument(
        "-o", "--output", type=file_path, required=True, help="trajectory file to write"
    )
    parser.add_argument("--force", action="store_true", help="replace an existing trajectory file")
    parser.add_argument("--seed", type=seed_number, default=0, help="game seed (default 0)")
    parser.add_argument("--players", type=whole_number, help="players (activity default)")
    parser.add_argument(
        "--coverage", action="store_true", help="a game in which every help situation occurs"
    )
    parser.add_argument(
        "--mistakes", type=float, default=0.0, metavar="RATE", help="share of wrong commands"
    )
    parser.add_argument(
        "--name", type=plain_text, default="scripted", help="demonstrator name in the file"
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Record one game."""
    from facilitator.cli.common import activity, check_output, players
    from facilitator.demonstrators import ScriptedDemonstrator
    from facilitator.errors import FacilitatorError
    from facilitator.interaction import Episode
    from facilitator.models import TrajectoryHeader
    from facilitator.recording import TrajectoryWriter

    if not args.scripted:
        raise FacilitatorError(
            "staff demonstrate in the teaching app: run 'facilitator teach'; "
            "add --scripted to record the scripted demonstrator here"
        )
    if not 0.0 <= args.mistakes <= 1.0:
        raise FacilitatorError(f"--mistakes must lie between 0 and 1, got {args.mistakes}")
    chosen = activity(args.activity, args)
    count = players(args.players, chosen)
    check_output(args.output, force=args.force)
    demonstrator = ScriptedDemonstrator(
        chosen, name=args.name, seed=args.seed, mistake_rate=args.mistakes
    )
    episode = Episode.simulated(chosen, seed=args.seed, players=count, coverage=args.coverage)
    header = TrajectoryHeader(
        activity=chosen.name,
        plugin_version=chosen.version,
        demonstrator=args.name,
        seed=args.seed,
        players=count,
        coverage=args.coverage,
    )
    with TrajectoryWriter.create(args.output, header, overwrite=args.force) as writer:
        # Each step reaches the disk before it is performed, as in the teaching app.
        for _ in episode.play(
            demonstrator.decide, before=lambda seen, choice: writer.append(seen, choice.command)
        ):
            pass
        steps = len(writer.steps)
    print(
        f"recorded {steps} steps of {chosen.title} ({count} players, seed {args.seed}) "
        f"to {args.output}"
    )
    return 0
