"""What the robot is judged on, and how a learned policy is judged, in the real teaching app.

Driven through Textual's Pilot by keys, as staff would: the panels show every quantity the
usual rules count (numbers called since the last joke, the time left to answer); a teacher
whose jokes come at another rhythm than the usual rules is told that the robot does what
*they* did — 100% of their steps replayed through the policy, and ✓ in the Watch screen —
and, apart and labelled as such, how that compares with the activity's usual rules; guidance
proposes the usual rule (the joke included) where nothing learned applies, and marks a
proposal unsure only when it means something; the rules read as sentences in game order; and
the Teach screen's views say what to do before anything is learned or evaluated.
"""

import asyncio
import subprocess
import sys

import pytest
from test_check_activity import COUNT, GOODBYE, HELP, WELCOME, CountingActivity
from test_tui_app import new_app, start, table_cells

from facilitator.demonstrators import ScriptedDemonstrator, demonstrate
from facilitator.hookspecs import hookimpl
from facilitator.learning import learn
from facilitator.models import Command, Observation
from facilitator.plugins import PluginHost
from facilitator.recording import save_trajectory
from facilitator.situations import (
    AR,
    LONGEST_WAITING,
    Quantity,
    Situation,
    SituationTable,
    always,
    label,
)
from facilitator.tally import Demonstrated
from facilitator.tui.app import TeachingApp
from facilitator.tui.coverage import expected_behaviors, help_rows
from facilitator.tui.guidance import propose
from facilitator.tui.scripted import give, play_game
from facilitator.tui.session import StartOptions
from facilitator.tui.widgets.panel import GenericPanel, RuleReadings
from facilitator.tui.widgets.steplog import StepLog

#: The other teacher tells a joke after every twenty numbers; the usual rules say fifteen.
OTHER_RHYTHM = 20


def run(coroutine):
    return asyncio.run(coroutine)


def other_teacher(bingo) -> ScriptedDemonstrator:
    from facilitator_bingo import instructed

    return ScriptedDemonstrator(bingo, name="Ruth", rules=instructed.table(OTHER_RHYTHM))


def text_of(widget) -> str:
    return str(widget.render())


# --- what the usual rules count, shown while teaching ----------------------------------------


def test_the_bingo_panel_counts_the_numbers_since_the_last_joke(tmp_path, bingo):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            readings = screen.query_one("#panel").query_one("#readings", RuleReadings)
            demo = app.session.demonstration
            seen = []
            while demo.observation.calls_since_joke < 15 or demo.observation.requests:
                await give(pilot, bingo.instructed(demo.observation), accept=False)
                await pilot.pause()
                count = demo.observation.calls_since_joke
                shown = text_of(readings)
                assert f"numbers called since the last joke: {count} of 15" in shown
                seen.append(count)
            # Fifteen numbers since the greeting: the joke is due, and the panel says so.
            assert "15 of 15 · due" in text_of(readings)
            assert bingo.instructed(demo.observation).behavior == "joke"
            await give(pilot, Command(behavior="joke"), accept=False)
            await pilot.pause()
            assert "numbers called since the last joke: 0 of 15" in text_of(readings)
            assert seen[0] == 0 and max(seen) == 15

    run(scenario())


def test_the_trivia_panel_counts_the_time_left_to_answer(tmp_path, trivia):
    async def scenario():
        app = new_app(tmp_path, activity="trivia")
        async with app.run_test(size=(120, 40)) as pilot:
            screen = await start(pilot)
            readings = screen.query_one("#panel").query_one("#readings", RuleReadings)
            assert "time left to answer: no question open" in text_of(readings)
            demo = app.session.demonstration
            while not demo.observation.question_open:
                await give(pilot, trivia.instructed(demo.observation), accept=False)
            await pilot.pause()
            shown = text_of(readings)
            assert f"time left to answer: {demo.observation.time_left} of 3 turns" in shown
            assert "questions asked: 1 of" in shown

    run(scenario())


class CountingWithRules(CountingActivity):
    """The counting game with its instructed rules written as a situation table."""

    situations = SituationTable[Observation](
        (
            Situation("start", lambda o: not o.started, label("start", user_state="following"),
                      WELCOME, description="nobody has been welcomed yet"),
            Situation("help", lambda o: bool(o.requests), label("help", AR, "lost"), HELP,
                      LONGEST_WAITING, description="a player lost count"),
            Situation("count", lambda o: o.count < o.target,
                      label("count", user_state="following"), COUNT,
                      description="the target is not reached yet"),
            Situation("end", always, label("end", user_state="following"), GOODBYE,
                      description="the target is reached"),
        ),
        quantities=(Quantity("numbers counted", lambda o: f"{o.count} of {o.target}"),),
    )  # fmt: skip


