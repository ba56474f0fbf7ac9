"""The teaching app driven through Textual's Pilot, by keys alone, as staff would use it.

A whole coverage game of Bingo is demonstrated by keys, saved, learned from in the Teach
screen and evaluated there on 20 simulated games: the policy must be fully correct
(the paper's Scenario 3 at 100% in every Table I row). Other tests cover typing with
completion, undo, guided teaching, resuming, the Watch screen, the picker, the help screen
and the generic panel of an activity that supplies none.
"""

import asyncio
from pathlib import Path

import pytest
from test_check_activity import CountingActivity
from textual.color import Color

from facilitator.hookspecs import hookimpl
from facilitator.models import Command
from facilitator.plugins import PluginHost
from facilitator.recording import load_trajectory
from facilitator.tui.app import TeachingApp
from facilitator.tui.contrast import BACKGROUNDS, TEXT_COLOURS, contrast
from facilitator.tui.screens.demonstrate import DemonstrateScreen
from facilitator.tui.screens.dialogs import ConfirmDialog
from facilitator.tui.screens.help import HelpScreen
from facilitator.tui.screens.setup import SetupScreen
from facilitator.tui.screens.teach import TeachScreen
from facilitator.tui.screens.watch import WatchScreen
from facilitator.tui.scripted import keys_for, play_game
from facilitator.tui.session import StartOptions
from facilitator.tui.widgets.panel import GenericPanel
from facilitator.tui.widgets.room import RoomView
from facilitator.tui.widgets.steplog import StepLog
from facilitator.tui.widgets.tally import TallyTable


def run(coroutine):
    return asyncio.run(coroutine)


def new_app(data: Path, activity: str | None = "bingo", **options) -> TeachingApp:
    values = {"seed": 3, "coverage": True, "guided": False, **options}
    return TeachingApp(activity, data_root=data, options=StartOptions(**values))


async def start(pilot) -> DemonstrateScreen:
    """From the set-up screen, start the game with the values given on the command line."""
    assert isinstance(pilot.app.screen, SetupScreen)
    await pilot.press("enter")
    assert isinstance(pilot.app.screen, DemonstrateScreen)
    return pilot.app.screen


def flat(text: str) -> str:
    """``text`` with each run of spaces and line breaks as one space, as a reader takes it in."""
    return " ".join(text.split())


def shown(widget) -> str:
    """What ``widget`` shows, its spacing flattened."""
    return flat(str(widget.render()))


def table_cells(table) -> list[list[str]]:
    return [[str(c) for c in table.get_row_at(i)] for i in range(table.row_count)]


def test_a_coverage_game_by_keys_teaches_a_fully_correct_policy(tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            played = await play_game(pilot, accept=False, wait_for_learning=False)
            assert played.corrections == 0 and played.accepted == 0
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog) and "game ended" in str(dialog.question)
            await pilot.press("y")
            demo = app.session.demonstration
            assert demo.finished
            saved = load_trajectory(demo.path)
            assert saved.complete and len(saved) == played.commands
            assert [s.command for s in saved.steps] == [s.command for s in demo.steps]

            await pilot.press("f3")
            assert isinstance(app.screen, TeachScreen)
            teach = app.screen
            assert table_cells(teach.query_one("#recordings"))[0][0] == "✓"
            await pilot.press("l")
            await app.workers.wait_for_complete()
            await pilot.pause()
            assert app.session.policy is not None
            assert (tmp_path / "bingo" / "policy.json").exists()
            rules = str(teach.query_one("#rules-text").render())
            assert "Rule 1:" in rules and "Call a number" in rules

            await pilot.press("2")
            covered = table_cells(teach.query_one("#coverage-table"))
            assert len(covered) == 11
            assert all(row[0] == f"{row[1]} of {row[1]}" for row in covered)

            await pilot.press("e")
            await app.workers.wait_for_complete()
            await pilot.pause()
            tally = teach.tally
            assert tally.steps > 20 * 40
            lines = tally.lines()
            assert all(line.instances > 0 and line.success_rate == 1.0 for line in lines), lines
            shown = table_cells(teach.query_one("#evaluation-table", TallyTable))
            assert len(shown) == 11 and {row[0] for row in shown} == {"100%"}
            assert "100.0% as expected" in str(teach.query_one("#teach-status").render())

    run(scenario())


