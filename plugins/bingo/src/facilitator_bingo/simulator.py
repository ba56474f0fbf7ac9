"""The Bingo activity simulator: the robot at the front of a room and players at a table.

Players mark the numbers the robot calls, sometimes miss one or mark one that was not called,
press their assistance button when they think they have Bingo or want help, and sometimes hold
their card out of the robot's view. The robot reads a card only while it is beside a player
who asked for help and the card is in view; otherwise that player's state is *occluded*.

The room layout, the call order, the checking of commands and the robot's speech are plain
functions here, so the robot's memory on real sensors (:mod:`facilitator_bingo.memory`) uses
the very same ones. Checking commands, counting steps and the step cap come from
:class:`facilitator.simulation.BaseSimulator`.
"""

import functools
from collections.abc import Callable, Sequence

import numpy as np

from facilitator import simulation
from facilitator.errors import FacilitatorError
from facilitator.models import (
    OCCLUDED,
    Command,
    Event,
    Point,
    RobotState,
    UserObservation,
    UserState,
    WorldState,
)
from facilitator_bingo import behaviors as b
from facilitator_bingo import rules
from facilitator_bingo.jokes import JOKES
from facilitator_bingo.players import (
    DEFAULT_NAMES,
    HIDE,
    MISS,
    PRESS,
    WRONG,
    WRONG_PICK,
    Habits,
    Player,
    new_player,
)
from facilitator_bingo.world import BingoObservation, BingoWorld

#: A game that has not ended after this many steps is stopped: a policy is looping.
MAX_STEPS = 1000
FRONT = Point(x=0.0, y=0.0)

# When each situation is staged in a coverage game (after this many numbers were called), for
# players in seat order: every help situation twice, and two requests at once at call 13 so the
# game shows a player waiting while the robot helps another.
_COVERAGE_SCHEDULE = (
    (2, "hide"), (5, "wrong"), (8, "miss"), (13, "wrong"), (13, "hide"), (21, "miss"),
)  # fmt: skip
_CAREFUL = Habits(miss=0.0, wrong=0.0, press=0.0, hide=0.0)


@functools.cache
def seat_location(seat: int, players: int) -> Point:
    """Where seat ``seat`` is: players sit in a row 3 m in front of the robot, 1 m apart."""
    return Point(x=3.0, y=round(seat - (players - 1) / 2, 2))