class _CountingPlugin:
    @hookimpl
    def facilitator_register_activities(self, register):
        register(CountingWithRules())


def test_the_generic_panel_shows_what_the_usual_rules_count(tmp_path):
    host = PluginHost(load_entry_points=False)
    host.register(_CountingPlugin(), name="counting")

    async def scenario():
        options = StartOptions(seed=2, guided=False)
        app = TeachingApp("counting", data_root=tmp_path, host=host, options=options)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            panel = screen.query_one("#panel")
            assert isinstance(panel, GenericPanel)
            keys = app.session.keys
            await pilot.press(keys["welcome"], keys["count"], keys["count"])
            target = app.session.demonstration.observation.target
            shown = text_of(panel.query_one("#readings"))
            assert "What the usual rules count" in shown
            assert f"numbers counted: 2 of {target}" in shown

    run(scenario())


def test_every_situation_says_when_it_holds_and_what_the_robot_does(bingo, trivia):
    from facilitator_bingo import instructed

    for activity in (bingo, trivia):
        for situation in activity.situations.situations:
            assert situation.description, situation.name
    listed = expected_behaviors(bingo)
    # In the order they are checked, as the help and the staff guide list them: the first
    # that fits decides, so the greeting comes first and calling a number last.
    behaviors = [behavior for _, behavior, _ in listed]
    assert behaviors[:2] == ["Greeting", "Say goodbye"] and behaviors[-1] == "Call a number"
    when, behavior, whom = listed[-2]
    assert "15 numbers or more have been called since the last joke" in when
    assert (behavior, whom) == ("Tell a joke", "")
    rows = help_rows(bingo)
    assert rows[0] == ("1.", "when the robot has not greeted the players yet: Greeting")
    assert ("Go to", "the user who has waited longest") in {(b, w) for _, b, w in listed}
    # Jokes at another rhythm are the same table with the joke situation changed.
    other = instructed.table(OTHER_RHYTHM)
    assert "20 numbers or more" in next(s for s in other.situations if s.name == "socialize").said
    same = [
        (s.name, s.label, s.behavior, s.said) for s in other.situations if s.name != "socialize"
    ]
    assert same == [
        (s.name, s.label, s.behavior, s.said)
        for s in instructed.TABLE.situations
        if s.name != "socialize"
    ]
    assert instructed.TABLE.replacing("socialize", when=lambda o: False).display_order == (
        instructed.TABLE.display_order
    )


# --- judged first against the teacher, then against the usual rules ----------------------------


def test_a_teacher_with_another_joke_rhythm_sees_the_robot_do_what_they_did(tmp_path, bingo):
    teacher = other_teacher(bingo)

    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await start(pilot)
            await play_game(pilot, accept=False, decide=teacher.right)
            await pilot.press("y", "f3", "l")
            await app.workers.wait_for_complete()
            await pilot.pause()
            teach = app.screen
            status = text_of(teach.query_one("#teach-status"))
            steps = len(app.session.demonstration.steps)
            assert f"it does what you did in {steps} of {steps} steps" in status

            # Situation by situation: the robot does what you did; you joke later than usual.
            await pilot.press("2")
            rows = {row[2]: row for row in table_cells(teach.query_one("#coverage-table"))}
            for row in rows.values():
                assert row[0] == f"{row[1]} of {row[1]}" or row[0] == "not yet", row
            socialize = rows["Socialize ANR"]
            assert socialize[3] == "joke" and socialize[4] != f"{socialize[1]} of {socialize[1]}"
            notes = text_of(teach.query_one("#coverage-notes"))
            assert f"The robot does what you did in all {steps} steps" in notes

            # The usual rules, second and labelled as such: the joke comes later than they say.
            await pilot.press("e")
            await app.workers.wait_for_complete()
            await pilot.pause()
            assert "usual rules" in str(teach.query_one("#evaluation").border_title)
            status = text_of(teach.query_one("#teach-status"))
            assert "as you did in 100.0% of the" in status
            assert "the usual rules:" in status and "100.0% as expected" not in status
            lines = {line.activity_state: line for line in teach.tally.lines()}
            assert lines["Socialize"].success_rate < 0.5
            assert teach.taught.rate == 1.0 and teach.taught.steps > 1000

            # Watch: ✓ as you, never ✗; the usual rule named beside, not as a miss.
            await pilot.press("f4")
            watch = app.screen
            await pilot.press("plus", "plus", "plus", "plus", "space")
            while watch.runner.observation.calls_since_joke < OTHER_RHYTHM:
                await pilot.pause(0.05)
            await pilot.press("space")
            log = "\n".join(str(e) for e in watch.query_one(StepLog).entries)
            assert "✓ as you" in log and "✗" not in log
            assert "usual rule: Tell a joke" in log
            assert watch.runner.taught.rate == 1.0
            assert "as you did 100% of" in text_of(watch.query_one("#watch-status"))

    run(scenario())


