"""``facilitator facilitate ACTIVITY --policy FILE``: the learned policy runs simulated games."""

import argparse
import sys

from facilitator.cli.activity_options import own_options
from facilitator.cli.common import (
    add_activity,
    file_path,
    positive_number,
    seed_number,
    whole_number,
)

#: The installed activities' own options (Trivia's ``--questions``) this command offers.
ACTIVITY_OPTIONS = own_options


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "facilitate", help="let a learned policy facilitate simulated games, scored as Table I"
    )
    add_activity(parser)
    parser.add_argument("--policy", type=file_path, required=True, help="policy JSON file")
    parser.add_argument(
        "--games", type=positive_number, default=20, help="games to play (default 20)"
    )
    parser.add_argument("--players", type=whole_number, help="players per game (activity default)")
    parser.add_argument("--seed", type=seed_number, default=0, help="seed of the first game")
    parser.add_argument(
        "--json", type=file_path, metavar="FILE", help="also write the rows as JSON"
    )
    parser.add_argument("--force", action="store_true", help="replace an existing --json file")
    return parser


def print_table_one(rows: list, titles: dict[str, str], heading: str) -> None:
    """Print Table I rows (``TableLine``) with behavior titles."""
    from facilitator.cli.common import print_table

    print_table(
        heading,
        [
            "activity state",
            "assistance",
            "user activity state",
            "expected behavior",
            "executed",
            "success",
            "instances",
        ],
        [
            [
                r.activity_state,
                r.assistance_request,
                r.user_activity_state.replace("_", " "),
                titles.get(r.expected_behavior, r.expected_behavior)
                + ("" if r.listed else "  (not in Table I)"),
                titles.get(r.executed_behavior, r.executed_behavior),
                f"{r.success_rate:.0%}" if r.instances else "—",
                str(r.instances),
            ]
            for r in rows
        ],
    )


def report_capped(capped: int, games: int) -> None:
    """Say on standard error how many games hit the step cap, so a looping policy is seen."""
    if capped:
        print(
            f"{capped} of {games} game(s) stopped at the step cap: the policy loops",
            file=sys.stderr,
        )


def run(args: argparse.Namespace) -> int:
    """Facilitate and print Table I."""
    from facilitator.cli.common import activity, check_output, players, progress, write_json
    from facilitator.experiments import facilitation
    from facilitator.policy import Policy

    chosen = activity(args.activity, args)
    count = players(args.players, chosen)
    games = args.games
    if args.json:
        check_output(args.json, force=args.force)
    policy = Policy.load(args.policy, chosen)
    with progress("facilitating") as update:
        done = facilitation(
            chosen, policy, games=games, players=count, seed=args.seed, progress=update
        )
    titles = {b.name: b.title for b in chosen.repertoire().behaviors}
    print_table_one(
        done.rows,
        titles,
        f"{games} games, {count} players, {done.steps} steps: {done.success_rate:.1%} as expected",
    )
    report_capped(done.capped_games, games)
    if args.json:
        write_json(
            args.json,
            {
                "games": games,
                "players": count,
                "steps": done.steps,
                "success_rate": done.success_rate,
                "capped_games": done.capped_games,
                "rows": [r.model_dump() for r in done.rows],
            },
            force=args.force,
        )
    return 0
