"""The paper's experiments hold as the project claims them (these run many simulated games).

The experiments themselves are the core's and are tested on the sing-along of the plugin
guide; the paper's results they reproduce are Bingo's, so those tests use Bingo.
"""

import pytest

from facilitator import experiments

pytestmark = pytest.mark.slow


def every_row_at_100(activity, result) -> None:
    """Each row of the activity's Table I was met, and always met with its behavior."""
    lines = {
        (r.activity_state, r.assistance_request, r.user_activity_state): r for r in result.rows
    }
    assert len(result.rows) == len(activity.table_rows())
    for row in activity.table_rows():
        label = row.label
        line = lines[(label.activity_state, label.assistance_request, label.user_activity_state)]
        assert line.instances > 0, line
        assert line.success_rate == 1.0, line
        assert line.executed_behavior == row.expected_behavior
    assert result.success_rate == 1.0 and all(r.listed for r in result.rows)


# --- the experiments, on the sing-along ------------------------------------------------------


def test_scenario_3_runs_every_row_of_the_activity_s_table_at_100_percent(singalong) -> None:
    result = experiments.scenario3(singalong, games=10, players=4)
    every_row_at_100(singalong, result)
    assert result.capped_games == 0


@pytest.mark.parametrize("players", [2, 6, 8])
def test_a_policy_learned_with_the_default_group_runs_other_group_sizes(singalong, players) -> None:
    result = experiments.scenario3(singalong, games=10, players=players)
    assert result.trained_players == singalong.default_players
    assert result.success_rate == 1.0


def test_scenario_1_reaches_a_correct_policy_from_random_and_coverage_games(singalong) -> None:
    result = experiments.scenario1(singalong, max_games=3)
    assert [point.games for point in result.curve] == [1, 2, 3]
    assert result.demos_to_correct.random is not None and result.demos_to_correct.random <= 3
    assert result.demos_to_correct.coverage == 1
    assert result.curve[-1].random_median == 1.0


def test_scenario_2_compares_five_demonstrators_decision_by_decision(singalong) -> None:
    result = experiments.scenario2(singalong)
    assert [d.name for d in result.demonstrators] == list(experiments.DEMONSTRATORS)
    assert result.agreement == 1.0
    assert all(d.correctness == 1.0 for d in result.demonstrators)


# --- the paper's results, on Bingo -----------------------------------------------------------


def test_scenario_3_is_table_one_at_100_percent(bingo) -> None:
    result = experiments.scenario3(bingo, games=20, players=4)
    assert len(result.rows) == 11
    every_row_at_100(bingo, result)


@pytest.mark.parametrize("players", [2, 6, 8])
def test_a_bingo_policy_learned_with_four_players_runs_other_group_sizes(bingo, players) -> None:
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
