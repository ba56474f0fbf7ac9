"""``facilitator trivia-questions FILE``: check staff's question file before a game uses it.

Prints how many questions the file holds (and how many have a fun fact) and how to use it;
a bad file gets one line per bad row and exit code 2, like every facilitator command.
Light at import: the command line is built with it for ``facilitator --help``.
"""

import argparse

from facilitator.cli.common import file_path


def add_parser(
    sub: "argparse._SubParsersAction[argparse.ArgumentParser]",
) -> argparse.ArgumentParser:
    """Add the ``trivia-questions`` parser."""
    parser = sub.add_parser(
        "trivia-questions",
        help="check a Trivia question file (CSV or JSON)",
        description="Check a Trivia question file. Play with it by setting "
        "FACILITATOR_TRIVIA_QUESTIONS=FILE for any command.",
    )
    parser.add_argument("file", type=file_path, metavar="FILE", help="questions as CSV or JSON")
    return parser


def run(args: argparse.Namespace) -> int:
    """Load the file; the CLI turns a bad one into one line per bad row and exit code 2."""
    from facilitator_trivia.questions import QUESTIONS_ENV, load_bank

    bank = load_bank(args.file)
    facts = sum(q.fact is not None for q in bank)
    print(f"{args.file}: {len(bank)} questions, {facts} with a fun fact")
    print(f"play with them: {QUESTIONS_ENV}={args.file} facilitator teach trivia")
    return 0
