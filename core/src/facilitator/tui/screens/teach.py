"""The Teach screen: choose demonstrations, learn a policy, read its rules, see whether the
robot does what you did, and compare it with the activity's usual rules (Table I).

A policy is judged first against the teacher: view 2 gives each recorded observation to the
policy again and compares its command with the one recorded, situation by situation, with
the steps where they differ. View 3 runs the policy on simulated games and tallies them
against the activity's usual (instructed) rules, as the paper's Table I, beside how often the
robot did what the teacher did in the same observed facts.
"""

from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.content import Content
from textual.screen import Screen
from textual.widgets import ContentSwitcher, DataTable, Footer, Header, Static
from textual.worker import get_current_worker

from facilitator.errors import FacilitatorError
from facilitator.models import Trajectory
from facilitator.tally import Tally, TaughtTally
from facilitator.tui.coverage import agreement, judge
from facilitator.tui.datafolder import Recording
from facilitator.tui.guidance import plural, remember
from facilitator.tui.screens.dialogs import ConfirmDialog
from facilitator.tui.session import ActivitySession
from facilitator.tui.watching import teacher_of
from facilitator.tui.widgets.judged import MISSES_SHOWN, JudgedTable
from facilitator.tui.widgets.tally import TallyTable, footnote, short, themed

if TYPE_CHECKING:
    from facilitator.policy import Policy

#: Seed of the first evaluation game: apart from the seeds staff usually demonstrate with.
EVALUATION_SEED = 1000
GAME_CHOICES = (1, 5, 10, 20, 50, 100)


def problem_in_file(recording: Recording) -> str:
    """What is wrong with an unreadable file, without its path (the table names the file).

    ``/…/game.jsonl:3: step index 4 …`` becomes ``line 3: step index 4 …``.
    """
    text = recording.problem or "unreadable"
    prefix = f"{recording.path}:"
    if not text.startswith(prefix):
        return text
    rest = text[len(prefix) :].lstrip()
    line, sep, message = rest.partition(": ")
    return f"line {line}: {message}" if sep and line.isdigit() else rest


