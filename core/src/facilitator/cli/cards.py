"""``facilitator cards ACTIVITY --players N [--seed S] -o DIR``: print a session's materials."""

import argparse
from pathlib import Path

from facilitator.cli.common import add_activity


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "cards",
        help="write the printable cards (or other materials) of a session",
        description="Write the printable materials players use in a session — for Bingo, one "
        "card per player as a PNG with its JSON manifest, and a PDF of them all. The same "
        "seed deals the same cards in the simulator.",
    )
    add_activity(parser)
    parser.add_argument(
        "--players", type=int, default=None, help="players (default: the activity's)"
    )
    parser.add_argument("--seed", type=int, default=0, help="session seed (default 0)")
    parser.add_argument(
        "-o", "--output", type=Path, required=True, metavar="DIR", help="folder to write"
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Render and list what was written."""
    from facilitator.cli.common import activity, players
    from facilitator.perception import perception_of

    chosen = activity(args.activity)
    hooks = perception_of(chosen)
    count = players(args.players, chosen)
    written = hooks.render_materials(args.output, seed=args.seed, players=count)
    for path in written:
        print(path)
    return 0
