"""The Teach screen: choose demonstrations, learn a policy, read its rules, check coverage,
and evaluate it on simulated games as the paper's Table I."""

from typing import ClassVar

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
from facilitator.tally import Tally
from facilitator.tui.coverage import coverage
from facilitator.tui.datafolder import Recording
from facilitator.tui.guidance import plural
from facilitator.tui.session import ActivitySession
from facilitator.tui.widgets.tally import (
    TallyTable,
    behavior_label,
    footnote,
    is_wide,
    set_columns,
    short,
    situations,
    themed,
)

#: Seed of the first evaluation game: apart from the seeds staff usually demonstrate with.
EVALUATION_SEED = 1000
GAME_CHOICES = (1, 5, 10, 20, 50, 100)
COVERAGE_COLUMNS = ("Covered", "Steps", "Activity state", "Request", "User state", "Expected")
#: On a narrow terminal the situation takes one column, so that the expected behavior fits.
COVERAGE_NARROW_COLUMNS = ("Covered", "Steps", "Situation", "Expected")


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
        Binding("e", "evaluate", "Evaluate", tooltip="run the policy on simulated games (Table I)"),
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
            "Coverage",
            show=False,
            tooltip="the situations the chosen games covered, and which not yet",
        ),
        Binding(
            "3",
            "view('evaluation')",
            "Table I",
            show=False,
            tooltip="Table I: how the policy did on simulated games",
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
                cov.border_title = "2 Situations the chosen demonstrations covered"
                yield DataTable(id="coverage-table", cursor_type="row", zebra_stripes=True)
            with Vertical(id="evaluation") as ev:
                ev.border_title = "3 Table I: the policy on simulated games"
                yield TallyTable(self.session.repertoire, id="evaluation-table")
        yield Static(id="teach-status")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self.title = f"{self.session.activity.title} · Teach"
        self.query_one("#recordings", DataTable).add_columns(
            "Use", "Demonstration", "By", "Seed", "Game", "Steps", "State"
        )
        self.reload(choose_new=True)
        if self.session.policy is not None:
            self._show_rules()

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

    def _chosen(self):
        return [
            r.trajectory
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
        self._status()

    def action_choose_all(self) -> None:
        """Choose every readable demonstration (or none, if all were chosen)."""
        readable = {r.path.name for r in self.recordings if r.trajectory is not None}
        self.chosen = set() if readable <= self.chosen else readable
        self._fill_recordings()
        self._fill_coverage()
        self._status()

    def _fill_coverage(self) -> None:
        table = self.query_one("#coverage-table", DataTable)
        wide = is_wide(self)
        set_columns(table, COVERAGE_COLUMNS if wide else COVERAGE_NARROW_COLUMNS)
        titles = {b.name: b.title for b in self.session.repertoire.behaviors}
        lines = coverage(self.session.activity, self._chosen())
        labels = [
            (c.label.activity_state, c.label.assistance_request, c.label.user_activity_state)
            for c in lines
        ]
        for line, (stage, request, user), together in zip(
            lines, labels, situations(labels), strict=True
        ):
            covered = "yes" if line.steps else "not yet"
            style = "" if line.steps else "bold $text-warning"
            expected = behavior_label(self, titles, line.expected, 64) if line.expected else ""
            where = (stage, request, user.replace("_", " ")) if wide else (together,)
            cells = (covered, str(line.steps), *where, expected or "(not in Table I)")
            table.add_row(*(themed(self, c, style) for c in cells))
        self.query_one("#coverage").border_subtitle = footnote(
            line.label.assistance_request for line in lines
        )

    # --- learning and evaluating -------------------------------------------------------------

    def action_learn(self) -> None:
        """Learn a policy from the chosen demonstrations (in a worker) and save it."""
        chosen = self._chosen()
        if not chosen:
            self._status("Choose at least one demonstration first (Space)", error=True)
            return
        self._status(f"Learning from {len(chosen)} demonstrations…")
        self._learn(chosen)

    @work(thread=True, exclusive=True, group="teach")
    def _learn(self, chosen) -> None:
        from facilitator.learning import learn

        try:
            policy = learn(chosen, self.session.activity)
            path = self.session.folder.save_policy(policy)
        except FacilitatorError as exc:
            self.app.call_from_thread(self._status, f"Could not learn: {exc}", True)
            return
        if not get_current_worker().is_cancelled:
            self.app.call_from_thread(self._learned, policy, path, len(chosen))

    def _learned(self, policy, path, count: int) -> None:
        self.session.policy = policy
        if self.session.demonstration is not None:
            self.session.guidance.policy = policy
        self._show_rules()
        self.action_view("rules")
        self._status(
            f"Learned {plural(len(policy.rules()), 'rule')} from "
            f"{plural(count, 'demonstration')}, saved to {path.name}. e evaluates it"
        )

    def _show_rules(self) -> None:
        policy = self.session.policy
        rules = []
        for rule in policy.rules() if policy is not None else ():
            # Each rule's first line names its behavior; bold, so the eye finds the next one.
            head, _, body = rule.partition("\n")
            rules.append(Content.assemble((head, "bold"), "\n" if body else "", body))
        self.query_one("#rules-text", Static).update(Content("\n\n").join(rules))

    def action_more_games(self) -> None:
        """Evaluate on more games."""
        bigger = [n for n in GAME_CHOICES if n > self.games]
        self.games = bigger[0] if bigger else self.games
        self._status()

    def action_fewer_games(self) -> None:
        """Evaluate on fewer games."""
        smaller = [n for n in GAME_CHOICES if n < self.games]
        self.games = smaller[-1] if smaller else self.games
        self._status()

    def action_evaluate(self) -> None:
        """Run the policy on simulated games and fill Table I (in a worker)."""
        if self.session.policy is None:
            self._status("Learn a policy first (l)", error=True)
            return
        self.action_view("evaluation")
        self._status(f"Evaluating on {self.games} games…")
        self._evaluate(self.session.policy, self.games)

    @work(thread=True, exclusive=True, group="teach")
    def _evaluate(self, policy, games: int) -> None:
        from facilitator.interaction import InteractionSystem

        activity = self.session.activity
        system = InteractionSystem(activity, policy)

        def progress(done: int) -> None:
            """Say how far the evaluation is."""
            self.app.call_from_thread(self._status, f"Evaluating… game {done} of {games}")

        tally = system.simulate(
            games=games, players=activity.default_players, seed=EVALUATION_SEED, on_game=progress
        )
        # A newer run (e pressed again) cancelled this one; its result must not overwrite it.
        if not get_current_worker().is_cancelled:
            self.app.call_from_thread(self._evaluated, tally, games)

    def _evaluated(self, tally, games: int) -> None:
        self.tally = tally
        self._show_tally(tally)
        players = self.session.activity.default_players
        self._status(
            f"Table I: {games} games · {players} players · {tally.steps} steps · "
            f"{tally.success_rate:.1%} as expected"
        )

    def _show_tally(self, tally: Tally) -> None:
        lines = tally.lines()
        self.query_one("#evaluation-table", TallyTable).show(lines)
        self.query_one("#evaluation").border_subtitle = footnote(
            line.assistance_request for line in lines
        )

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
