"""Trajectory files and atomic JSON files: round trips, crashes, bad lines, one-line errors.

Crashes are real: a child process is killed mid-recording, or the operating system's file
size limit makes a write fail half way, and the files are then read back.
"""

import json
import os
import signal
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import pytest
from pydantic import TypeAdapter
from test_check_activity import CountingActivity, CountingObservation

import facilitator.plugins
from facilitator.errors import DataFileError, FacilitatorError, UnknownActivityError
from facilitator.hookspecs import hookimpl
from facilitator.jsonio import atomic_write_text, read_json_model
from facilitator.models import Command, Observation, Step, Trajectory, TrajectoryHeader
from facilitator.plugins import PluginHost, default_host
from facilitator.recording import (
    NothingToUndoError,
    RecordingError,
    TrajectoryWriter,
    TruncatedTrajectoryWarning,
    load_trajectories,
    load_trajectory,
    save_trajectory,
)

CHILD_ENV = {**os.environ, "PYTHONPATH": str(Path(__file__).parent)}


def counting_game(seed: int = 1, players: int = 3) -> list[tuple[Observation, Command]]:
    """The (observation, command) steps of a counting game played by its instructed rules."""
    activity = CountingActivity()
    simulator = activity.simulator()
    observation = simulator.reset(seed=seed, players=players, coverage=True)
    steps = []
    while not observation.done:
        command = activity.instructed(observation)
        steps.append((observation, command))
        observation = simulator.apply(command).observation
    return steps


def header(players: int = 3, activity: str = "counting") -> TrajectoryHeader:
    return TrajectoryHeader(
        activity=activity, plugin_version="1.0", demonstrator="sam", seed=1, players=players
    )


def record(path: Path, steps: list[tuple[Observation, Command]], *, finish: bool = True) -> None:
    writer = TrajectoryWriter.create(path, header())
    for observation, command in steps:
        writer.append(observation, command)
    if finish:
        writer.finish()
    else:
        writer.close()


