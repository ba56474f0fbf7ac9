"""One game demonstrated in the activity simulator and recorded as it goes.

Every command is written to the trajectory file (and forced to disk) before the simulator
performs it, so a crash, a closed terminal or a killed process loses nothing but the step in
progress. Undo, redo and resume rely on the simulator's determinism: the same seed gives the
same game whatever commands are applied, so replaying the recorded commands rebuilds the world.

Before a command is given, :meth:`Demonstration.caution` says whether staff should be asked
first: a command that would end the game, or one the activity's situation table gives only in
situations the room does not show. Both are decided from the activity (its simulator and its
table), never from words of one activity.
"""

import copy
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from facilitator.activity import Activity, StepResult
from facilitator.errors import FacilitatorError
from facilitator.interaction import Episode
from facilitator.models import (
    Command,
    Event,
    FrozenModel,
    Observation,
    Step,
    Trajectory,
    TrajectoryHeader,
    WorldState,
)
from facilitator.recording import TrajectoryWriter
from facilitator.situations import BESIDE, Situation
from facilitator.tui.commands import describe
from facilitator.tui.datafolder import ActivityFolder


class SessionSettings(FrozenModel):
    """What staff set before a game: who demonstrates, how many players, which game."""

    demonstrator: str = "staff"
    players: int
    names: tuple[str, ...] | None = None
    coverage: bool = False
    seed: int


@dataclass(frozen=True)
class LogEntry:
    """A demonstrated step as the log shows it: the command and what it made happen."""

    index: int
    command: Command
    events: tuple[Event, ...] = field(default=())


@dataclass(frozen=True)
class Caution:
    """Why a command is asked about before it is given, in staff words.

    ``reason`` says what the command does or what the room shows; ``question`` asks whether to
    give it all the same; ``ends`` is True when the command would end the game.
    """

    title: str
    reason: str
    question: str
    ends: bool = False


