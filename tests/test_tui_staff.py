"""The Demonstrate screen as staff meet it, driven through Textual's Pilot by keys alone.

What the staff guide promises, checked on what the screen shows: the next proposal stays in
view, key first, after a correction (notes go to the log of steps); one plain vocabulary, the
behaviors' staff labels, wherever staff look; a command that ends the game or that the room
does not bear out is asked about first, and redo gives back what undo took; the smaller
gaps (a missing microphone, a new game, a resumed game, keys that do nothing, ctrl+c, the
footer, the room and the panel at 80×24 and 160×50, Watch's room and help); and the habits
of good terminal apps: a footer that follows the mode, a message history, a help that
filters, the command palette.

The asking-first rules are the core's, decided from the activity: the last tests check them on
the sing-along of the plugin guide, with no Bingo word in sight.
"""

import asyncio
import threading
from pathlib import Path

import pytest
from textual.widgets import Input
from textual.widgets._footer import FooterKey

from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.learning import learn
from facilitator.models import Behavior, Command
from facilitator.recording import load_trajectory, save_trajectory
from facilitator.tui.app import TeachingApp
from facilitator.tui.datafolder import ActivityFolder
from facilitator.tui.demonstration import Demonstration, SessionSettings
from facilitator.tui.screens.demonstrate import DemonstrateScreen
from facilitator.tui.screens.dialogs import ConfirmDialog, MessagesScreen
from facilitator.tui.screens.help import HelpScreen, HelpSection
from facilitator.tui.screens.setup import SetupScreen
from facilitator.tui.screens.watch import WatchScreen
from facilitator.tui.scripted import keys_for, play_game
from facilitator.tui.session import StartOptions, counts_path
from facilitator.tui.voice import VoiceInput
from facilitator.tui.widgets.room import RoomView
from facilitator.tui.widgets.steplog import StepLog

NAMES = ("Mary", "John", "Ruth", "George")
#: The paper's terms, which only a table reproducing the paper (Table I) may show.
PAPER_TERMS = ("Valediction", "Navigate to user", "Request to remove", "Call Bingo number")


def run(coroutine):
    return asyncio.run(coroutine)


def new_app(data: Path, **options) -> TeachingApp:
    values = {"seed": 3, "coverage": True, "guided": False, "names": NAMES, **options}
    return TeachingApp("bingo", data_root=data, options=StartOptions(**values))


async def start(pilot) -> DemonstrateScreen:
    await pilot.pause()
    assert isinstance(pilot.app.screen, SetupScreen)
    await pilot.press("enter")
    assert isinstance(pilot.app.screen, DemonstrateScreen)
    return pilot.app.screen


async def settle(pilot) -> None:
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


async def instructed(pilot, until) -> None:
    """Give the instructed commands by key until ``until(observation)`` holds."""
    demo = pilot.app.session.demonstration
    while not until(demo.observation):
        await pilot.press(*keys_for(pilot.app, demo.activity.instructed(demo.observation)))
    await pilot.pause()


def screen_text(app) -> str:
    """Every line the terminal shows now."""
    return "\n".join(strip.text for strip in app.screen._compositor.render_strips())


def status(screen) -> str:
    """The status line under the boxes, its spacing flattened."""
    return " ".join(str(screen.query_one("#proposal").render()).split())


def log_text(screen) -> str:
    return "\n".join(str(entry) for entry in screen.query_one("#log", StepLog).entries)


def footer(app) -> list[str]:
    """The descriptions the footer of the screen shown offers, in order."""
    return [key.description for key in app.screen.query(FooterKey)]


# --- 2: the proposal stays in view -------------------------------------------------------------


@pytest.mark.parametrize("size", [(80, 24), (100, 30)])
def test_the_next_proposal_stays_in_view_key_first_after_a_correction(bingo, tmp_path, size):
    async def scenario():
        app = new_app(tmp_path, guided=True)
        async with app.run_test(size=size) as pilot:
            screen = await start(pilot)
            await pilot.press("g")
            await settle(pilot)
            # After the greeting the robot proposes something; call a number only if it is not
            # the proposal, so that the next key is a correction either way.
            proposed = screen.proposal.command
            correction = Command(behavior="joke")
            assert proposed != correction
            await pilot.press(app.session.keys["joke"])
            await settle(pilot)
            line = status(screen)
            new = screen.proposal
            assert new is not None
            # Key first, the whole proposal, and no note about the correction on this line.
            assert line.startswith(f"Enter {screen.describe_command(new.command)}"), line
            assert "Correction" not in line and "correction" not in line
            # The note went into the log of steps, under the step it is about.
            said = screen.describe_command(proposed)
            assert f"✎ correction: the robot proposed {said}" in log_text(screen)
            # Enter gives exactly what the line shows.
            steps = len(app.session.demonstration.steps)
            await pilot.press("enter")
            assert app.session.demonstration.steps[steps].command == new.command

    run(scenario())


