"""``facilitator learn FILE... -o policy.json``: learn a policy from demonstrations."""

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser("learn", help="learn a policy from demonstration trajectories")
    parser.add_argument(
        "trajectories", nargs="+", type=Path, metavar="FILE", help="trajectory files or folders"
    )
    parser.add_argument("-o", "--output", type=Path, required=True, help="policy file to write")
    parser.add_argument(
        "--algorithm", choices=("c45", "cart"), default="c45", help="tree inducer (default c45)"
    )
    parser.add_argument("--force", action="store_true", help="replace an existing policy file")
    return parser


def run(args: argparse.Namespace) -> int:
    """Learn and save."""
    from facilitator.errors import FacilitatorError
    from facilitator.learning import learn
    from facilitator.plugins import default_host
    from facilitator.recording import load_trajectories

    if args.output.exists() and not args.force:
        raise FacilitatorError(f"{args.output}: already exists; choose another name or add --force")
    trajectories = load_trajectories(args.trajectories)
    names = sorted({t.header.activity for t in trajectories})
    if len(names) > 1:
        raise FacilitatorError(
            f"the trajectories are of different activities ({', '.join(names)}); "
            "learn one activity at a time"
        )
    chosen = default_host().activity(names[0])
    policy = learn(trajectories, chosen, algorithm=args.algorithm)
    policy.save(args.output)
    steps = sum(len(t) for t in trajectories)
    count = len(trajectories)
    print(
        f"learned {len(policy.rules())} rules for {chosen.title} from {count} "
        f"demonstration{'s' if count != 1 else ''} ({steps} steps) → {args.output}"
    )
    return 0
