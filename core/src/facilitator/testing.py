"""Conformance checks for activity plugins, in the spirit of Gymnasium's ``check_env``.

:func:`check_activity` plays whole games with the activity's own instructed rules and checks
everything the rest of the system relies on: the repertoire, determinism of the simulator,
commands that name real behaviors and users, observations the extractor can turn into
features and a trajectory file can hold, labels that are rows of Table I, and games that end.
It reports every problem it finds at once, so a plugin author sees the whole list.
"""

import math
import numbers
import re
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from facilitator.activity import Activity, Simulator, StateLabel, StepResult, TableRow
from facilitator.errors import FacilitatorError
from facilitator.features import FeatureSpec, StateExtractor
from facilitator.interaction import Episode
from facilitator.jsonio import describe_validation_error
from facilitator.limits import MAX_PLAYERS
from facilitator.models import Command, Observation, Repertoire, WorldState

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


class ActivityCheckError(FacilitatorError):
    """An activity does not fulfil the contract; ``problems`` lists every failed check."""

    def __init__(self, activity: str, problems: Sequence[str]) -> None:
        """Collect ``problems`` found in the activity called ``activity``."""
        self.activity = activity
        self.problems = tuple(problems)
        count = len(self.problems)
        lines = "\n".join(f"  - {problem}" for problem in self.problems)
        super().__init__(
            f"activity {activity!r} fails {count} check{'s' if count != 1 else ''}:\n{lines}"
        )


class _Problems:
    """Problems in the order found; the same kind of problem is told once, with a count."""

    def __init__(self) -> None:
        self._first: dict[str, str] = {}
        self._count: dict[str, int] = {}

    def add(self, kind: str, message: str) -> None:
        if kind not in self._first:
            self._first[kind] = message
        self._count[kind] = self._count.get(kind, 0) + 1

    def raised(self, kind: str, where: str, call: str, exc: Exception) -> None:
        self.add(f"raised:{call}", f"{where}: {call} raised {type(exc).__name__}: {exc}")

    def messages(self) -> list[str]:
        out = []
        for kind, message in self._first.items():
            more = self._count[kind] - 1
            out.append(message + (f" (and {more} more like it)" if more else ""))
        return out


@dataclass
class _Game:
    """One game played with the instructed rules."""

    where: str
    observations: list[Observation] = field(default_factory=list)
    worlds: list[WorldState] = field(default_factory=list)
    commands: list[Command] = field(default_factory=list)
    rows: set[TableRow] = field(default_factory=set)
    ended: bool = False
    broke: bool = False


@dataclass
class _Context:
    """What every game of one check shares."""

    activity: Activity
    problems: _Problems
    repertoire: Repertoire | None
    extractor: StateExtractor | None
    rows: frozenset[TableRow]
    max_steps: int


def check_activity(
    activity: Activity, *, seed: int = 0, games: int = 3, max_steps: int = 1000
) -> None:
    """Check ``activity`` against the activity contract; raise if anything is wrong.

    Plays ``games`` ordinary games and ``games`` coverage games from ``seed`` on, replays the
    first to check determinism, and plays one game with 1 player and one with ``max_players``;
    a game must end within ``max_steps`` commands. Raises :class:`ActivityCheckError` listing
    every problem.
    """
    problems = _Problems()
    name = str(getattr(activity, "name", "?"))
    _check_identity(activity, problems)
    repertoire = _check_repertoire(activity, problems)
    extractor = _check_extractor(activity, problems)
    rows = _check_rows(activity, repertoire, problems)
    context = _Context(activity, problems, repertoire, extractor, rows, max_steps)
    if isinstance(activity.observation_type, type) and issubclass(
        activity.observation_type, Observation
    ):
        _check_games(context, seed=seed, games=max(games, 1))
    _check_materials(activity, problems, seed=seed)
    if problems.messages():
        raise ActivityCheckError(name, problems.messages())


def _check_materials(activity: Activity, problems: _Problems, *, seed: int) -> None:
    """An activity's printed materials are all files it recognises as its own.

    ``facilitator materials`` refuses a folder holding what ``materials_in`` lists, and with
    ``--force`` deletes it; a written file missing from that list would be left behind, to be
    taken for the next session's.
    """
    hooks = activity.perception()
    if hooks is None:
        return
    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        try:
            written = hooks.render_materials(folder, seed=seed, players=activity.default_players)
            known = set(hooks.materials_in(folder))
        except Exception as exc:  # the check reports any failure, as a problem
            problems.raised("materials", "printed materials", "render_materials", exc)
            return
        every = {path for path in folder.rglob("*") if path.is_file()}
        missing = sorted(p.name for p in every | set(written) if p not in known)
        if missing:
            problems.add(
                "materials",
                "materials_in does not list materials that render_materials writes: "
                + ", ".join(missing),
            )


