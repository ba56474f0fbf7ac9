"""The Bingo robot's memory: fed the simulator's commands and faultless readings of its room,
it builds the very observation the simulator produces, step by step, and says the same words."""

import subprocess
import sys
from collections import Counter
from collections.abc import Callable, Iterator

import pytest

from facilitator.errors import FacilitatorError
from facilitator.memory import NavigationGoal, RobotMemory
from facilitator.models import OCCLUDED, Command, Observation
from facilitator.perception import AssistanceRequest, RequestReading, StateReading
from facilitator_bingo import behaviors as b
from facilitator_bingo import rules
from facilitator_bingo.memory import BingoMemory
from facilitator_bingo.perception import BingoPerception
from facilitator_bingo.perception.reader import BingoCardReading
from facilitator_bingo.simulator import MAX_STEPS, BingoSimulator
from facilitator_bingo.world import BingoObservation, BingoWorld

Decider = Callable[[BingoObservation], Command]


def faultless_states(world: BingoWorld) -> StateReading:
    """What a perfect camera reads: every card in view as it is, every other one occluded."""
    cards = []
    for user, card, marked in zip(world.users, world.cards, world.marked, strict=True):
        state, numbers = (user.activity_state, marked) if user.visible else (OCCLUDED, None)
        cards.append(
            BingoCardReading(material_id=card.card_id, user_activity_state=state, marked=numbers)
        )
    return StateReading(materials=tuple(cards))


def faultless_requests(world: BingoWorld) -> RequestReading:
    """What a perfect IR detector finds: the seat of every player asking for help."""
    return RequestReading(
        requests=tuple(
            AssistanceRequest(seat=u.seat, x=0.0, y=0.0)
            for u in world.users
            if u.assistance_request
        )
    )


def side_by_side(
    decide: Decider, *, seed: int, players: int, coverage: bool = False
) -> Iterator[tuple[Command, BingoObservation, str]]:
    """Run one game in the simulator and the robot's memory at once, checking every step.

    Yields each command with the observation after it (the same in both) and what was said.
    """
    simulator, memory, perception = BingoSimulator(), BingoMemory(), BingoPerception()
    expected = simulator.reset(seed=seed, players=players, coverage=coverage)
    observed = memory.start(seed=seed, players=players, coverage=coverage)
    assert observed == expected
    while not expected.done:
        command = decide(expected)
        result = simulator.apply(command)
        performance = memory.perform(observed, command)
        assert performance.speech == result.events[0].text
        assert result.events[0].kind == "speech"
        observed = memory.sense(
            performance.observation,
            perception,
            states=faultless_states(result.world),
            requests=faultless_requests(result.world),
        )
        expected = result.observation
        assert observed == expected, f"step {expected.k}: {command}"
        yield command, expected, performance.speech


@pytest.mark.parametrize(
    ("seed", "players", "coverage"),
    [(0, 2, False), (1, 4, False), (2, 6, False), (3, 4, True), (4, 6, True), (5, 1, False)],
)
def test_the_memory_builds_the_simulator_s_observation_at_every_step(
    bingo, seed: int, players: int, coverage: bool
) -> None:
    steps = list(side_by_side(bingo.instructed, seed=seed, players=players, coverage=coverage))
    behaviors = Counter(command.behavior for command, _, _ in steps)
    last = steps[-1][1]
    assert last.winner is not None and last.done
    assert behaviors[b.CALL_NUMBER] > 10 and behaviors[b.CELEBRATE] == 1
    if coverage:  # every help the robot gives, jokes told and a card brought closer
        assert set(b.HELP_BEHAVIORS) <= set(behaviors) and behaviors[b.JOKE] >= 2