def test_typing_with_completion_and_choosing_a_player(tmp_path):
    async def scenario():
        app = new_app(tmp_path, names=("Ada", "Bo", "Cy", "Di"), players=4)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            demo = app.session.demonstration
            await pilot.press("slash", *"go to a")
            typed = screen.query_one("#typed")
            assert typed._suggestion == "go to Ada"  # the completion offered
            # Nobody asked for help: going to Ada is asked about first (y gives it).
            await pilot.press("right", "enter")
            assert isinstance(app.screen, ConfirmDialog)
            await pilot.press("y")
            assert demo.steps[-1].command == Command(behavior="navigate_to_user", target="p1")
            # A behavior aimed at a player, typed without one, asks for the player.
            await pilot.press("slash", *"encourage", "enter")
            assert "which player?" in shown(screen.query_one("#proposal"))
            await pilot.press("2", "y")
            assert demo.steps[-1].command == Command(behavior="encourage", target="p2")
            # Something that names no behavior is one clear line, and nothing is recorded.
            await pilot.press("slash", *"dance", "enter")
            assert "names no behavior" in shown(screen.query_one("#proposal"))
            assert len(demo.steps) == 2
            # By key: "u" asks which player; Esc cancels, Enter takes the one suggested (the
            # player beside the robot: Ada, whom it went to).
            go = app.session.keys["navigate_to_user"]
            await pilot.press(go)
            assert "Enter 1 Ada" in shown(screen.query_one("#proposal"))
            await pilot.press("escape")
            assert "Cancelled" in shown(screen.query_one("#proposal"))
            assert len(demo.steps) == 2
            await pilot.press(go, "enter", "y")
            assert demo.steps[-1].command == Command(behavior="navigate_to_user", target="p1")

    run(scenario())


def test_undo_takes_back_the_last_step_in_the_file_and_the_room(tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            demo = app.session.demonstration
            await pilot.press("g", "c", "c")
            room = screen.query_one(RoomView)
            called_before = demo.observation.called
            await pilot.press("backspace")
            await pilot.pause()
            assert len(demo.steps) == 2 and len(load_trajectory(demo.path)) == 2
            assert demo.observation.called == called_before[:-1]
            assert room.drawn_step == demo.observation.k == 2
            notes = "\n".join(str(e) for e in screen.query_one(StepLog).entries)
            assert "undone: step 3" in notes
            assert "Steps · 2" in screen.query_one(StepLog).border_title

    run(scenario())


def test_guided_teaching_proposes_and_enter_accepts(tmp_path):
    async def scenario():
        app = new_app(tmp_path, guided=True)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            # Nothing learned yet: the activity's usual rule is proposed.
            observation = app.session.demonstration.observation
            assert screen.proposal.command == app.session.activity.instructed(observation)
            played = await play_game(pilot, accept=True)
            # Every correction taught the robot one situation: far fewer than commands given.
            assert played.accepted > played.corrections
            assert played.corrections < 20
            counts = app.session.guidance.counts
            assert counts["accepted"] == played.accepted
            assert counts["corrected"] == played.corrections
            subtitle = screen.query_one("#palette-box").border_subtitle
            assert subtitle == (
                f"{played.commands} inputs · {played.accepted} accepted · "
                f"{played.corrections} correction{'' if played.corrections == 1 else 's'}"
            )
            # And the game taught the full policy: Scenario 3 at 100% in the Teach screen.
            await pilot.press("y", "f3", "l")
            await app.workers.wait_for_complete()
            await pilot.press("e")
            await app.workers.wait_for_complete()
            await pilot.pause()
            lines = app.screen.tally.lines()
            assert all(line.instances > 0 and line.success_rate == 1.0 for line in lines), lines

    run(scenario())


def test_closing_mid_game_offers_to_resume(tmp_path):
    async def first():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            for _ in range(7):
                await pilot.press(
                    *keys_for(
                        app, app.session.activity.instructed(app.session.demonstration.observation)
                    )
                )
            return app.session.demonstration.observation

    async def second(expected):
        app = new_app(tmp_path, seed=99)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog) and "stopped after 7 steps" in dialog.question
            await pilot.press("y")
            assert isinstance(app.screen, DemonstrateScreen)
            demo = app.session.demonstration
            assert len(demo.steps) == 7 and demo.observation == expected
            assert demo.settings.seed == 3  # the recorded game's seed, not the new default

    run(second(run(first())))


