"""The teaching app's logic without Textual: keys, typed commands, the room plan, recording
step by step with undo and resume, guidance counts, coverage, the set-up form's checks.

The activity taught is the sing-along of the plugin guide, so no activity plugin is needed.
"""

import json

import pytest

from facilitator.errors import FacilitatorError
from facilitator.models import OCCLUDED, Behavior, Command, Repertoire
from facilitator.recording import load_trajectory
from facilitator.tui.commands import assign_keys, completions, parse
from facilitator.tui.coverage import coverage
from facilitator.tui.datafolder import ActivityFolder, default_data_root
from facilitator.tui.demonstration import Demonstration, SessionSettings
from facilitator.tui.guidance import Guidance, learn_policy
from facilitator.tui.roomplan import plan
from facilitator.tui.screens.setup import read_settings
from facilitator.tui.watching import WatchRun

NAMES = ["Mary", "John", "Ruth", "Siobhan", "Ada", "Bo", "Cy", "Di"]


@pytest.fixture
def folder(tmp_path, singalong, singalong_installed):
    """The sing-along's data folder; its recordings read back as any reader's would, through
    the installed activity their header names."""
    return ActivityFolder(tmp_path, singalong)


def settings(**changes) -> SessionSettings:
    values = {"players": 4, "seed": 5, "coverage": True, "demonstrator": "Ann"}
    return SessionSettings(**{**values, **changes})


def play(demo: Demonstration, steps: int) -> None:
    for _ in range(steps):
        demo.give(demo.activity.instructed(demo.observation))


# --- keys and typed commands ---------------------------------------------------------------


def test_every_behavior_gets_its_own_memorable_key(singalong):
    keys = assign_keys(singalong.repertoire())
    assert len(set(keys.values())) == len(keys) == len(singalong.repertoire().behaviors)
    assert keys["welcome"] == "w" and keys["sing_verse"] == "s" and keys["cheer_up"] == "c"
    # "g" is taken by go_to, so go_back and goodbye get the next letter of their names.
    assert keys["go_to"] == "g" and keys["go_back"] == "b" and keys["goodbye"] == "o"
    assert all(len(k) == 1 for k in keys.values())


def test_keys_avoid_reserved_ones(singalong):
    keys = assign_keys(singalong.repertoire(), reserved="gc")
    assert "g" not in keys.values() and "c" not in keys.values()
    assert len(set(keys.values())) == len(keys)


def test_typed_phrases_name_behaviors_and_players(singalong):
    users = singalong.simulator().reset(seed=1, players=4, names=NAMES[:4]).users
    r = singalong.repertoire()
    assert parse("Go to Mary", r, users).command == Command(behavior="go_to", target="p1")
    assert parse("go back", r, users).command == Command(behavior="go_back")
    assert parse("cheer up player three", r, users).command.target == "p3"
    assert parse("cheer up 4", r, users).command.target == "p4"
    assert parse("go to", r, users).command is None  # the player is asked for next
    assert parse("next verse", r, users).command == Command(behavior="sing_verse")
    # The longest phrase that fits wins: "go to the front" is not "go to" a player.
    front = Behavior(name="go_front", phrases=("go to the front",), speech="To the front.")
    more = Repertoire(behaviors=(*r.behaviors, front))
    assert parse("go to the front", more, users).command == Command(behavior="go_front")
    assert parse("go to Ruth", more, users).command == Command(behavior="go_to", target="p3")


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("dance", "names no behavior"),
        ("next verse to Mary", "not aimed at a player"),
        ("go to Zed", "no player 'zed'"),
        ("", "type a behavior"),
    ],
)
def test_a_typed_command_that_names_nothing_says_why(singalong, text, problem):
    users = singalong.simulator().reset(seed=1, players=4, names=NAMES[:4]).users
    with pytest.raises(FacilitatorError, match=problem):
        parse(text, singalong.repertoire(), users)


def test_completions_offer_each_phrase_with_each_player(singalong):
    users = singalong.simulator().reset(seed=1, players=2, names=["Ada", "Bo"]).users
    found = completions(singalong.repertoire(), users)
    assert "go to Ada" in found and "go to Bo" in found and "next verse" in found
    assert "next verse Ada" not in found