def test_speech_and_goals_follow_the_command(bingo) -> None:
    memory = BingoMemory()
    observation = memory.start(seed=7, players=3)
    greeting = memory.perform(observation, Command(behavior=b.GREETING))
    assert greeting.goal is None and greeting.observation.greeted
    going = memory.perform(greeting.observation, Command(behavior=b.NAVIGATE_TO_USER, target="p3"))
    assert going.goal == NavigationGoal(kind="seat", seat=2, user="p3")
    assert going.speech == "I'm coming over, Ruth."
    assert going.observation.robot.at_user == "p3"
    back = memory.perform(going.observation, Command(behavior=b.NAVIGATE_TO_FRONT))
    assert back.goal == NavigationGoal(kind="front") and str(back.goal) == "the front of the room"
    assert back.observation.robot.at_user is None and back.observation.k == 3
    call = memory.perform(back.observation, Command(behavior=b.CALL_NUMBER))
    (number,) = call.observation.called
    assert call.speech == f"The next number is {rules.call_name(number)}."
    assert call.observation.calls_since_joke == 1
    # The robot's own part changes; what perception reads is left as it was.
    assert call.observation.users == observation.users


def test_jokes_come_round_in_turn_until_the_step_cap_stops_the_game(bingo) -> None:
    jokes = list(side_by_side(lambda _: Command(behavior=b.JOKE), seed=1, players=2))
    assert len(jokes) == MAX_STEPS and jokes[-1][1].done
    assert len({speech for _, _, speech in jokes}) > 5


def test_after_the_last_number_a_call_draws_nothing(bingo) -> None:
    def call_on(observation: BingoObservation) -> Command:
        if not observation.greeted:
            return Command(behavior=b.GREETING)
        if len(observation.called) == rules.HIGHEST and observation.k > 80:
            return Command(behavior=b.VALEDICTION)
        return Command(behavior=b.CALL_NUMBER)

    steps = list(side_by_side(call_on, seed=2, players=3))
    assert sorted(steps[-1][1].called) == list(range(1, rules.HIGHEST + 1))
    assert [s for _, _, s in steps].count("The next number is no number left.") == 5


def test_after_the_win_calls_draw_nothing_and_the_winner_stays(bingo) -> None:
    script = [b.CALL_NUMBER, b.JOKE, b.NAVIGATE_TO_FRONT, b.CALL_NUMBER, b.VALEDICTION]
    after_the_win = iter(script)

    def keep_going(observation: BingoObservation) -> Command:
        if observation.winner is None:
            return bingo.instructed(observation)
        return Command(behavior=next(after_the_win))

    steps = list(side_by_side(keep_going, seed=3, players=4))
    won = next(i for i, (_, observation, _) in enumerate(steps) if observation.winner)
    assert [command.behavior for command, _, _ in steps[won + 1 :]] == script
    assert {observation.winner for _, observation, _ in steps[won:]} == {steps[won][1].winner}
    assert {observation.called for _, observation, _ in steps[won:]} == {steps[won][1].called}


def test_a_celebration_counts_only_beside_a_card_read_as_bingo(bingo) -> None:
    memory = BingoMemory()
    observation = memory.start(seed=0, players=2)
    there = memory.perform(observation, Command(behavior=b.NAVIGATE_TO_USER, target="p1"))
    at_p1 = there.observation
    bingo_card = at_p1.user("p1").model_copy(update={"activity_state": rules.BINGO})
    shows = at_p1.model_copy(update={"users": (bingo_card, at_p1.user("p2"))})
    celebrate = Command(behavior=b.CELEBRATE, target="p1")
    assert memory.perform(shows, celebrate).observation.winner == "p1"
    assert memory.perform(at_p1, celebrate).observation.winner is None  # card not read as Bingo
    elsewhere = shows.model_copy(update={"robot": observation.robot})
    assert memory.perform(elsewhere, celebrate).observation.winner is None  # not beside p1


