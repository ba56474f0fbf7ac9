"""BaseSimulator checks, counts, speaks and caps; a looping policy is stopped and reported.

The tiny activity here is a tally: the robot says hello, adds one aloud, cheers a player on
and says goodbye; only :meth:`perform` and the speech fields are its own.
"""

import json
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

import pytest
from test_check_activity import _behavior

from facilitator import experiments
from facilitator.demonstrators import demonstrate
from facilitator.errors import FacilitatorError
from facilitator.learning import learn
from facilitator.models import (
    Command,
    Event,
    Observation,
    Point,
    Repertoire,
    RobotState,
    UserObservation,
    UserState,
    WorldState,
)
from facilitator.simulation import TIMEOUT, BaseSimulator, command_target

REPERTOIRE = Repertoire(
    behaviors=(
        _behavior("hello", "hello", "Hello!"),
        _behavior("add", "add", "{total} and one"),
        _behavior("cheer", "cheer", "Well done, {target}!", target="user"),
        _behavior("goodbye", "goodbye", "Goodbye!"),
    )
)


class TallySimulator(BaseSimulator[UserState]):
    """Adds one per ``add``; ends on ``goodbye``."""

    repertoire = REPERTOIRE
    max_steps = 5

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> Observation:
        self.start()
        self.total = 0
        self._users = tuple(
            UserState(
                id=f"u{i}",
                name=f"Ann {i}",
                seat=i,
                location=Point(x=1.0, y=float(i)),
                activity_state="playing",
            )
            for i in range(players)
        )
        return self.observe()

    def users(self) -> Sequence[UserState]:
        return self._users

    def perform(self, command: Command, target: UserState | None) -> list[Event]:
        if command.behavior == "add":
            self.total += 1
        elif command.behavior == "goodbye":
            self.done = True
        elif target is not None:
            return [Event(kind="player", user=target.id, text=f"{target.name} smiles")]
        return []

    def speech_fields(self, command: Command, target: UserState | None) -> dict[str, str]:
        return {**super().speech_fields(command, target), "total": str(self.total)}

    @property
    def world(self) -> WorldState:
        return WorldState(k=self.k, robot=RobotState(), users=self._users, done=self.done)

    def observe(self) -> Observation:
        users = tuple(
            UserObservation(
                id=u.id,
                name=u.name,
                seat=u.seat,
                location=u.location,
                activity_state=u.activity_state,
                assistance_request=False,
            )
            for u in self._users
        )
        return Observation(k=self.k, robot=RobotState(), users=users, done=self.done)


@pytest.fixture
def tally() -> TallySimulator:
    simulator = TallySimulator()
    simulator.reset(seed=0, players=2)
    return simulator


def test_apply_says_the_filled_in_speech_then_what_perform_made_happen(tally) -> None:
    first = tally.apply(Command(behavior="add"))
    assert [e.text for e in first.events] == ["0 and one"]
    cheer = tally.apply(Command(behavior="cheer", target="u1"))
    assert [(e.kind, e.text) for e in cheer.events] == [
        ("speech", "Well done, Ann 1!"),
        ("player", "Ann 1 smiles"),
    ]
    assert cheer.observation.k == cheer.world.k == 2 and not cheer.done


def test_bad_commands_and_commands_after_the_end_are_refused(tally) -> None:
    with pytest.raises(FacilitatorError, match="unknown behavior 'dance'; known: hello, add"):
        tally.apply(Command(behavior="dance"))
    with pytest.raises(FacilitatorError, match="needs a target player, one of u0, u1; got 'u9'"):
        tally.apply(Command(behavior="cheer", target="u9"))
    with pytest.raises(FacilitatorError, match="needs a target player, one of u0, u1; got None"):
        tally.apply(Command(behavior="cheer"))
    with pytest.raises(FacilitatorError, match="add takes no target, got 'u0'"):
        tally.apply(Command(behavior="add", target="u0"))
    assert tally.k == 0  # a refused command is no step
    assert tally.apply(Command(behavior="goodbye")).done
    with pytest.raises(FacilitatorError, match="the game has ended; reset the simulator"):
        tally.apply(Command(behavior="hello"))


def test_the_step_cap_stops_a_looping_game_with_a_timeout_event(tally) -> None:
    results = [tally.apply(Command(behavior="add")) for _ in range(TallySimulator.max_steps)]
    assert [r.done for r in results] == [False] * 4 + [True]
    assert results[-1].events[-1] == Event(kind=TIMEOUT, text="the game was stopped after 5 steps")
    assert all(e.kind != TIMEOUT for r in results[:-1] for e in r.events)
    tally.reset(seed=0, players=1)
    assert tally.k == 0 and not tally.apply(Command(behavior="add")).done


def test_command_target_works_without_a_simulator() -> None:
    assert command_target(Command(behavior="cheer", target="u1"), REPERTOIRE, ["u1"]) == "u1"
    assert command_target(Command(behavior="hello"), REPERTOIRE, ["u1"]) is None


# --- a looping policy in the sing-along ---------------------------------------------------------


class _Encore:
    """A demonstrator who only ever sings the next verse, long after the song is over."""

    name = "encore"

    def decide(self, observation: Observation) -> Command:
        return Command(behavior="sing_verse")


@pytest.fixture(scope="module")
def looping_policy(singalong, tmp_path_factory) -> Path:
    """A policy learned from one game of nothing but verses: it never ends a game."""
    path = tmp_path_factory.mktemp("encore") / "policy.json"
    game = demonstrate(singalong, _Encore(), seed=0, players=2)
    learn([game], singalong).save(path)
    return path


def test_facilitation_counts_the_games_stopped_at_the_step_cap(singalong, looping_policy) -> None:
    from facilitator.policy import Policy

    policy = Policy.load(looping_policy, singalong)
    done = experiments.facilitation(singalong, policy, games=2, players=2)
    assert done.capped_games == 2
    assert done.steps == 2 * singalong.simulator().max_steps


def test_the_cli_says_how_many_games_hit_the_step_cap(
    looping_policy, singalong_env, tmp_path
) -> None:
    out = tmp_path / "rows.json"
    result = subprocess.run(
        [
            *(sys.executable, "-m", "facilitator.cli.main", "facilitate", "singalong"),
            *("--policy", str(looping_policy), "--games", "2", "--players", "2"),
            *("--json", str(out)),
        ],
        env=singalong_env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert "2 of 2 game(s) stopped at the step cap: the policy loops" in result.stderr
    assert json.loads(out.read_text())["capped_games"] == 2