def test_a_message_never_pushes_the_proposal_off_the_line(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path, guided=True)
        async with app.run_test(size=(100, 30)) as pilot:
            screen = await start(pilot)
            await instructed(pilot, lambda o: bool(o.requests))
            await settle(pilot)
            said = screen.describe_command(screen.proposal.command)
            await pilot.press("x")  # a key that does nothing: a long message follows
            line = str(screen.query_one("#proposal").render())
            assert line.lstrip().startswith("Enter") and said in line
            assert "'x' is not a key here" in line and len(line) <= 100
            # Cut where the line ends, with the history (ctrl+l) holding it whole.
            assert line.rstrip().endswith("ctrl+l")
            assert "ctrl+q quits" in app.messages.messages[-1].text

    run(scenario())


# --- 3: one vocabulary -------------------------------------------------------------------------


def test_a_behavior_is_shown_in_the_words_staff_say_for_it():
    plain = Behavior(name="sing_verse", phrases=("next verse", "sing on"), speech="La.")
    assert plain.label == "Next verse" and plain.title == "Sing verse"
    named = Behavior(name="go_to", phrases=("go to",), speech="Coming.", label="Walk over to")
    assert named.label == "Walk over to"


def test_staff_words_everywhere_staff_look_on_the_demonstrate_screen(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(120, 40)) as pilot:
            screen = await start(pilot)
            await instructed(pilot, lambda o: o.beside is not None)
            # The room's caption, the steps and the question for a player: the keys' words.
            room = room_text(screen.query_one(RoomView))
            assert "◆ Robot Go to Mary" in room
            steps = log_text(screen)
            assert "Go to Mary" in steps and "Greeting" in steps and "Call a number" in steps
            await pilot.press(app.session.keys["remove_markers"])
            assert status(screen).startswith("Remove markers: which player?")
            await pilot.press("escape", "v")
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog)
            assert "Say goodbye and end the game?" in str(dialog.question)
            await pilot.press("n", "f1")
            help_words = " ".join(str(s.render()) for s in app.screen.query(HelpSection))
            assert "Say goodbye" in help_words and "Remove markers, then the player" in help_words
            await pilot.press("escape")
            for term in PAPER_TERMS:
                assert term not in screen_text(app), term

    run(scenario())


def room_text(room: RoomView) -> str:
    """The room as the widget draws it now."""
    return "\n".join(str(line) for line in room.render().split("\n"))


# --- 4: no surprises: asking first, redo -------------------------------------------------------


def test_saying_goodbye_mid_game_asks_first_and_no_changes_nothing(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            demo = app.session.demonstration
            await pilot.press("g", "c", "c", "c")
            await pilot.press(app.session.keys["valediction"])
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog) and dialog.title_text == "End the game?"
            question = str(dialog.question)
            assert question.startswith("Say goodbye ends the game.")
            # Why, from the activity's own table: when the rules say goodbye, and what instead.
            assert "a winner has been celebrated" in question
            assert "The rules now say:" in question
            await pilot.press("n")
            assert not demo.done and len(demo.steps) == 4
            assert "Not given: Say goodbye" in status(app.screen)
            await pilot.press(app.session.keys["valediction"], "y")
            assert demo.done and len(demo.steps) == 5
            assert "game ended" in str(app.screen.question)  # then the offer to save

    run(scenario())


