"""The teaching app's logic without Textual: keys, typed commands, the room plan, recording
step by step with undo and resume, guidance counts, coverage, the set-up form's checks."""

import json

import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, Command
from facilitator.plugins import default_host
from facilitator.recording import load_trajectory
from facilitator.tui.commands import assign_keys, completions, parse
from facilitator.tui.coverage import coverage
from facilitator.tui.datafolder import ActivityFolder, default_data_root
from facilitator.tui.demonstration import Demonstration, SessionSettings
from facilitator.tui.guidance import Guidance, learn_policy
from facilitator.tui.roomplan import plan
from facilitator.tui.screens.setup import read_settings
from facilitator.tui.watching import WatchRun


@pytest.fixture(scope="module")
def bingo():
    return default_host().activity("bingo")


@pytest.fixture
def folder(tmp_path, bingo):
    return ActivityFolder(tmp_path, bingo)


def settings(**changes) -> SessionSettings:
    values = {"players": 4, "seed": 5, "coverage": True, "demonstrator": "Ann"}
    return SessionSettings(**{**values, **changes})


def play(demo: Demonstration, steps: int) -> None:
    for _ in range(steps):
        demo.give(demo.activity.instructed(demo.observation))


# --- keys and typed commands ---------------------------------------------------------------


def test_every_behavior_gets_its_own_memorable_key(bingo):
    keys = assign_keys(bingo.repertoire())
    assert len(set(keys.values())) == len(keys) == len(bingo.repertoire().behaviors)
    assert keys["greeting"] == "g" and keys["call_number"] == "c" and keys["joke"] == "j"
    assert all(len(k) == 1 for k in keys.values())


def test_keys_avoid_reserved_ones(bingo):
    keys = assign_keys(bingo.repertoire(), reserved="gc")
    assert "g" not in keys.values() and "c" not in keys.values()


def test_typed_phrases_name_behaviors_and_players(bingo):
    users = bingo.simulator().reset(seed=1, players=4).users
    r = bingo.repertoire()
    assert parse("Go to Mary", r, users).command == Command(
        behavior="navigate_to_user", target="p1"
    )
    assert parse("go to the front", r, users).command == Command(behavior="navigate_to_front")
    assert parse("encourage player three", r, users).command.target == "p3"
    assert parse("celebrate 4", r, users).command.target == "p4"
    assert parse("mark numbers", r, users).command is None  # the player is asked for next
    assert parse("call a number", r, users).command == Command(behavior="call_number")


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("dance", "names no behavior"),
        ("tell a joke to Mary", "not aimed at a player"),
        ("go to Zed", "no player 'zed'"),
        ("", "type a behavior"),
    ],
)
def test_a_typed_command_that_names_nothing_says_why(bingo, text, problem):
    users = bingo.simulator().reset(seed=1, players=4).users
    with pytest.raises(FacilitatorError, match=problem):
        parse(text, bingo.repertoire(), users)


def test_completions_offer_each_phrase_with_each_player(bingo):
    users = bingo.simulator().reset(seed=1, players=2, names=["Ada", "Bo"]).users
    found = completions(bingo.repertoire(), users)
    assert "go to Ada" in found and "go to Bo" in found and "call a number" in found
    assert "call a number Ada" not in found


# --- the room ------------------------------------------------------------------------------


def room_text(observation, world, width=50, height=12):
    return ["".join(text for text, _ in line) for line in plan(observation, world, width, height)]


