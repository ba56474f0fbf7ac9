"""The Teach screen: choose demonstrations, learn a policy, read its rules, check coverage,
and evaluate it on simulated games as the paper's Table I."""

from typing import ClassVar

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.content import Content
from textual.screen import Screen
from textual.widgets import ContentSwitcher, DataTable, Footer, Header, Static

from facilitator.errors import FacilitatorError
from facilitator.tui.coverage import coverage
from facilitator.tui.datafolder import Recording
from facilitator.tui.guidance import plural
from facilitator.tui.session import ActivitySession
from facilitator.tui.widgets.tally import TallyTable, behavior_label, short, themed

#: Seed of the first evaluation game: apart from the seeds staff usually demonstrate with.
EVALUATION_SEED = 1000
GAME_CHOICES = (1, 5, 10, 20, 50, 100)


class TeachScreen(Screen[None]):
    """Learn from the recorded demonstrations and see what the robot learned."""

    AUTO_FOCUS = "#recordings"
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("space", "toggle", "Choose"),
        Binding("a", "choose_all", "Choose all", show=False),
        Binding("l", "learn", "Learn"),
        Binding("e", "evaluate", "Evaluate"),
        Binding("plus,equals_sign", "more_games", "More games", show=False),
        Binding("minus", "fewer_games", "Fewer games", show=False),
        Binding("1", "view('rules')", "Rules", show=False),
        Binding("2", "view('coverage')", "Coverage", show=False),
        Binding("3", "view('evaluation')", "Table I", show=False),
    ]

    def __init__(self, session: ActivitySession) -> None:
        super().__init__()
        self.session = session
        self.recordings: list[Recording] = []
        self.chosen: set[str] = set()
        self.games = 20

    def compose(self) -> ComposeResult:
        yield Header()
        with Vertical(id="recordings-box") as box:
            box.border_title = "Demonstrations · Space chooses · a all"
            table = DataTable(id="recordings", cursor_type="row", zebra_stripes=True)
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
        self.query_one("#coverage-table", DataTable).add_columns(
            "Covered", "Steps", "Activity state", "Request", "User state", "Expected"
        )
        self.reload(choose_new=True)
        if self.session.policy is not None:
            self._show_rules()

    def on_screen_resume(self) -> None:
        self.reload(choose_new=True)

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
                problem = themed(self, short(r.problem or "unreadable", 60), "bold $text-error")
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

    def action_toggle(self) -> None:
        """Choose or drop the highlighted demonstration."""
        table = self.query_one("#recordings", DataTable)
        if not self.recordings:
            return
        r = self.recordings[table.cursor_row]
        if r.trajectory is None:
            self._status(f"{r.path.name} cannot be used: {r.problem}", error=True)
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
        table.clear()
        titles = {b.name: b.title for b in self.session.repertoire.behaviors}
        for line in coverage(self.session.activity, self._chosen()):
            covered = "yes" if line.steps else "not yet"
            style = "" if line.steps else "bold $text-warning"
            expected = behavior_label(self, titles, line.expected, 64) if line.expected else ""
            cells = (
                covered,
                str(line.steps),
                line.label.activity_state,
                line.label.assistance_request,
                line.label.user_activity_state.replace("_", " "),
                expected or "(not in Table I)",
            )
            table.add_row(*(themed(self, c, style) for c in cells))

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
        text = "\n\n".join(policy.rules()) if policy is not None else ""
        self.query_one("#rules-text", Static).update(Content(text))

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
        self.app.call_from_thread(self._evaluated, tally, games)

    def _evaluated(self, tally, games: int) -> None:
        self.tally = tally
        self.query_one("#evaluation-table", TallyTable).show(tally.lines())
        players = self.session.activity.default_players
        self._status(
            f"Table I: {games} games · {players} players · {tally.steps} steps · "
            f"{tally.success_rate:.1%} as expected"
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
