"""check_activity: a small working activity passes, broken variants get every problem named.

The toy activity is a counting game: the robot welcomes the players, counts aloud to a target
drawn from the seed, helps any player who lost count and asked for help, then says goodbye.
It fulfils the whole activity contract, so it also serves the plugin host's tests.
"""

import random
from collections.abc import Sequence
from typing import ClassVar

import numpy as np
import pytest

from facilitator.activity import Activity, Simulator, StateLabel, StepResult, TableRow
from facilitator.features import FeatureSpec, StateExtractor, flag
from facilitator.models import (
    Behavior,
    Command,
    Display,
    Event,
    Gesture,
    Observation,
    Point,
    Repertoire,
    RobotState,
    UserObservation,
    UserState,
    WorldState,
)
from facilitator.plugins import default_host
from facilitator.testing import ActivityCheckError, check_activity

FOLLOWING, LOST = "following", "lost"
WELCOME, COUNT, HELP, GOODBYE = "welcome", "count", "help", "goodbye"


def _behavior(name: str, phrase: str, speech: str, target: str = "none") -> Behavior:
    return Behavior(
        name=name,
        title=name.title(),
        phrases=(phrase,),
        speech=speech,
        gesture=Gesture(name="nod"),
        display=Display(text=speech),
        target=target,
    )


REPERTOIRE = Repertoire(
    behaviors=(
        _behavior(WELCOME, "welcome everyone", "Hello! Let's count together."),
        _behavior(COUNT, "count on", "{count}"),
        _behavior(HELP, "help", "We are at {count}, {target}.", target="user"),
        _behavior(GOODBYE, "say goodbye", "Well counted, goodbye!"),
    )
)


class CountingWorld(WorldState):
    """Ground truth of a counting game."""

    target: int
    count: int = 0
    started: bool = False


class CountingObservation(Observation):
    """What the robot knows: the count so far, the target, whether it has welcomed everyone."""

    target: int
    count: int = 0
    started: bool = False


def observe(world: CountingWorld) -> CountingObservation:
    """Everything in a counting game is visible."""
    users = tuple(
        UserObservation(
            id=u.id,
            name=u.name,
            seat=u.seat,
            location=u.location,
            activity_state=u.activity_state,
            assistance_request=u.assistance_request,
            request_since=u.request_since,
        )
        for u in world.users
    )
    return CountingObservation(
        k=world.k,
        robot=world.robot,
        users=users,
        done=world.done,
        target=world.target,
        count=world.count,
        started=world.started,
    )


class CountingSimulator(Simulator):
    """After each number a player may lose count and press their button for help."""

    lose_chance: ClassVar[float] = 0.25

    def __init__(self) -> None:
        self._world: CountingWorld | None = None
        self._rng = np.random.default_rng(0)
        self._coverage = False

    def generator(self, seed: int) -> np.random.Generator:
        """Where all of a game's randomness comes from."""
        return np.random.default_rng(seed)

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> Observation:
        self._rng = self.generator(seed)
        self._coverage = coverage
        names = names or [f"Player {i + 1}" for i in range(players)]
        users = tuple(
            UserState(
                id=f"p{i + 1}",
                name=names[i],
                seat=i,
                location=Point(x=float(i), y=2.0),
                activity_state=FOLLOWING,
            )
            for i in range(players)
        )
        target = int(self._rng.integers(5, 12))
        self._world = CountingWorld(k=0, robot=RobotState(), users=users, target=target)
        return self.observe()

    @property
    def world(self) -> CountingWorld:
        assert self._world is not None, "reset the simulator first"
        return self._world

    def observe(self) -> Observation:
        return observe(self.world)

    def apply(self, command: Command) -> StepResult:
        world = self.world
        changes: dict[str, object] = {"k": world.k + 1}
        events: list[Event] = []
        users = list(world.users)
        if command.behavior == WELCOME:
            changes["started"] = True
        elif command.behavior == COUNT:
            changes["count"] = world.count + 1
            users = self.maybe_lose(users, world.k + 1, events)
        elif command.behavior == HELP:
            users = [
                u.model_copy(
                    update={
                        "activity_state": FOLLOWING,
                        "assistance_request": False,
                        "request_since": None,
                    }
                )
                if u.id == command.target
                else u
                for u in users
            ]
            events.append(Event(kind="help", text="helped", user=command.target))
        elif command.behavior == GOODBYE:
            changes["done"] = self.ends_on_goodbye()
        robot = RobotState(at_user=command.target, last_command=command)
        self._world = world.model_copy(update={**changes, "users": tuple(users), "robot": robot})
        return StepResult(world=self._world, observation=self.observe(), events=tuple(events))

    def maybe_lose(self, users: list[UserState], k: int, events: list[Event]) -> list[UserState]:
        """A player may lose count; in a coverage game the first one always does once."""
        lost_before = any(u.activity_state == LOST for u in users) or self.world.count > 0
        forced = self._coverage and not lost_before
        if forced or self._rng.random() < self.lose_chance:
            i = 0 if forced else int(self._rng.integers(len(users)))
            if users[i].activity_state != LOST:
                users[i] = users[i].model_copy(
                    update={"activity_state": LOST, "assistance_request": True, "request_since": k}
                )
                events.append(Event(kind="lost", text="lost count", user=users[i].id))
        return users

    def ends_on_goodbye(self) -> bool:
        """Saying goodbye ends the game."""
        return True


