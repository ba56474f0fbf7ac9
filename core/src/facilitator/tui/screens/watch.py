"""The Watch screen: the robot facilitates simulated games with the learned policy.

Step, play, pause and speed. Each decision is judged first against the teacher — ``✓ as
you`` where the robot did what the teacher did in the same observed facts, ``✗ you did …``
where it did not — and then against the activity's usual rules, named beside it where they
differ. A decision the teacher's games never showed (or showed both ways) is marked unsure.
The table tallies both, situation by situation.
"""

from typing import TYPE_CHECKING, ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal
from textual.content import Content
from textual.screen import Screen
from textual.timer import Timer
from textual.widgets import Footer, Header, Static

from facilitator.models import Command, Observation
from facilitator.tui.commands import describe
from facilitator.tui.screens.teach import EVALUATION_SEED
from facilitator.tui.session import ActivitySession
from facilitator.tui.watching import Watched, WatchRun, teacher_of
from facilitator.tui.widgets.panel import panel_for
from facilitator.tui.widgets.room import RoomView
from facilitator.tui.widgets.steplog import StepLog
from facilitator.tui.widgets.tally import TallyTable, footnote

if TYPE_CHECKING:
    from facilitator.policy import Policy

SPEEDS = (1, 2, 5, 10, 20, 50, 100, 200)
#: The screen redraws at most this often; faster speeds play several steps per frame.
FRAME = 1 / 20
GAMES = 20


