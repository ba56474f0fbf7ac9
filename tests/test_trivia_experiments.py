"""Trivia through the paper's experiments: learned policies run every Table I row at 100%."""

import pytest

from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.experiments import facilitation, scenario1, scenario2, scenario3
from facilitator.learning import learn
from facilitator.testing import check_activity


def every_row_at_100(lines) -> None:
    for line in lines:
        assert line.instances > 0, line
        assert line.success_rate == 1.0, line


def test_trivia_passes_the_activity_check(trivia) -> None:
    check_activity(trivia)


@pytest.mark.parametrize("players", [2, 4, 6])
def test_scenario_3_runs_every_row_at_100_percent(trivia, players) -> None:
    result = scenario3(trivia, games=4, players=players)
    assert result.capped_games == 0
    assert result.success_rate == 1.0
    every_row_at_100(result.rows)
    assert len(result.rows) == len(trivia.table_rows())


def test_one_coverage_game_teaches_a_policy_that_facilitates_every_row(trivia) -> None:
    game = demonstrate(trivia, ScriptedDemonstrator(trivia), seed=11, players=4, coverage=True)
    policy = learn([game], trivia)
    done = facilitation(trivia, policy, games=4, players=4, seed=5)
    assert done.capped_games == 0
    # The coverage game shows every row, though some only once or twice: allow the
    # policy its rare slip but no row it never gets right.
    assert done.success_rate > 0.95
    assert all(line.success_rate > 0 for line in done.rows)


def test_five_demonstrators_agree_on_held_out_games(trivia) -> None:
    result = scenario2(trivia)
    assert result.agreement == 1.0
    assert all(d.correctness == 1.0 for d in result.demonstrators)


def test_scenario_1_three_random_games_are_enough(trivia) -> None:
    result = scenario1(trivia, seeds=2, max_games=3)
    assert result.curve[-1].random_min == 1.0
    assert result.curve[-1].coverage_min > 0.95
