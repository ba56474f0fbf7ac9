"""The Bingo simulator: determinism, what the robot can observe, and Table I coverage."""

from collections import Counter

import pytest

from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, Command
from facilitator_bingo import behaviors as b
from facilitator_bingo.world import BingoObservation, BingoWorld


def play(activity, seed: int, players: int = 4, coverage: bool = False):
    return demonstrate(
        activity, ScriptedDemonstrator(activity), seed=seed, players=players, coverage=coverage
    )


def test_same_seed_same_game_whatever_the_commands(bingo) -> None:
    a, b_ = bingo.simulator(), bingo.simulator()
    a.reset(seed=11, players=4)
    b_.reset(seed=11, players=4)
    # One robot jokes first; the numbers called next and the players' reactions must not change.
    a.apply(Command(behavior=b.GREETING))
    b_.apply(Command(behavior=b.GREETING))
    b_.apply(Command(behavior=b.JOKE))
    for _ in range(10):
        ra = a.apply(Command(behavior=b.CALL_NUMBER))
        rb = b_.apply(Command(behavior=b.CALL_NUMBER))
    assert ra.world.called == rb.world.called
    assert ra.world.marked == rb.world.marked
    assert [u.assistance_request for u in ra.world.users] == [
        u.assistance_request for u in rb.world.users
    ]
    assert play(bingo, 5).steps == play(bingo, 5).steps
    assert play(bingo, 5).steps != play(bingo, 6).steps


def test_robot_reads_a_card_only_beside_a_player_who_asked_with_the_card_in_view(bingo) -> None:
    simulator = bingo.simulator()
    observation = simulator.reset(seed=2, players=4)
    seen_states = Counter()
    while not simulator.world.done:
        world: BingoWorld = simulator.world
        for user, truth in zip(observation.users, world.users, strict=True):
            helping = observation.robot.at_user == user.id and user.assistance_request
            if helping and truth.visible:
                assert user.activity_state == truth.activity_state
            else:
                assert user.activity_state == OCCLUDED
            seen_states[user.activity_state] += 1
            assert user.assistance_request == truth.assistance_request
        observation = simulator.apply(bingo.instructed(observation)).observation
    assert seen_states[OCCLUDED] > 0 and len(seen_states) > 1


def test_observation_type_is_the_activity_s(bingo) -> None:
    observation = bingo.simulator().reset(seed=0, players=3)
    assert isinstance(observation, BingoObservation)
    assert [u.id for u in observation.users] == ["p1", "p2", "p3"]


def test_coverage_game_reaches_every_row_of_table_one(bingo) -> None:
    for seed in range(5):
        game = play(bingo, seed, coverage=True)
        labels = {(bingo.label(s.observation), s.command.behavior) for s in game.steps}
        rows = {(row.label, row.expected_behavior) for row in bingo.table_rows()}
        assert rows <= labels, rows - labels


def test_every_game_ends_with_a_celebrated_winner_and_a_valediction(bingo) -> None:
    for players in (1, 2, 4, 8):
        for seed in range(5):
            game = play(bingo, seed, players)
            behaviors = [s.command.behavior for s in game.steps]
            assert behaviors[0] == b.GREETING
            assert behaviors[-2:] == [b.CELEBRATE, b.VALEDICTION]


def test_names_are_the_players_and_bad_set_ups_are_refused(bingo) -> None:
    simulator = bingo.simulator()
    observation = simulator.reset(seed=0, players=2, names=["Iris", "Omar"])
    assert [u.name for u in observation.users] == ["Iris", "Omar"]
    with pytest.raises(FacilitatorError, match="at least 1 player"):
        simulator.reset(seed=0, players=0)
    with pytest.raises(FacilitatorError, match="1 names given for 2 players"):
        simulator.reset(seed=0, players=2, names=["Iris"])


def test_bad_commands_get_clear_errors(bingo) -> None:
    simulator = bingo.simulator()
    simulator.reset(seed=0, players=2)
    with pytest.raises(FacilitatorError, match="unknown behavior 'dance'"):
        simulator.apply(Command(behavior="dance"))
    with pytest.raises(FacilitatorError, match="needs a target player, one of p1, p2"):
        simulator.apply(Command(behavior=b.NAVIGATE_TO_USER, target="p9"))
    with pytest.raises(FacilitatorError, match="takes no target"):
        simulator.apply(Command(behavior=b.JOKE, target="p1"))


def test_helping_changes_the_card_as_asked(bingo) -> None:
    simulator = bingo.simulator()
    observation = simulator.reset(seed=0, players=4, coverage=True)
    fixed = Counter()
    while not simulator.world.done:
        command = bingo.instructed(observation)
        before = simulator.world
        result = simulator.apply(command)
        if command.behavior in (b.REMOVE_MARKERS, b.MARK_NUMBERS):
            seat = before.user(command.target).seat
            assert before.marked[seat] != result.world.marked[seat]
            fixed[command.behavior] += 1
        if command.behavior == b.MOVE_CARD_CLOSER:
            assert result.world.user(command.target).visible
        observation = result.observation
    assert fixed[b.REMOVE_MARKERS] and fixed[b.MARK_NUMBERS]


def test_speech_fills_in_the_number_and_the_player(bingo) -> None:
    simulator = bingo.simulator()
    simulator.reset(seed=0, players=2)
    simulator.apply(Command(behavior=b.GREETING))
    result = simulator.apply(Command(behavior=b.CALL_NUMBER))
    called = result.world.called[-1]
    speech = [e.text for e in result.events if e.kind == "speech"]
    assert speech and str(called) in speech[0]
    result = simulator.apply(Command(behavior=b.NAVIGATE_TO_USER, target="p2"))
    assert "John" in result.events[0].text


def test_the_fast_observation_is_the_one_the_world_gives(bingo) -> None:
    """Bingo builds its observation from its players for speed; it must equal what the core's
    ``from_world`` makes of the world with the simulator's ``sees``, at every step."""
    from facilitator_bingo.world import BingoObservation

    simulator = bingo.simulator()
    for seed, coverage in ((0, False), (1, True), (2, False)):
        observation = simulator.reset(seed=seed, players=4, coverage=coverage)
        steps = 0
        while not observation.done:
            world = simulator.world
            slow = BingoObservation.from_world(world, seen=lambda u, w=world: simulator.sees(w, u))
            assert observation == slow, f"seed {seed}, step {observation.k}"
            observation = simulator.apply(bingo.instructed(observation)).observation
            steps += 1
        assert steps > 30