class CountingExtractor(StateExtractor):
    """Counting features: whether welcomed, how far counted, whether anyone needs help."""

    features = (
        FeatureSpec(name="started", description="the robot has welcomed everyone"),
        FeatureSpec(name="count", description="numbers counted", kind="count"),
        FeatureSpec(name="remaining", description="numbers left to count", kind="count"),
        FeatureSpec(name="help_requested", description="a player asks for help"),
    )
    user_states = (FOLLOWING, LOST)

    def extract(self, observation: CountingObservation) -> list[float]:  # type: ignore[override]
        return [
            flag(observation.started),
            float(observation.count),
            float(observation.target - observation.count),
            flag(bool(observation.requests)),
        ]


def _label(activity: str, request: str = "ANR", user: str = FOLLOWING) -> StateLabel:
    return StateLabel(activity_state=activity, assistance_request=request, user_activity_state=user)


ROWS = (
    TableRow(label=_label("start"), expected_behavior=WELCOME),
    TableRow(label=_label("count"), expected_behavior=COUNT),
    TableRow(label=_label("help", "AR", LOST), expected_behavior=HELP),
    TableRow(label=_label("end"), expected_behavior=GOODBYE),
)


class CountingActivity(Activity):
    """Count to a number together; help whoever lost count."""

    name: ClassVar[str] = "counting"
    title: ClassVar[str] = "Counting"
    summary: ClassVar[str] = "Count aloud together to a number."
    observation_type: ClassVar[type[Observation]] = CountingObservation

    @property
    def version(self) -> str:
        return "1.0"

    def repertoire(self) -> Repertoire:
        return REPERTOIRE

    def simulator(self) -> Simulator:
        return CountingSimulator()

    def extractor(self) -> StateExtractor:
        return CountingExtractor()

    def instructed(self, observation: CountingObservation) -> Command:  # type: ignore[override]
        if not observation.started:
            return Command(behavior=WELCOME)
        if observation.requests:
            return Command(behavior=HELP, target=observation.requests[0].id)
        if observation.count < observation.target:
            return Command(behavior=COUNT)
        return Command(behavior=GOODBYE)

    def label(self, observation: CountingObservation) -> StateLabel:  # type: ignore[override]
        if not observation.started:
            return _label("start")
        if observation.requests:
            return _label("help", "AR", observation.requests[0].activity_state)
        if observation.count < observation.target:
            return _label("count")
        return _label("end")

    def table_rows(self) -> tuple[TableRow, ...]:
        return ROWS


# --- broken variants: each breaks one part of the contract ----------------------------------


class UnseededSimulator(CountingSimulator):
    def generator(self, seed: int) -> np.random.Generator:
        return np.random.default_rng(random.randrange(2**32))