# --- the room ------------------------------------------------------------------------------


def room_text(observation, world, width=50, height=12):
    return ["".join(text for text, _ in line) for line in plan(observation, world, width, height)]


def test_the_room_draws_each_player_with_what_the_robot_sees_and_the_truth_apart(singalong):
    sim = singalong.simulator()
    observation = sim.reset(seed=1, players=4, coverage=True)
    while not observation.requests:
        observation = sim.apply(singalong.instructed(observation)).observation
    asking = observation.requests[0]
    observation = sim.apply(Command(behavior="go_to", target=asking.id)).observation
    lines = room_text(observation, sim.world)
    rule = next(i for i, line in enumerate(lines) if "only the simulator knows" in line)
    seen, truth = "\n".join(lines[:rule]), "\n".join(lines[rule:])
    for user in observation.users:
        assert f"{user.seat + 1} {user.name}" in seen
    assert "asks 1st" in seen and OCCLUDED in seen
    # The simulator's truth (how singers the robot is not beside are) appears only below it.
    true_states = {u.activity_state.replace("_", " ").split()[0] for u in sim.world.users}
    assert all(state in truth for state in true_states)
    assert ("hidden" in truth) == (not sim.world.user(asking.id).visible)
    # The robot is drawn on the row just above the player it went to.
    robot_row = next(i for i, line in enumerate(lines) if "◆ Robot" in line)
    names_row = next(i for i, line in enumerate(lines) if asking.name in line)
    assert robot_row < names_row
    assert abs(lines[robot_row].index("◆") - lines[names_row].index(asking.name)) <= 6


def test_the_room_without_a_simulator_shows_no_truth(singalong):
    observation = singalong.simulator().reset(seed=2, players=3)
    lines = room_text(observation, None)
    assert not any("simulator" in line for line in lines)
    assert all(len(line) == 50 for line in lines)


def test_the_room_fits_any_size(singalong):
    sim = singalong.simulator()
    observation = sim.reset(seed=2, players=8)
    for width, height in ((10, 3), (30, 8), (200, 60)):
        lines = room_text(observation, sim.world, width, height)
        assert all(len(line) == max(10, width) for line in lines)


def test_a_crowded_room_keeps_each_request_s_place_in_the_queue(singalong):
    sim = singalong.simulator()
    observation = sim.reset(seed=3, players=8, names=NAMES)
    while len(observation.requests) < 3:
        assert observation.sung < observation.verses, "the song ended with fewer requests"
        observation = sim.apply(Command(behavior="sing_verse")).observation
    for width in (48, 60):  # four and five cells a player
        lines = room_text(observation, sim.world, width=width)
        names = next(i for i, line in enumerate(lines) if "1 M" in line)
        asks = lines[names + 1]
        for place, user in enumerate(observation.requests, start=1):
            column = lines[names].index(f"{user.seat + 1} ")
            assert asks[column : column + 5].replace(" ", "").startswith(f"ask{place}"), asks


# --- recording a demonstration -------------------------------------------------------------