def test_celebrating_a_player_without_bingo_asks_first(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            demo = app.session.demonstration
            await pilot.press("g", "c")
            await pilot.press(app.session.keys["celebrate"], "3")
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog)
            question = str(dialog.question)
            assert "Celebrate is for when" in question and "shows bingo" in question
            assert "the room does not show now" in question
            assert question.rstrip().endswith("Celebrate → Ruth anyway?")
            assert "which player?" not in status(screen)  # the dialog asks now, not the line
            await pilot.press("n")
            assert len(demo.steps) == 2 and isinstance(app.screen, DemonstrateScreen)
            # Beside the player who asked, the help their card calls for, given to another
            # player, is asked about too.
            await instructed(pilot, lambda o: o.beside is not None)
            beside = demo.observation.beside
            helping = demo.activity.instructed(demo.observation).behavior
            other = next(u for u in demo.observation.users if u.id != beside.id)
            await pilot.press(app.session.keys[helping], str(other.seat + 1))
            assert isinstance(app.screen, ConfirmDialog)
            assert f"the player beside the robot: {beside.name}, not {other.name}" in str(
                app.screen.question
            )
            await pilot.press("y")  # staff may still insist: it is given and recorded
            assert demo.steps[-1].command == Command(behavior=helping, target=other.id)
            assert screen.demo is demo

    run(scenario())