def test_a_step_is_judged_against_the_teacher_s_own_command(bingo):
    teacher = other_teacher(bingo)
    games = [demonstrate(bingo, teacher, seed=3, players=4, coverage=True)]
    judge = Demonstrated(bingo.extractor(), games)
    jokes = [s for s in games[0].steps if s.command.behavior == "joke"]
    assert jokes and all(s.observation.calls_since_joke == OTHER_RHYTHM for s in jokes)
    joke = jokes[0].observation
    assert judge.judge(joke, Command(behavior="joke")).agrees
    said = judge.judge(joke, Command(behavior="call_number"))
    assert said.seen and not said.agrees and said.taught == Command(behavior="joke")
    # Aimed at a player: the player where the teacher's stood, whoever it is.
    helped = next(s for s in games[0].steps if s.command.behavior == "navigate_to_user")
    assert judge.judge(helped.observation, helped.command).agrees
    other = next(u.id for u in helped.observation.users if u.id != helped.command.target)
    wrong = judge.judge(helped.observation, helped.command.model_copy(update={"target": other}))
    assert wrong.seen and not wrong.agrees and wrong.taught == helped.command
    # Facts the teacher's games never showed: nothing to judge by.
    start = games[0].steps[0].observation
    odd = start.model_copy(update={"winner": start.users[0].id})
    assert not judge.judge(odd, Command(behavior="greeting")).seen


# --- guidance -----------------------------------------------------------------------------------


def test_guidance_proposes_the_usual_rule_where_nothing_learned_applies(tmp_path, bingo):
    async def scenario():
        app = new_app(tmp_path, guided=True)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await start(pilot)
            demo = app.session.demonstration
            await give(pilot, Command(behavior="greeting"))
            await app.workers.wait_for_complete()
            await pilot.pause()
            # One greeting learned: not "Greeting" again, but the usual rule, and sure of it.
            assert screen.proposal.command == Command(behavior="call_number")
            assert screen.proposal.reason == "the usual rule" and not screen.proposal.unsure
            reasons, unsure, jokes = set(), 0, 0
            while not demo.done:
                await app.workers.wait_for_complete()
                await pilot.pause()
                proposal = screen.proposal
                expected = bingo.instructed(demo.observation)
                assert proposal is not None and proposal.command == expected, demo.observation.k
                if expected.behavior == "joke":
                    jokes += 1
                    assert demo.observation.calls_since_joke >= 15
                reasons.add(proposal.reason)
                unsure += proposal.unsure
                await give(pilot, expected)
            # Every proposal was right, the first joke too; none was unsure.
            assert jokes >= 2 and unsure == 0
            assert {"the usual rule", "as you did here"} <= reasons
            assert app.session.guidance.counts["corrected"] == 0

    run(scenario())


def test_guidance_follows_a_teacher_who_differs_from_the_usual_rules(bingo):
    teacher = other_teacher(bingo)
    first = demonstrate(bingo, teacher, seed=3, players=4, coverage=True)
    policy = learn([first], bingo)
    from facilitator.tui.guidance import remember

    remember(policy, bingo, [first])
    second = demonstrate(bingo, teacher, seed=4, players=4, coverage=True)
    for step in second.steps:
        o = step.observation
        proposal = propose(o, policy, bingo)
        if o.beside is None and not o.requests and o.greeted and o.winner is None:
            # Between 15 and 19 numbers the usual rule says joke; this teacher calls on.
            assert proposal.command == step.command, o.calls_since_joke
            if 15 <= o.calls_since_joke < OTHER_RHYTHM:
                assert proposal.reason.endswith("not the usual rule")
                assert proposal.usual == Command(behavior="joke")
            assert not proposal.unsure


# --- rules in sentences, in game order ------------------------------------------------------