class Demonstration:
    """A game in the simulator, driven by staff commands and recorded step by step.

    The trajectory file is created with the first command, so a session left before any
    command leaves no empty file behind.
    """

    def __init__(self, activity: Activity, folder: ActivityFolder, settings: SessionSettings):
        self.activity = activity
        self.folder = folder
        self.settings = settings
        self.repertoire = activity.repertoire()
        self.simulator = activity.simulator()
        self.episode = self._reset()
        self.log: list[LogEntry] = []
        self._writer: TrajectoryWriter | None = None
        self._finished: Trajectory | None = None
        self._finished_path: Path | None = None
        #: Commands taken back by undo, the latest last: what redo gives again.
        self._undone: list[Command] = []
        #: Steps replayed from the file when the game was resumed (0 for a new game).
        self.resumed = 0

    # --- opening ----------------------------------------------------------------------------

    @classmethod
    def resume(cls, activity: Activity, folder: ActivityFolder, path: Path) -> "Demonstration":
        """Carry on an unfinished demonstration: reopen its file and replay its steps."""
        writer = TrajectoryWriter.resume(path, activity.observation_type)
        try:
            header = writer.header
            steps = writer.steps
            names = tuple(u.name for u in steps[0].observation.users) if steps else None
            settings = SessionSettings(
                demonstrator=header.demonstrator,
                players=header.players,
                names=names,
                coverage=header.coverage,
                seed=header.seed,
            )
            demo = cls(activity, folder, settings)
            demo._replay(steps)
            demo.resumed = len(steps)
        except BaseException:
            writer.close()
            raise
        demo._writer = writer
        return demo

    def _reset(self) -> Episode:
        s = self.settings
        return Episode.simulated(
            self.activity,
            seed=s.seed,
            players=s.players,
            names=list(s.names) if s.names else None,
            coverage=s.coverage,
            simulator=self.simulator,
        )

    def _replay(self, steps: Sequence[Step]) -> None:
        """Rebuild the game from recorded steps, checking the simulator still agrees."""
        self.episode = self._reset()
        self.log = []
        for step in steps:
            if step.observation != self.observation:
                raise FacilitatorError(
                    f"step {step.index}: the simulator no longer shows what was recorded (the "
                    f"{self.activity.name} plugin changed since); start a new demonstration"
                )
            turn = self.episode.step(step.command)
            self.log.append(LogEntry(step.index, step.command, turn.outcome.events))

    # --- state ------------------------------------------------------------------------------

    @property
    def observation(self) -> Observation:
        """What the robot observes now."""
        return self.episode.observation

    @property
    def world(self) -> WorldState:
        """The simulator's ground truth, including what the robot cannot see."""
        return self.simulator.world

    @property
    def steps(self) -> tuple[Step, ...]:
        """The steps recorded so far."""
        if self._finished is not None:
            return self._finished.steps
        return () if self._writer is None else self._writer.steps

    @property
    def done(self) -> bool:
        """True once the activity has ended."""
        return self.observation.done

    @property
    def finished(self) -> bool:
        """True once the demonstration was saved as complete."""
        return self._finished is not None

    @property
    def path(self) -> Path | None:
        """The trajectory file, once the first command created it."""
        if self._writer is not None:
            return self._writer.path
        return None if self._finished is None else self._finished_path

    @property
    def trajectory(self) -> Trajectory:
        """The demonstration so far (complete once finished)."""
        if self._finished is not None:
            return self._finished
        if self._writer is not None:
            return self._writer.trajectory
        return Trajectory(header=self._header(), steps=(), complete=False)

    def _header(self) -> TrajectoryHeader:
        s = self.settings
        return TrajectoryHeader(
            activity=self.activity.name,
            plugin_version=self.activity.version,
            demonstrator=s.demonstrator,
            seed=s.seed,
            players=s.players,
            coverage=s.coverage,
        )

    # --- commands ---------------------------------------------------------------------------

    def check(self, command: Command) -> None:
        """Raise one clear error if ``command`` cannot be given now."""
        if self._finished is not None:
            raise FacilitatorError("this demonstration is saved; start a new game to go on")
        if self.done:
            raise FacilitatorError("the game has ended; save it or undo the last step")
        if command.behavior not in self.repertoire.names:
            raise FacilitatorError(
                f"unknown behavior {command.behavior!r}; known: {', '.join(self.repertoire.names)}"
            )
        behavior = self.repertoire.get(command.behavior)
        ids = self.observation.user_ids
        if behavior.target == "user" and command.target not in ids:
            raise FacilitatorError(f"{behavior.title} needs a player: one of {', '.join(ids)}")
        if behavior.target == "none" and command.target is not None:
            raise FacilitatorError(f"{behavior.title} is not aimed at a player")

    def give(self, command: Command) -> StepResult:
        """Record ``command`` for the current observation, then perform it."""
        self.check(command)
        writer = self._open_writer()
        step = writer.append(self.observation, command)
        try:
            result = self.episode.step(command).outcome
        except BaseException:
            writer.undo()  # the file must not keep a step the simulator refused
            raise
        assert isinstance(result, StepResult)  # a simulated game's outcome
        self.log.append(LogEntry(step.index, command, result.events))
        # Giving again what was undone is a redo; anything else starts a new line of steps.
        if self._undone and self._undone[-1] == command:
            self._undone.pop()
        else:
            self._undone.clear()
        return result

    def undo(self) -> Step:
        """Take back the last step: an undo line in the file, and the game replayed without it."""
        if self._finished is not None:
            raise FacilitatorError("this demonstration is saved; it can no longer be changed")
        if self._writer is None or not self._writer.steps:
            raise FacilitatorError("nothing to undo yet")
        last = self._writer.undo()
        self._replay(self._writer.steps)
        self._undone.append(last.command)
        return last

    @property
    def redoable(self) -> Command | None:
        """The command the last undo took back, which redo gives again (``give`` it); None if
        there is none."""
        return self._undone[-1] if self._undone else None

    # --- asking first -----------------------------------------------------------------------

    def caution(self, command: Command) -> Caution | None:
        """Why staff should confirm ``command`` before it is given; None to give it at once.

        A command the activity's rules give now is never asked about. Otherwise staff are
        asked when the command would end the game, or when it is aimed at a player and the
        activity's situation table gives it only in situations that do not hold now.
        """
        try:
            self.check(command)
        except FacilitatorError:
            return None  # giving it says what is wrong
        expected = self._expected()
        if expected == command:
            return None
        obs, repertoire = self.observation, self.repertoire
        said = describe(command, repertoire, obs)
        label = repertoire.get(command.behavior).label
        rules = f" The rules now say: {describe(expected, repertoire, obs)}." if expected else ""
        situations = self._situations_for(command.behavior)
        unmet = [s for s in situations if not s.when(obs)]
        when = "; or when ".join(s.said for s in situations)
        if self.would_end(command):
            shown = (
                f" It is for when {when}, which the room does not show now."
                if situations and len(unmet) == len(situations)
                else ""
            )
            return Caution(
                "End the game?",
                f"{label} ends the game.{shown}{rules}",
                f"{said} and end the game?",
                ends=True,
            )
        if command.target is None or not situations:
            return None
        other = self._beside_instead(situations, command)
        if other is not None:
            reason = f"{label} is for the player beside the robot: {other}, not "
            reason += f"{obs.user(command.target).name}."
        elif len(unmet) == len(situations):
            reason = f"{label} is for when {when}, which the room does not show now."
        else:
            return None
        return Caution(f"{said}?", reason + rules, f"{said} anyway?")

    def would_end(self, command: Command) -> bool:
        """True if ``command`` would end the game; tried on a copy, so the game is untouched."""
        try:
            trial = copy.deepcopy(self.simulator)
        except (TypeError, copy.Error):
            # A simulator that cannot be copied (it holds a lock, say) is rebuilt instead: the
            # same seed and the same commands give the same game.
            trial = self.activity.simulator()
            s = self.settings
            names = list(s.names) if s.names else None
            trial.reset(seed=s.seed, players=s.players, names=names, coverage=s.coverage)
            for step in self.steps:
                trial.apply(step.command)
        try:
            return trial.apply(command).observation.done
        except FacilitatorError:
            return False

    def _expected(self) -> Command | None:
        """The command the activity's rules give now, or None if it states no rules."""
        try:
            return self.activity.instructed(self.observation)
        except FacilitatorError:
            return None

    def _situations_for(self, behavior: str) -> tuple[Situation, ...]:
        """The situations of the activity's table that give ``behavior`` (none without one)."""
        table = self.activity.situations
        if table is None:
            return ()
        return tuple(s for s in table.situations if s.behavior == behavior)

    def _beside_instead(self, situations: Sequence[Situation], command: Command) -> str | None:
        """The player beside the robot, when a situation holds for them but not ``command``'s."""
        obs = self.observation
        for s in situations:
            if s.target is BESIDE and s.when(obs) and s.target(obs) != command.target:
                picked = s.target(obs)
                return obs.user(picked).name if picked is not None else None
        return None

    def finish(self) -> Trajectory:
        """Save the demonstration as complete (its end line) and close the file."""
        if self._finished is not None:
            return self._finished
        if self._writer is None:
            raise FacilitatorError("nothing to save: no command was given")
        self._finished_path = self._writer.path
        self._finished = self._writer.finish()
        self._writer = None
        return self._finished

    def close(self) -> None:
        """Stop recording without an end line, so the game can be resumed later."""
        if self._writer is not None:
            self._writer.close()

    def _open_writer(self) -> TrajectoryWriter:
        if self._writer is None:
            self.folder.ensure()
            header = self._header()
            self._writer = TrajectoryWriter.create(self.folder.new_trajectory_path(header), header)
        return self._writer
