"""The Trivia activity simulator: the robot at the front of the room and teams at tables.

The robot asks a question; while it gives the teams time, each team talks it over and holds
up its answer card (A–D), sometimes so that the robot cannot read it, sometimes not before
time is up, and now and then presses its assistance button for a hint. The robot reads every
card from the front, so unlike Bingo it sees each team's state without driving over; it drives
to a team only to give the hint it asked for.

Time passes only with the "more time" behavior: each one is a turn in which teams may answer
or press their button. Everything else the robot does (hints, reminders, driving) takes no
thinking time from the teams, so a game's events depend on the seed alone. Checking
commands, counting steps and the step cap come from
:class:`facilitator.simulation.BaseSimulator`.
"""

import functools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from facilitator import simulation
from facilitator.errors import FacilitatorError
from facilitator.models import (
    OCCLUDED,
    Command,
    Event,
    Point,
    RobotState,
    UserState,
)
from facilitator_trivia import behaviors as b
from facilitator_trivia import rules
from facilitator_trivia.players import (
    DEFAULT_NAMES,
    HEEDS,
    HIDE,
    PICK,
    RIGHT,
    Habits,
    Team,
    new_team,
)
from facilitator_trivia.questions import LETTERS, Question, bank_from_environment
from facilitator_trivia.world import ANSWERED, THINKING, WAITING, TriviaObservation, TriviaWorld

#: A game that has not ended after this many steps is stopped: a policy is looping.
MAX_STEPS = 1000
FRONT = Point(x=0.0, y=0.0)

# What a coverage game stages, as (round, seat, situation): two teams asking for a hint at
# once (one waits while the robot helps the other), right and wrong answers, an unreadable
# card, a team too slow that answers when told time is up (once with a card the robot cannot
# read) and one that never answers.
_COVERAGE_SCHEDULE = (
    (0, 0, "hint"), (0, 1, "hint"), (0, 2, "wrong"),
    (1, 1, "hide"), (1, 2, "slow"), (1, 0, "right"),
    (2, 3, "silent"), (2, 0, "wrong"), (3, 1, "slow_hide"),
)  # fmt: skip
_CAREFUL = Habits(skill=0.6, slow=0.0, press=0.0, hide=0.0, heed=1.0)
#: How much a hint raises a team's chance of a right answer.
HINT_BONUS = 0.3


@functools.cache
def seat_location(seat: int, players: int) -> Point:
    """Where a team's table is: in a row 3 m in front of the robot, 1.5 m apart."""
    return Point(x=3.0, y=round(1.5 * (seat - (players - 1) / 2), 2))


def beside_location(seat: int, players: int) -> Point:
    """Where the robot stands beside the team in ``seat``: just in front of its table."""
    location = seat_location(seat, players)
    return Point(x=location.x - 0.6, y=location.y)


def seat_names(players: int, names: Sequence[str] | None) -> list[str]:
    """The teams' names in seat order: ``names``, or the default ones; checked for ``players``."""
    if players < 1:
        raise FacilitatorError(f"a game needs at least 1 team, got {players}")
    if names is not None and len(names) != players:
        raise FacilitatorError(f"{len(names)} names given for {players} teams")
    if names:
        return list(names)
    return [DEFAULT_NAMES[i] if i < len(DEFAULT_NAMES) else f"Team {i + 1}" for i in range(players)]


def game_questions(
    seed: int, bank: Sequence[Question], *, coverage: bool = False
) -> tuple[Question, ...]:
    """The questions of a game, from its seed; a coverage game opens with one that has a fact."""
    picked = rules.choose_questions(np.random.default_rng([seed, 0x9E57]), bank)
    if coverage and not any(q.fact for q in picked[:1]):
        with_fact = next((q for q in bank if q.fact and q not in picked), None)
        if with_fact is not None:
            picked = (with_fact, *picked[1:])
    return picked