def test_declining_to_resume_sets_up_a_new_game(tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("g")
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            await pilot.press("n")
            assert isinstance(app.screen, SetupScreen)

    run(scenario())


def test_the_watch_screen_steps_plays_and_tallies(tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(120, 40)) as pilot:
            await start(pilot)
            await pilot.press("f4")
            watch = app.screen
            assert isinstance(watch, WatchScreen)
            assert "No policy yet" in str(watch.query_one("#watch-status").render())
            # A policy from a few steps only: it meets situations it never saw.
            await pilot.press("f2", "g", "c", "c")
            # The game being recorded is not chosen by itself; Space chooses it.
            await pilot.press("f3", "space", "l")
            await app.workers.wait_for_complete()
            await pilot.press("f4")
            await pilot.press("s", "s", "s")
            assert watch.runner.observation.k == 3
            assert watch.runner.tally.steps == 3
            await pilot.press("plus", "plus", "space")
            await pilot.pause(0.5)
            await pilot.press("space")
            assert watch.runner.tally.steps > 3
            assert watch.runner.unsure > 0
            status = str(watch.query_one("#watch-status").render())
            assert "paused at 50 steps/s (+/-)" in status and "unsure" in status
            entries = "\n".join(str(e) for e in watch.query_one(StepLog).entries)
            assert "? unsure" in entries
            await pilot.press("r")  # restart: the first game again, an empty tally
            assert watch.runner.observation.k == 0 and watch.runner.tally.steps == 0
            assert not watch.query_one(StepLog).entries

    run(scenario())


def test_the_picker_lists_installed_activities(tmp_path):
    async def scenario():
        app = new_app(tmp_path, activity=None)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            options = app.screen.query_one("#activities")
            assert options.option_count >= 1
            assert options.get_option_at_index(0).id == "bingo"
            await pilot.press("enter")
            assert isinstance(app.screen, SetupScreen)
            assert app.session.activity.name == "bingo"

    run(scenario())


def help_text(app) -> str:
    assert isinstance(app.screen, HelpScreen)
    return "\n".join(str(s.render()) for s in app.screen.query(".help-section"))


def help_words(app) -> str:
    """The help as a reader takes it in: wrapped descriptions read on as one line."""
    return flat(help_text(app))


def test_the_help_lists_every_key_of_the_demonstrate_screen(tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("question_mark")
            text = help_text(app)
            for key in (
                "Enter",
                "Space",
                "Backspace / ctrl+z",
                "ctrl+s",
                "ctrl+n",
                "Esc",
                "F1",
                "F2",
                "F3",
                "F4",
                "ctrl+q",
                "/",
                "1–9",
                "ctrl+y",
                "ctrl+l",
                "ctrl+p",
                "y / n",
            ):
                assert key in text, key
            for key in app.session.keys.values():
                assert f"\n{key} " in text
            await pilot.press("escape")
            assert isinstance(app.screen, DemonstrateScreen)
            await pilot.press("f1")
            assert isinstance(app.screen, HelpScreen)

    run(scenario())


@pytest.mark.parametrize("where", ["picker", "setup", "f2", "f3", "f4"])
def test_the_help_lists_every_key_of_each_screen_in_words(tmp_path, where):
    from facilitator.tui.screens.help import key_label

    async def scenario():
        app = new_app(tmp_path, activity=None if where == "picker" else "bingo")
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            if where.startswith("f"):
                await start(pilot)
                await pilot.press(where)
            below = app.screen
            await pilot.press("f1")
            text = help_words(app)
            for binding in (*below.BINDINGS, *app.BINDINGS):
                if binding.description:
                    said = binding.tooltip or binding.description
                    keys = binding.key_display or key_label(binding.key)
                    assert keys in text and flat(said[1:]) in text, said
            for keys, what in getattr(below, "HELP_KEYS", ()):
                assert keys in text and flat(what[1:]) in text
            await pilot.press("escape")
            assert app.screen is below

    run(scenario())


def test_a_bad_setup_is_one_clear_line_and_starts_nothing(tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            app.screen.query_one("#players").value = "3"
            app.screen.query_one("#names").value = "Ada, Bo"
            await pilot.press("enter")
            assert isinstance(app.screen, SetupScreen)
            error = str(app.screen.query_one("#error").render())
            assert "Names: 2 names for 3 players" in error
            assert not (tmp_path / "bingo").exists()

    run(scenario())


class _CountingPlugin:
    @hookimpl
    def facilitator_register_activities(self, register):
        register(CountingActivity())


def test_an_activity_without_a_panel_gets_the_generic_one(tmp_path):
    host = PluginHost(load_entry_points=False)
    host.register(_CountingPlugin(), name="counting")

    async def scenario():
        app = TeachingApp(
            "counting", data_root=tmp_path, host=host, options=StartOptions(seed=2, guided=False)
        )
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            panel = screen.query_one("#panel")
            assert isinstance(panel, GenericPanel)
            await pilot.press(app.session.keys["welcome"], app.session.keys["count"])
            observed = str(panel.query_one("#observed").render())
            assert "count: 1" in observed and "target:" in observed

    run(scenario())


@pytest.mark.parametrize("theme", ["textual-light", "textual-dark"])
def test_text_keeps_contrast_in_both_default_themes(tmp_path, theme):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            app.theme = theme
            screen = await start(pilot)
            while not app.session.demonstration.observation.requests:
                await pilot.press(
                    *keys_for(
                        app, app.session.activity.instructed(app.session.demonstration.observation)
                    )
                )
            variables = app.theme_variables
            background = Color.parse(variables["background"])
            for ground in BACKGROUNDS:  # the screen, tables and dialogs, panels
                colour = Color.parse(variables[ground])
                behind = background.blend(colour, colour.a).with_alpha(1.0)
                for name in TEXT_COLOURS:
                    assert contrast(Color.parse(variables[name]), behind) >= 4.5, (name, ground)
            # The room writes a player's request in the theme's (readable) warning colour, and
            # what the robot cannot see ("occluded") in its (readable) muted colour.
            room = screen.query_one(RoomView)

            def colours_of(words: str) -> set[str]:
                return {
                    segment.style.color.triplet.hex
                    for y in range(room.size.height)
                    for segment in room.render_line(y)
                    if words in segment.text
                }

            assert colours_of("asks") == {Color.parse(variables["text-warning"]).hex.lower()}
            muted = Color.parse(variables["foreground-muted"]).hex.lower()
            assert colours_of("occluded") == {muted}

    run(scenario())


def test_a_new_game_leaves_the_unfinished_one_resumable(tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("g", "c")
            first = app.session.demonstration
            await pilot.press("ctrl+n")
            assert isinstance(app.screen, SetupScreen)
            await pilot.press("f2")  # back to the game being played, nothing lost
            assert app.session.demonstration is first and len(first.steps) == 2
            await pilot.press("ctrl+n", "enter")
            second = app.session.demonstration
            assert second is not first and isinstance(app.screen, DemonstrateScreen)
            await pilot.press("g")
            assert second.path != first.path
        unfinished = {r.path: r.steps for r in app.session.folder.unfinished()}
        assert unfinished == {first.path: 2, second.path: 1}

    run(scenario())


def test_the_setup_form_is_filled_in_by_keys_and_the_game_follows_it(tmp_path):
    async def scenario():
        app = new_app(tmp_path, coverage=False)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            setup = app.screen
            assert setup.query_one("#seed").value == "3"  # the seed is shown, to replay a game
            assert "● Random game" in str(setup.query_one("#game").render())
            # Players: 3; names; the game kind with →; a new seed drawn, then one typed.
            await pilot.press("backspace", "3", "tab", *"Ada, Bo, Cy", "tab", "right", "tab")
            assert "● Coverage game" in str(setup.query_one("#game").render())
            drawn = []
            for _ in range(2):
                await pilot.press("ctrl+r")
                drawn.append(setup.query_one("#seed").value)
            assert all(0 <= int(seed) < 100_000 for seed in drawn) and drawn != ["3", "3"]
            await pilot.press("end", *["backspace"] * 6, "4", "2", "tab", "tab")
            # Guidance is off (--no-guidance); Space ticks it, and the tick shows without colour.
            guided = setup.query_one("#guided")
            assert app.focused is guided and "✓" not in str(guided.render())
            await pilot.press("space")
            assert "✓" in str(guided.render())
            await pilot.press("enter")  # Enter on the box starts the game, it does not untick it
            screen = app.screen
            assert isinstance(screen, DemonstrateScreen)
            demo = app.session.demonstration
            assert (demo.settings.players, demo.settings.names) == (3, ("Ada", "Bo", "Cy"))
            assert (demo.settings.coverage, demo.settings.seed) == (True, 42)
            assert app.session.guidance.enabled
            assert screen.sub_title == "seed 42 · coverage game"
            assert [u.name for u in demo.observation.users] == ["Ada", "Bo", "Cy"]
            await pilot.press("g")
        header = load_trajectory(demo.path).header
        assert (header.seed, header.players, header.coverage) == (42, 3, True)

    run(scenario())


def test_the_bingo_panel_shows_the_calls_and_each_card_with_its_markers(tmp_path):
    from facilitator_bingo.panel import CalledNumbers, PlayerCard

    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(120, 40)) as pilot:
            screen = await start(pilot)
            demo = app.session.demonstration
            # Play until the robot stands beside a player whose card carries a wrong marker.
            while not (
                demo.observation.beside is not None
                and demo.world.user(demo.observation.beside.id).activity_state
                == "incorrectly_marked"
            ):
                await pilot.press(*keys_for(app, demo.activity.instructed(demo.observation)))
            await pilot.pause()
            world, observation = demo.world, demo.observation
            called = str(screen.query_one(CalledNumbers).render())
            assert called.startswith(f"Called {len(world.called)}: ")
            assert called.endswith(f"{'BINGO'[(world.called[-1] - 1) // 15]}{world.called[-1]}")
            cards = list(screen.query(PlayerCard))
            assert len(cards) == len(observation.users)
            for card, user in zip(cards, observation.users, strict=True):
                text = str(card.render())
                lines = text.splitlines()
                seen = user.activity_state.replace("_", " ")
                true = world.user(user.id).activity_state.replace("_", " ")
                # What the robot observes comes first; what only the simulator knows, apart.
                assert lines[0] == f"{user.seat + 1} {user.name}"
                assert lines[1] == f"seen: {seen}"
                assert f"true: {true}" in lines[-2]
                marked = set(world.marked[user.seat])
                for number in marked & set(world.called):
                    assert f"{number:>3}●" in text
                for number in marked - set(world.called):
                    assert f"{number:>3}✗" in text
                for number in set(world.called) - marked:
                    if number in world.cards[user.seat].numbers:
                        assert f"{number:>3}○" in text
            helped = cards[observation.beside.seat]
            assert "✗" in str(helped.render())

    run(scenario())


def test_the_teach_screen_learns_from_the_chosen_games_only(tmp_path):
    from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
    from facilitator.plugins import default_host
    from facilitator.recording import save_trajectory

    bingo = default_host().activity("bingo")
    folder = tmp_path / "bingo"
    whole = demonstrate(bingo, ScriptedDemonstrator(bingo), seed=11, players=4, coverage=True)
    save_trajectory(folder / "a-whole.jsonl", whole)
    save_trajectory(folder / "b-short.jsonl", whole.model_copy(update={"steps": whole.steps[:5]}))
    (folder / "c-broken.jsonl").write_text("not a trajectory\n")

    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            await pilot.press("f3")
            teach = app.screen
            rows = table_cells(teach.query_one("#recordings"))
            assert [r[0] for r in rows] == ["✓", "✓", " "]  # the readable games are chosen
            assert rows[0][5] == str(len(whole)) and rows[1][5] == "5"
            assert rows[2][6].startswith("line 1: not valid JSON")
            status = lambda: str(teach.query_one("#teach-status").render())  # noqa: E731
            await pilot.press("down", "down", "space")
            assert "cannot be used" in status() and "c-broken.jsonl" in status()
            await pilot.press("up", "up", "space")  # drop the whole game
            assert status().startswith("1 of 3 chosen (5 steps)")
            await pilot.press("2")
            covered = {row[2]: row[:2] for row in table_cells(teach.query_one("#coverage-table"))}
            assert covered["Start ANR"] == ["—", "1"]
            assert covered["Help AR bingo"] == ["not yet", "0"]
            await pilot.press("l")
            await app.workers.wait_for_complete()
            await pilot.pause()
            assert "from 1 demonstration," in status()
            assert app.session.policy.decide(whole.steps[-1].observation).command != (
                whole.steps[-1].command
            )  # five steps never showed the end of the game
            first = (tmp_path / "bingo" / "policy.json").read_bytes()
            await pilot.press("a", "l")
            # A policy is there already: learning again asks first.
            assert isinstance(app.screen, ConfirmDialog) and "Replace" in str(app.screen.question)
            await pilot.press("n")
            assert "Kept the policy learned before" in status()
            assert (tmp_path / "bingo" / "policy.json").read_bytes() == first
            await pilot.press("l", "y")
            await app.workers.wait_for_complete()
            await pilot.pause()
            assert "from 2 demonstrations," in status()
            assert (tmp_path / "bingo" / "policy.previous.json").read_bytes() == first
            await pilot.press("a", "l")  # pressed again, "a" chooses none
            assert "Choose at least one demonstration first" in status()

    run(scenario())