def test_the_room_draws_each_player_with_what_the_robot_sees_and_the_truth_apart(bingo):
    sim = bingo.simulator()
    observation = sim.reset(seed=1, players=4, coverage=True)
    while not observation.requests:
        observation = sim.apply(bingo.instructed(observation)).observation
    asking = observation.requests[0]
    observation = sim.apply(Command(behavior="navigate_to_user", target=asking.id)).observation
    lines = room_text(observation, sim.world)
    rule = next(i for i, line in enumerate(lines) if "only the simulator knows" in line)
    seen, truth = "\n".join(lines[:rule]), "\n".join(lines[rule:])
    for user in observation.users:
        assert f"{user.seat + 1} {user.name}" in seen
    assert "asks 1st" in seen and OCCLUDED in seen
    # The simulator's truth (e.g. a card out of view) appears only below the rule.
    true_states = {u.activity_state.replace("_", " ").split()[0] for u in sim.world.users}
    assert all(state in truth for state in true_states)
    assert ("hidden" in truth) == (not sim.world.user(asking.id).visible)
    # The robot is drawn on the row just above the player it went to.
    robot_row = next(i for i, line in enumerate(lines) if "◆ Robot" in line)
    names_row = next(i for i, line in enumerate(lines) if asking.name in line)
    assert robot_row < names_row
    assert abs(lines[robot_row].index("◆") - lines[names_row].index(asking.name)) <= 6


def test_the_room_without_a_simulator_shows_no_truth(bingo):
    observation = bingo.simulator().reset(seed=2, players=3)
    lines = room_text(observation, None)
    assert not any("simulator" in line for line in lines)
    assert all(len(line) == 50 for line in lines)


def test_the_room_fits_any_size(bingo):
    sim = bingo.simulator()
    observation = sim.reset(seed=2, players=8)
    for width, height in ((10, 3), (30, 8), (200, 60)):
        lines = room_text(observation, sim.world, width, height)
        assert all(len(line) == max(10, width) for line in lines)


def test_a_crowded_room_keeps_each_request_s_place_in_the_queue(bingo):
    sim = bingo.simulator()
    observation = sim.reset(seed=3, players=8)
    while len(observation.requests) < 3:
        observation = sim.apply(Command(behavior="call_number")).observation
    for width in (48, 60):  # four and five cells a player
        lines = room_text(observation, sim.world, width=width)
        names = next(i for i, line in enumerate(lines) if "1 M" in line)
        asks = lines[names + 1]
        for place, user in enumerate(observation.requests, start=1):
            column = lines[names].index(f"{user.seat + 1} ")
            assert asks[column : column + 5].replace(" ", "").startswith(f"ask{place}"), asks


# --- recording a demonstration -------------------------------------------------------------


