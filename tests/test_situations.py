"""Situation tables: the first situation that holds decides command and label alike.

A small made-up table over core observations checks the order of matching, the target rules,
the printed order of the rows, the checks made when a table is built, and the report of
situations that never held; then Bingo's table is checked against its own Table I.
"""

import pytest

from facilitator.activity import TableRow
from facilitator.errors import FacilitatorError
from facilitator.models import Command, Observation, Point, RobotState, UserObservation
from facilitator.situations import (
    ANR,
    AR,
    BESIDE,
    LONGEST_WAITING,
    NO_TARGET,
    Situation,
    SituationTable,
    always,
    first_user,
    label,
)


def observation(
    *, k: int = 5, requests: dict[str, int] | None = None, at: str | None = None
) -> Observation:
    """Three users; ``requests`` maps user id to the step their request started."""
    requests = requests or {}
    users = tuple(
        UserObservation(
            id=uid,
            name=uid.upper(),
            seat=seat,
            location=Point(x=1.0, y=float(seat)),
            activity_state="lost" if uid == "u3" else "fine",
            assistance_request=uid in requests,
            request_since=requests.get(uid),
        )
        for seat, uid in enumerate(("u1", "u2", "u3"))
    )
    return Observation(k=k, robot=RobotState(at_user=at), users=users)


def lost(o: Observation, user: str) -> bool:
    return o.user(user).activity_state == "lost"


TABLE = SituationTable[Observation](
    (
        Situation(
            "help", lambda o: o.beside is not None, label("Help", AR, "fine"), "help", BESIDE
        ),
        Situation(
            "go", lambda o: bool(o.requests), label("Navigate", AR), "go_to", LONGEST_WAITING
        ),
        Situation("early", lambda o: o.k < 3, label("Start"), "welcome"),
        Situation(
            "nudge",
            lambda o: o.k == 4,
            label("Help", ANR, "lost"),
            "nudge",
            first_user("the first lost user", lost),
        ),
        Situation("count", always, label("Facilitate"), "count"),
    ),
    display_order=("early", "count", "go", "help", "nudge"),
)


def test_the_first_situation_that_holds_decides_command_and_label() -> None:
    # Beside u1 and u2 waiting: "help" comes before "go" in the table.
    o = observation(requests={"u2": 1}, at="u1")
    assert TABLE.situation(o).name == "help"
    assert TABLE.instructed(o) == Command(behavior="help", target="u1")
    assert TABLE.label(o) == label("Help", AR, "fine")
    # Early in the game a request still comes first.
    assert TABLE.instructed(observation(k=1, requests={"u3": 0})).behavior == "go_to"
    assert TABLE.instructed(observation(k=1)) == Command(behavior="welcome")
    assert TABLE.instructed(observation(k=9)) == Command(behavior="count")


def test_targets_pick_the_longest_waiting_and_the_first_in_seat_order() -> None:
    o = observation(requests={"u3": 1, "u1": 2, "u2": 1})
    # u2 and u3 waited as long; the seat breaks the tie.
    assert TABLE.instructed(o) == Command(behavior="go_to", target="u2")
    assert TABLE.instructed(observation(k=4)) == Command(behavior="nudge", target="u3")
    assert NO_TARGET(o) is None
    assert BESIDE(o) is None and LONGEST_WAITING(observation()) is None


def test_instructed_and_label_always_make_a_row_of_the_table() -> None:
    rows = set(TABLE.table_rows())
    for o in (
        observation(k=k, requests=r, at=at)
        for k in range(6)
        for r in ({}, {"u2": 0})
        for at in (None, "u3")
    ):
        row = TableRow(label=TABLE.label(o), expected_behavior=TABLE.instructed(o).behavior)
        assert row in rows


def test_rows_print_in_the_display_order() -> None:
    behaviors = [row.expected_behavior for row in TABLE.table_rows()]
    assert behaviors == ["welcome", "count", "go_to", "help", "nudge"]
    plain = SituationTable[Observation](TABLE.situations)
    assert [r.expected_behavior for r in plain.table_rows()] == [
        "help", "go_to", "welcome", "nudge", "count",
    ]  # fmt: skip


def test_a_situation_that_never_held_is_reported() -> None:
    played = [observation(k=k) for k in range(6)] + [observation(requests={"u1": 0})]
    assert [s.name for s in TABLE.never_held(played)] == ["help"]
    assert TABLE.never_held([]) == TABLE.situations


def test_an_observation_no_situation_holds_for_is_an_error() -> None:
    table = SituationTable[Observation]((Situation("x", lambda o: o.k > 100, label("X"), "x"),))
    with pytest.raises(FacilitatorError, match="no situation of the table holds at step 5"):
        table.instructed(observation())


@pytest.mark.parametrize(
    ("situations", "order", "message"),
    [
        ((), (), "at least one situation"),
        (
            (
                Situation("a", always, label("A"), "x"),
                Situation("a", always, label("B"), "y"),
            ),
            (),
            "repeats situation names: a",
        ),
        (
            (
                Situation("a", always, label("A"), "x"),
                Situation("b", always, label("A"), "y"),
            ),
            (),
            r"repeats labels: \(A, ANR, occluded\)",
        ),
        (
            (Situation("a", always, label("A"), "x"), Situation("b", always, label("B"), "y")),
            ("a", "c"),
            "missing: b, unknown: c",
        ),
    ],
)
def test_a_table_that_cannot_be_table_one_is_refused(situations, order, message) -> None:
    with pytest.raises(FacilitatorError, match=message):
        SituationTable[Observation](situations, display_order=order)


def test_bingo_follows_its_table() -> None:
    from facilitator_bingo import instructed

    assert instructed.TABLE.table_rows() == instructed.TABLE_ROWS
    assert len(instructed.TABLE_ROWS) == 11
    assert instructed.TABLE_ROWS[0].expected_behavior == "greeting"
    assert instructed.TABLE_ROWS[-1].expected_behavior == "valediction"