class WatchScreen(Screen[None]):
    """Watch the learned policy run games; check it step by step."""

    # No widget takes the keys: they go to the screen, where each behavior has its own.
    AUTO_FOCUS = ""
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("space", "play_pause", "Play", tooltip="play the games, or pause them"),
        Binding("s,right", "step", "Step", tooltip="play one step (pauses first)"),
        Binding("plus,equals_sign", "faster", "Faster", show=False, tooltip="play faster"),
        Binding("minus", "slower", "Slower", show=False, tooltip="play slower"),
        Binding("r", "restart", "Restart", tooltip="start the games again from the first"),
    ]
    #: Keys the help lists that are not bindings of the screen.
    HELP_KEYS: ClassVar[list[tuple[str, str]]] = [
        ("Tab", "move to the activity's panel, to scroll it with ↑ ↓"),
    ]

    def __init__(self, session: ActivitySession) -> None:
        super().__init__()
        self.session = session
        self.runner: WatchRun | None = None
        self.policy: Policy | None = None
        self.speed = SPEEDS[3]
        self.timer: Timer | None = None
        self.last: Watched | None = None

    def compose(self) -> ComposeResult:
        s = self.session
        yield Header()
        with Horizontal(id="top"):
            room = RoomView(id="room")
            room.border_title = "Room · the robot on its own"
            yield room
            panel = panel_for(s.activity, s.panel_factories)
            panel.id = "panel"
            panel.border_title = s.activity.title
            yield panel
        with Horizontal(id="bottom"):
            tally = TallyTable(s.repertoire, compact=True, id="tally")
            tally.border_title = "As you did · the usual rules (Table I)"
            tally.can_focus = False
            yield tally
            log = StepLog(id="decisions")
            log.border_title = "Decisions"
            yield log
        yield Static(id="watch-status")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self.title = f"{self.session.activity.title} · Watch"
        self.restart_if_new()
        self._status()

    def on_screen_resume(self) -> None:
        self.restart_if_new()

    def on_screen_suspend(self) -> None:
        self._stop()

    def on_resize(self) -> None:
        # Table I's columns depend on the terminal's width.
        self._draw()

    def restart_if_new(self) -> None:
        """Start over when a policy was learned since the last run."""
        if self.session.policy is not self.policy:
            self.action_restart()

    # --- control ----------------------------------------------------------------------------

    def action_restart(self) -> None:
        """Start the games again from the first one."""
        self._stop()
        self.policy = self.session.policy
        self.query_one("#decisions", StepLog).clear()
        if self.policy is None:
            self.runner = None
            self._status()
            return
        a = self.session.activity
        # A policy read from a file does not say which games taught it: the folder's games do.
        games = [r.trajectory for r in self.session.folder.recordings() if r.trajectory]
        self.runner = WatchRun(
            a,
            self.policy,
            games=GAMES,
            players=a.default_players,
            seed=EVALUATION_SEED,
            teacher=teacher_of(a, self.policy, games),
        )
        self.last = None
        self._draw()

    def action_play_pause(self) -> None:
        """Play the games, or pause them."""
        if self.timer is not None:
            self._stop()
        elif self.runner is not None and not self.runner.finished:
            self.timer = self.set_interval(max(FRAME, 1 / self.speed), self._tick)
        self._status()

    def action_step(self) -> None:
        """Play one step (pauses first)."""
        self._stop()
        self._advance(1)

    def action_faster(self) -> None:
        """Play faster."""
        self._set_speed(min(len(SPEEDS) - 1, SPEEDS.index(self.speed) + 1))

    def action_slower(self) -> None:
        """Play slower."""
        self._set_speed(max(0, SPEEDS.index(self.speed) - 1))

    def _set_speed(self, index: int) -> None:
        self.speed = SPEEDS[index]
        if self.timer is not None:
            self._stop()
            self.action_play_pause()
        self._status()

    def _stop(self) -> None:
        if self.timer is not None:
            self.timer.stop()
            self.timer = None

    def _tick(self) -> None:
        self._advance(max(1, round(self.speed * FRAME)))

    def _advance(self, steps: int) -> None:
        if self.runner is None:
            return
        for _ in range(steps):
            watched = self.runner.step()
            if watched is None:
                self._stop()
                break
            self.last = watched
            self._log(watched)
        self._draw()

    # --- drawing ----------------------------------------------------------------------------

    def _log(self, watched: Watched) -> None:
        record = watched.record
        d = record.decision
        assert d is not None  # the policy decides every watched step
        parts = [
            Content(f"g{record.game + 1} {record.observation.k:>3} "),
            Content.styled(self._said(record.command, record.observation), "bold"),
        ]
        verdict = watched.verdict
        if verdict is not None and verdict.seen:
            if verdict.agrees:
                parts.append(Content.styled("  ✓ as you", "bold $text-success"))
            else:
                taught = verdict.taught
                did = self._said(taught, record.observation) if taught else "otherwise"
                parts.append(Content.styled(f"  ✗ you did {did}", "bold $text-error"))
        if watched.unsure:
            if verdict is None:
                why = "new situation" if d.unseen else f"support {d.support}, {d.purity:.0%} agree"
            elif not verdict.seen:
                why = "new to your games"
            else:
                why = f"you did different things here ({d.purity:.0%} alike)"
            parts.append(Content.styled(f"  ? unsure: {why}", "bold $text-warning"))
        if not record.success:
            # The activity's usual rules come second, and a teacher may differ from them.
            usual = self.session.repertoire.get(record.expected.behavior).label
            style = "bold $text-error" if verdict is None else "$foreground-muted"
            said = "expected" if verdict is None else "usual rule:"
            parts.append(Content.styled(f"  {said} {usual}", style))
        self.query_one("#decisions", StepLog).add(Content("").join(parts))

    def _said(self, command: Command, observation: Observation) -> str:
        """A command as the log says it, in staff words: "Go to Ruth"."""
        return describe(command, self.session.repertoire, observation)

    def _draw(self) -> None:
        run = self.runner
        if run is None:
            return
        says = ""
        if self.last is not None:
            record = self.last.record
            says = self._said(record.command, record.observation) + (
                " ?" if self.last.unsure else ""
            )
        self.query_one("#room", RoomView).show(run.observation, run.world, says)
        self.query_one("#panel").show(run.observation, run.world)  # type: ignore[attr-defined]
        table = self.query_one("#tally", TallyTable)
        lines = run.tally.lines()
        table.show(lines, taught=run.taught if run.teacher is not None else None)
        table.border_subtitle = footnote(line.assistance_request for line in lines)
        if self.last is not None:  # the cursor follows the situation just tallied
            label = self.last.record.label
            expected = self.last.record.expected.behavior
            for row, line in enumerate(lines):
                situation = (line.activity_state, line.assistance_request, line.user_activity_state)
                if (
                    situation
                    == (label.activity_state, label.assistance_request, label.user_activity_state)
                    and line.expected_behavior == expected
                ):
                    table.move_cursor(row=row, animate=False)
        self._status()

    def _status(self) -> None:
        status = self.query_one("#watch-status", Static)
        run = self.runner
        if run is None:
            status.update(
                Content.styled(
                    "No policy yet: learn one in the Teach screen (F3), then come back",
                    "bold $text-warning",
                )
            )
            return
        state = "finished" if run.finished else "playing" if self.timer else "paused"
        game = min(run.game + 1, run.games)
        tally, taught = run.tally, run.taught
        unsure_style = "bold $text-warning" if run.unsure else ""
        judged = ""
        if run.teacher is not None and taught.steps:
            judged = f" · as you did {taught.rate:.0%} of {taught.steps}"
        status.update(
            Content.assemble(
                f"game {game}/{run.games} · step {run.observation.k} · "
                f"{state} at {self.speed} steps/s (+/-)",
                judged,
                f" · usual rules {tally.success_rate:.0%}" if tally.steps else "",
                " · ",
                (f"{run.unsure} unsure", unsure_style),
            )
        )
        self.sub_title = f"{state} · seeds {EVALUATION_SEED}–{EVALUATION_SEED + run.games - 1}"
