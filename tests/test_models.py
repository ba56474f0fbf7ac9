"""The data models: frozen, strict about unknown fields, and clear when an invariant fails."""

import inspect
from datetime import UTC

import pytest
from pydantic import BaseModel, ValidationError

import facilitator.activity
import facilitator.features
import facilitator.models
from facilitator.activity import StateLabel, StepResult, TableRow
from facilitator.features import FeatureSpec
from facilitator.models import (
    Behavior,
    Command,
    Display,
    Event,
    FrozenModel,
    Gesture,
    Keyframe,
    Observation,
    Point,
    Repertoire,
    RobotState,
    Step,
    Trajectory,
    TrajectoryEnd,
    TrajectoryHeader,
    Undo,
    UserObservation,
    UserState,
    WorldState,
)


def user_state(i: int, **changes: object) -> UserState:
    fields = {
        "id": f"u{i}",
        "name": f"Player {i}",
        "seat": i,
        "location": Point(x=float(i), y=1.0),
        "activity_state": "playing",
    }
    return UserState(**{**fields, **changes})


def seen(i: int, **changes: object) -> UserObservation:
    fields = user_state(i).model_dump(exclude={"visible"})
    return UserObservation(**{**fields, **changes})


def observation(users: int | tuple[UserObservation, ...] = 2, **changes: object) -> Observation:
    """An observation of ``users`` (a count, or the users themselves)."""
    if isinstance(users, int):
        users = tuple(seen(i) for i in range(users))
    return Observation(**{"k": 0, "robot": RobotState(), "users": users, **changes})


def header(players: int = 2) -> TrajectoryHeader:
    return TrajectoryHeader(
        activity="counting", plugin_version="1.0", demonstrator="sam", seed=3, players=players
    )


def behavior(name: str = "wave", *phrases: str, target: str = "none") -> Behavior:
    return Behavior(
        name=name,
        title=name.title(),
        phrases=phrases or (name,),
        speech="Hello {target}",
        gesture=Gesture(name="wave", keyframes=(Keyframe(t=0, joints={"head_tilt": 0.1}),)),
        display=Display(text="Hi"),
        target=target,
    )


SAMPLES: dict[type[BaseModel], BaseModel] = {
    Point: Point(x=1, y=2),
    Keyframe: Keyframe(t=0.5, joints={"r_shoulder": 1.0}),
    Gesture: Gesture(name="nod"),
    Display: Display(text="Hi", image="wave"),
    Behavior: behavior(),
    Repertoire: Repertoire(behaviors=(behavior(),)),
    Command: Command(behavior="wave", target="u1"),
    UserState: user_state(1),
    UserObservation: seen(1),
    RobotState: RobotState(at_user="u1", last_command=Command(behavior="wave")),
    Event: Event(kind="call", text="B 12 was called", user="u1"),
    WorldState: WorldState(k=3, robot=RobotState(), users=(user_state(0),)),
    Observation: observation(),
    TrajectoryHeader: header(),
    Step: Step(index=0, observation=observation(), command=Command(behavior="wave")),
    Undo: Undo(index=4),
    TrajectoryEnd: TrajectoryEnd(steps=5),
    Trajectory: Trajectory(header=header(), steps=()),
    FeatureSpec: FeatureSpec(name="started", description="the game has started"),
    StateLabel: StateLabel(
        activity_state="start", assistance_request="ANR", user_activity_state="x"
    ),
    TableRow: TableRow(
        label=StateLabel(activity_state="start", assistance_request="ANR", user_activity_state="x"),
        expected_behavior="wave",
    ),
}


def public_models() -> set[type[BaseModel]]:
    """Every pydantic model the core's data and contract modules expose."""
    found = set()
    for module in (facilitator.models, facilitator.activity, facilitator.features):
        for _, value in inspect.getmembers(module, inspect.isclass):
            if issubclass(value, BaseModel) and value.__module__.startswith("facilitator"):
                found.add(value)
    return found - {FrozenModel}


def test_every_public_model_has_a_sample() -> None:
    assert public_models() <= set(SAMPLES), public_models() - set(SAMPLES)


@pytest.mark.parametrize("model", list(SAMPLES), ids=lambda m: m.__name__)
def test_models_are_frozen_and_forbid_extra_fields(model: type[BaseModel]) -> None:
    assert issubclass(model, FrozenModel)
    sample = SAMPLES[model]
    field = next(iter(model.model_fields))
    with pytest.raises(ValidationError, match="frozen"):
        setattr(sample, field, getattr(sample, field))
    with pytest.raises(ValidationError) as caught:
        model.model_validate({**sample.model_dump(), "surprise": 1})
    assert caught.value.errors()[0]["type"] == "extra_forbidden"
    assert caught.value.errors()[0]["loc"] == ("surprise",)


@pytest.mark.parametrize("model", list(SAMPLES), ids=lambda m: m.__name__)
def test_models_survive_a_json_round_trip(model: type[BaseModel]) -> None:
    sample = SAMPLES[model]
    assert model.model_validate_json(sample.model_dump_json()) == sample


def test_frozen_models_can_be_set_members() -> None:
    rows = {SAMPLES[TableRow], TableRow.model_validate(SAMPLES[TableRow].model_dump())}
    assert len(rows) == 1


def test_a_trajectory_names_position_and_index_of_a_misnumbered_step() -> None:
    steps = (
        Step(index=0, observation=observation(), command=Command(behavior="wave")),
        Step(index=2, observation=observation(), command=Command(behavior="wave")),
    )
    with pytest.raises(ValidationError, match="step at position 1 has index 2"):
        Trajectory(header=header(), steps=steps)


