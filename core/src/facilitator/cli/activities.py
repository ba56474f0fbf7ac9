"""``facilitator activities``: the installed activities and their plugin versions."""

import argparse
import sys


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser("activities", help="list installed activities")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    return parser


def run(args: argparse.Namespace) -> int:
    """List activities; plugins that failed to load are named on standard error."""
    import json

    from facilitator.plugins import default_host

    host = default_host()
    found = host.activities()
    if args.json:
        items = [
            {"name": a.name, "title": a.title, "version": a.version, "summary": a.summary}
            for a in found.values()
        ]
        print(json.dumps(items, indent=2))
    else:
        from facilitator.cli.common import print_table

        rows = [[a.name, a.title, a.version, a.summary] for a in found.values()]
        print_table("Installed activities", ["name", "title", "version", "summary"], rows)
    for failure in host.failures:
        print(
            f"facilitator: plugin {failure.name!r} failed to load: {failure.error}", file=sys.stderr
        )
    return 0