def lines_of(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def write_lines(path: Path, lines: list[dict | str]) -> None:
    path.write_text(
        "".join((line if isinstance(line, str) else json.dumps(line)) + "\n" for line in lines)
    )


@pytest.fixture
def counting_host(monkeypatch: pytest.MonkeyPatch) -> PluginHost:
    """Make the process-wide host one that knows only the counting activity."""

    class Plugin:
        @hookimpl
        def facilitator_register_activities(self, register):  # type: ignore[no-untyped-def]
            register(CountingActivity())

    host = PluginHost(load_entry_points=False)
    host.register(Plugin(), name="counting")
    monkeypatch.setattr(facilitator.plugins, "_default_host", host)
    return host


# --- recording and loading -------------------------------------------------------------------


def test_a_recorded_game_loads_back_equal(tmp_path: Path) -> None:
    game = counting_game()
    path = tmp_path / "game.jsonl"
    with TrajectoryWriter.create(path, header()) as writer:
        for observation, command in game:
            writer.append(observation, command)
    written = writer.trajectory
    assert written.complete and len(written) == len(game) > 5
    loaded = load_trajectory(path, CountingObservation)
    assert loaded == written
    assert all(type(step.observation) is CountingObservation for step in loaded.steps)
    assert [step.command for step in loaded.steps] == [command for _, command in game]
    kinds = [line["kind"] for line in lines_of(path)]
    assert kinds == ["header", *["step"] * len(game), "end"]


def test_the_observation_class_comes_from_the_activity_in_the_header(
    tmp_path: Path, counting_host: PluginHost
) -> None:
    path = tmp_path / "game.jsonl"
    record(path, counting_game())
    loaded = load_trajectory(path)
    assert isinstance(loaded.steps[0].observation, CountingObservation)
    assert loaded.steps[-1].observation.count == loaded.steps[-1].observation.target


def test_an_activity_that_is_not_installed_is_named_with_the_file(
    tmp_path: Path, counting_host: PluginHost
) -> None:
    path = tmp_path / "chess.jsonl"
    TrajectoryWriter.create(path, header(activity="chess")).close()
    with pytest.raises(UnknownActivityError) as caught:
        load_trajectory(path)
    assert str(caught.value).startswith(f"{path}: unknown activity 'chess' (installed: counting)")


def test_every_installed_activity_records_and_loads_a_game(
    tmp_path: Path, singalong_installed: PluginHost
) -> None:
    activities = default_host().activities()
    assert "singalong" in activities  # so there is always one, whatever else is blocked
    for name, activity in activities.items():
        simulator = activity.simulator()
        observation = simulator.reset(seed=2, players=activity.default_players)
        path = tmp_path / f"{name}.jsonl"
        made = header(players=activity.default_players, activity=name)
        with TrajectoryWriter.create(path, made) as writer:
            while not observation.done:
                command = activity.instructed(observation)
                writer.append(observation, command)
                observation = simulator.apply(command).observation
        loaded = load_trajectory(path)
        assert loaded == writer.trajectory
        assert {type(step.observation) for step in loaded.steps} == {activity.observation_type}


def test_each_step_is_on_disk_when_append_returns(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    writer = TrajectoryWriter.create(path, header())
    game = counting_game()
    for i, (observation, command) in enumerate(game[:4]):
        step = writer.append(observation, command)
        assert step.index == i
        assert len(load_trajectory(path, CountingObservation)) == i + 1
    assert not load_trajectory(path, CountingObservation).complete
    writer.close()


def test_an_existing_file_is_never_overwritten(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    path.write_text("precious\n")
    with pytest.raises(DataFileError) as caught:
        TrajectoryWriter.create(path, header())
    assert str(caught.value) == (
        f"{path}: already exists; choose another file name for the new demonstration"
    )
    assert path.read_text() == "precious\n"
    assert list(tmp_path.iterdir()) == [path]


def test_a_new_file_is_made_in_missing_folders_and_never_seen_without_header(
    tmp_path: Path,
) -> None:
    path = tmp_path / "staff" / "sam" / "game.jsonl"
    writer = TrajectoryWriter.create(path, header())
    assert lines_of(path)[0]["kind"] == "header"
    assert sorted(p.name for p in path.parent.iterdir()) == ["game.jsonl"]
    writer.close()


def test_a_step_with_the_wrong_number_of_users_is_refused_and_not_written(
    tmp_path: Path,
) -> None:
    path = tmp_path / "game.jsonl"
    writer = TrajectoryWriter.create(path, header(players=3))
    before = path.read_bytes()
    observation, command = counting_game(players=2)[0]
    with pytest.raises(RecordingError, match="the observation has 2 users, the header says 3"):
        writer.append(observation, command)
    assert path.read_bytes() == before
    writer.close()


def test_steps_of_one_recording_share_one_observation_class(tmp_path: Path) -> None:
    writer = TrajectoryWriter.create(tmp_path / "game.jsonl", header())
    observation, command = counting_game()[0]
    writer.append(observation, command)
    plain = Observation.model_validate(
        observation.model_dump(include=set(Observation.model_fields))
    )
    with pytest.raises(RecordingError, match="cannot record a Observation; the steps so far"):
        writer.append(plain, command)
    writer.close()


def test_undo_takes_back_the_last_step(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    game = counting_game()
    writer = TrajectoryWriter.create(path, header())
    for observation, command in game[:3]:
        writer.append(observation, command)
    taken = writer.undo()
    assert taken.index == 2 and taken.command == game[2][1]
    assert len(writer.steps) == 2
    again = writer.append(game[2][0], Command(behavior="goodbye"))
    assert again.index == 2
    trajectory = writer.finish()
    assert [line["kind"] for line in lines_of(path)] == [
        "header",
        "step",
        "step",
        "step",
        "undo",
        "step",
        "end",
    ]
    loaded = load_trajectory(path, CountingObservation)
    assert loaded == trajectory
    assert loaded.steps[2].command == Command(behavior="goodbye")


def test_undo_with_nothing_recorded_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    writer = TrajectoryWriter.create(path, header())
    writer.append(*counting_game()[0])
    writer.undo()
    with pytest.raises(NothingToUndoError) as caught:
        writer.undo()
    assert isinstance(caught.value, ValueError) and isinstance(caught.value, FacilitatorError)
    assert str(caught.value) == f"{path}: nothing to undo; no step is recorded"
    writer.close()


def test_a_finished_recording_takes_nothing_more(tmp_path: Path) -> None:
    writer = TrajectoryWriter.create(tmp_path / "game.jsonl", header())
    writer.finish()
    assert writer.closed
    for attempt in (lambda: writer.append(*counting_game()[0]), writer.undo, writer.finish):
        with pytest.raises(RecordingError, match="the recording is finished; cannot"):
            attempt()


def test_leaving_the_block_with_an_error_leaves_the_file_resumable(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    game = counting_game()
    with pytest.raises(KeyboardInterrupt), TrajectoryWriter.create(path, header()) as writer:
        for observation, command in game[:5]:
            writer.append(observation, command)
        raise KeyboardInterrupt
    assert writer.closed
    assert lines_of(path)[-1]["kind"] == "step"
    partial = load_trajectory(path, CountingObservation)
    assert not partial.complete and len(partial) == 5
    with TrajectoryWriter.resume(path, CountingObservation) as writer:
        assert len(writer.steps) == 5
        for observation, command in game[5:]:
            writer.append(observation, command)
    assert load_trajectory(path, CountingObservation) == Trajectory(
        header=partial.header, steps=writer.steps
    )
    assert len(writer.steps) == len(game)


def test_a_finished_file_cannot_be_resumed(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    record(path, counting_game())
    with pytest.raises(DataFileError, match=r"already finished .*record into a new file"):
        TrajectoryWriter.resume(path, CountingObservation)


def test_resuming_a_missing_file_creates_nothing(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.jsonl"
    with pytest.raises(DataFileError, match="not found"):
        TrajectoryWriter.resume(path, CountingObservation)
    assert not path.exists()


def test_two_writers_cannot_record_into_one_file(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    writer = TrajectoryWriter.create(path, header())
    with pytest.raises(DataFileError, match="another program is recording into it"):
        TrajectoryWriter.resume(path, CountingObservation)
    writer.close()
    TrajectoryWriter.resume(path, CountingObservation).close()


# --- crashes ------------------------------------------------------------------------------


def test_a_killed_recording_keeps_every_step_it_wrote(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    child = textwrap.dedent(
        f"""
        import os, signal
        from test_recording import counting_game, header
        from facilitator.recording import TrajectoryWriter

        writer = TrajectoryWriter.create({str(path)!r}, header())
        for observation, command in counting_game()[:7]:
            writer.append(observation, command)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    done = subprocess.run([sys.executable, "-c", child], env=CHILD_ENV, timeout=60)
    assert done.returncode == -signal.SIGKILL
    loaded = load_trajectory(path, CountingObservation)
    assert not loaded.complete
    assert [s.command for s in loaded.steps] == [c for _, c in counting_game()[:7]]


def test_a_line_cut_short_loads_up_to_the_last_whole_line_with_a_warning(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    game = counting_game()
    record(path, game[:4], finish=False)
    step = Step(index=4, observation=game[4][0], command=game[4][1]).model_dump_json()
    with path.open("a") as handle:
        handle.write(step[: len(step) // 2])
    with pytest.warns(TruncatedTrajectoryWarning) as caught:
        loaded = load_trajectory(path, CountingObservation)
    assert str(caught[0].message).startswith(f"{path}:6: last line cut short")
    assert "loaded the 4 steps before it" in str(caught[0].message)
    assert caught[0].filename == __file__
    assert len(loaded) == 4 and not loaded.complete


def test_resuming_removes_a_line_cut_short(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    game = counting_game()
    record(path, game[:4], finish=False)
    with path.open("ab") as handle:
        handle.write(b'{"kind": "step", "index": 4, "observ')
    with pytest.warns(TruncatedTrajectoryWarning, match="removed it, resuming after 4 steps"):
        writer = TrajectoryWriter.resume(path, CountingObservation)
    for observation, command in game[4:]:
        writer.append(observation, command)
    writer.finish()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loaded = load_trajectory(path, CountingObservation)
    assert loaded.complete and [s.command for s in loaded.steps] == [c for _, c in game]


def test_a_whole_last_line_without_its_newline_is_kept_on_resume(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    game = counting_game()
    record(path, game[:3], finish=False)
    path.write_bytes(path.read_bytes().rstrip(b"\n"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(load_trajectory(path, CountingObservation)) == 3
        with TrajectoryWriter.resume(path, CountingObservation) as writer:
            writer.append(*game[3])
        assert len(load_trajectory(path, CountingObservation)) == 4


def test_a_failed_write_leaves_only_whole_lines(tmp_path: Path) -> None:
    path = tmp_path / "game.jsonl"
    child = textwrap.dedent(
        f"""
        import os, resource, signal
        from test_recording import counting_game, header
        from facilitator.errors import DataFileError
        from facilitator.recording import TrajectoryWriter

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        writer = TrajectoryWriter.create({str(path)!r}, header())
        limit = os.path.getsize({str(path)!r}) + 2500
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        try:
            for observation, command in counting_game():
                writer.append(observation, command)
        except DataFileError as exc:
            print(exc)
            print(len(writer.steps))
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", child], env=CHILD_ENV, capture_output=True, text=True, timeout=60
    )
    message, kept = done.stdout.splitlines()
    assert message.startswith(f"{path}: cannot write (File too large")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loaded = load_trajectory(path, CountingObservation)
    assert len(loaded) == int(kept) > 0
    assert path.read_bytes().endswith(b"\n")


# --- bad files ------------------------------------------------------------------------------


@pytest.fixture
def recorded(tmp_path: Path) -> tuple[Path, list[dict]]:
    """A finished 4-step recording and its lines as dicts."""
    path = tmp_path / "game.jsonl"
    record(path, counting_game()[:4])
    return path, lines_of(path)


def _missing_user_id(lines: list[dict]) -> list[dict | str]:
    del lines[2]["observation"]["users"][1]["id"]
    return lines


def _bad_count(lines: list[dict]) -> list[dict | str]:
    lines[2]["observation"]["count"] = "many"
    return lines


BAD_LINES = {
    "missing field": (_missing_user_id, "3: observation.users[1].id: Field required"),
    "activity field": (
        _bad_count,
        "3: observation.count: Input should be a valid integer, unable to parse string",
    ),
    "not JSON": (
        lambda lines: [*lines[:2], '{"kind": "step", "index": 1,,}', *lines[3:]],
        "3: not valid JSON at column 29 (Expecting property name",
    ),
    "unknown kind": (
        lambda lines: [*lines[:2], {"kind": "jump"}, *lines[3:]],
        "3: kind: 'jump' is not a line kind (header, step, undo or end)",
    ),
    "no kind": (
        lambda lines: [*lines[:2], {"index": 1}, *lines[3:]],
        "3: kind: missing; every line has a kind: header, step, undo or end",
    ),
    "not an object": (
        lambda lines: [*lines[:2], "[1, 2]", *lines[3:]],
        "3: expected a JSON object",
    ),
    "step out of order": (
        lambda lines: [lines[0], lines[1], lines[3], lines[2], *lines[4:]],
        "3: step index 2 where index 1 comes next",
    ),
    "second header": (
        lambda lines: [lines[0], lines[0], *lines[1:]],
        "2: a second header line; a trajectory file has one header, on its first line",
    ),
    "end count": (
        lambda lines: [*lines[:-1], {**lines[-1], "steps": 9}],
        "6: the end line counts 9 steps, the file holds 4",
    ),
    "after the end": (
        lambda lines: [*lines, {"kind": "undo", "index": 3}],
        "7: a line after the end line; the end line must be the last",
    ),
    "undo of another step": (
        lambda lines: [*lines[:3], {"kind": "undo", "index": 0}, *lines[3:]],
        "4: undo of step 0, but the last step is 1",
    ),
    "undo too much": (
        lambda lines: [lines[0], {"kind": "undo", "index": 0}, *lines[1:]],
        "2: undo of step 0, but no step is left to take back",
    ),
    "players": (
        lambda lines: [{**lines[0], "players": 4}, *lines[1:]],
        "2: the step observes 3 users, the header says 4 players",
    ),
    "header not first": (lambda lines: lines[1:], "1: not a trajectory header (kind 'step')"),
    "header not JSON": (
        lambda lines: ["{oops", *lines[1:]],
        "1: not valid JSON at column 2 (Expecting property name enclosed in double quotes); "
        "the first line of a trajectory file is its header",
    ),
    "other format": (
        lambda lines: [{**lines[0], "format": "other.log"}, *lines[1:]],
        "1: not a facilitator trajectory (format 'other.log', expected 'facilitator.trajectory')",
    ),
    "newer version": (
        lambda lines: [{**lines[0], "version": 3}, *lines[1:]],
        "1: written by a newer facilitator (trajectory version 3, this one reads version 1); "
        "upgrade facilitator",
    ),
    "bad header field": (
        lambda lines: [{**lines[0], "seed": "x"}, *lines[1:]],
        "1: header: seed: Input should be a valid integer",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD_LINES))
def test_a_bad_line_is_one_error_naming_file_line_and_field(
    name: str, recorded: tuple[Path, list[dict]]
) -> None:
    path, lines = recorded
    change, expected = BAD_LINES[name]
    write_lines(path, change(lines))
    with pytest.raises(DataFileError) as caught:
        load_trajectory(path, CountingObservation)
    message = str(caught.value)
    assert message.startswith(f"{path}:{expected}"), message
    assert "\n" not in message


def test_blank_lines_are_ignored(recorded: tuple[Path, list[dict]]) -> None:
    path, lines = recorded
    write_lines(path, [lines[0], "", *lines[1:3], "   ", *lines[3:]])
    assert len(load_trajectory(path, CountingObservation)) == 4


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"", ": empty file; a trajectory file starts with its header line"),
        (b"\n \n", ": empty file; a trajectory file starts with its header line"),
        (b'{"kind": "hea', ":1: the header line is cut short"),
    ],
)
def test_a_file_without_a_header_is_one_clear_line(
    tmp_path: Path, content: bytes, expected: str
) -> None:
    path = tmp_path / "game.jsonl"
    path.write_bytes(content)
    with pytest.raises(DataFileError) as caught:
        load_trajectory(path, CountingObservation)
    assert str(caught.value).startswith(f"{path}{expected}")


def test_a_missing_trajectory_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(DataFileError, match=r"nowhere\.jsonl: not found"):
        load_trajectory(tmp_path / "nowhere.jsonl", CountingObservation)
    with pytest.raises(DataFileError, match=": is a folder"):
        load_trajectory(tmp_path, CountingObservation)


# --- whole files ------------------------------------------------------------------------------


def test_save_writes_a_trajectory_that_loads_back_equal(tmp_path: Path) -> None:
    source = tmp_path / "recorded.jsonl"
    record(source, counting_game())
    trajectory = load_trajectory(source, CountingObservation)
    copy = tmp_path / "copy.jsonl"
    save_trajectory(copy, trajectory)
    assert load_trajectory(copy, CountingObservation) == trajectory
    with pytest.raises(DataFileError, match="already exists; choose another file name"):
        save_trajectory(copy, trajectory)
    shorter = Trajectory(header=trajectory.header, steps=trajectory.steps[:2], complete=False)
    save_trajectory(copy, shorter, overwrite=True)
    assert load_trajectory(copy, CountingObservation) == shorter
    assert lines_of(copy)[-1]["kind"] == "step"


def test_several_trajectories_load_from_files_and_folders(tmp_path: Path) -> None:
    folder = tmp_path / "sam"
    for seed in (3, 1, 2):
        record(folder / f"game-{seed}.jsonl", counting_game(seed=seed))
    (folder / "notes.txt").write_text("not a trajectory")
    single = tmp_path / "extra.jsonl"
    record(single, counting_game(seed=9))
    loaded = load_trajectories([folder, single], CountingObservation)
    assert [len(t) for t in loaded] == [len(counting_game(seed=s)) for s in (1, 2, 3, 9)]
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(DataFileError, match=r"empty: no trajectory files \(\*.jsonl\)"):
        load_trajectories([empty], CountingObservation)


# --- atomic files -----------------------------------------------------------------------------


def test_an_atomic_write_replaces_the_whole_file_and_keeps_its_permissions(
    tmp_path: Path,
) -> None:
    path = tmp_path / "deep" / "policy.json"
    atomic_write_text(path, "first")
    path.chmod(0o640)
    atomic_write_text(path, "second ünïcode")
    assert path.read_text(encoding="utf-8") == "second ünïcode"
    assert path.stat().st_mode & 0o777 == 0o640
    assert os.listdir(path.parent) == ["policy.json"]


def test_a_failed_atomic_write_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    path = tmp_path / "policy.json"
    atomic_write_text(path, "old")
    with pytest.raises(UnicodeEncodeError):
        atomic_write_text(path, "half written \ud800 never")
    assert path.read_text() == "old"
    assert os.listdir(tmp_path) == ["policy.json"]


def test_an_atomic_write_can_refuse_to_overwrite(tmp_path: Path) -> None:
    path = tmp_path / "policy.json"
    atomic_write_text(path, "old", overwrite=False)
    with pytest.raises(DataFileError) as caught:
        atomic_write_text(path, "new", overwrite=False)
    assert str(caught.value) == f"{path}: already exists; choose another file name"
    assert path.read_text() == "old"
    assert os.listdir(tmp_path) == ["policy.json"]


def test_an_atomic_write_beyond_the_size_limit_changes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "policy.json"
    atomic_write_text(path, "old")
    child = textwrap.dedent(
        f"""
        import resource, signal
        from pathlib import Path
        from facilitator.errors import DataFileError
        from facilitator.jsonio import atomic_write_text

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))
        try:
            atomic_write_text(Path({str(path)!r}), "x" * 100_000)
        except DataFileError as exc:
            print(exc)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", child], capture_output=True, text=True, timeout=60, check=True
    )
    assert done.stdout.startswith(f"{path}: cannot write (File too large")
    assert path.read_text() == "old"
    assert os.listdir(tmp_path) == ["policy.json"]


def test_a_killed_atomic_writer_never_leaves_half_a_file(tmp_path: Path) -> None:
    path = tmp_path / "policy.json"
    size = 2_000_000
    child = textwrap.dedent(
        f"""
        import sys
        from pathlib import Path
        from facilitator.jsonio import atomic_write_text

        path = Path({str(path)!r})
        atomic_write_text(path, "a" * {size})
        print("ready", flush=True)
        while True:
            for letter in "bcd":
                atomic_write_text(path, letter * {size})
        """
    )
    process = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline() == "ready\n"
    try:
        process.wait(timeout=0.5)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
    text = path.read_text()
    assert len(text) == size and len(set(text)) == 1


def test_a_json_model_file_reads_back_validated(tmp_path: Path) -> None:
    path = tmp_path / "header.json"
    made = header()
    atomic_write_text(path, made.model_dump_json())
    assert read_json_model(path, TrajectoryHeader, "header") == made
    adapter = TypeAdapter(list[Command])
    atomic_write_text(path, '[{"behavior": "count"}, {"behavior": "help", "target": "p1"}]')
    assert read_json_model(path, adapter, "command list")[1] == Command(
        behavior="help", target="p1"
    )


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (None, "not found; give the path of a policy file"),
        ("", "empty file; expected a policy file"),
        ('{\n  "behavior": "count",\n  "target" }', "not valid JSON at line 3 column 12"),
        ('[{"behavior": "count"}, {"target": "p1"}]', "[1].behavior: Field required"),
        ('[{"behavior": "Count"}]', "[0].behavior: String should match pattern"),
        ('[{"behavior": "count", "loud": true}]', "[0].loud: Extra inputs are not permitted"),
        ('{"behavior": "count"}', "Input should be a valid array"),
    ],
)
def test_a_bad_json_model_file_is_one_line(
    tmp_path: Path, content: str | None, expected: str
) -> None:
    path = tmp_path / "policy.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(DataFileError) as caught:
        read_json_model(path, TypeAdapter(list[Command]), "policy")
    assert str(caught.value).startswith(f"{path}: {expected}")
    assert "\n" not in str(caught.value)


def test_a_folder_is_not_a_json_model_file(tmp_path: Path) -> None:
    with pytest.raises(DataFileError, match="is a folder; give the path of a policy file"):
        read_json_model(tmp_path, Command, "policy")
