"""The simulated Bingo room: camera and IR frames of a simulated game, read by the real card
reader and triangle detector, give the robot's memory the very observation the simulator has."""

from collections import Counter

import numpy as np
import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, Command, RobotState, WorldState
from facilitator.perception import RoomRenderer, StateReader
from facilitator_bingo import behaviors as b
from facilitator_bingo import rules
from facilitator_bingo.memory import BingoMemory
from facilitator_bingo.perception import BingoPerception
from facilitator_bingo.perception.photos import photograph
from facilitator_bingo.perception.room import IN_VIEW_KINDS, OUT_OF_VIEW_KINDS, BingoRoom
from facilitator_bingo.simulator import BingoSimulator, beside_location
from facilitator_bingo.world import BingoObservation, BingoWorld

#: How many more looks the robot may take at a card in view that it could not read.
RETRIES = 3


@pytest.fixture(scope="module")
def game() -> BingoWorld:
    """A four-player game 25 calls in: the players' cards carry markers."""
    simulator = BingoSimulator()
    simulator.reset(seed=5, players=4)
    for _ in range(25):
        world = simulator.apply(Command(behavior=b.CALL_NUMBER)).world
    assert any(world.marked)
    return world


def room_and_reader() -> tuple[BingoRoom, StateReader]:
    """The room of the ``game`` fixture and a reader of its cards."""
    perception = BingoPerception()
    return perception.room_renderer(players=4), perception.state_reader(seed=5)


def beside(world: BingoWorld, user_id: str, *, visible: bool = True) -> BingoWorld:
    """``world`` with the robot beside ``user_id``, whose card is or is not in view."""
    user = world.user(user_id)
    robot = RobotState(at_user=user_id, location=beside_location(user.seat, len(world.users)))
    users = tuple(
        u.model_copy(update={"visible": visible}) if u.id == user_id else u for u in world.users
    )
    return world.model_copy(update={"robot": robot, "users": users})


def test_the_perception_hooks_give_a_room_laid_out_as_the_request_detector() -> None:
    perception = BingoPerception()
    room = perception.room_renderer(players=3)
    assert isinstance(room, BingoRoom) and isinstance(room, RoomRenderer)
    assert room.seats == perception.request_detector(players=3).seats


def test_beside_a_player_the_camera_sees_their_card_as_it_is(game: BingoWorld) -> None:
    room, reader = room_and_reader()
    world = beside(game, "p2")
    user, card, marked = world.users[1], world.cards[1], world.marked[1]
    rng = np.random.default_rng(0)
    kinds = Counter()
    for _ in range(8):
        photo = room.photo(world, rng)
        assert photo is not None and photo.image.shape == (720, 1280, 3)
        (truth,) = photo.cards
        assert (truth.card_id, truth.marked) == (card.card_id, marked)
        assert truth.state == user.activity_state and truth.readable
        assert photo.kind in IN_VIEW_KINDS and photo.called == world.called
        kinds[photo.kind] += 1
        reading = reader.read(photo.image, called=world.called).material(card.card_id)
        assert reading is not None and reading.user_activity_state == user.activity_state
        assert reading.marked == marked
    assert len(kinds) > 3  # photographed in many ways


def test_a_card_held_out_of_view_is_not_readable(game: BingoWorld) -> None:
    room, reader = room_and_reader()
    world = beside(game, "p3", visible=False)
    rng = np.random.default_rng(1)
    for _ in range(5):
        photo = room.photo(world, rng)
        assert photo is not None and photo.kind in OUT_OF_VIEW_KINDS
        assert not photo.cards[0].readable and photo.cards[0].expected == OCCLUDED
        reading = reader.read(room.camera(world, rng), called=world.called).material("card-3")
        assert reading is None or not reading.readable


def test_away_from_the_players_the_camera_sees_no_card(game: BingoWorld) -> None:
    room, reader = room_and_reader()
    assert room.photo(game, np.random.default_rng(2)) is None
    frame = room.camera(game, np.random.default_rng(2))
    assert frame.shape == (720, 1280, 3) and frame.dtype == np.uint8
    assert reader.read(frame, called=game.called).materials == ()


@pytest.mark.parametrize("players", [1, 4, 6])
def test_the_ir_camera_shows_every_request_at_its_seat(players: int) -> None:
    perception = BingoPerception()
    room = perception.room_renderer(players=players)
    detector = perception.request_detector(players=players)
    simulator = BingoSimulator()
    simulator.reset(seed=players, players=players)
    world = simulator.world
    rng = np.random.default_rng(players)
    for _ in range(6):
        asking = {s for s in range(players) if rng.random() < 0.5}
        users = tuple(
            u.model_copy(update={"assistance_request": True, "request_since": 0})
            if u.seat in asking
            else u
            for u in world.users
        )
        frame = room.ir(world.model_copy(update={"users": users}), rng)
        assert detector.detect(frame).seats == asking


