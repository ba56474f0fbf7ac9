"""What a robot backend is, how one is made, and how a session runs on it.

A robot backend is a source and backend of the one episode runner
(:mod:`facilitator.interaction`) that also halts on demand. Plugins register factories
through ``facilitator_register_robot_backends``; ``facilitator run`` picks one by name and
hands it :class:`RobotSettings`. The simulator is built in as ``simulator``.

:func:`run_session` is the supervised loop: each decision may be overridden by staff or, when
the policy is unsure, held for their confirmation; every step is recorded before it is
performed, overrides marked, so a session on the robot is also a demonstration to learn from.
"""

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from facilitator.activity import Activity
from facilitator.interaction import (
    Choice,
    Episode,
    InteractionSystem,
    Outcome,
    SimulatedRobot,
    StepRecord,
)
from facilitator.models import Behavior, Command, Observation, TrajectoryHeader
from facilitator.policy import Decision, Policy
from facilitator.supervision import SessionStopped, Supervisor

if TYPE_CHECKING:
    from facilitator.recording import TrajectoryWriter


@dataclass(frozen=True)
class RobotSettings:
    """Everything a backend factory needs to build a robot for one session.

    ``room`` is the room file (seat poses); ``simulated_room`` asks for the
    hardware-in-the-loop room, in which the simulator plays the players and renders what the
    cameras would see. ``folder`` holds what the session writes besides its trajectory (the
    voice's WAV files in a simulated room). ``seats`` is the IR camera's seat calibration
    (see ``facilitator perceive --ir --seats``).
    """

    activity: Activity
    players: int
    supervisor: Supervisor
    seed: int = 0
    room: Path | None = None
    simulated_room: bool = False
    folder: Path | None = None
    mute: bool = False
    drive: bool = True
    camera: str | None = None
    ir_camera: str | None = None
    seats: Path | None = None
    ask: Callable[[str], bool] | None = None
    options: dict[str, str] = field(default_factory=dict)


class Robot(Protocol):
    """A robot the episode runner can drive: it opens games, performs commands and halts."""

    name: str

    def reset(
        self,
        *,
        seed: int,
        players: int,
        names: Sequence[str] | None = None,
        coverage: bool = False,
    ) -> Observation:
        """Open a game and return the first observation, as the robot senses it."""
        ...

    def perform(self, command: Command, behavior: Behavior) -> Outcome:
        """Carry out ``command`` and sense the room afterwards."""
        ...

    def truth(self) -> Observation | None:
        """What perfect sensors would show now: only a simulated room knows; else None."""
        ...

    def close(self) -> None:
        """Release drivers and devices."""
        ...


#: Builds a robot for a session; registered by name through the plugin host.
RobotFactory = Callable[[RobotSettings], Robot]


class SimulatorRobot(SimulatedRobot):
    """The built-in ``simulator`` backend: the policy acts in the activity simulator."""

    def truth(self) -> Observation:
        """The simulator's observation is already what perfect sensors show."""
        return self.simulator.observe()

    def close(self) -> None:
        """Nothing to release."""


def simulator_backend(settings: RobotSettings) -> Robot:
    """The activity simulator, no hardware: what ``facilitate`` runs, under supervision."""
    return SimulatorRobot(settings.activity.simulator())


# --- the supervised session ----------------------------------------------------------------


@dataclass
class SessionReport:
    """How a session went: Table I against the room's truth, and what staff did."""

    records: list[StepRecord] = field(default_factory=list)
    games: int = 0
    overrides: int = 0
    unsure: int = 0
    capped: int = 0
    stopped: bool = False
    recordings: list[Path] = field(default_factory=list)


class StaffChoice(Protocol):
    """Asks staff about a decision the policy is unsure of."""

    def __call__(self, observation: Observation, decision: Decision) -> Command | None:
        """The command staff want instead, or None to accept the policy's."""
        ...


def supervised(
    policy: Policy,
    supervisor: Supervisor,
    *,
    confirm: StaffChoice | None = None,
    describe: Callable[[Command], str] = str,
) -> Callable[[Observation], Choice]:
    """A decider: the policy, held while paused, overridden by staff, confirmed when unsure."""

    def decide(observation: Observation) -> Choice:
        supervisor.hold()
        staff = supervisor.take_override()
        decision = policy.decide(observation)
        if staff is not None:
            return Choice(staff, decision, "staff")
        if decision.unsure:
            why = (
                "a situation the demonstrations never showed"
                if decision.unseen
                else (f"support {decision.support}, {decision.purity:.0%} agree")
            )
            supervisor.announce(f"unsure: {describe(decision.command)} ({why})")
            if confirm is not None:
                answer = confirm(observation, decision)
                supervisor.check()
                if answer is not None and answer != decision.command:
                    return Choice(answer, decision, "staff")
        return Choice(decision.command, decision, "policy")

    return decide


def run_session(
    activity: Activity,
    policy: Policy,
    robot: Robot,
    supervisor: Supervisor,
    *,
    games: int,
    players: int,
    seed: int = 0,
    record: Callable[[int], "TrajectoryWriter"] | None = None,
    confirm: StaffChoice | None = None,
    max_steps: int | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
) -> tuple[InteractionSystem, SessionReport]:
    """Facilitate ``games`` games on ``robot``; game ``g`` uses seed ``seed + g``.

    ``record(g)`` opens the trajectory writer of game ``g``. Each step is scored against the
    robot's :meth:`Robot.truth` where it has one (a simulated room), else its own observation.
    """
    system = InteractionSystem(activity, policy)
    report = SessionReport()
    titles = {b.name: b.title for b in activity.repertoire().behaviors}
    decide = supervised(
        policy, supervisor, confirm=confirm, describe=lambda c: _describe(c, titles)
    )
    try:
        for game in range(games):
            for scored in _game(
                system, robot, decide, game, seed=seed + game, players=players,
                writer=record(game) if record else None, max_steps=max_steps, report=report,
            ):  # fmt: skip
                report.records.append(scored)
                if on_step is not None:
                    on_step(scored)
            report.games += 1
    except SessionStopped:
        report.stopped = True
    return system, report


def _game(
    system: InteractionSystem,
    robot: Robot,
    decide: Callable[[Observation], Choice],
    game: int,
    *,
    seed: int,
    players: int,
    writer: "TrajectoryWriter | None",
    max_steps: int | None,
    report: SessionReport,
) -> Iterator[StepRecord]:
    episode = Episode(system.activity, robot, robot, seed=seed, players=players)
    truths: list[Observation | None] = []

    def before(observation: Observation, choice: Choice) -> None:
        truths.append(robot.truth())
        if writer is not None:
            writer.append(observation, choice.command, override=choice.override)

    try:
        for turn in episode.play(decide, before=before, max_steps=max_steps):
            report.overrides += turn.choice.override
            decision = turn.choice.decision
            report.unsure += decision is not None and decision.unsure
            yield system.score(turn, game, truths[-1])
    finally:
        report.capped += episode.capped
        if writer is not None:
            report.recordings.append(writer.path)
            if episode.done:
                writer.finish()
            else:
                writer.close()


def _describe(command: Command, titles: dict[str, str]) -> str:
    title = titles.get(command.behavior, command.behavior)
    return title if command.target is None else f"{title} → {command.target}"


def session_header(activity: Activity, *, robot: str, seed: int, players: int) -> TrajectoryHeader:
    """The trajectory header of a game run on ``robot``."""
    return TrajectoryHeader(
        activity=activity.name,
        plugin_version=activity.version,
        demonstrator=f"robot:{robot}",
        seed=seed,
        players=players,
    )
