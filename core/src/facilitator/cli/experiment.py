"""``facilitator experiment ACTIVITY --scenario 1|2|3``: the paper's experiments, reproduced."""

import argparse
from typing import TYPE_CHECKING

from facilitator.cli.activity_options import own_options
from facilitator.cli.common import (
    add_activity,
    file_path,
    positive_number,
    seed_number,
    whole_number,
)

if TYPE_CHECKING:
    from facilitator.experiments import Scenario1, Scenario2, Scenario3

_DEFAULT_GAMES = {1: 6, 2: 3, 3: 20}


#: The installed activities' own options (Trivia's ``--questions``) this command offers.
ACTIVITY_OPTIONS = own_options


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "experiment",
        help="reproduce the paper's experiments",
        description="Scenario 1: correctness against the number of demonstrated games. "
        "Scenario 2: five demonstrators, three games each, policies compared. "
        "Scenario 3: a learned policy facilitates games, printed as Table I.",
    )
    add_activity(parser)
    parser.add_argument("--scenario", type=int, choices=(1, 2, 3), required=True)
    parser.add_argument("--seed", type=seed_number, default=0, help="base seed (default 0)")
    parser.add_argument(
        "--games",
        type=positive_number,
        help="scenario 1: most demonstrations tried (6); scenario 2: games per demonstrator "
        "(3); scenario 3: games facilitated (20)",
    )
    parser.add_argument("--players", type=whole_number, help="players per game (activity default)")
    parser.add_argument(
        "--mistakes",
        type=float,
        default=0.0,
        metavar="RATE",
        help="scenario 1: share of demonstrated steps that are wrong (default 0)",
    )
    parser.add_argument(
        "--json", type=file_path, metavar="FILE", help="also write the figures as JSON"
    )
    parser.add_argument("--force", action="store_true", help="replace an existing --json file")
    return parser


def run(args: argparse.Namespace) -> int:
    """Run one scenario and print its figures."""
    from facilitator import experiments
    from facilitator.cli.common import activity, check_output, players, progress, write_json
    from facilitator.errors import FacilitatorError

    chosen = activity(args.activity, args)
    count = players(args.players, chosen)
    if not 0.0 <= args.mistakes < 1.0:
        raise FacilitatorError(f"--mistakes must lie in [0, 1), got {args.mistakes}")
    if args.mistakes and args.scenario != 1:
        raise FacilitatorError("--mistakes applies to scenario 1 only")
    if args.json:
        check_output(args.json, force=args.force)  # before the experiment, not after it
    games = args.games if args.games is not None else _DEFAULT_GAMES[args.scenario]
    result: Scenario1 | Scenario2 | Scenario3
    with progress(f"scenario {args.scenario}") as update:
        if args.scenario == 1:
            result = experiments.scenario1(
                chosen,
                seed=args.seed,
                max_games=games,
                players=count,
                mistake_rate=args.mistakes,
                progress=update,
            )
        elif args.scenario == 2:
            result = experiments.scenario2(
                chosen, seed=args.seed, games=games, players=count, progress=update
            )
        else:
            result = experiments.scenario3(
                chosen, seed=args.seed, games=games, players=count, progress=update
            )
    _show(result, chosen)
    if args.json:
        write_json(args.json, result.model_dump(mode="json"), force=args.force)
    return 0


def _show(result, activity) -> None:
    from facilitator.cli.common import print_table

    if result.scenario == 1:
        print_table(
            f"Scenario 1: correctness on {result.held_out_observations} observations of "
            f"{result.held_out_games} held-out games ({result.seeds} demonstrator seeds, "
            f"{result.mistake_rate:.0%} wrong steps)",
            ["games", "random: median", "random: worst", "coverage: median", "coverage: worst"],
            [
                [
                    str(p.games),
                    f"{p.random_median:.2%}",
                    f"{p.random_min:.2%}",
                    f"{p.coverage_median:.2%}",
                    f"{p.coverage_min:.2%}",
                ]
                for p in result.curve
            ],
        )
        d = result.demos_to_correct
        print(
            f"Fully correct after (median over seeds): random games {_n(d.random)}, "
            f"coverage games {_n(d.coverage)}"
        )
        for kind, values in result.per_seed.items():
            print(f"  {kind} games, per seed: {', '.join(_n(v) for v in values)}")
    elif result.scenario == 2:
        print_table(
            f"Scenario 2: five demonstrators, compared on {result.held_out_observations} "
            f"observations of {result.held_out_games} held-out games",
            ["demonstrator", "games", "steps", "rules", "correct"],
            [
                [d.name, str(d.games), str(d.steps), str(d.rules), f"{d.correctness:.2%}"]
                for d in result.demonstrators
            ],
        )
        print(f"Agreement: all five decide the same on {result.agreement:.2%} of observations")
        print(f"Identical rules: {'yes' if result.identical_rules else 'no'}")
    else:
        from facilitator.cli.facilitate import print_table_one, report_capped

        titles = {b.name: b.title for b in activity.repertoire().behaviors}
        print_table_one(
            result.rows,
            titles,
            f"Table I: {result.games} games with {result.players} players, policy learned from "
            f"{result.demonstrator}'s demonstrations; {result.success_rate:.1%} as expected",
        )
        report_capped(result.capped_games, result.games)


def _n(value: float | int | None) -> str:
    if value is None:
        return "not reached"
    return f"{value:g}"