def test_the_reader_judges_cards_against_the_numbers_the_observation_called(
    game: BingoWorld,
) -> None:
    perception, memory = BingoPerception(), BingoMemory()
    card = game.cards[0]
    wrong = min(card.numbers - set(game.called))
    marked = sorted((card.numbers & set(game.called)) | {wrong})
    photo = photograph(np.random.default_rng(3), "plain", [(0, card, marked)], game.called)
    assert photo.cards[0].state == rules.INCORRECTLY_MARKED
    observation = memory.start(seed=5, players=4)
    reader = perception.state_reader(seed=5)
    before = observation.model_copy(update={"called": game.called})
    after = observation.model_copy(update={"called": (*game.called, wrong)})
    read = reader.read(photo.image, before).material(card.card_id)
    assert read is not None and read.user_activity_state == rules.INCORRECTLY_MARKED
    read = reader.read(photo.image, after).material(card.card_id)
    assert read is not None and read.user_activity_state != rules.INCORRECTLY_MARKED
    assert read.user_activity_state == rules.card_state(card, marked, after.called)


def test_bad_worlds_and_marks_are_refused(game: BingoWorld) -> None:
    room, rng = BingoPerception().room_renderer(players=3), np.random.default_rng(0)
    with pytest.raises(FacilitatorError, match="laid out for 3 players, the game has 4"):
        room.ir(game, rng)
    plain = WorldState.model_validate(game.model_dump(include={"k", "robot", "users", "done"}))
    with pytest.raises(FacilitatorError, match="draws a BingoWorld, got WorldState"):
        room.camera(plain, rng)
    card = game.cards[0]
    stray = min(set(range(1, 76)) - card.numbers)
    with pytest.raises(ValueError, match=f"card-1 has no {stray} to mark"):
        photograph(rng, "plain", [(0, card, [stray])], game.called)
    with pytest.raises(ValueError, match="unknown photo kind"):
        photograph(rng, "sideways", [(0, card, [])], game.called)


def only_a_card_in_view_left_unread(observed: BingoObservation, expected: BingoObservation) -> bool:
    """True when the one difference is a readable card the reader reported occluded."""
    for seen, truth in zip(observed.users, expected.users, strict=True):
        unread = seen.model_copy(update={"activity_state": truth.activity_state}) == truth
        if seen != truth and not (seen.activity_state == OCCLUDED and unread):
            return False
    return observed.model_copy(update={"users": expected.users}) == expected


def play_through_frames(bingo, *, seed: int, players: int, coverage: bool) -> Counter:
    """One game whose room the robot knows only from rendered frames; counts steps and looks.

    At every step the observation the memory builds from the frames must be the simulator's;
    a card in view that the reader could not read is looked at again (a fresh frame).
    """
    perception, memory, simulator = BingoPerception(), BingoMemory(), BingoSimulator()
    room = perception.room_renderer(players=players)
    reader = perception.state_reader(seed=seed)
    detector = perception.request_detector(players=players)
    rng = np.random.default_rng(seed)
    expected = simulator.reset(seed=seed, players=players, coverage=coverage)
    observed = memory.start(seed=seed, players=players, coverage=coverage)
    looks: Counter = Counter()
    while not expected.done:
        command = bingo.instructed(observed)
        result = simulator.apply(command)
        performance = memory.perform(observed, command)
        assert performance.speech == result.events[0].text
        expected = result.observation
        mine = performance.observation
        for _ in range(1 + RETRIES):
            states = reader.read(room.camera(result.world, rng), mine)
            requests = detector.detect(room.ir(result.world, rng))
            observed = memory.sense(mine, perception, states=states, requests=requests)
            if observed == expected:
                break
            assert only_a_card_in_view_left_unread(observed, expected), (expected.k, states)
            looks["retries"] += 1
        else:
            pytest.fail(f"step {expected.k}: a card in view stayed unread after {RETRIES} retries")
        looks["steps"] += 1
        looks["beside"] += result.world.robot.at_user is not None
    return looks


@pytest.mark.parametrize(
    ("seed", "players", "coverage"),
    [(0, 4, True), (102, 6, False)],  # in the second a card in view is read at the second look
    ids=["coverage", "random"],
)
def test_a_game_seen_through_rendered_frames_is_the_simulated_game(
    bingo, seed: int, players: int, coverage: bool
) -> None:
    looks = play_through_frames(bingo, seed=seed, players=players, coverage=coverage)
    assert looks["beside"] > 10
    # Readable cards are read at the first look nearly always (the reader's benchmark: 99 %+).
    assert looks["retries"] <= max(1, looks["beside"] // 10), looks
