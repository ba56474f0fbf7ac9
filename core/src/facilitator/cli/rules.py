"""``facilitator rules POLICY``: a learned policy in plain words."""

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser("rules", help="print a policy's rules in plain words")
    parser.add_argument("policy", type=Path, metavar="POLICY", help="policy JSON file")
    return parser


def run(args: argparse.Namespace) -> int:
    """Print the rules."""
    import json

    from facilitator.errors import DataFileError
    from facilitator.plugins import default_host
    from facilitator.policy import Policy

    try:
        raw = json.loads(args.policy.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFileError(f"{args.policy}: no such policy file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DataFileError(f"{args.policy}: not a policy file ({exc})") from None
    name = raw.get("activity") if isinstance(raw, dict) else None
    if not isinstance(name, str):
        raise DataFileError(f"{args.policy}: not a facilitator policy file (no activity named)")
    policy = Policy.load(args.policy, default_host().activity(name))
    training = policy.document.training
    print(
        f"{policy.document.activity} policy learned from {training.trajectories} "
        f"demonstrations ({training.steps} steps) by {', '.join(training.demonstrators)}\n"
    )
    print("\n\n".join(policy.rules()))
    return 0
