"""Compare the tree inducers, C4.5 and CART, on the paper's Scenarios 1 and 2.

C4.5 (with information gain, the default, and with Quinlan's gain ratio) and CART learn from
the very same demonstrated games and are judged on the very same
held-out games (``facilitator.experiments.HeldOut``: on every observation of 100 games played
by the instructed rules, is the decision exactly the instructed command, target included?).

- Scenario 1: 10 demonstrator seeds, 1..6 games each, random games and coverage games. For
  each learner: the median number of games until the policy is fully correct (a seed that
  never gets there counts as more than any that did), the median and worst correctness
  after 1 and 3 games, and the median learning time.
- Scenario 2: the five demonstrators of ``DEMONSTRATORS``, 3 games each: the share of held-out
  observations on which all five policies decide alike, whether their rules have identical
  conditions and behaviors, and the worst demonstrator's correctness.

Each is run with perfect demonstrators and with demonstrators who give a wrong command on 5%
of the steps (``--mistakes``). Prints one Markdown table per scenario.

Run: ``python examples/compare_learners.py [--mistakes 0 0.05] [--seeds 10]``.
"""

import argparse
import statistics
import time

from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.experiments import DEMONSTRATORS, HELD_OUT_GAMES, HeldOut
from facilitator.learning import learn
from facilitator.plugins import default_host

#: The learners compared: C4.5 as the default learner runs it, C4.5 with Quinlan's gain ratio,
#: and CART.
LEARNERS = {
    "c45": {},
    "c45, gain ratio": {"criterion": "gain_ratio"},
    "cart": {"algorithm": "cart"},
}
MAX_GAMES = 6
# Seed blocks of their own, apart from the held-out games' seeds.
TRAIN_SEED, SCENARIO2_SEED = 7_000_000, 8_000_000


def games_to_correct(scores: list[float]) -> int | None:
    """The first number of games after which the policy is fully correct."""
    return next((n + 1 for n, score in enumerate(scores) if score == 1.0), None)


def median_games(values: list[int | None]) -> str:
    """Median over seeds; a seed that never got there ranks above every other."""
    ranked = sorted(values, key=lambda v: float("inf") if v is None else v)
    low, high = ranked[(len(ranked) - 1) // 2], ranked[len(ranked) // 2]
    if low is None or high is None:
        return f"> {MAX_GAMES}"
    return f"{(low + high) / 2:g}"


def scenario1(activity, held: HeldOut, seeds: int, mistakes: float) -> list[str]:
    """Markdown rows: one per learner and kind of game."""
    out = []
    for kind in ("random", "coverage"):
        played = []
        for s in range(seeds):
            teacher = ScriptedDemonstrator(
                activity, name=f"demonstrator-{s}", seed=s, mistake_rate=mistakes
            )
            played.append(
                [
                    demonstrate(
                        activity,
                        teacher,
                        seed=TRAIN_SEED + s * 1000 + g,
                        players=4,
                        coverage=kind == "coverage",
                    )
                    for g in range(MAX_GAMES)
                ]
            )
        for learner, params in LEARNERS.items():
            curves, seconds = [], []
            for games in played:
                curve = []
                for n in range(1, MAX_GAMES + 1):
                    start = time.perf_counter()
                    policy = learn(games[:n], activity, **params)
                    seconds.append(time.perf_counter() - start)
                    curve.append(held.correctness(policy))
                curves.append(curve)
            after = {n: [curve[n - 1] for curve in curves] for n in (1, 3)}
            out.append(
                f"| {mistakes:.0%} | {kind} | {learner} "
                f"| {median_games([games_to_correct(c) for c in curves])} "
                f"| {statistics.median(after[1]):.2%} / {min(after[1]):.2%} "
                f"| {statistics.median(after[3]):.2%} / {min(after[3]):.2%} "
                f"| {statistics.median(seconds) * 1000:.0f} ms |"
            )
    return out


def _rule_set(policy) -> frozenset:
    """A policy's behavior rules as (behavior, set of conditions) pairs."""
    return frozenset((rule.label, frozenset(rule.conditions)) for rule in policy.document.rules)


def scenario2(activity, held: HeldOut, mistakes: float) -> list[str]:
    """Markdown rows: one per learner."""
    played = []
    for i, name in enumerate(DEMONSTRATORS):
        teacher = ScriptedDemonstrator(activity, name=name, seed=i, mistake_rate=mistakes)
        played.append(
            [
                demonstrate(activity, teacher, seed=SCENARIO2_SEED + i * 1000 + g, players=4)
                for g in range(3)
            ]
        )
    out = []
    for learner, params in LEARNERS.items():
        policies = [learn(games, activity, **params) for games in played]
        alike = sum(
            len({policy.decide(observation).command for policy in policies}) == 1
            for observation, _ in held.pairs
        )
        # The same conditions (in any order) leading to the same behaviors; how often each
        # rule was seen differs between demonstrators, so the printed rules' counts are left out.
        identical = len({_rule_set(policy) for policy in policies}) == 1
        worst = min(held.correctness(policy) for policy in policies)
        rules = sorted({len(policy.rules()) for policy in policies})
        out.append(
            f"| {mistakes:.0%} | {learner} | {alike / len(held):.2%} "
            f"| {'yes' if identical else 'no'} | {worst:.2%} "
            f"| {', '.join(map(str, rules))} |"
        )
    return out


def main() -> None:
    """Run both scenarios for every mistake rate and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mistakes", type=float, nargs="+", default=[0.0, 0.05])
    parser.add_argument("--seeds", type=int, default=10, help="Scenario 1 seeds (10)")
    args = parser.parse_args()
    activity = default_host().activity("bingo")
    held1 = HeldOut(activity, games=HELD_OUT_GAMES, players=4, seed=0)
    held2 = HeldOut(activity, games=HELD_OUT_GAMES, players=4, seed=1)

    print(
        f"Scenario 1: {args.seeds} seeds, 1..{MAX_GAMES} games, judged on "
        f"{len(held1)} observations of {HELD_OUT_GAMES} held-out games\n"
    )
    print(
        "| wrong steps | games | learner | games until fully correct (median) "
        "| correct after 1 game (median / worst) | after 3 games (median / worst) "
        "| learning time (median) |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for mistakes in args.mistakes:
        print("\n".join(scenario1(activity, held1, args.seeds, mistakes)))

    print(
        f"\nScenario 2: {len(DEMONSTRATORS)} demonstrators, 3 games each, judged on "
        f"{len(held2)} observations of {HELD_OUT_GAMES} held-out games\n"
    )
    print(
        "| wrong steps | learner | all five decide alike | identical rule conditions "
        "| worst demonstrator's correctness | rules per policy |"
    )
    print("| --- | --- | --- | --- | --- | --- |")
    for mistakes in args.mistakes:
        print("\n".join(scenario2(activity, held2, mistakes)))


if __name__ == "__main__":
    main()
