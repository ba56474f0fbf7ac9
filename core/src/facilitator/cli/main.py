"""Entry point of the ``facilitator`` command.

Start-up stays fast: sub-command modules are imported only to build their parser, and they
import heavy libraries (scikit-learn, OpenCV, pocketsphinx, Textual) inside ``run``.
"""

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence

from facilitator import __version__
from facilitator.errors import FacilitatorError

#: Sub-command modules in the order ``--help`` lists them. Each has ``add_parser`` and ``run``.
COMMANDS = (
    "teach",
    "activities",
    "behaviors",
    "experiment",
    "demo",
    "learn",
    "rules",
    "facilitate",
    "cards",
    "perceive",
    "listen",
    "robots",
    "run",
)


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser, one sub-parser per command module."""
    parser = argparse.ArgumentParser(
        prog="facilitator",
        description="Teach a social robot group activities from demonstrations, then let it "
        "facilitate them.",
    )
    parser.add_argument("--version", action="version", version=f"facilitator {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"facilitator.cli.{name}")
        command = module.add_parser(sub)
        command.set_defaults(run=module.run)
    from facilitator.plugins import default_host

    for plugin_command in default_host().commands():
        command = plugin_command.add_parser(sub)
        command.set_defaults(run=plugin_command.run)
    return parser


def _warn(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings reach the user as one line each, without source context."""
    print(f"facilitator: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the process exit code."""
    warnings.showwarning = _warn
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "run"):
        parser.print_help()
        return 2
    try:
        return int(args.run(args) or 0)
    except FacilitatorError as exc:
        print(f"facilitator: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("facilitator: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
