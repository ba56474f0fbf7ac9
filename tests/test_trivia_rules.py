"""Trivia's pure rules and its Table I, decided from hand-made observations."""

from typing import Any

import numpy as np
import pytest

from facilitator.models import OCCLUDED, Command, Point, RobotState, UserObservation
from facilitator_trivia import behaviors as b
from facilitator_trivia import instructed, rules
from facilitator_trivia.questions import default_bank
from facilitator_trivia.world import ANSWERED, THINKING, WAITING, TriviaObservation

TEAMS = ("t1", "t2", "t3")


def observe(states: tuple[str, ...] = (WAITING,) * 3, **fields: Any) -> TriviaObservation:
    """Three teams in ``states``; ``requests`` maps a team to the step it pressed."""
    requests: dict[str, int] = fields.pop("requests", {})
    at = fields.pop("at", None)
    users = [
        UserObservation(
            id=team,
            name=team.upper(),
            seat=seat,
            location=Point(x=3.0, y=float(seat)),
            activity_state=state,
            assistance_request=team in requests,
            request_since=requests.get(team),
        )
        for seat, (team, state) in enumerate(zip(TEAMS, states, strict=True))
    ]
    base = {
        "k": 10,
        "robot": RobotState(at_user=at),
        "users": users,
        "greeted": True,
        "rules_explained": True,
        "rounds": 6,
        "asked": 1,
        "scores": (0, 0, 0),
        "answers": (None, None, None),
    }
    return TriviaObservation.model_validate({**base, **fields})


def decide(o: TriviaObservation) -> Command:
    return instructed.instructed(o)


def test_choose_questions_are_distinct_and_reproducible() -> None:
    bank = default_bank()
    first = rules.choose_questions(np.random.default_rng(1), bank)
    assert len(first) == rules.ROUNDS == len({q.id for q in first})
    assert first == rules.choose_questions(np.random.default_rng(1), bank)
    assert len(rules.choose_questions(np.random.default_rng(1), bank[:2])) == 2


def test_judging_scoring_and_saying_the_score() -> None:
    assert rules.judge("C", "C") == rules.RIGHT
    assert rules.judge("A", "C") == rules.judge(None, "C") == rules.WRONG
    assert {rules.wrong_letter("B", d) for d in (0.0, 0.4, 0.7, 0.999)} == {"A", "C", "D"}
    assert rules.award((1, 0, 2), ("C", None, "A"), "C") == (2, 0, 2)
    names = ("Roses", "Tulips", "Daisies")
    assert rules.score_line(names, (2, 0, 2)) == "Roses 2, Tulips 0 and Daisies 2"
    assert rules.leader_line(names, (2, 0, 2)) == "Roses and Daisies share the lead"
    assert rules.leader_line(names, (0, 3, 2)) == "Tulips lead"


def test_the_game_opens_with_a_welcome_and_the_rules() -> None:
    assert decide(observe(greeted=False, rules_explained=False)).behavior == b.GREETING
    assert decide(observe(rules_explained=False, asked=0)).behavior == b.EXPLAIN_RULES
    assert decide(observe(asked=0)).behavior == b.ASK_QUESTION


def test_time_is_given_until_every_team_answers_then_the_answer_is_revealed() -> None:
    o = observe((ANSWERED, THINKING, ANSWERED), question_open=True, time_left=2)
    assert decide(o) == Command(behavior=b.GIVE_TIME)
    o = observe((ANSWERED,) * 3, question_open=True, time_left=2, answers=("A", "B", "C"))
    assert decide(o) == Command(behavior=b.REVEAL_ANSWER)


def test_the_three_help_situations() -> None:
    # A team asked for a hint: the robot drives over, hints, and drives back.
    asks = observe((THINKING,) * 3, question_open=True, time_left=2, requests={"t3": 8, "t2": 9})
    assert decide(asks) == Command(behavior=b.NAVIGATE_TO_TEAM, target="t3")
    beside = asks.model_copy(update={"robot": RobotState(at_user="t3")})
    assert decide(beside) == Command(behavior=b.GIVE_HINT, target="t3")
    assert instructed.situation_label(beside).assistance_request == "AR"
    back = observe((THINKING,) * 3, question_open=True, time_left=2, at="t3")
    assert decide(back) == Command(behavior=b.NAVIGATE_TO_FRONT)
    # Time is up and two teams have not answered: the first is told, then the next.
    late = observe((ANSWERED, THINKING, THINKING), question_open=True, time_left=0)
    assert decide(late) == Command(behavior=b.REMIND_TEAM, target="t2")
    told = late.model_copy(update={"reminded": ("t2",)})
    assert decide(told) == Command(behavior=b.REMIND_TEAM, target="t3")
    assert decide(told.model_copy(update={"reminded": ("t2", "t3")})).behavior == b.REVEAL_ANSWER
    # A card the robot cannot read.
    hidden = observe((ANSWERED, OCCLUDED, THINKING), question_open=True, time_left=1)
    assert decide(hidden) == Command(behavior=b.ASK_SHOW_CARD, target="t2")
    label = instructed.situation_label(hidden)
    assert (label.activity_state, label.user_activity_state) == ("Help", OCCLUDED)


def test_right_teams_are_praised_before_the_others_are_consoled() -> None:
    revealed = {"correct": "B", "answers": ("A", "B", None), "scores": (0, 1, 0)}
    o = observe((ANSWERED, ANSWERED, WAITING), **revealed)
    assert decide(o) == Command(behavior=b.PRAISE_TEAM, target="t2")
    assert instructed.situation_label(o).user_activity_state == rules.RIGHT
    o = o.model_copy(update={"feedback": ("t2",)})
    assert decide(o) == Command(behavior=b.CONSOLE_TEAM, target="t1")
    o = o.model_copy(update={"feedback": ("t2", "t1")})
    assert decide(o) == Command(behavior=b.CONSOLE_TEAM, target="t3")
    o = o.model_copy(update={"feedback": ("t2", "t1", "t3")})
    assert decide(o) == Command(behavior=b.ANNOUNCE_SCORE)


@pytest.mark.parametrize(
    ("asked", "fact", "expected"),
    [(3, True, b.FUN_FACT), (3, False, b.ASK_QUESTION), (6, False, b.CLOSE_GAME)],
)
def test_between_rounds_a_fun_fact_and_after_the_last_the_close(asked, fact, expected) -> None:
    done = {"feedback": TEAMS, "correct": "A", "score_announced": True, "fact_pending": fact}
    assert decide(observe(asked=asked, **done)).behavior == expected


def test_every_row_of_table_one_has_a_behavior_of_the_repertoire() -> None:
    rows = instructed.TABLE_ROWS
    assert len(rows) == len(instructed.TABLE.situations) == 15
    assert {r.expected_behavior for r in rows} == set(b.REPERTOIRE.names)
    help_rows = [r for r in rows if r.label.activity_state == "Help"]
    assert len(help_rows) == 3