class BingoSimulator(simulation.BaseSimulator[Player, BingoObservation]):
    """Simulates a Bingo game; deterministic for a seed, whatever commands it is given."""

    repertoire = b.REPERTOIRE
    observation_type = BingoObservation
    max_steps = MAX_STEPS

    def __init__(self) -> None:
        self._players: list[Player] = []

    # --- set-up -----------------------------------------------------------------------------

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> BingoObservation:
        """Deal the session's cards and start a game with ``players`` players."""
        names = seat_names(players, names)
        self.start()
        self.seed = seed
        self.coverage = coverage
        self._cards = rules.session_cards(seed, players)
        self._order = game_call_order(seed, self._cards, coverage=coverage)
        self._players = [new_player(seed, seat, name) for seat, name in enumerate(names)]
        if coverage:
            for index, (after, situation) in enumerate(_COVERAGE_SCHEDULE):
                player = self._players[index % players]
                player.habits = _CAREFUL
                player.scheduled[after] = situation
            for player in self._players:
                player.habits = _CAREFUL
        self._robot = RobotState()
        self._called: list[int] = []
        self._greeted = False
        self._since_joke = 0
        self._jokes = 0
        self._winner: str | None = None
        self._farewell = False
        return self.observe()

    # --- stepping ---------------------------------------------------------------------------

    def users(self) -> list[Player]:
        """The players, in seat order."""
        return self._players

    def perform(self, command: Command, target: Player | None) -> list[Event]:
        """Change the game for ``command``: the robot moves, calls, helps or says goodbye."""
        events = self._act(command.behavior, target)
        self._robot = self._robot.model_copy(update={"last_command": command})
        return events

    def speech_fields(self, command: Command, target: Player | None) -> dict[str, str]:
        """The player's name, the joke due and the number a call would draw."""
        return speech_fields(
            target=target.name if target else "",
            jokes_told=self._jokes,
            next_number=next_call(self._order, self._called),
        )

    def _act(self, behavior: str, target: Player | None) -> list[Event]:
        beside = target is not None and self._robot.at_user == target.id
        if behavior == b.GREETING:
            self._greeted = True
        elif behavior == b.JOKE:
            self._since_joke = 0
            self._jokes += 1
        elif behavior == b.CALL_NUMBER:
            return self._call()
        elif behavior == b.NAVIGATE_TO_USER and target is not None:
            where = beside_location(target.seat, len(self._players))
            self._robot = self._robot.model_copy(update={"at_user": target.id, "location": where})
        elif behavior == b.NAVIGATE_TO_FRONT:
            self._robot = self._robot.model_copy(update={"at_user": None, "location": FRONT})
        elif behavior == b.VALEDICTION:
            self._farewell = True
            self.done = True
        elif target is not None and beside:
            return self._help(behavior, target)
        return []

    def _help(self, behavior: str, player: Player) -> list[Event]:
        card = self._cards[player.seat]
        if behavior == b.MOVE_CARD_CLOSER:
            player.visible = True
            return [
                Event(kind="player", user=player.id, text=f"{player.name} moves the card closer")
            ]
        if behavior == b.REMOVE_MARKERS:
            wrong = rules.wrong_marks(card, player.marked, self._called)
            player.marked -= wrong
            return [_player_event(player, f"removes markers from {_numbers(wrong)}")]
        if behavior == b.MARK_NUMBERS:
            missed = rules.missed(card, player.marked, self._called)
            player.marked |= missed
            return [_player_event(player, f"marks {_numbers(missed)}")]
        if behavior == b.ENCOURAGE:
            player.request_since = None
            return [_player_event(player, "smiles and carries on")]
        if (
            behavior == b.CELEBRATE
            and rules.card_state(card, player.marked, self._called) == rules.BINGO
        ):
            player.request_since = None
            self._winner = player.id
            return [Event(kind="win", user=player.id, text=f"{player.name} wins the game")]
        return []

    def _call(self) -> list[Event]:
        if self._winner is not None or len(self._called) == len(self._order):
            return self._nothing_left()
        number = self._order[len(self._called)]
        self._called.append(number)
        self._since_joke += 1
        events: list[Event] = []
        for player in self._players:
            events += self._react(player, number, len(self._called))
        return events

    def _nothing_left(self) -> list[Event]:
        # Every number is out and nobody has a line: the players who are stuck ask for help.
        if self._winner is not None:
            return []
        return [
            self._press(player, visible=True, why="has no line left to make")
            for player in self._players
            if player.request_since is None
            and rules.card_state(self._cards[player.seat], player.marked, self._called)
            != rules.BINGO
        ]

    def _react(self, player: Player, number: int, calls: int) -> list[Event]:
        """A player hears ``number``, the ``calls``-th call, and marks, slips or asks."""
        card = self._cards[player.seat]
        draw = player.draws[calls - 1]
        habits = player.habits
        situation = player.scheduled.pop(calls, None)
        events: list[Event] = []
        if situation == "miss":
            player.pending_miss = True
        if number in card.numbers:
            if player.pending_miss:
                player.pending_miss = False
                events.append(_player_event(player, f"does not hear {rules.call_name(number)}"))
                events.append(self._press(player, visible=True, why="is not sure of a number"))
            elif draw[MISS] >= habits.miss:
                player.marked.add(number)
        if situation == "wrong" or draw[WRONG] < habits.wrong:
            free = sorted(card.numbers - set(self._called) - player.marked)
            if free:
                wrong = free[int(draw[WRONG_PICK] * len(free))]
                player.marked.add(wrong)
                if situation == "wrong":
                    events.append(self._press(player, visible=True, why="is not sure of a marker"))
        if situation == "hide":
            events.append(self._press(player, visible=False, why="would like some help"))
        if player.request_since is None:
            if rules.has_line(card, player.marked):
                events.append(self._press(player, draw[HIDE] >= habits.hide, why="calls Bingo"))
            elif draw[PRESS] < habits.press:
                events.append(self._press(player, draw[HIDE] >= habits.hide, why="wants help"))
        return events

    def _press(self, player: Player, visible: bool, why: str) -> Event:
        if player.request_since is None:
            player.request_since = self.k
            player.visible = visible
        return _player_event(player, f"{why} and presses the assistance button")

    # --- state ------------------------------------------------------------------------------

    @property
    def world(self) -> BingoWorld:
        """The ground truth: every card, every marker, who asked for help and whether seen."""
        return self.snapshot()()

    def snapshot(self) -> Callable[[], BingoWorld]:
        """The world state as it is now, built into a model only when the result is called.

        A step's result builds it only if someone reads it (see StepResult).
        """
        players = len(self._players)
        cards, called = self._cards, tuple(self._called)
        users = [
            (p.id, p.name, p.seat, frozenset(p.marked), p.request_since, p.visible)
            for p in self._players
        ]
        k, robot, done, winner = self.k, self._robot, self.done, self._winner
        greeted, since_joke, jokes, farewell = (
            self._greeted,
            self._since_joke,
            self._jokes,
            self._farewell,
        )

        def build() -> BingoWorld:
            return BingoWorld(
                users=tuple(
                    UserState(
                        id=uid,
                        name=name,
                        seat=seat,
                        location=seat_location(seat, players),
                        activity_state=rules.card_state(cards[seat], marked, called),
                        assistance_request=since is not None,
                        request_since=since,
                        visible=visible,
                    )
                    for uid, name, seat, marked, since, visible in users
                ),
                marked=tuple(tuple(sorted(user[3])) for user in users),
                k=k,
                robot=robot,
                done=done,
                cards=cards,
                called=called,
                greeted=greeted,
                calls_since_joke=since_joke,
                jokes_told=jokes,
                winner=winner,
                farewell=farewell,
            )

        return build

    def sees(self, world: WorldState, user: UserState) -> bool:
        """The robot sees a card only beside a player who asked for help and shows it."""
        return world.robot.at_user == user.id and user.assistance_request and user.visible

    def observe(self) -> BingoObservation:
        """What the robot perceives: every button, and the card of the player it is helping.

        The same as the base's :meth:`Observation.from_world` of the world with :meth:`sees`
        (the tests hold the two equal), but built from the players directly: a facilitated
        step reads only the observation, and building the world's snapshot for it would
        nearly double the time of a thousand games (Scenario 3).
        """
        users = tuple(
            UserObservation(
                id=p.id,
                name=p.name,
                seat=p.seat,
                location=seat_location(p.seat, len(self._players)),
                activity_state=self._seen_state(p),
                assistance_request=p.request_since is not None,
                request_since=p.request_since,
            )
            for p in self._players
        )
        return BingoObservation(
            k=self.k,
            robot=self._robot,
            users=users,
            done=self.done,
            called=tuple(self._called),
            greeted=self._greeted,
            calls_since_joke=self._since_joke,
            winner=self._winner,
        )

    def _seen_state(self, player: Player) -> str:
        helping = self._robot.at_user == player.id and player.request_since is not None
        if not (helping and player.visible):
            return OCCLUDED
        return rules.card_state(self._cards[player.seat], player.marked, self._called)