class SeedBlindSimulator(CountingSimulator):
    def generator(self, seed: int) -> np.random.Generator:
        return np.random.default_rng(7)


class EndlessSimulator(CountingSimulator):
    def ends_on_goodbye(self) -> bool:
        return False


class NoCoverageSimulator(CountingSimulator):
    def maybe_lose(self, users: list[UserState], k: int, events: list[Event]) -> list[UserState]:
        return users


class FixedPlayersSimulator(CountingSimulator):
    def reset(self, *, seed: int, players: int, **options: object) -> Observation:
        return super().reset(seed=seed, players=4)


class BaseObservationSimulator(CountingSimulator):
    def reset(self, *, seed: int, players: int, **options: object) -> Observation:
        obs = super().reset(seed=seed, players=players, **options)
        return Observation(k=obs.k, robot=obs.robot, users=obs.users)


class CrashingSimulator(CountingSimulator):
    def apply(self, command: Command) -> StepResult:
        if command.behavior == COUNT and self.world.count == 3:
            raise RuntimeError("motor fault")
        return super().apply(command)


class ShortExtractor(CountingExtractor):
    def extract(self, observation: CountingObservation) -> list[float]:  # type: ignore[override]
        return super().extract(observation)[:-1]


class TextExtractor(CountingExtractor):
    def extract_user(self, observation: Observation, user: UserObservation) -> list[float]:
        return ["yes" for _ in super().extract_user(observation, user)]  # type: ignore[misc]


class DuplicateFeatureExtractor(CountingExtractor):
    features = (*CountingExtractor.features[:3], CountingExtractor.features[0])


def variant(**overrides: object) -> CountingActivity:
    """A counting activity with some methods or classes replaced."""
    simulator = overrides.pop("simulator_class", None)
    extractor = overrides.pop("extractor_class", None)
    namespace: dict[str, object] = dict(overrides)
    if simulator is not None:
        namespace["simulator"] = lambda self: simulator()
    if extractor is not None:
        namespace["extractor"] = lambda self: extractor()
    return type("BrokenCounting", (CountingActivity,), namespace)()


def _untargeted_help(self: CountingActivity, observation: CountingObservation) -> Command:
    command = CountingActivity.instructed(self, observation)
    return Command(behavior=HELP) if command.behavior == HELP else command


def _targeted_count(self: CountingActivity, observation: CountingObservation) -> Command:
    command = CountingActivity.instructed(self, observation)
    return Command(behavior=COUNT, target="p1") if command.behavior == COUNT else command


def _dancing(self: CountingActivity, observation: CountingObservation) -> Command:
    command = CountingActivity.instructed(self, observation)
    return Command(behavior="dance") if command.behavior == GOODBYE else command


def _wrong_label(self: CountingActivity, observation: CountingObservation) -> StateLabel:
    label = CountingActivity.label(self, observation)
    return _label("counting") if label.activity_state == "count" else label


def _bad_repertoire(self: CountingActivity) -> Repertoire:
    silent = REPERTOIRE.behaviors[0].model_copy(update={"phrases": ()})
    return Repertoire.model_construct(behaviors=(silent, *REPERTOIRE.behaviors[1:]))


def _clashing_rows(self: CountingActivity) -> tuple[TableRow, ...]:
    return (*ROWS, TableRow(label=ROWS[1].label, expected_behavior=GOODBYE))