def test_each_command_is_on_disk_before_the_next_one(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    assert demo.path is None  # no file until the first command
    play(demo, 5)
    trajectory = load_trajectory(demo.path)
    assert len(trajectory) == 5 and not trajectory.complete
    assert [s.command for s in trajectory.steps] == [s.command for s in demo.steps]
    assert trajectory.header.seed == 5 and trajectory.header.demonstrator == "Ann"


def test_an_impossible_command_changes_nothing(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    play(demo, 2)
    before = demo.observation
    for bad in (
        Command(behavior="celebrate"),
        Command(behavior="joke", target="p1"),
        Command(behavior="fly"),
    ):
        with pytest.raises(FacilitatorError):
            demo.give(bad)
    assert demo.observation == before and len(load_trajectory(demo.path)) == 2


def test_undo_replays_the_game_without_the_last_step(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    play(demo, 6)
    after_five = Demonstration(bingo, ActivityFolder(folder.root / "other", bingo), settings())
    play(after_five, 5)
    demo.undo()
    assert demo.observation == after_five.observation and demo.world == after_five.world
    assert len(load_trajectory(demo.path)) == 5
    kinds = [json.loads(line)["kind"] for line in demo.path.read_text().splitlines()]
    assert kinds[-1] == "undo"


def test_a_game_played_to_its_end_is_saved_complete(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    while not demo.done:
        play(demo, 1)
    trajectory = demo.finish()
    assert trajectory.complete and load_trajectory(demo.path).complete
    with pytest.raises(FacilitatorError, match="saved"):
        demo.undo()


def test_an_unfinished_game_is_offered_and_resumes_where_it_stopped(folder, bingo):
    demo = Demonstration(bingo, folder, settings(names=("Ada", "Bo", "Cy", "Di")))
    play(demo, 9)
    demo.close()
    (unfinished,) = folder.unfinished()
    resumed = Demonstration.resume(bingo, folder, unfinished.path)
    assert len(resumed.steps) == 9 and resumed.observation == demo.observation
    assert [u.name for u in resumed.observation.users] == ["Ada", "Bo", "Cy", "Di"]
    play(resumed, 1)
    assert len(load_trajectory(unfinished.path)) == 10


def test_a_recording_being_made_elsewhere_cannot_be_resumed(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    play(demo, 3)
    with pytest.raises(FacilitatorError, match="another program is recording"):
        Demonstration.resume(bingo, folder, demo.path)


def test_unreadable_files_are_listed_with_their_problem(folder, bingo):
    folder.ensure()
    (folder.path / "broken.jsonl").write_text('{"kind": "header"}\n')
    (recording,) = folder.recordings()
    assert recording.trajectory is None and "broken.jsonl" in recording.problem
    assert folder.unfinished() == []


def test_the_data_root_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    assert default_data_root() == tmp_path / "facilitator"
    monkeypatch.delenv("XDG_DATA_HOME")
    assert default_data_root().parts[-3:] == (".local", "share", "facilitator")


# --- guidance, coverage, watching ----------------------------------------------------------


def test_guidance_counts_accepted_proposals_and_corrections(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    play(demo, 12)
    guidance = Guidance(policy=learn_policy(bingo, [demo.trajectory]))
    proposal = guidance.propose(demo.observation)
    assert proposal is not None
    right = bingo.instructed(demo.observation)
    wrong = Command(behavior="joke") if right.behavior != "joke" else Command(behavior="greeting")
    guidance.record(proposal.command, proposal)
    guidance.record(wrong, proposal)
    guidance.record(right, None)
    assert guidance.counts == {"accepted": 1, "corrected": 1, "unguided": 1}
    assert guidance.summary() == "3 inputs · 1 accepted · 1 correction"
    guidance.undo()
    assert guidance.inputs == 2
    assert Guidance(enabled=False, policy=guidance.policy).propose(demo.observation) is None


def test_coverage_counts_the_steps_of_each_table_row(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    play(demo, 3)
    lines = coverage(bingo, [demo.trajectory])
    assert len(lines) == len(bingo.table_rows())
    counts = {line.expected: line.steps for line in lines}
    assert counts["greeting"] == 1 and counts["call_number"] == 2 and counts["celebrate"] == 0


def test_a_watch_run_plays_every_game_and_tallies_it(folder, bingo):
    demo = Demonstration(bingo, folder, settings())
    while not demo.done:
        play(demo, 1)
    policy = learn_policy(bingo, [demo.finish()])
    run = WatchRun(bingo, policy, games=2, players=4, seed=40)
    steps = 0
    while (watched := run.step()) is not None:
        steps += 1
        assert watched.world.k == watched.observation.k
    assert run.finished and run.tally.steps == steps and run.tally.success_rate == 1.0


# --- the set-up form -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("players", "names", "seed", "problem"),
    [
        ("four", "", "1", "Players: 'four' is not a number"),
        ("0", "", "1", "Players: 0 is out of range"),
        ("3", "Ada, Bo", "1", "Names: 2 names for 3 players"),
        ("2", "Ada, ada", "1", "Names: two players share a name"),
        ("2", "", "x", "Seed: 'x' is not a whole number"),
        ("2", "", "-3", "Seed: must be 0 or more"),
    ],
)
def test_the_setup_form_names_the_wrong_field(players, names, seed, problem):
    with pytest.raises(FacilitatorError, match=problem):
        read_settings("Ann", players, names, False, seed)


def test_the_setup_form_reads_names_and_defaults_the_demonstrator():
    s = read_settings("  ", "2", " Ada , Bo ", True, "12")
    assert s == SessionSettings(
        demonstrator="staff", players=2, names=("Ada", "Bo"), coverage=True, seed=12
    )