def test_the_rules_read_as_sentences_in_game_order(tmp_path, bingo):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(120, 40)) as pilot:
            await start(pilot)
            await play_game(pilot, accept=False, decide=ScriptedDemonstrator(bingo).right)
            await pilot.press("y", "f3", "l")
            await app.workers.wait_for_complete()
            await pilot.pause()
            rules = text_of(app.screen.query_one("#rules-text"))
            assert rules.startswith(
                "Rule 1: Greeting\n  When the robot has not greeted the players."
            )
            assert ": yes" not in rules and ": no" not in rules and " if they ask" in rules
            assert "When the card beside the robot shows bingo." in rules
            assert "at least 15 numbers called since the last joke" in rules
            heads = [line for line in rules.splitlines() if line.startswith("Rule ")]
            assert heads[-1].endswith("Say goodbye")
            # Where two rules could fit one situation, the one that goes first is named.
            assert "go first where they also fit" in rules or "goes first where" in rules
            return app.session.folder.policy_path

    path = run(scenario())
    printed = subprocess.run(
        [sys.executable, "-m", "facilitator.cli.main", "rules", str(path)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    from facilitator.policy import Policy

    # `facilitator rules` prints the very rules the app shows.
    assert "\n\n".join(Policy.load(path, bingo).rules(words=bingo.repertoire().labels)) in printed


@pytest.mark.parametrize(
    ("description", "negated"),
    [
        ("the robot has greeted the players", "the robot has not greeted the players"),
        ("a winner has been celebrated", "no winner has been celebrated"),
        ("the card beside the robot shows bingo", "the card beside the robot does not show bingo"),
        ("the time to answer is up", "the time to answer is not up"),
        ("they ask for assistance", "they do not ask for assistance"),
        ("every verse has been sung", "not every verse has been sung"),
        ("the singer beside the robot asks", "the singer beside the robot does not ask"),
    ],
)
def test_a_fact_is_said_as_not_so_in_plain_english(description, negated):
    from facilitator.sentences import amount, negate

    assert negate(description) == negated
    assert (amount(14.5, None), amount(None, 14.5), amount(None, 0.5)) == (
        "at least 15",
        "at most 14",
        "none",
    )
    assert amount(14.5, 29.5) == "15 to 29"


def test_a_single_joke_is_no_threshold_but_flagged_as_too_few(bingo):
    from facilitator_bingo import instructed

    once = ScriptedDemonstrator(bingo, rules=instructed.table(30))
    game = demonstrate(bingo, once, seed=3, players=4, coverage=True)
    assert sum(s.command.behavior == "joke" for s in game.steps) == 1
    policy = learn([game], bingo)
    text = "\n\n".join(policy.rules())
    assert "numbers called since the last joke" not in text  # no "at most 31"
    assert "here you also did Joke once, too few to learn it from" in text
    assert policy.unlearned() == ["Joke (shown once)"]


# --- views that say what to do ----------------------------------------------------------------


def test_the_teach_views_say_what_to_do_before_learning_and_evaluating(tmp_path, bingo):
    folder = tmp_path / "bingo"
    game = demonstrate(bingo, ScriptedDemonstrator(bingo), seed=11, players=4, coverage=True)
    save_trajectory(folder / "a-game.jsonl", game)

    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause()
            await pilot.press("f3")
            teach = app.screen
            assert "Press l to learn from 1 chosen game" in text_of(teach.query_one("#rules-text"))
            await pilot.press("2")
            assert "Press l to learn" in text_of(teach.query_one("#coverage-notes"))
            assert {row[0] for row in table_cells(teach.query_one("#coverage-table"))} == {"—"}
            await pilot.press("3")
            hint = teach.query_one("#evaluation-hint")
            assert hint.display and not teach.query_one("#evaluation-table").display
            assert "Learn a policy first (l)" in text_of(hint)
            await pilot.press("space")  # drop the game: nothing to learn from
            assert "Choose a game with Space" in text_of(teach.query_one("#rules-text"))
            await pilot.press("space", "l")
            await app.workers.wait_for_complete()
            await pilot.pause()
            await pilot.press("3")
            assert "Press e: the robot plays 20 simulated games" in text_of(hint)
            await pilot.press("e")
            await app.workers.wait_for_complete()
            await pilot.pause()
            assert not hint.display and teach.query_one("#evaluation-table").display

    run(scenario())


def test_a_thin_policy_is_unsure_in_watch_only_where_the_games_showed_nothing(tmp_path, bingo):
    async def scenario():
        app = new_app(tmp_path)
        async with app.run_test(size=(120, 40)) as pilot:
            await start(pilot)
            await pilot.press("g", "c", "c", "f3", "space", "l")
            await app.workers.wait_for_complete()
            await pilot.press("f4")
            watch = app.screen
            await pilot.press(*["s"] * 6)
            log = "\n".join(str(e) for e in watch.query_one(StepLog).entries)
            assert "Greeting  ✓ as you" in log
            assert "? unsure: new to your games" in log
            assert watch.runner.unsure > 0

    run(scenario())


@pytest.mark.parametrize("every", [10, OTHER_RHYTHM])
def test_a_policy_learns_a_teacher_s_own_rhythm_from_one_game(bingo, every):
    from facilitator_bingo import instructed

    teacher = ScriptedDemonstrator(bingo, rules=instructed.table(every))
    policy = learn([demonstrate(bingo, teacher, seed=3, players=4, coverage=True)], bingo)
    from facilitator.interaction import InteractionSystem

    system = InteractionSystem(bingo, policy)
    records = list(system.iter_simulate(games=5, players=4, seed=1000))
    assert all(teacher.right(r.observation) == r.command for r in records)
    assert system.tally.success_rate < 1.0  # and so not the usual rules