BROKEN = {
    "unseeded": ({"simulator_class": UnseededSimulator}, ["the same seed gave a different game"]),
    "seed-blind": ({"simulator_class": SeedBlindSimulator}, ["are the same game"]),
    "endless": ({"simulator_class": EndlessSimulator}, ["did not end within 200 steps"]),
    "no coverage": (
        {"simulator_class": NoCoverageSimulator},
        ["coverage game seed 0, 4 players: never reached table rows (help, AR, lost) → help"],
    ),
    "fixed players": (
        {"simulator_class": FixedPlayersSimulator},
        ["asked for 1 player", "asked for 12 players"],
    ),
    "base observation": (
        {"simulator_class": BaseObservationSimulator},
        ["returned Observation, not CountingObservation"],
    ),
    "crashing": ({"simulator_class": CrashingSimulator}, ["raised RuntimeError: motor fault"]),
    "short features": ({"extractor_class": ShortExtractor}, ["gave 3 values for 4 declared"]),
    "text features": (
        {"extractor_class": TextExtractor},
        ["extract_user gave values that are not floats: 'yes', 'yes', 'yes', …"],
    ),
    "duplicate features": (
        {"extractor_class": DuplicateFeatureExtractor},
        ["features names must be unique, repeated: started"],
    ),
    "untargeted help": (
        {"instructed": _untargeted_help},
        ["'help' is aimed at a user, but target None"],
    ),
    "targeted count": ({"instructed": _targeted_count}, ["'count' takes no target"]),
    "unknown behavior": ({"instructed": _dancing}, ["'dance' is no behavior"]),
    "wrong label": ({"label": _wrong_label}, ["(counting, ANR, following) → count is no table"]),
    "no phrases": ({"repertoire": _bad_repertoire}, ["'welcome' needs at least one phrase"]),
    "clashing rows": ({"table_rows": _clashing_rows}, ["one situation two behaviors"]),
}


def problems_of(activity: Activity, max_steps: int = 200) -> tuple[str, ...]:
    """The problems check_activity finds; a counting game takes fewer than 40 steps."""
    with pytest.raises(ActivityCheckError) as caught:
        check_activity(activity, max_steps=max_steps)
    return caught.value.problems


def test_the_counting_activity_passes() -> None:
    check_activity(CountingActivity(), seed=5, games=4)


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_a_broken_activity_is_reported(name: str) -> None:
    overrides, expected = BROKEN[name]
    problems = problems_of(variant(**overrides))
    for text in expected:
        assert any(text in problem for problem in problems), (text, problems)


def test_every_problem_is_listed_not_only_the_first() -> None:
    activity = variant(
        extractor_class=ShortExtractor, instructed=_untargeted_help, label=_wrong_label
    )
    problems = problems_of(activity)
    for text in ("gave 3 values", "target None", "is no table row"):
        assert sum(text in problem for problem in problems) == 1, (text, problems)


def test_a_repeated_problem_is_told_once_with_a_count() -> None:
    problems = problems_of(variant(extractor_class=ShortExtractor))
    (short,) = [p for p in problems if "gave 3 values" in p]
    assert short.startswith("game seed 0, 4 players, step 0: extract gave 3 values")
    assert "more like it)" in short


def test_the_error_message_lists_the_problems_one_a_line() -> None:
    with pytest.raises(ActivityCheckError) as caught:
        check_activity(variant(simulator_class=EndlessSimulator, instructed=_dancing), max_steps=50)
    lines = str(caught.value).splitlines()
    assert lines[0] == f"activity 'counting' fails {len(caught.value.problems)} checks:"
    assert all(line.startswith("  - ") for line in lines[1:])
    assert len(lines) == 1 + len(caught.value.problems)


def test_a_single_game_still_compares_two_seeds() -> None:
    problems = problems_of(variant(simulator_class=SeedBlindSimulator))
    assert any("seed 0" in p and "seed 1" in p for p in problems)
    with pytest.raises(ActivityCheckError, match="are the same game"):
        check_activity(variant(simulator_class=SeedBlindSimulator), games=1, max_steps=200)


def test_the_sing_along_of_the_plugin_guide_passes(singalong) -> None:
    check_activity(singalong)


def test_every_installed_activity_passes(installed_activity) -> None:
    """Through the ``installed_activity`` fixture facilitator gives pytest."""
    check_activity(installed_activity)


def test_installed_plugins_load_without_failures() -> None:
    assert default_host().failures == ()


@pytest.mark.activity("bingo", "trivia")
def test_the_first_party_plugins_supply_their_activities() -> None:
    assert {"bingo", "trivia"} <= set(default_host().activities())