def test_each_command_is_on_disk_before_the_next_one(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    assert demo.path is None  # no file until the first command
    play(demo, 5)
    trajectory = load_trajectory(demo.path)
    assert len(trajectory) == 5 and not trajectory.complete
    assert [s.command for s in trajectory.steps] == [s.command for s in demo.steps]
    assert trajectory.header.seed == 5 and trajectory.header.demonstrator == "Ann"


def test_an_impossible_command_changes_nothing(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    play(demo, 2)
    before = demo.observation
    for bad in (
        Command(behavior="cheer_up"),
        Command(behavior="sing_verse", target="p1"),
        Command(behavior="fly"),
    ):
        with pytest.raises(FacilitatorError):
            demo.give(bad)
    assert demo.observation == before and len(load_trajectory(demo.path)) == 2


def test_undo_replays_the_game_without_the_last_step(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    play(demo, 6)
    after_five = Demonstration(
        singalong, ActivityFolder(folder.root / "other", singalong), settings()
    )
    play(after_five, 5)
    demo.undo()
    assert demo.observation == after_five.observation and demo.world == after_five.world
    assert len(load_trajectory(demo.path)) == 5
    kinds = [json.loads(line)["kind"] for line in demo.path.read_text().splitlines()]
    assert kinds[-1] == "undo"


def test_a_game_played_to_its_end_is_saved_complete(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    while not demo.done:
        play(demo, 1)
    trajectory = demo.finish()
    assert trajectory.complete and load_trajectory(demo.path).complete
    with pytest.raises(FacilitatorError, match="saved"):
        demo.undo()


def test_an_unfinished_game_is_offered_and_resumes_where_it_stopped(folder, singalong):
    demo = Demonstration(singalong, folder, settings(names=("Ada", "Bo", "Cy", "Di")))
    play(demo, 9)
    demo.close()
    (unfinished,) = folder.unfinished()
    resumed = Demonstration.resume(singalong, folder, unfinished.path)
    assert len(resumed.steps) == 9 and resumed.observation == demo.observation
    assert [u.name for u in resumed.observation.users] == ["Ada", "Bo", "Cy", "Di"]
    play(resumed, 1)
    assert len(load_trajectory(unfinished.path)) == 10


def test_a_recording_being_made_elsewhere_cannot_be_resumed(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    play(demo, 3)
    with pytest.raises(FacilitatorError, match="another program is recording"):
        Demonstration.resume(singalong, folder, demo.path)


def test_unreadable_files_are_listed_with_their_problem(folder, singalong):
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


def test_guidance_counts_accepted_proposals_and_corrections(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    play(demo, 12)
    guidance = Guidance(policy=learn_policy(singalong, [demo.trajectory]))
    proposal = guidance.propose(demo.observation)
    assert proposal is not None
    right = singalong.instructed(demo.observation)
    wrong = Command(behavior="goodbye" if right.behavior != "goodbye" else "welcome")
    guidance.record(proposal.command, proposal)
    guidance.record(wrong, proposal)
    guidance.record(right, None)
    assert guidance.counts == {"accepted": 1, "corrected": 1, "unguided": 1}
    assert guidance.summary() == "3 inputs · 1 accepted · 1 correction"
    guidance.undo()
    assert guidance.inputs == 2
    assert Guidance(enabled=False, policy=guidance.policy).propose(demo.observation) is None


def test_coverage_counts_the_steps_of_each_table_row(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    play(demo, 3)
    lines = coverage(singalong, [demo.trajectory])
    assert len(lines) == len(singalong.table_rows())
    counts = {line.expected: line.steps for line in lines}
    assert counts["welcome"] == 1 and counts["sing_verse"] == 1 and counts["go_to"] == 1
    assert counts["cheer_up"] == counts["goodbye"] == 0


def test_a_watch_run_plays_every_game_and_tallies_it(folder, singalong):
    demo = Demonstration(singalong, folder, settings())
    while not demo.done:
        play(demo, 1)
    policy = learn_policy(singalong, [demo.finish()])
    run = WatchRun(singalong, policy, games=2, players=4, seed=40)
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
        ("2", "", "-3", "Seed: must be 0 to 4294967295"),
        ("2", "", "4294967296", "Seed: must be 0 to 4294967295"),
        ("13", "", "1", "Players: 13 is out of range; choose 1 to 12"),
    ],
)
def test_the_setup_form_names_the_wrong_field(players, names, seed, problem):
    with pytest.raises(FacilitatorError, match=problem):
        read_settings("Ann", players, names, False, seed)


def test_the_setup_form_allows_no_more_players_than_the_activity(trivia):
    most = trivia.max_players
    assert read_settings("Ann", str(most), "", False, "1", most=most).players == most
    with pytest.raises(FacilitatorError, match=f"Players: 7 is out of range; choose 1 to {most}"):
        read_settings("Ann", "7", "", False, "1", most=most)


def test_the_setup_form_reads_names_and_defaults_the_demonstrator():
    s = read_settings("  ", "2", " Ada , Bo ", True, "12")
    assert s == SessionSettings(
        demonstrator="staff", players=2, names=("Ada", "Bo"), coverage=True, seed=12
    )
