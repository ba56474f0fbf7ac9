"""What the Bingo robot remembers of its own game when it runs Bingo on real sensors.

The robot draws its numbers itself, in the order the simulator calls them for the same seed,
so a simulated room and a robot sharing a seed call the same numbers. It remembers whether it
greeted, how many numbers it called since its last joke, the winner it celebrated and where its
navigation put it; perception supplies the rest (card states, assistance requests), its card
reader judging each card against the numbers this observation says were called. The
observation built here is exactly the one the simulator produces, so a policy learned in
simulation runs unchanged.

Pure bookkeeping: no camera, driver or OpenCV is touched here.
"""

from collections.abc import Sequence

from facilitator.errors import FacilitatorError
from facilitator.memory import NavigationGoal, Performance, RobotMemory
from facilitator.models import (
    OCCLUDED,
    Command,
    Observation,
    RobotState,
    UserObservation,
)
from facilitator.perception import Perception, RequestReading, StateReading
from facilitator_bingo import behaviors as b
from facilitator_bingo import rules
from facilitator_bingo.simulator import (
    FRONT,
    MAX_STEPS,
    beside_location,
    command_target,
    game_call_order,
    next_call,
    seat_location,
    seat_names,
    speech_fields,
)
from facilitator_bingo.world import BingoObservation


class BingoMemory(RobotMemory[BingoObservation]):
    """The robot's own part of a Bingo game: its calls, greeting, jokes, winner and position.

    Besides what the observation carries it keeps the game's call order and how many jokes it
    told (so the next joke is a new one); both are set afresh by :meth:`start`.
    """

    def __init__(self) -> None:
        """A memory with no game yet; :meth:`start` opens one."""
        self._order: tuple[int, ...] | None = None
        self._jokes = 0

    def start(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> BingoObservation:
        """The first observation: players seated as the simulator seats them, nothing sensed.

        ``coverage`` draws the calls of a coverage game of the same seed (one in which no card
        can win early), for a robot playing against a simulated coverage room.
        """
        seated = seat_names(players, names)
        self._order = game_call_order(seed, rules.session_cards(seed, players), coverage=coverage)
        self._jokes = 0
        users = tuple(
            UserObservation(
                id=f"p{seat + 1}",  # the simulator's player ids
                name=name,
                seat=seat,
                location=seat_location(seat, players),
                activity_state=OCCLUDED,
                assistance_request=False,
            )
            for seat, name in enumerate(seated)
        )
        return BingoObservation(k=0, robot=RobotState(), users=users)

    def perform(self, observation: BingoObservation, command: Command) -> Performance:
        """The speech, goal and the robot's own next observation for ``command``.

        The players' part is carried over unchanged: what they do in answer is for
        :meth:`sense` to read.
        """
        game = _bingo(observation)
        order = self._calls()
        if game.done:
            raise FacilitatorError("the game has ended; start a new one")
        target_id = command_target(command, game.user_ids)
        target = game.user(target_id) if target_id is not None else None
        fields = speech_fields(
            target=target.name if target else "",
            jokes_told=self._jokes,
            next_number=next_call(order, game.called),
        )
        text = b.REPERTOIRE.get(command.behavior).speech.format(**fields)
        update = self._act(game, order, command.behavior, target)
        goal, robot = _navigate(game, command.behavior, target)
        update["robot"] = robot.model_copy(update={"last_command": command})
        update["k"] = game.k + 1
        if game.k + 1 >= MAX_STEPS:
            update["done"] = True  # as the simulator stops a looping game
        return Performance(
            speech=text, fields=fields, goal=goal, observation=game.model_copy(update=update)
        )

    def _calls(self) -> tuple[int, ...]:
        if self._order is None:
            raise FacilitatorError("the robot's memory has no game yet; start one first")
        return self._order

    def _act(
        self,
        game: BingoObservation,
        order: Sequence[int],
        behavior: str,
        target: UserObservation | None,
    ) -> dict[str, object]:
        """The fields of the robot's memory ``behavior`` changes (position aside)."""
        if behavior == b.GREETING:
            return {"greeted": True}
        if behavior == b.JOKE:
            self._jokes += 1
            return {"calls_since_joke": 0}
        if behavior == b.CALL_NUMBER:
            return _call(game, order)
        if behavior == b.VALEDICTION:
            return {"done": True}
        if behavior == b.CELEBRATE and target is not None and _shows_bingo(game, target):
            return {"winner": target.id}
        return {}

    def sense(
        self,
        observation: BingoObservation,
        perception: Perception[BingoObservation],
        *,
        states: StateReading | None = None,
        requests: RequestReading | None = None,
    ) -> BingoObservation:
        """``observation`` with the readings folded in, as the simulator would show it.

        The robot looks only at the card of the player it is beside and who is asking for
        help (their request as now read); every other player's card counts as occluded, as
        in the simulator, even if the camera happened to catch it.
        """
        folded = _bingo(perception.observe(observation, states=states, requests=requests))
        helping = folded.robot.at_user
        users = tuple(
            user
            if (user.id == helping and user.assistance_request)
            else user.model_copy(update={"activity_state": OCCLUDED})
            for user in folded.users
        )
        return folded.model_copy(update={"users": users})


def _bingo(observation: Observation) -> BingoObservation:
    if not isinstance(observation, BingoObservation):
        raise FacilitatorError(
            f"the Bingo robot's memory needs a BingoObservation, got {type(observation).__name__}"
        )
    return observation


def _call(game: BingoObservation, order: Sequence[int]) -> dict[str, object]:
    """A call draws the next number, unless the game is won or every number is out."""
    number = next_call(order, game.called) if game.winner is None else None
    if number is None:
        return {}
    return {"called": (*game.called, number), "calls_since_joke": game.calls_since_joke + 1}


def _shows_bingo(game: BingoObservation, target: UserObservation) -> bool:
    """A win is the robot's to confirm: it is beside the player and reads Bingo on the card."""
    return game.robot.at_user == target.id and target.activity_state == rules.BINGO


def _navigate(
    game: BingoObservation, behavior: str, target: UserObservation | None
) -> tuple[NavigationGoal | None, RobotState]:
    """Where ``behavior`` sends the robot, and its state once there."""
    if behavior == b.NAVIGATE_TO_USER and target is not None:
        where = beside_location(target.seat, len(game.users))
        goal = NavigationGoal(kind="seat", seat=target.seat, user=target.id)
        return goal, game.robot.model_copy(update={"at_user": target.id, "location": where})
    if behavior == b.NAVIGATE_TO_FRONT:
        goal = NavigationGoal(kind="front")
        return goal, game.robot.model_copy(update={"at_user": None, "location": FRONT})
    return None, game.robot
