"""``facilitator learn FILE... -o policy.json``: learn a policy from demonstrations."""

import argparse

from facilitator.cli.common import file_path


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser("learn", help="learn a policy from demonstration trajectories")
    parser.add_argument(
        "trajectories",
        nargs="+",
        type=file_path,
        metavar="FILE",
        help="trajectory files or folders",
    )
    parser.add_argument(
        "-o", "--output", type=file_path, required=True, help="policy file to write"
    )
    parser.add_argument(
        "--algorithm", choices=("c45", "cart"), default="c45", help="tree inducer (default c45)"
    )
    parser.add_argument("--force", action="store_true", help="replace an existing policy file")
    return parser


def run(args: argparse.Namespace) -> int:
    """Learn and save."""
    from facilitator.cli.common import check_output
    from facilitator.errors import FacilitatorError
    from facilitator.jsonio import atomic_write_text
    from facilitator.learning import learn
    from facilitator.plugins import default_host
    from facilitator.recording import load_trajectories

    check_output(args.output, force=args.force)  # before learning, which can take a while
    trajectories = load_trajectories(args.trajectories)
    names = sorted({t.header.activity for t in trajectories})
    if len(names) > 1:
        raise FacilitatorError(
            f"the trajectories are of different activities ({', '.join(names)}); "
            "learn one activity at a time"
        )
    chosen = default_host().activity(names[0])
    policy = learn(trajectories, chosen, algorithm=args.algorithm)
    # Written here rather than by Policy.save, which replaces: without --force the file is
    # created only if absent, atomically, so of two runs racing for one name exactly one wins.
    text = policy.document.model_dump_json(indent=1) + "\n"
    atomic_write_text(args.output, text, overwrite=args.force)
    steps = sum(len(t) for t in trajectories)
    count = len(trajectories)
    print(
        f"learned {len(policy.rules())} rules for {chosen.title} from {count} "
        f"demonstration{'s' if count != 1 else ''} ({steps} steps) → {args.output}"
    )
    return 0
