"""``facilitator rules POLICY``: a learned policy in plain words."""

import argparse

from facilitator.cli.common import file_path


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser("rules", help="print a policy's rules in plain words")
    parser.add_argument("policy", type=file_path, metavar="POLICY", help="policy JSON file")
    return parser


def run(args: argparse.Namespace) -> int:
    """Print the rules."""
    from facilitator.plugins import default_host
    from facilitator.policy import Policy

    # The policy names its activity; Policy.load reads the file as every reader does.
    policy = Policy.load(args.policy)
    training = policy.document.training
    print(
        f"{policy.document.activity} policy learned from {training.trajectories} "
        f"demonstrations ({training.steps} steps) by {', '.join(training.demonstrators)}\n"
    )
    # In staff words ("Say goodbye"), as the teaching app shows them.
    words = default_host().activity(policy.activity).repertoire().labels
    print("\n\n".join(policy.rules(words=words)))
    return 0
