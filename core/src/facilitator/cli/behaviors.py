"""``facilitator behaviors ACTIVITY``: what the robot can do, and what staff say for it."""

import argparse

from facilitator.cli.common import add_activity


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser("behaviors", help="list an activity's behaviors and their phrases")
    add_activity(parser)
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    return parser


def run(args: argparse.Namespace) -> int:
    """Print the repertoire."""
    import json

    from facilitator.cli.common import activity, print_table

    repertoire = activity(args.activity).repertoire()
    if args.json:
        print(
            json.dumps(
                [
                    {
                        "name": b.name,
                        "title": b.title,
                        "phrases": list(b.phrases),
                        "target": b.target,
                        "description": b.description,
                    }
                    for b in repertoire.behaviors
                ],
                indent=2,
            )
        )
        return 0
    rows = [
        [
            b.name,
            b.title,
            " / ".join(f'"{p} …player"' if b.target == "user" else f'"{p}"' for p in b.phrases),
            "a player" if b.target == "user" else "",
        ]
        for b in repertoire.behaviors
    ]
    print_table(
        f"Behaviors of {args.activity} (say a phrase; '…player' means a name or 'player three')",
        ["behavior", "title", "say", "target"],
        rows,
    )
    return 0