# --- what the activity declares --------------------------------------------------------------


def _check_identity(activity: Activity, problems: _Problems) -> None:
    name = getattr(activity, "name", None)
    if not isinstance(name, str) or not _NAME.match(name):
        problems.add("name", f"name {name!r} must be lower-case letters, digits and _")
    title = getattr(activity, "title", None)
    if not isinstance(title, str) or not title.strip():
        problems.add("title", f"title {title!r} must be a non-empty string")
    try:
        version = activity.version
        if not isinstance(version, str) or not version.strip():
            problems.add("version", f"version {version!r} must be a non-empty string")
    except Exception as exc:
        problems.raised("version", "activity", "version", exc)
    obs_type = getattr(activity, "observation_type", None)
    if not (isinstance(obs_type, type) and issubclass(obs_type, Observation)):
        problems.add("observation_type", f"observation_type {obs_type!r} is no Observation class")
    players = getattr(activity, "default_players", None)
    most = getattr(activity, "max_players", None)
    if not isinstance(most, int) or not 1 <= most <= MAX_PLAYERS:
        problems.add(
            "max_players", f"max_players {most!r} must be a whole number 1 to {MAX_PLAYERS}"
        )
    elif not isinstance(players, int) or not 1 <= players <= most:
        problems.add(
            "default_players", f"default_players {players!r} must be a whole number 1 to {most}"
        )


def _check_repertoire(activity: Activity, problems: _Problems) -> Repertoire | None:
    try:
        repertoire = activity.repertoire()
    except Exception as exc:
        problems.raised("repertoire", "activity", "repertoire()", exc)
        return None
    if not isinstance(repertoire, Repertoire):
        problems.add("repertoire", f"repertoire() returned {type(repertoire).__name__}")
        return None
    try:
        # Validating the dumped data again catches a repertoire built without validation.
        Repertoire.model_validate(repertoire.model_dump())
    except ValidationError as exc:
        problems.add(
            "repertoire", f"repertoire does not validate: {describe_validation_error(exc)}"
        )
    for behavior in repertoire.behaviors:
        if not behavior.phrases or not all(p.strip() for p in behavior.phrases):
            problems.add(
                f"phrases:{behavior.name}",
                f"behavior {behavior.name!r} needs at least one phrase and no empty ones",
            )
    return repertoire


def _check_extractor(activity: Activity, problems: _Problems) -> StateExtractor | None:
    try:
        extractor = activity.extractor()
        specs = {"features": tuple(extractor.features), "user_features": extractor.user_features}
    except Exception as exc:
        problems.raised("extractor", "activity", "extractor()", exc)
        return None
    for attribute, features in specs.items():
        if not all(isinstance(spec, FeatureSpec) for spec in features):
            problems.add(attribute, f"extractor {attribute} must all be FeatureSpec")
            return None
        names = [spec.name for spec in features]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            problems.add(
                f"unique:{attribute}",
                f"extractor {attribute} names must be unique, repeated: {', '.join(repeated)}",
            )
    return extractor


def _check_rows(
    activity: Activity, repertoire: Repertoire | None, problems: _Problems
) -> frozenset[TableRow]:
    try:
        rows = tuple(activity.table_rows())
    except Exception as exc:
        problems.raised("table_rows", "activity", "table_rows()", exc)
        return frozenset()
    if not rows or not all(isinstance(row, TableRow) for row in rows):
        problems.add("table_rows", "table_rows() must return one or more TableRow")
        return frozenset()
    behaviors: dict[StateLabel, str] = {}
    for row in rows:
        if repertoire is not None and row.expected_behavior not in repertoire.names:
            problems.add(
                "row_behavior",
                f"table row {_row_text(row)} expects {row.expected_behavior!r}, which is no "
                "behavior of the repertoire",
            )
        other = behaviors.setdefault(row.label, row.expected_behavior)
        if other != row.expected_behavior:
            problems.add(
                "row_clash",
                f"table rows give one situation two behaviors: {_label_text(row.label)} → "
                f"{other!r} and {row.expected_behavior!r}",
            )
    return frozenset(rows)


def _players(count: int) -> str:
    return f"{count} player{'s' if count != 1 else ''}"


def _label_text(label: StateLabel) -> str:
    return f"({label.activity_state}, {label.assistance_request}, {label.user_activity_state})"


def _row_text(row: TableRow) -> str:
    return f"{_label_text(row.label)} → {row.expected_behavior}"


# --- games ----------------------------------------------------------------------------------