def test_only_the_card_of_the_player_being_helped_counts(bingo) -> None:
    memory, perception = BingoMemory(), BingoPerception()
    start = memory.start(seed=0, players=3)
    at_p2 = memory.perform(start, Command(behavior=b.NAVIGATE_TO_USER, target="p2")).observation
    every_card = StateReading(
        materials=tuple(
            BingoCardReading(
                material_id=f"card-{i}", user_activity_state=rules.CORRECTLY_MARKED, marked=()
            )
            for i in (1, 2, 3)
        )
    )
    asking = RequestReading(requests=(AssistanceRequest(seat=1, x=0, y=0),))
    seen = memory.sense(at_p2, perception, states=every_card, requests=asking)
    assert [u.activity_state for u in seen.users] == [OCCLUDED, rules.CORRECTLY_MARKED, OCCLUDED]
    assert seen.user("p2").request_since == 1
    # Beside p2, who no longer asks: the card is not looked at.
    quiet = memory.sense(seen, perception, states=every_card, requests=RequestReading())
    assert [u.activity_state for u in quiet.users] == [OCCLUDED] * 3
    # A request already waiting keeps the step it started at.
    later = memory.perform(seen, Command(behavior=b.ENCOURAGE, target="p2")).observation
    still = memory.sense(later, perception, requests=asking)
    assert still.k == 2 and still.user("p2").request_since == 1


def test_start_seats_the_players_as_the_simulator_does() -> None:
    memory, simulator = BingoMemory(), BingoSimulator()
    names = ["Iris", "Omar", "Lin"]
    assert memory.start(seed=4, players=3, names=names) == simulator.reset(
        seed=4, players=3, names=names
    )
    many = memory.start(seed=4, players=12)  # the most a game may have
    assert many == simulator.reset(seed=4, players=12)
    assert len({u.name for u in many.users}) == 12
    for players, given in ((0, None), (3, ["Iris"])):
        with pytest.raises(FacilitatorError) as robot:
            memory.start(seed=0, players=players, names=given)
        with pytest.raises(FacilitatorError) as simulated:
            simulator.reset(seed=0, players=players, names=given)
        assert str(robot.value) == str(simulated.value) and "\n" not in str(robot.value)


@pytest.mark.parametrize(
    "command",
    [
        Command(behavior="dance"),
        Command(behavior=b.JOKE, target="p1"),
        Command(behavior=b.CELEBRATE),
        Command(behavior=b.NAVIGATE_TO_USER, target="p9"),
    ],
    ids=["unknown behavior", "unexpected target", "missing target", "unknown target"],
)
def test_bad_commands_get_the_simulator_s_one_line_errors(command: Command) -> None:
    memory, simulator = BingoMemory(), BingoSimulator()
    observation = memory.start(seed=0, players=2)
    simulator.reset(seed=0, players=2)
    with pytest.raises(FacilitatorError) as robot:
        memory.perform(observation, command)
    with pytest.raises(FacilitatorError) as simulated:
        simulator.apply(command)
    assert str(robot.value) == str(simulated.value) and "\n" not in str(robot.value)


def test_a_memory_refuses_what_it_cannot_perform() -> None:
    memory = BingoMemory()
    plain = BingoSimulator().reset(seed=0, players=2)
    with pytest.raises(FacilitatorError, match="no game yet"):
        memory.perform(plain, Command(behavior=b.GREETING))
    observation = memory.start(seed=0, players=2)
    ended = memory.perform(observation, Command(behavior=b.VALEDICTION)).observation
    assert ended.done
    with pytest.raises(FacilitatorError, match="the game has ended"):
        memory.perform(ended, Command(behavior=b.GREETING))
    own = {"called", "greeted", "calls_since_joke", "winner"}
    generic = Observation.model_validate(observation.model_dump(exclude=own))
    with pytest.raises(FacilitatorError, match="needs a BingoObservation, got Observation"):
        memory.perform(generic, Command(behavior=b.GREETING))


def test_the_activity_supplies_its_memory_without_loading_opencv(bingo) -> None:
    memory = bingo.robot_memory()
    assert isinstance(memory, BingoMemory) and isinstance(memory, RobotMemory)
    code = (
        "import sys; from facilitator_bingo.memory import BingoMemory; "
        "BingoMemory().start(seed=0, players=2); "
        "assert 'cv2' not in sys.modules, 'OpenCV was imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