def test_a_game_played_by_the_rules_is_never_interrupted(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            played = await play_game(pilot, accept=False, wait_for_learning=False)
            assert played.commands > 40
            # The only question is the offer to save, after the goodbye the rules called for.
            assert isinstance(app.screen, ConfirmDialog)
            assert "game ended" in str(app.screen.question)

    run(scenario())


def test_redo_gives_back_what_undo_took_until_another_command_is_given(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            demo = app.session.demonstration
            await pilot.press("g", "c", "c")
            called = demo.observation.called
            assert "Redo" not in footer(app)
            await pilot.press("backspace", "backspace")
            assert len(demo.steps) == 1 and "Redo" in footer(app)
            assert "↶ undone: step 3, Call a number" in log_text(screen)
            await pilot.press("ctrl+y", "ctrl+y")
            assert demo.observation.called == called and len(load_trajectory(demo.path)) == 3
            assert "↷ redone" in log_text(screen) and "Redo" not in footer(app)
            # Another command after an undo starts a new line of steps: nothing to redo.
            await pilot.press("backspace", app.session.keys["joke"], "ctrl+y")
            assert demo.steps[-1].command == Command(behavior="joke")
            assert "Nothing to redo" in status(screen)

    run(scenario())


# --- 7: the smaller gaps -----------------------------------------------------------------------


def test_no_microphone_is_said_in_staff_words_and_kept_whole_in_the_history(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        app.voice = VoiceInput(device="no such microphone")
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            await pilot.press("space")
            await settle(pilot)
            line = status(screen)
            assert line == "No microphone here: use the keys, or type with /", line
            details = [m.text for m in app.messages.messages if m.text.startswith("microphone:")]
            assert details and "--device" in details[0]

    run(scenario())


def test_a_new_game_keeps_the_names_typed_for_the_last_one(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path, names=None, players=None)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            setup = app.screen
            setup.query_one("#players", Input).value = "3"
            setup.query_one("#names", Input).value = "Ada, Bo, Cy"
            await pilot.press("enter", "g", "ctrl+n")
            again = app.screen
            assert isinstance(again, SetupScreen)
            assert again.query_one("#players", Input).value == "3"
            assert again.query_one("#names", Input).value == "Ada, Bo, Cy"
            assert again.query_one("#seed", Input).value != "3"  # a new game, not a replay

    run(scenario())


def test_a_resumed_game_keeps_its_counts_and_says_where_it_carries_on(bingo, tmp_path):
    async def first():
        app = new_app(tmp_path, guided=True)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            for _ in range(4):
                demo = app.session.demonstration
                await pilot.press(*keys_for(app, demo.activity.instructed(demo.observation)))
                await settle(pilot)
            path = app.session.demonstration.path
            return screen.query_one("#palette-box").border_subtitle, path

    async def second(counted, path):
        assert counts_path(path).exists()
        app = new_app(tmp_path, guided=True)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            # The offer sits over the game it is about, not a blank screen.
            assert isinstance(app.screen, ConfirmDialog)
            assert isinstance(app.screen_stack[-2], DemonstrateScreen)
            assert "Resume it from step 5?" in str(app.screen.question)
            assert app.screen_stack[-2].query_one(StepLog).border_title == "Steps · 4"
            await pilot.press("y")
            screen = app.screen
            assert screen.sub_title.endswith("· resumed")
            assert "carries on from step 5" in log_text(screen)
            assert screen.query_one("#palette-box").border_subtitle == counted
            assert counted.startswith("4 inputs")
            await play_game(pilot)
            await pilot.press("y")  # saved: the counts beside the file are no longer needed
            assert not counts_path(path).exists()

    run(second(*run(first())))


def test_keys_that_do_nothing_say_so(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            await pilot.press("q")
            assert "'q' is not a key here" in status(screen)
            await pilot.press("x")
            assert "'x' is not a key here" in status(screen)
            await pilot.press("7")
            assert "7 is a player's number" in status(screen)
            await pilot.press("g", app.session.keys["navigate_to_user"], "7")
            assert "No player 7; press 1 to 4" in status(screen)
            assert len(app.session.demonstration.steps) == 1

    run(scenario())


def test_ctrl_c_asks_before_quitting(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("ctrl+c")
            dialog = app.screen
            assert isinstance(dialog, ConfirmDialog) and "Quit the teaching app?" in str(
                dialog.question
            )
            assert "resumed" in str(dialog.detail)
            assert not any("ctrl+q" in m.text for m in app.messages.messages)  # no toast
            await pilot.press("n")
            assert isinstance(app.screen, DemonstrateScreen)
            await pilot.press("ctrl+c", "y")
            await pilot.pause()
        assert app.return_code == 0

    run(scenario())


def test_the_footer_follows_the_mode(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path, guided=True)
        async with app.run_test(size=(100, 30)) as pilot:
            screen = await start(pilot)
            await settle(pilot)
            assert screen.proposal is not None and footer(app)[0] == "Accept"
            assert "Demonstrate" not in footer(app)  # the screen shown needs no key
            await pilot.press(app.session.keys["navigate_to_user"])
            shown = footer(app)
            assert shown[:3] == ["Player", "Suggested player", "Cancel"], shown
            assert "Accept" not in shown
            await pilot.press("escape", "slash")
            assert footer(app)[0] == "Back to keys"
            await pilot.press("escape")
            await play_game(pilot)
            await pilot.press("n")  # not saved yet: the game is over
            shown = footer(app)
            assert "Save" in shown and "Speak" not in shown and "Accept" not in shown
            await pilot.press("ctrl+s")
            shown = footer(app)
            assert "New game" in shown and "Save" not in shown

    run(scenario())


def test_at_160_by_50_the_robot_stands_just_above_the_player_and_calls_stay_in_view(
    bingo, tmp_path
):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(160, 50)) as pilot:
            screen = await start(pilot)
            # Beside the last player, whose card is the lowest in the panel.
            await pilot.press("g")
            await pilot.press(app.session.keys["navigate_to_user"], "4", "y")
            lines = room_text(screen.query_one(RoomView)).splitlines()
            robot = next(i for i, line in enumerate(lines) if "◆ Robot" in line)
            assert "4 George" in lines[robot + 1]
            await pilot.pause()
            text = screen_text(app)
            panel = screen.query_one("#panel")
            top = text.splitlines()[panel.region.y + 1]
            assert "Called" in top or "No number called yet" in top

    run(scenario())


def test_at_80_by_24_a_whole_bingo_card_shows(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("g", "c")
            await pilot.pause()
            card = app.session.demonstration.world.cards[0]
            text = screen_text(app)
            for row in card.rows:
                cells = "".join(f"{n:>3} " for n in row).rstrip()
                assert any(cells in line for line in text.splitlines()), cells

    run(scenario())


@pytest.fixture
def learned(bingo, tmp_path) -> Path:
    """A data folder holding one scripted coverage game and the policy learned from it."""
    folder = tmp_path / "bingo"
    game = demonstrate(bingo, ScriptedDemonstrator(bingo), seed=11, players=4, coverage=True)
    save_trajectory(folder / "game.jsonl", game)
    learn([game], bingo).save(folder / "policy.json")
    return tmp_path


def test_watch_names_whom_the_robot_goes_to_and_its_help_lists_no_behaviors(learned):
    async def scenario():
        app = new_app(learned)
        async with app.run_test(size=(120, 40)) as pilot:
            await start(pilot)
            await pilot.press("f4")
            watch = app.screen
            assert isinstance(watch, WatchScreen)
            while not (watch.last and watch.last.record.decision.command.target):
                await pilot.press("s")
            target = watch.last.record.decision.command.target
            name = watch.runner.observation.user(target).name
            caption = next(
                line
                for line in room_text(watch.query_one(RoomView)).splitlines()
                if "◆ Robot" in line
            )
            assert f"→ {name}" in caption or f"to {name}" in caption, caption
            await pilot.press("f1")
            titles = [s.heading for s in app.screen.query(HelpSection)]
            assert "Behaviors" not in titles and titles[0].endswith("Watch")

    run(scenario())


def test_help_descriptions_wrap_in_their_own_column(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("f1")
            wrapped = 0
            for section in app.screen.query(HelpSection):
                lines = str(section.render()).splitlines()[1:]
                for line in lines:
                    if not line.startswith(" " * section.key_width):
                        continue
                    wrapped += 1  # a continuation: nothing under the key column
                assert all(len(line) <= section.content_size.width for line in lines)
            assert wrapped > 0  # at 80 columns some descriptions do wrap

    run(scenario())


# --- 8: habits of good terminal apps -----------------------------------------------------------


def test_the_message_history_keeps_every_message_and_filters(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("q", "g", "c", "backspace", "ctrl+l")
            history = app.screen
            assert isinstance(history, MessagesScreen)
            shown = str(history.query_one("#messages").render())
            assert "'q' is not a key here" in shown and "undone: step 2" in shown
            await pilot.press(*"undone")
            shown = str(history.query_one("#messages").render())
            assert "undone: step 2" in shown and "'q'" not in shown
            await pilot.press("escape")
            assert isinstance(app.screen, DemonstrateScreen)

    run(scenario())


def test_the_help_filters_as_staff_type(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await pilot.press("f1")
            assert isinstance(app.screen, HelpScreen)
            await pilot.press(*"redo")  # typed into the filter, which has the focus
            rows = [row for s in app.screen.query(HelpSection) if s.display for row in s.shown]
            assert rows == [("ctrl+y", "redo the step undone last")]
            await pilot.press(*"zzz")
            assert "No key matches 'redozzz'" in str(app.screen.query_one("#no-match").render())
            await pilot.press("escape")
            assert isinstance(app.screen, DemonstrateScreen)

    run(scenario())


def test_the_command_palette_gives_behaviors_and_actions_by_name(bingo, tmp_path):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(100, 30)) as pilot:
            await start(pilot)
            demo = app.session.demonstration
            await pilot.press("ctrl+p", *"greeting")
            await settle(pilot)
            await pilot.press("enter")
            await settle(pilot)
            assert demo.steps[-1].command == Command(behavior="greeting")
            # A behavior aimed at a player, found by the player's name, is asked about first
            # like the same keys (nobody asked for help yet).
            await pilot.press("ctrl+p", *"go to ruth")
            await settle(pilot)
            await pilot.press("enter")
            await settle(pilot)
            assert isinstance(app.screen, ConfirmDialog)
            await pilot.press("y")
            assert demo.steps[-1].command == Command(behavior="navigate_to_user", target="p3")
            await pilot.press("ctrl+p", *"undo the last")
            await settle(pilot)
            await pilot.press("enter")
            await settle(pilot)
            assert len(demo.steps) == 1

    run(scenario())


# --- the asking-first rules, on any activity ---------------------------------------------------


@pytest.fixture
def sing(tmp_path, singalong, singalong_installed) -> Demonstration:
    folder = ActivityFolder(tmp_path, singalong)
    settings = SessionSettings(players=3, seed=5, coverage=True, demonstrator="Ann")
    return Demonstration(singalong, folder, settings)


def test_a_command_that_ends_any_activity_is_asked_about_unless_its_rules_call_for_it(sing):
    caution = sing.caution(Command(behavior="goodbye"))
    assert caution is not None and caution.ends
    assert caution.reason.startswith("Say goodbye ends the game.")
    assert "The rules now say: Welcome everyone." in caution.reason
    assert sing.caution(Command(behavior="welcome")) is None  # what the rules say now
    assert sing.caution(Command(behavior="sing_verse")) is None  # style, not a contradiction
    while not sing.done:
        expected = sing.activity.instructed(sing.observation)
        assert sing.caution(expected) is None
        sing.give(expected)


def test_a_command_aimed_at_a_player_the_room_does_not_bear_out_is_asked_about(sing):
    sing.give(Command(behavior="welcome"))
    caution = sing.caution(Command(behavior="cheer_up", target="p2"))
    assert caution is not None and not caution.ends
    assert caution.question.endswith("anyway?") and "the room does not show" in caution.reason


def test_a_simulator_that_cannot_be_copied_is_replayed_to_try_a_command(sing):
    sing.give(Command(behavior="welcome"))
    sing.simulator.lock = threading.Lock()  # deepcopy refuses a lock
    assert sing.would_end(Command(behavior="goodbye"))
    assert not sing.would_end(Command(behavior="sing_verse"))
    assert not sing.done and len(sing.steps) == 1  # the game itself is untouched