def _check_games(context: _Context, *, seed: int, games: int) -> None:
    activity, problems = context.activity, context.problems
    players = activity.default_players if isinstance(activity.default_players, int) else 4
    seeds = range(seed, seed + max(games, 2))
    try:
        simulator = activity.simulator()
    except Exception as exc:
        problems.raised("simulator", "activity", "simulator()", exc)
        return
    played = [_play(context, simulator, seed=s, players=players) for s in seeds]
    again = _play(context, simulator, seed=seed, players=players, where_suffix=", played again")
    if not played[0].broke and not again.broke:
        _compare_replay(played[0], again, problems)
    _compare_seeds([g for g in played if not g.broke], problems)
    for s in seeds[:games]:
        game = _play(context, activity.simulator(), seed=s, players=players, coverage=True)
        missing = context.rows - game.rows
        if not game.broke and missing:
            problems.add(
                "coverage",
                f"{game.where}: never reached table rows "
                + "; ".join(sorted(_row_text(row) for row in missing)),
            )
    # The smallest and the largest game the activity allows, as staff may set them up.
    most = activity.max_players if isinstance(activity.max_players, int) else MAX_PLAYERS
    for count in (1, most):
        _play(context, activity.simulator(), seed=seed, players=count)


def _play(
    context: _Context,
    simulator: Simulator,
    *,
    seed: int,
    players: int,
    coverage: bool = False,
    where_suffix: str = "",
) -> _Game:
    """Play one game to its end with ``activity.instructed``, checking every step."""
    activity, problems = context.activity, context.problems
    kind = "coverage game" if coverage else "game"
    game = _Game(where=f"{kind} seed {seed}, {_players(players)}{where_suffix}")
    call = f"reset(seed={seed}, players={players}{', coverage=True' if coverage else ''})"
    try:
        episode = Episode.simulated(
            activity, seed=seed, players=players, coverage=coverage, simulator=simulator
        )
        observation, world = episode.observation, simulator.world
    except Exception as exc:
        problems.raised("reset", game.where, call, exc)
        game.broke = True
        return game
    if not isinstance(observation, activity.observation_type):
        problems.add(
            "reset_type",
            f"{game.where}: {call} returned {type(observation).__name__}, not "
            f"{activity.observation_type.__name__}",
        )
        game.broke = True
        return game

    def decide(observation: Observation) -> Command:
        where = f"{game.where}, step {len(game.commands)}"
        try:
            command = activity.instructed(observation)
        except Exception as exc:
            problems.raised("instructed", where, "instructed(observation)", exc)
            raise _Broken from None
        _check_command(context, observation, command, where, game)
        game.commands.append(command)
        return command

    turns = episode.play(decide, max_steps=context.max_steps)
    while True:
        game.observations.append(observation)
        game.worlds.append(world)
        where = f"{game.where}, step {len(game.commands)}"
        if not _check_observation(context, observation, world, players, where):
            game.broke = True
            return game
        if world.done:
            game.ended = True
            return game
        try:
            turn = next(turns, None)
        except _Broken:
            game.broke = True
            return game
        except Exception as exc:
            problems.raised("apply", where, f"apply({game.commands[-1]})", exc)
            game.broke = True
            return game
        if turn is None:
            if episode.capped:
                problems.add(
                    "endless",
                    f"{game.where}: the game did not end within {context.max_steps} steps",
                )
            return game  # otherwise the observation said done when the world did not
        if not _check_result(context, simulator, turn.outcome, where):
            game.broke = True
            return game
        assert isinstance(turn.outcome, StepResult)
        observation, world = turn.outcome.observation, turn.outcome.world


class _Broken(Exception):
    """The game cannot go on; the problem is already reported."""


def _check_observation(
    context: _Context, observation: Observation, world: WorldState, players: int, where: str
) -> bool:
    """Checks of one observation; False when the game cannot go on."""
    problems, obs_type = context.problems, context.activity.observation_type
    if not isinstance(world, WorldState):
        problems.add("world_type", f"{where}: the world state is a {type(world).__name__}")
        return False
    if len(observation.users) != players or len(world.users) != players:
        problems.add(
            f"players:{players}",
            f"{where}: asked for {_players(players)}, the observation has "
            f"{len(observation.users)} users and the world state has {len(world.users)}",
        )
    ids = observation.user_ids
    if len(set(ids)) != len(ids):
        problems.add("user_ids", f"{where}: user ids repeat: {', '.join(ids)}")
    if observation.done != world.done:
        problems.add(
            "done",
            f"{where}: the observation says done={observation.done}, the world state "
            f"done={world.done}",
        )
    try:
        again = obs_type.model_validate_json(observation.model_dump_json())
        if again != observation:
            problems.add("json", f"{where}: the observation changes on a JSON round trip")
    except ValidationError as exc:
        problems.add(
            "json",
            f"{where}: the observation does not survive JSON: {describe_validation_error(exc)}",
        )
    if context.extractor is not None:
        _check_features(context, observation, where)
    return True