class TriviaSimulator(simulation.BaseSimulator[Team, TriviaObservation]):
    """Simulates a team Trivia game; deterministic for a seed, whatever commands it is given."""

    repertoire = b.REPERTOIRE
    max_steps = MAX_STEPS

    def __init__(self, bank: Sequence[Question] | None = None) -> None:
        """A simulator asking questions from ``bank`` (default: the environment's bank)."""
        self._bank = tuple(bank) if bank is not None else None
        self._teams: list[Team] = []

    # --- set-up -----------------------------------------------------------------------------

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> TriviaObservation:
        """Draw the game's questions and teams and start a game with ``players`` teams."""
        names = seat_names(players, names)
        if self._bank is None:
            self._bank = bank_from_environment()
        self.start()
        self.seed, self.coverage = seed, coverage
        self._questions = game_questions(seed, self._bank, coverage=coverage)
        self._teams = [new_team(seed, seat, name) for seat, name in enumerate(names)]
        if coverage:
            for team in self._teams:
                team.habits = _CAREFUL
            for round_index, seat, situation in _COVERAGE_SCHEDULE:
                self._teams[seat % players].scheduled[round_index] = situation
        self._robot = RobotState()
        self._greeted = self._explained = False
        self._asked = 0
        self._open = False
        self._turn = 0
        self._correct: str | None = None
        self._feedback: list[str] = []
        self._scores = [0] * players
        self._score_announced = False
        self._fact_told = False
        self._hints = self._facts = 0
        self._closed = False
        return self.observe()

    @property
    def question(self) -> Question | None:
        """The question asked last, or None before the first."""
        return self._questions[self._asked - 1] if self._asked else None

    # --- stepping ---------------------------------------------------------------------------

    def users(self) -> list[Team]:
        """The teams, in seat order."""
        return self._teams

    def speech_fields(self, command: Command, target: Team | None) -> dict[str, str]:
        """Everything Trivia's templates name, for the question a command would be about."""
        asking = command.behavior == b.ASK_QUESTION and self._can_ask()
        number = self._asked + 1 if asking else max(self._asked, 1)
        question = self._questions[number - 1]
        names = [t.name for t in self._teams]
        return {
            "target": target.name if target else "",
            "round": str(number),
            "rounds": str(len(self._questions)),
            "question": question.question,
            "options": spoken_options(question),
            "hint": question.hint,
            "answer": question.answer_text,
            "fact": question.fact or "every question has a story.",
            "scores": rules.score_line(names, self._scores),
            "leader": rules.leader_line(names, self._scores),
            "letter": (target.card or "") if target else "",
        }

    def perform(self, command: Command, target: Team | None) -> list[Event]:
        """Change the game for ``command``: the robot asks, waits, helps, judges or closes."""
        events = self._act(command.behavior, target)
        self._robot = self._robot.model_copy(update={"last_command": command})
        return events

    def _act(self, behavior: str, target: Team | None) -> list[Event]:
        handlers: dict[str, Callable[[Team | None], list[Event]]] = {
            b.GREETING: self._greet,
            b.EXPLAIN_RULES: self._explain,
            b.ASK_QUESTION: self._ask,
            b.GIVE_TIME: self._give_time,
            b.GIVE_HINT: self._hint,
            b.REMIND_TEAM: self._remind,
            b.ASK_SHOW_CARD: self._show_card,
            b.REVEAL_ANSWER: self._reveal,
            b.PRAISE_TEAM: self._feedback_to,
            b.CONSOLE_TEAM: self._feedback_to,
            b.ANNOUNCE_SCORE: self._announce,
            b.FUN_FACT: self._fun_fact,
            b.NAVIGATE_TO_TEAM: self._drive_to,
            b.NAVIGATE_TO_FRONT: self._drive_back,
            b.CLOSE_GAME: self._close,
        }
        return handlers[behavior](target)

    def _greet(self, _: Team | None) -> list[Event]:
        self._greeted = True
        return []

    def _explain(self, _: Team | None) -> list[Event]:
        self._explained = True
        return []

    def _can_ask(self) -> bool:
        return not self._open and self._asked < len(self._questions)

    def _ask(self, _: Team | None) -> list[Event]:
        if not self._can_ask():
            return []  # a question is open, or none is left: nothing to ask
        self._asked += 1
        self._open, self._turn, self._correct = True, 0, None
        self._feedback, self._score_announced, self._fact_told = [], False, False
        for team in self._teams:
            team.new_round()
        return []

    def _give_time(self, _: Team | None) -> list[Event]:
        if not self._open or self._turn >= rules.ANSWER_TURNS:
            return []
        self._turn += 1
        round_index = self._asked - 1
        thinking = [t for t in self._teams if t.card is None and t.request_since is None]
        pressing = [t for t in thinking if not t.hinted and t.press_turn(round_index) == self._turn]
        events: list[Event] = []
        for team in thinking:
            if team not in pressing and (
                team.hinted or self._turn >= team.answer_turn(round_index)
            ):
                events += self._hold_up(team)
        # A team does not press for a hint in a turn in which the robot must first ask another
        # to show its card: it thinks on instead (so a game never needs both at once).
        if all(t.readable for t in self._teams):
            for team in pressing:
                team.request_since = self.k
                events.append(
                    _team_event(team, "would like a hint and presses the assistance button")
                )
        return events

    def _hold_up(self, team: Team) -> list[Event]:
        round_index = self._asked - 1
        draw = team.draws[round_index]
        question = self._questions[round_index]
        situation = team.scheduled.get(round_index)
        skill = team.habits.skill + (HINT_BONUS if team.hinted else 0.0)
        right = situation in ("hint", "right") or (situation != "wrong" and draw[RIGHT] < skill)
        team.card = question.answer if right else rules.wrong_letter(question.answer, draw[PICK])
        team.readable = not (situation in ("hide", "slow_hide") or draw[HIDE] < team.habits.hide)
        how = "" if team.readable else ", but the robot cannot read it"
        return [_team_event(team, f"holds up card {team.card}{how}")]

    def _beside(self, team: Team | None) -> bool:
        return team is not None and self._robot.at_user == team.id

    def _hint(self, team: Team | None) -> list[Event]:
        if team is None or not self._beside(team) or team.request_since is None:
            return []
        team.request_since, team.hinted = None, True
        self._hints += 1
        return [_team_event(team, "talks the hint over")]

    def _remind(self, team: Team | None) -> list[Event]:
        if team is None or not self._open or team.card is not None or team.reminded:
            return []
        team.reminded = True
        round_index = self._asked - 1
        heeds = team.draws[round_index][HEEDS] < team.habits.heed
        if team.scheduled.get(round_index) == "silent" or not heeds:
            return [_team_event(team, "cannot agree on an answer")]
        return self._hold_up(team)

    def _show_card(self, team: Team | None) -> list[Event]:
        if team is None or team.card is None or team.readable:
            return []
        team.readable = True
        return [_team_event(team, "holds the card up clearly")]

    def _reveal(self, _: Team | None) -> list[Event]:
        question = self.question
        if not self._open or question is None:
            return []
        self._open, self._correct = False, question.answer
        for team in self._teams:
            team.request_since = None  # a hint is no use once the answer is out
        seen = [t.card if t.readable else None for t in self._teams]
        self._scores = list(rules.award(self._scores, seen, question.answer))
        return []

    def _feedback_to(self, team: Team | None) -> list[Event]:
        if team is None or self._correct is None or team.id in self._feedback:
            return []
        self._feedback.append(team.id)
        return [_team_event(team, "smiles")]

    def _announce(self, _: Team | None) -> list[Event]:
        if self._correct is not None:
            self._score_announced = True
        return []

    def _fun_fact(self, _: Team | None) -> list[Event]:
        if self._correct is not None and not self._fact_told:
            self._fact_told = True
            self._facts += 1
        return []

    def _drive_to(self, team: Team | None) -> list[Event]:
        assert team is not None  # checked by the base: the behavior takes a target
        where = beside_location(team.seat, len(self._teams))
        self._robot = self._robot.model_copy(update={"at_user": team.id, "location": where})
        return []

    def _drive_back(self, _: Team | None) -> list[Event]:
        self._robot = self._robot.model_copy(update={"at_user": None, "location": FRONT})
        return []

    def _close(self, _: Team | None) -> list[Event]:
        self._closed = True
        self.done = True
        return []

    # --- state ------------------------------------------------------------------------------

    def _seen_state(self, team: Team) -> str:
        if team.card is None:
            return THINKING if self._open else WAITING
        return ANSWERED if team.readable else OCCLUDED

    @property
    def world(self) -> TriviaWorld:
        """The ground truth: every card as held, and whether the robot can read it."""
        return self.snapshot()()

    def snapshot(self) -> Callable[[], TriviaWorld]:
        """The world state as it is now, built into a model only when the result is called."""
        players = len(self._teams)
        teams = [
            (t.id, t.name, t.seat, self._seen_state(t), t.request_since, t.readable, t.card)
            for t in self._teams
        ]
        # Copied now, so that a later step cannot change the snapshot before it is built.
        fields: dict[str, Any] = {
            "k": self.k,
            "robot": self._robot,
            "done": self.done,
            "questions": self._questions,
            "greeted": self._greeted,
            "rules_explained": self._explained,
            "asked": self._asked,
            "question_open": self._open,
            "time_left": rules.ANSWER_TURNS - self._turn if self._open else 0,
            "correct": self._correct,
            "scores": tuple(self._scores),
            "hints_given": self._hints,
            "facts_told": self._facts,
            "closed": self._closed,
        }

        def build() -> TriviaWorld:
            return TriviaWorld(
                users=tuple(
                    UserState(
                        id=uid,
                        name=name,
                        seat=seat,
                        location=seat_location(seat, players),
                        activity_state=state,
                        assistance_request=since is not None,
                        request_since=since,
                        visible=readable,
                    )
                    for uid, name, seat, state, since, readable, _ in teams
                ),
                cards=tuple(t[6] for t in teams),
                readable=tuple(t[5] for t in teams),
                **fields,
            )

        return build

    def observe(self) -> TriviaObservation:
        """What the robot perceives: every team's card from the front, and every button."""
        question = self.question
        # A fun fact is told between rounds, so not after the last question.
        fact_due = (
            question is not None
            and question.fact is not None
            and self._asked < len(self._questions)
            and self._score_announced
            and not self._fact_told
        )
        # Every card is seen from the front: the world's team state is already what the reader
        # reports (an unreadable card is occluded there), so every team counts as seen.
        return TriviaObservation.from_world(
            self.world,
            seen=lambda _: True,
            rounds=len(self._questions),
            question=question.question if question else "",
            options=question.options if question else (),
            answers=tuple(t.card if t.readable else None for t in self._teams),
            reminded=tuple(t.id for t in self._teams if t.reminded),
            feedback=tuple(self._feedback),
            score_announced=self._score_announced,
            fact_pending=fact_due,
        )


def spoken_options(question: Question) -> str:
    """The four options as the robot reads them: "A, Six; B, Eight; C, Ten; or D, Twelve"."""
    parts = [f"{letter}, {text}" for letter, text in zip(LETTERS, question.options, strict=True)]
    return "; ".join(parts[:-1]) + "; or " + parts[-1]


def command_target(command: Command, user_ids: Sequence[str]) -> str | None:
    """The id of the team ``command`` is aimed at, or None; one clear error otherwise."""
    return simulation.command_target(command, b.REPERTOIRE, user_ids)


def _team_event(team: Team, text: str) -> Event:
    return Event(kind="player", user=team.id, text=f"{team.name} {text}")
