"""An outside script: teach the Bingo robot with a demonstrator of your own, then test it.

The demonstrator here is a small class that decides from what the robot observes, the way a
coordinator on duty might run the game: greet, call numbers, tell a joke every so often, go to
whoever pressed their button first, help according to the card, go back to the front, and say
goodbye once the winner is celebrated. The script

1. plays ``--games`` Bingo games in the simulator with that demonstrator, recording each
   into a trajectory file with ``TrajectoryWriter``;
2. reads the files back and learns a policy, saved as ``policy.json``;
3. lets the policy facilitate ``--evaluate`` new games through the interaction system and
   prints the paper's Table I with the success rate of every row.

It uses only the public API described in docs/api.md. Run it from any folder::

    python examples/own_demonstrator.py --out my-demos

Try ``--joke-every 10``: the demonstrator then jokes more often than Table I's rules expect
(every 15 numbers), the policy learns that habit, and Table I shows where it differs.
"""

import argparse
import sys
from pathlib import Path

from facilitator.errors import FacilitatorError
from facilitator.interaction import InteractionSystem
from facilitator.learning import learn
from facilitator.models import Command, Observation, TrajectoryHeader
from facilitator.plugins import default_host
from facilitator.policy import Policy
from facilitator.recording import TrajectoryWriter, load_trajectories

#: What the coordinator asks for on reading the card of the player they are helping.
HELP_FOR_CARD = {
    "bingo": "celebrate",
    "incorrectly_marked": "remove_markers",
    "missing_numbers": "mark_numbers",
    "correctly_marked": "encourage",
    "occluded": "move_card_closer",
}


class CoordinatorOnDuty:
    """A demonstrator of its own: decides every command from the observation alone."""

    def __init__(self, name: str, joke_every: int) -> None:
        self.name = name
        self.joke_every = joke_every

    def decide(self, observation: Observation) -> Command:
        """The command this coordinator gives on seeing ``observation``."""
        # Bingo's observation adds greeted, winner and calls_since_joke to the core fields.
        if not observation.greeted:
            return Command(behavior="greeting")
        if observation.winner is not None:
            return Command(behavior="valediction")
        helping = observation.beside
        if helping is not None:
            if not helping.assistance_request:
                return Command(behavior="navigate_to_front")
            return Command(behavior=HELP_FOR_CARD[helping.activity_state], target=helping.id)
        waiting = observation.requests  # longest-waiting first
        if waiting:
            return Command(behavior="navigate_to_user", target=waiting[0].id)
        if observation.calls_since_joke >= self.joke_every:
            return Command(behavior="joke")
        return Command(behavior="call_number")


def record_game(activity, demonstrator: CoordinatorOnDuty, path: Path, seed: int) -> int:
    """Play one game with ``demonstrator`` and record it to ``path``; returns its steps."""
    players = activity.default_players
    simulator = activity.simulator()
    observation = simulator.reset(seed=seed, players=players)
    header = TrajectoryHeader(
        activity=activity.name,
        plugin_version=activity.version,
        demonstrator=demonstrator.name,
        seed=seed,
        players=players,
    )
    # Leaving the block normally writes the end line; an error leaves a resumable file.
    with TrajectoryWriter.create(path, header) as writer:
        while not simulator.world.done:
            command = demonstrator.decide(observation)
            writer.append(observation, command)
            observation = simulator.apply(command).observation
        return len(writer.steps)


def print_table(rows, titles: dict[str, str]) -> None:
    """Table I as plain text: situation, expected behavior, success rate, instances."""
    print(
        f"{'stage':<11} {'request':<7} {'user state':<18} {'expected behavior':<66} "
        f"{'success':>7} {'instances':>9}"
    )
    for row in rows:
        expected = titles.get(row.expected_behavior, row.expected_behavior)
        if not row.listed:
            expected += " (not in Table I)"
        rate = f"{row.success_rate:.0%}" if row.instances else "-"
        print(
            f"{row.activity_state:<11} {row.assistance_request:<7} "
            f"{row.user_activity_state:<18} {expected:<66} "
            f"{rate:>7} {row.instances:>9}"
        )


def main(argv: list[str] | None = None) -> int:
    """Record, learn, facilitate, report."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("own-demonstrator"), help="folder")
    parser.add_argument("--games", type=int, default=3, help="games to demonstrate (3)")
    parser.add_argument("--evaluate", type=int, default=20, help="games to facilitate (20)")
    parser.add_argument("--joke-every", type=int, default=15, help="numbers between jokes (15)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first game (0)")
    args = parser.parse_args(argv)
    if args.games < 1 or args.evaluate < 1 or args.joke_every < 1:
        parser.error("--games, --evaluate and --joke-every must be at least 1")

    activity = default_host().activity("bingo")
    demonstrator = CoordinatorOnDuty("coordinator", args.joke_every)
    demos = args.out / "demonstrations"
    for game in range(args.games):
        path = demos / f"game-{args.seed + game}.jsonl"
        steps = record_game(activity, demonstrator, path, seed=args.seed + game)
        print(f"recorded {path} ({steps} steps)")

    trajectories = load_trajectories([demos])
    policy = learn(trajectories, activity)
    policy_path = args.out / "policy.json"
    policy.save(policy_path)
    policy = Policy.load(policy_path, activity)  # what a robot would load
    print(f"learned {len(policy.rules())} rules from {len(trajectories)} games → {policy_path}")

    # Facilitated games use seeds the demonstrations did not.
    system = InteractionSystem(activity, policy)
    tally = system.simulate(games=args.evaluate, players=activity.default_players, seed=10_000)
    titles = {b.name: b.title for b in activity.repertoire().behaviors}
    print(f"\nTable I: {args.evaluate} facilitated games, {tally.steps} steps")
    print_table(tally.lines(), titles)
    print(f"success rate: {tally.success_rate:.1%}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except FacilitatorError as error:  # a bad folder or file: one line, no traceback
        print(f"own_demonstrator: {error}", file=sys.stderr)
        sys.exit(2)