def _check_features(context: _Context, observation: Observation, where: str) -> None:
    extractor, problems = context.extractor, context.problems
    assert extractor is not None
    try:
        values = extractor.extract(observation)
    except Exception as exc:
        problems.raised("extract", where, "extract(observation)", exc)
        return
    _check_vector(problems, "extract", values, len(extractor.features), where)
    for user in observation.users:
        try:
            values = extractor.extract_user(observation, user)
        except Exception as exc:
            problems.raised("extract_user", where, f"extract_user(observation, {user.id})", exc)
            return
        _check_vector(problems, "extract_user", values, len(extractor.user_features), where)


def _check_vector(problems: _Problems, call: str, values: object, size: int, where: str) -> None:
    if not isinstance(values, Iterable):
        problems.add(f"{call}:type", f"{where}: {call} returned {type(values).__name__}")
        return
    values = list(values)
    if len(values) != size:
        problems.add(
            f"{call}:size",
            f"{where}: {call} gave {len(values)} values for {size} declared features",
        )
    wrong = [v for v in values if not _is_number(v)]
    if wrong:
        shown = ", ".join(repr(v) for v in wrong[:3]) + (", …" if len(wrong) > 3 else "")
        problems.add(f"{call}:float", f"{where}: {call} gave values that are not floats: {shown}")


def _is_number(value: object) -> bool:
    """A real number (NaN included) that is not a bool; infinities are not feature values."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    return not math.isinf(float(value))


def _check_command(
    context: _Context, observation: Observation, command: object, where: str, game: _Game
) -> None:
    problems, repertoire = context.problems, context.repertoire
    if not isinstance(command, Command):
        problems.add("command_type", f"{where}: instructed returned {type(command).__name__}")
        return
    if repertoire is None:
        return
    if command.behavior not in repertoire.names:
        problems.add(
            "command_behavior",
            f"{where}: instructed command {command.behavior!r} is no behavior of the repertoire",
        )
        return
    wants_user = repertoire.get(command.behavior).target == "user"
    if wants_user and command.target not in observation.user_ids:
        problems.add(
            "command_target",
            f"{where}: {command.behavior!r} is aimed at a user, but target {command.target!r} "
            f"is none of the users {', '.join(observation.user_ids)}",
        )
    if not wants_user and command.target is not None:
        problems.add(
            "command_untargeted",
            f"{where}: {command.behavior!r} takes no target, but was given {command.target!r}",
        )
    try:
        label = context.activity.label(observation)
    except Exception as exc:
        problems.raised("label", where, "label(observation)", exc)
        return
    if not isinstance(label, StateLabel):
        problems.add("label_type", f"{where}: label returned {type(label).__name__}")
        return
    row = TableRow(label=label, expected_behavior=command.behavior)
    if context.rows and row not in context.rows:
        problems.add(
            "label_row", f"{where}: the situation and command {_row_text(row)} is no table row"
        )
    game.rows.add(row)


def _check_result(context: _Context, simulator: Simulator, result: object, where: str) -> bool:
    problems, obs_type = context.problems, context.activity.observation_type
    if not isinstance(result, StepResult):
        problems.add("apply_type", f"{where}: apply returned {type(result).__name__}")
        return False
    if not isinstance(result.observation, obs_type):
        problems.add(
            "apply_observation",
            f"{where}: apply gave a {type(result.observation).__name__}, not {obs_type.__name__}",
        )
        return False
    try:
        if result.world != simulator.world or result.observation != simulator.observe():
            problems.add(
                "apply_state",
                f"{where}: apply's world state and observation differ from world and observe()",
            )
    except Exception as exc:
        problems.raised("observe", where, "observe()", exc)
    return True


def _compare_replay(first: _Game, again: _Game, problems: _Problems) -> None:
    """The same seed must give the same game, step for step."""
    pairs = (
        ("world states", first.worlds, again.worlds),
        ("observations", first.observations, again.observations),
        ("commands", first.commands, again.commands),
    )
    for what, a, b in pairs:
        step = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), None)
        if step is None and len(a) != len(b):
            step = min(len(a), len(b))
        if step is not None:
            problems.add(
                "determinism",
                f"{first.where}: the same seed gave a different game when reset again "
                f"({what} differ from step {step}); draw all randomness from the seed",
            )
            return


def _compare_seeds(played: list[_Game], problems: _Problems) -> None:
    """Different seeds must give different games."""
    for i, a in enumerate(played):
        for b in played[i + 1 :]:
            if a.worlds == b.worlds:
                problems.add(
                    "seeds",
                    f"{a.where} and {b.where} are the same game; the seed must change it",
                )