def test_a_trajectory_names_users_seen_and_players_expected() -> None:
    step = Step(index=0, observation=observation(users=3), command=Command(behavior="wave"))
    with pytest.raises(ValidationError, match="step 0 observes 3 users, the header says 2 players"):
        Trajectory(header=header(players=2), steps=(step,))


def test_a_trajectory_counts_its_steps() -> None:
    steps = tuple(
        Step(index=i, observation=observation(), command=Command(behavior="wave")) for i in range(4)
    )
    trajectory = Trajectory(header=header(), steps=steps, complete=False)
    assert len(trajectory) == 4
    assert not trajectory.complete


def test_a_command_reads_as_its_behavior_and_target() -> None:
    assert str(Command(behavior="call_number")) == "call_number"
    assert str(Command(behavior="celebrate", target="u2")) == "celebrate → u2"


@pytest.mark.parametrize("name", ["Call", "call number", "2call", ""])
def test_a_command_names_a_behavior_in_snake_case(name: str) -> None:
    with pytest.raises(ValidationError, match="behavior"):
        Command(behavior=name)


def test_a_header_records_its_format_and_utc_time() -> None:
    made = header()
    assert (made.kind, made.format, made.version) == ("header", "facilitator.trajectory", 1)
    assert made.created.tzinfo == UTC
    assert made.created.microsecond == 0
    with pytest.raises(ValidationError, match="version"):
        TrajectoryHeader.model_validate({**made.model_dump(), "version": 2})
    with pytest.raises(ValidationError, match="players"):
        TrajectoryHeader.model_validate({**made.model_dump(), "players": 0})


def test_a_step_keeps_the_fields_of_an_activity_observation_when_written() -> None:
    class ScoredObservation(Observation):
        score: int

    obs = ScoredObservation(**observation().model_dump(), score=7)
    step = Step(index=0, observation=obs, command=Command(behavior="wave"))
    assert step.observation is obs
    assert '"score":7' in step.model_dump_json()
    assert '"score":7' in Trajectory(header=header(), steps=(step,)).model_dump_json()


def test_gesture_keyframes_may_not_go_back_in_time() -> None:
    frames = (Keyframe(t=0.6, joints={}), Keyframe(t=0.2, joints={}))
    with pytest.raises(ValidationError, match=r"must not go backwards, got \[0.6, 0.2\]"):
        Gesture(name="jerk", keyframes=frames)
    with pytest.raises(ValidationError, match="greater than or equal to 0"):
        Keyframe(t=-1, joints={})


@pytest.mark.parametrize("phrase", ["Tell a joke", " joke", "joke ", "   "])
def test_behavior_phrases_are_bare_lower_case_words(phrase: str) -> None:
    with pytest.raises(ValidationError, match="must be lower-case words without padding"):
        behavior("joke", phrase)


def test_a_behavior_needs_a_phrase() -> None:
    with pytest.raises(ValidationError, match="phrases"):
        Behavior.model_validate({**behavior().model_dump(), "phrases": ()})


def test_a_repertoire_names_repeated_behaviors_and_phrases() -> None:
    with pytest.raises(ValidationError, match="behavior names must be unique, repeated: wave"):
        Repertoire(behaviors=(behavior("wave", "wave"), behavior("wave", "hello")))
    with pytest.raises(ValidationError, match="a phrase may name one behavior only, repeated: hi"):
        Repertoire(behaviors=(behavior("wave", "hi"), behavior("nod", "hi")))


def test_a_repertoire_looks_behaviors_up_by_name() -> None:
    repertoire = Repertoire(behaviors=(behavior("wave"), behavior("nod", target="user")))
    assert repertoire.names == ("wave", "nod")
    assert repertoire.get("nod").target == "user"
    with pytest.raises(KeyError, match="unknown behavior 'bow'; known: wave, nod"):
        repertoire.get("bow")


def test_a_request_time_is_set_exactly_when_help_is_requested() -> None:
    with pytest.raises(ValidationError, match="request_since is set exactly when"):
        user_state(1, assistance_request=True)
    with pytest.raises(ValidationError, match="request_since is set exactly when"):
        user_state(1, request_since=4)
    assert user_state(1, assistance_request=True, request_since=4).request_since == 4


def test_requests_come_longest_waiting_first_then_by_seat() -> None:
    users = (
        seen(0, assistance_request=True, request_since=5),
        seen(1),
        seen(2, assistance_request=True, request_since=2),
        seen(3, assistance_request=True, request_since=5),
    )
    obs = observation(users=users)
    assert [u.id for u in obs.requests] == ["u2", "u0", "u3"]
    assert obs.user_ids == ("u0", "u1", "u2", "u3")


def test_an_observation_knows_who_the_robot_is_beside() -> None:
    assert observation().beside is None
    near = observation(robot=RobotState(at_user="u1"))
    assert near.beside == seen(1)
    with pytest.raises(KeyError, match="no user 'u9'"):
        near.user("u9")
    world = SAMPLES[WorldState]
    assert world.user("u0").seat == 0
    with pytest.raises(KeyError, match="no user 'u9'"):
        world.user("u9")


def test_an_activity_needs_at_least_one_user() -> None:
    with pytest.raises(ValidationError, match="users"):
        observation(users=())
    with pytest.raises(ValidationError, match="users"):
        WorldState(k=0, robot=RobotState(), users=())


def test_step_result_builds_its_world_once_when_read_and_cannot_change() -> None:
    built = []
    world = WorldState(k=0, robot=RobotState(), users=(user_state(0),))

    def build() -> WorldState:
        built.append(1)
        return world

    result = StepResult(world=build, observation=observation(1))
    assert built == [] and result.done is False
    assert result.world is world and result.world is world
    assert built == [1]
    with pytest.raises(AttributeError, match="cannot be changed"):
        result.events = ()  # type: ignore[misc]
    assert StepResult(world=world, observation=observation(1)).world is world