class TeachScreen(Screen[None]):
    """Learn from the recorded demonstrations and see what the robot learned."""

    AUTO_FOCUS = "#recordings"
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("space", "choose", "Choose", tooltip="choose or drop the highlighted game"),
        Binding(
            "a",
            "choose_all",
            "Choose all",
            show=False,
            tooltip="choose every game (pressed again: none)",
        ),
        Binding("l", "learn", "Learn", tooltip="learn a policy from the chosen games and save it"),
        Binding(
            "e",
            "evaluate",
            "Evaluate",
            tooltip="let the robot play simulated games: as you did, and the usual rules (Table I)",
        ),
        Binding(
            "plus,equals_sign",
            "more_games",
            "More games",
            show=False,
            tooltip="evaluate on more games",
        ),
        Binding(
            "minus", "fewer_games", "Fewer games", show=False, tooltip="evaluate on fewer games"
        ),
        Binding("1", "view('rules')", "Rules", show=False, tooltip="the rules the robot learned"),
        Binding(
            "2",
            "view('coverage')",
            "As you did",
            show=False,
            tooltip="does the robot do what you did in the chosen games? situation by situation",
        ),
        Binding(
            "3",
            "view('evaluation')",
            "Usual rules",
            show=False,
            tooltip="the activity's usual rules (Table I) on simulated games",
        ),
    ]
    #: The list's keys, for the help.
    HELP_KEYS: ClassVar[list[tuple[str, str]]] = [
        ("↑ ↓", "move in the list of games"),
        ("Tab", "move to the view below, to scroll it with ↑ ↓"),
    ]

    def __init__(self, session: ActivitySession) -> None:
        super().__init__()
        self.session = session
        self.recordings: list[Recording] = []
        self.chosen: set[str] = set()
        self.games = 20
        #: Table I of the last evaluation, or None before any.
        self.tally: Tally | None = None
        #: The same evaluation judged against the teacher (None: nobody to judge by).
        self.taught: TaughtTally | None = None

    def compose(self) -> ComposeResult:
        yield Header()
        with Vertical(id="recordings-box") as box:
            box.border_title = "Demonstrations · Space chooses · a all"
            table: DataTable[str | Text] = DataTable(
                id="recordings", cursor_type="row", zebra_stripes=True
            )
            yield table
        with ContentSwitcher(initial="rules", id="views"):
            with VerticalScroll(id="rules") as rules:
                rules.border_title = "1 Rules the robot learned"
                yield Static(id="rules-text")
            with Vertical(id="coverage") as cov:
                cov.border_title = "2 Does the robot do what you did? Situation by situation"
                yield JudgedTable(self.session.repertoire, id="coverage-table")
                notes = Static(id="coverage-notes")
                notes.styles.max_height = MISSES_SHOWN + 1
                yield notes
            with Vertical(id="evaluation") as ev:
                ev.border_title = "3 The activity's usual rules (Table I) on simulated games"
                yield Static(id="evaluation-hint")
                yield TallyTable(self.session.repertoire, id="evaluation-table")
        yield Static(id="teach-status")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self.title = f"{self.session.activity.title} · Teach"
        self.query_one("#recordings", DataTable).add_columns(
            "Use", "Demonstration", "By", "Seed", "Game", "Steps", "State"
        )
        self.reload(choose_new=True)
        self._show_rules()
        self._show_evaluation_hint()

    def on_screen_resume(self) -> None:
        self.reload(choose_new=True)

    def on_resize(self) -> None:
        # The tables' columns depend on the terminal's width.
        self._fill_coverage()
        if self.tally is not None:
            self._show_tally(self.tally)

    # --- demonstrations ---------------------------------------------------------------------

    def reload(self, choose_new: bool = False) -> None:
        """Read the data folder again; new readable demonstrations are chosen."""
        known = {r.path.name for r in self.recordings}
        self.recordings = self.session.folder.recordings()
        demo = self.session.demonstration
        current = demo.path if demo is not None and not demo.finished else None
        for r in self.recordings:
            name = r.path.name
            if choose_new and name not in known and r.trajectory is not None and r.path != current:
                self.chosen.add(name)
        self.chosen &= {r.path.name for r in self.recordings if r.trajectory is not None}
        self._fill_recordings()
        self._fill_coverage()
        self._show_rules()
        self._status()

    def _fill_recordings(self) -> None:
        table = self.query_one("#recordings", DataTable)
        row = table.cursor_row
        table.clear()
        for r in self.recordings:
            h = r.header
            use = "✓" if r.path.name in self.chosen else " "
            if h is None:
                problem = themed(self, short(problem_in_file(r), 60), "bold $text-error")
                table.add_row(" ", r.path.name, "", "", "", "", problem, key=r.path.name)
                continue
            state = "complete" if r.complete else "unfinished"
            game = "coverage" if h.coverage else "random"
            table.add_row(
                use,
                r.path.stem,
                h.demonstrator,
                str(h.seed),
                game,
                str(r.steps),
                state,
                key=r.path.name,
            )
        if self.recordings:
            table.move_cursor(row=min(row, len(self.recordings) - 1))

    def _chosen(self) -> list[Trajectory]:
        return [t for _, t in self._chosen_named()]

    def _chosen_named(self) -> list[tuple[str, Trajectory]]:
        """The chosen demonstrations with the names the list gives them."""
        return [
            (r.path.stem, r.trajectory)
            for r in self.recordings
            if r.path.name in self.chosen and r.trajectory is not None
        ]

    def action_choose(self) -> None:
        """Choose or drop the highlighted demonstration."""
        table = self.query_one("#recordings", DataTable)
        if not self.recordings:
            return
        r = self.recordings[table.cursor_row]
        if r.trajectory is None:
            self._status(f"{r.path.name} cannot be used: {problem_in_file(r)}", error=True)
            return
        self.chosen ^= {r.path.name}
        self._fill_recordings()
        self._fill_coverage()
        self._show_rules()
        self._status()

    def action_choose_all(self) -> None:
        """Choose every readable demonstration (or none, if all were chosen)."""
        readable = {r.path.name for r in self.recordings if r.trajectory is not None}
        self.chosen = set() if readable <= self.chosen else readable
        self._fill_recordings()
        self._fill_coverage()
        self._show_rules()
        self._status()

    def _fill_coverage(self) -> None:
        named = self._chosen_named()
        lines = judge(self.session.activity, [t for _, t in named], self.session.policy)
        view = self.query_one("#coverage-table", JudgedTable)
        view.show(lines, [name for name, _ in named], learned=self.session.policy is not None)
        self.query_one("#coverage").border_subtitle = footnote(
            line.label.assistance_request for line in lines
        )
        self.query_one("#coverage-notes", Static).update(view.notes)

    # --- learning and evaluating -------------------------------------------------------------

    def action_learn(self) -> None:
        """Learn a policy from the chosen demonstrations (in a worker) and save it."""
        chosen = self._chosen()
        if not chosen:
            self._status("Choose at least one demonstration first (Space)", error=True)
            return
        if not self.session.folder.policy_path.exists():
            self._start_learning(chosen)
            return
        # A policy learned before is not replaced unasked; replaced, it is kept beside.
        previous = self.session.folder.previous_policy_path.name

        def answered(replace: bool | None) -> None:
            if replace:
                self._start_learning(chosen)
            else:  # said once the screen is back, which redraws its status line first
                self.call_after_refresh(
                    self._status, "Kept the policy learned before; nothing was learned"
                )

        self.app.push_screen(
            ConfirmDialog(
                "Learn again",
                f"Replace the policy learned before with one learned from "
                f"{plural(len(chosen), 'chosen game')}?",
                f"y learns and replaces it (the old one is kept as {previous}) · n keeps it",
            ),
            answered,
        )

    def _start_learning(self, chosen: list[Trajectory]) -> None:
        self._status(f"Learning from {plural(len(chosen), 'demonstration')}…")
        self._learn(chosen)

    @work(thread=True, exclusive=True, group="teach")
    def _learn(self, chosen: list[Trajectory]) -> None:
        from facilitator.learning import learn

        try:
            policy = learn(chosen, self.session.activity)
            path = self.session.folder.save_policy(policy)
        except FacilitatorError as exc:
            self.app.call_from_thread(self._status, f"Could not learn: {exc}", True)
            return
        # Remembered so that Watch and guidance judge the policy against these very games.
        remember(policy, self.session.activity, chosen)
        if not get_current_worker().is_cancelled:
            self.app.call_from_thread(self._learned, policy, path, len(chosen))

    def _learned(self, policy: "Policy", path: Path, count: int) -> None:
        self.session.policy = policy
        if self.session.demonstration is not None:
            self.session.guidance.policy = policy
        self.tally = self.taught = None
        self._show_rules()
        self._fill_coverage()
        self._show_evaluation_hint()
        self.action_view("rules")
        total = agreement(judge(self.session.activity, self._chosen(), policy))
        self._status(
            f"Learned {plural(len(policy.rules()), 'rule')} from "
            f"{plural(count, 'demonstration')}, saved to {path.name} · it does what you did in "
            f"{total.as_taught} of {total.steps} steps (2) · e: the usual rules (3)"
        )

    def _show_rules(self) -> None:
        policy = self.session.policy
        text = self.query_one("#rules-text", Static)
        if policy is None:
            chosen = len(self._chosen())
            hint = (
                f"No rules yet. Press l to learn from {plural(chosen, 'chosen game')}."
                if chosen
                else "No rules yet. Choose a game with Space, then press l to learn from it."
            )
            text.update(Content.styled(hint, "bold"))
            return
        rules = []
        for rule in policy.rules(words=self.session.repertoire.labels):
            # Each rule's first line names its behavior; bold, so the eye finds the next one.
            head, _, body = rule.partition("\n")
            rules.append(Content.assemble((head, "bold"), "\n" if body else "", body))
        unlearned = policy.unlearned()
        if unlearned:
            rules.append(
                Content.styled(
                    f"Not learned yet: {', '.join(unlearned)}. Show it in more games: one "
                    "example is too few to learn when to do it.",
                    "bold $text-warning",
                )
            )
        text.update(Content("\n\n").join(rules))

    def action_more_games(self) -> None:
        """Evaluate on more games."""
        bigger = [n for n in GAME_CHOICES if n > self.games]
        self.games = bigger[0] if bigger else self.games
        self._show_evaluation_hint()
        self._status()

    def action_fewer_games(self) -> None:
        """Evaluate on fewer games."""
        smaller = [n for n in GAME_CHOICES if n < self.games]
        self.games = smaller[-1] if smaller else self.games
        self._show_evaluation_hint()
        self._status()

    def action_evaluate(self) -> None:
        """Run the policy on simulated games and fill Table I (in a worker)."""
        if self.session.policy is None:
            self._status("Learn a policy first (l)", error=True)
            return
        self.action_view("evaluation")
        self._status(f"Evaluating on {self.games} games…")
        games = [r.trajectory for r in self.recordings if r.trajectory is not None]
        self._evaluate(self.session.policy, self.games, games)

    @work(thread=True, exclusive=True, group="teach")
    def _evaluate(self, policy: "Policy", games: int, folder: list[Trajectory]) -> None:
        from facilitator.interaction import InteractionSystem, StepRecord

        activity = self.session.activity
        system = InteractionSystem(activity, policy)
        teacher = teacher_of(activity, policy, folder)
        taught = TaughtTally() if teacher is not None else None

        def judged(record: StepRecord) -> None:
            """Judge the step against the teacher as well."""
            if teacher is not None and taught is not None:
                verdict = teacher.judge(record.observation, record.command)
                taught.add(record.label, record.expected, verdict)

        def progress(done: int) -> None:
            """Say how far the evaluation is."""
            self.app.call_from_thread(self._status, f"Evaluating… game {done} of {games}")

        tally = system.simulate(
            games=games,
            players=activity.default_players,
            seed=EVALUATION_SEED,
            on_step=judged,
            on_game=progress,
        )
        # A newer run (e pressed again) cancelled this one; its result must not overwrite it.
        if not get_current_worker().is_cancelled:
            self.app.call_from_thread(self._evaluated, tally, taught, games)

    def _evaluated(self, tally: Tally, taught: TaughtTally | None, games: int) -> None:
        self.tally, self.taught = tally, taught
        self._show_tally(tally)
        self._show_evaluation_hint()
        you = ""
        if taught is not None and taught.steps:
            you = (
                f"as you did in {taught.rate:.1%} of the {taught.steps} steps your games show "
                f"({taught.unseen} new to them) · "
            )
        self._status(
            f"{games} games · {tally.steps} steps · {you}the usual rules: "
            f"{tally.success_rate:.1%} as expected"
        )

    def _show_tally(self, tally: Tally) -> None:
        lines = tally.lines()
        self.query_one("#evaluation-table", TallyTable).show(lines, taught=self.taught)
        self.query_one("#evaluation").border_subtitle = footnote(
            line.assistance_request for line in lines
        )

    def _show_evaluation_hint(self) -> None:
        """Before any evaluation, say what it is and how to start it, instead of an empty table."""
        hint = self.query_one("#evaluation-hint", Static)
        table = self.query_one("#evaluation-table", TallyTable)
        evaluated = self.tally is not None
        hint.display = not evaluated
        table.display = evaluated
        if evaluated:
            return
        if self.session.policy is None:
            text = "Learn a policy first (l); e then lets the robot play simulated games."
        else:
            text = (
                f"Press e: the robot plays {self.games} simulated games on its own, and each "
                "situation is checked against the activity's usual rules (the paper's Table I) "
                "and against what you did."
            )
        hint.update(Content.styled(text, "bold"))

    def action_view(self, view: str) -> None:
        """Show the rules, the coverage or Table I."""
        self.query_one("#views", ContentSwitcher).current = view

    def _status(self, message: str | None = None, error: bool = False) -> None:
        if message is None:
            steps = sum(len(t) for t in self._chosen())
            message = (
                f"{len(self.chosen)} of {len(self.recordings)} chosen ({steps} steps) · "
                f"l learns · e evaluates on {self.games} games (+/-)"
            )
        style = "bold $text-error" if error else ""
        self.query_one("#teach-status", Static).update(Content.styled(message, style))