#: A coverage game lasts at least this many calls, so that jokes come round more than once.
COVERAGE_MIN_CALLS = 30


def game_call_order(
    seed: int, cards: Sequence[rules.Card], *, coverage: bool = False
) -> tuple[int, ...]:
    """The order a game's numbers are called in, from the session's seed and its cards.

    The robot on real sensors draws its calls here too, so that players hear the numbers a
    simulated room of the same seed hears. A coverage game draws again until no card wins early.
    """
    rng = np.random.default_rng([seed, 0xCA11])
    order = rules.call_order(rng)
    for _ in range(200 if coverage else 0):
        if min(rules.first_line_call(card, order) for card in cards) >= COVERAGE_MIN_CALLS:
            break
        order = rules.call_order(rng)
    return order


def next_call(order: Sequence[int], called: Sequence[int]) -> int | None:
    """The number drawn next after ``called``, or None once every number of ``order`` is out."""
    return order[len(called)] if len(called) < len(order) else None


def seat_names(players: int, names: Sequence[str] | None) -> list[str]:
    """The players' names in seat order: ``names``, or the default ones; checked for ``players``."""
    if players < 1:
        raise FacilitatorError(f"a game needs at least 1 player, got {players}")
    if names is not None and len(names) != players:
        raise FacilitatorError(f"{len(names)} names given for {players} players")
    if names:
        return list(names)
    return [
        DEFAULT_NAMES[i] if i < len(DEFAULT_NAMES) else f"Player {i + 1}" for i in range(players)
    ]


def beside_location(seat: int, players: int) -> Point:
    """Where the robot stands when it is beside the player in ``seat``: just in front of them."""
    location = seat_location(seat, players)
    return Point(x=location.x - 0.6, y=location.y)


def command_target(command: Command, user_ids: Sequence[str]) -> str | None:
    """The id of the player ``command`` is aimed at, or None for a behavior without a target.

    Raises one clear :class:`FacilitatorError` for an unknown behavior, a target given to a
    behavior that takes none, or a missing or unknown target.
    """
    return simulation.command_target(command, b.REPERTOIRE, user_ids)


def speech_fields(*, target: str, jokes_told: int, next_number: int | None) -> dict[str, str]:
    """The values Bingo's speech and display templates are filled in with.

    ``target`` is the target player's name (or empty), ``jokes_told`` picks the joke, and
    ``next_number`` is the number a call would draw (None once every number is out).
    """
    return {
        "target": target,
        "joke": JOKES[jokes_told % len(JOKES)],
        "call": rules.call_name(next_number) if next_number is not None else "no number left",
    }


def _player_event(player: Player, text: str) -> Event:
    return Event(kind="player", user=player.id, text=f"{player.name} {text}")


def _numbers(numbers: frozenset[int] | set[int]) -> str:
    return ", ".join(rules.call_name(n) for n in sorted(numbers)) or "nothing"
