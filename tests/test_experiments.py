"""The paper's experiments hold as the project claims them (these run many simulated games)."""

import pytest

from facilitator import experiments
from facilitator.plugins import default_host

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def bingo():
    return default_host().activity("bingo")


def test_scenario_3_is_table_one_at_100_percent(bingo) -> None:
    result = experiments.scenario3(bingo, games=20, players=4)
    rows = {(r.activity_state, r.assistance_request, r.user_activity_state): r for r in result.rows}
    assert len(result.rows) == len(bingo.table_rows()) == 11
    for row in bingo.table_rows():
        line = rows[
            (row.label.activity_state, row.label.assistance_request, row.label.user_activity_state)
        ]
        assert line.instances > 0, line
        assert line.success_rate == 1.0, line
        assert line.executed_behavior == row.expected_behavior
    assert result.success_rate == 1.0 and all(r.listed for r in result.rows)


@pytest.mark.parametrize("players", [2, 6, 8])
def test_a_policy_learned_with_four_players_runs_other_group_sizes(bingo, players) -> None:
    result = experiments.scenario3(bingo, games=10, players=players)
    assert result.trained_players == 4
    assert result.success_rate == 1.0


def test_scenario_1_three_random_games_or_one_coverage_game_suffice(bingo) -> None:
    result = experiments.scenario1(bingo, max_games=3)
    assert result.demos_to_correct.random is not None
    assert result.demos_to_correct.random <= 3
    assert result.demos_to_correct.coverage == 1
    assert result.curve[-1].random_median == 1.0


def test_scenario_1_with_five_percent_wrong_steps_five_games_still_suffice(bingo) -> None:
    result = experiments.scenario1(bingo, max_games=5, mistake_rate=0.05)
    assert result.curve[4].random_median == 1.0


def test_scenario_2_five_demonstrators_decide_alike(bingo) -> None:
    result = experiments.scenario2(bingo)
    assert [d.name for d in result.demonstrators] == list(experiments.DEMONSTRATORS)
    assert result.agreement == 1.0
    assert all(d.correctness == 1.0 for d in result.demonstrators)
