"""No hostile file hangs or crashes a command: each is refused with one line and exit code 2.

Every case here is a file a user could hand a command: a policy whose tree loops, a FIFO where
a file should be, JSON nested a hundred thousand deep, numbers too large or not finite, a
trajectory that validates field by field but describes an impossible game. Each must end the
command at once with ``facilitator: error: <file>: <what is wrong>; <what to do>`` as the only
line on standard error. FIFOs are tried in a subprocess with a timeout, as a read that blocks
would never return; everything else runs in-process under an alarm, so a loop fails the test
instead of hanging it.
"""

import contextlib
import json
import os
import signal
import struct
import subprocess
import sys
import zlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from facilitator.cli.main import main
from facilitator.errors import DataFileError

CLI = [sys.executable, "-m", "facilitator.cli.main"]
#: No refusal here takes more than a few seconds; a hang is caught well before pytest's own.
BOUND = 60
#: Stands for a number in a step until the text is written, so it can become any digits.
SENTINEL = 987654321987

needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")


# --- helpers --------------------------------------------------------------------------------------


@contextlib.contextmanager
def within(seconds: int) -> Iterator[None]:
    """Fail with TimeoutError if the block runs longer than ``seconds`` (a loop, a block)."""

    def expire(signum: int, frame: object) -> None:
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def one_line(code: int, stderr: str, needles: tuple[str, ...]) -> str:
    """The single error line, after checking exit code 2, no traceback and every needle."""
    assert code == 2, stderr
    assert "Traceback" not in stderr, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("facilitator: error: "), lines[0]
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def refused(capsys: pytest.CaptureFixture[str], argv: list[str], *needles: str) -> str:
    """Run the CLI in-process; it must refuse with one line holding every needle."""
    capsys.readouterr()
    with within(BOUND):
        code = main(argv)
    return one_line(code, capsys.readouterr().err, needles)


def refused_in_subprocess(argv: list[str], *needles: str) -> str:
    """Run the CLI in a subprocess that is killed if it blocks; it must refuse at once."""
    try:
        result = subprocess.run(
            [*CLI, *argv],
            capture_output=True,
            text=True,
            timeout=BOUND,
            stdin=subprocess.DEVNULL,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"facilitator {' '.join(argv)} still blocked after {BOUND} s")
    return one_line(result.returncode, result.stderr, needles)


def ok(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    """Run the CLI in-process; it must succeed (the unspoilt file, as a control)."""
    with within(BOUND * 5):
        code = main(argv)
    assert code == 0, capsys.readouterr().err


def write_step(
    source: Path, target: Path, change: Callable[[dict[str, Any]], None], *, digits: int = 0
) -> Path:
    """``source`` with its last step changed by ``change``; ``SENTINEL`` becomes ``digits``
    nines (JSON of more digits than Python writes)."""
    lines = source.read_text().splitlines()
    step = json.loads(lines[-2])  # the end line is last
    assert step["kind"] == "step"
    change(step)
    text = json.dumps(step)
    if digits:
        text = text.replace(str(SENTINEL), "9" * digits)
    lines[-2] = text
    target.write_text("\n".join(lines) + "\n")
    return target


def deep(levels: int) -> str:
    return "[" * levels + "]" * levels


# --- the files every test starts from -------------------------------------------------------------


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A real Bingo demonstration and the policy learned from it, a Trivia demonstration,
    a room file, a seat map, both activities' printed materials and an image."""
    import cv2
    import numpy as np

    from facilitator_bingo.perception.seats import SeatMap

    folder = tmp_path_factory.mktemp("made")
    files = {
        "bingo": folder / "bingo.jsonl",
        "policy": folder / "policy.json",
        "trivia": folder / "trivia.jsonl",
        "room": folder / "room.json",
        "seats": folder / "seats.json",
        "bingo_materials": folder / "bingo-materials",
        "trivia_materials": folder / "trivia-materials",
        "image": folder / "frame.png",
    }
    steps = [
        ["demo", "bingo", "--scripted", "--coverage", "--seed", "2", "-o", str(files["bingo"])],
        ["learn", str(files["bingo"]), "-o", str(files["policy"])],
        ["demo", "trivia", "--scripted", "--seed", "1", "-o", str(files["trivia"])],
        ["room", "bingo", "--players", "4", "-o", str(files["room"])],
        ["materials", "bingo", "--players", "2", "-o", str(files["bingo_materials"])],
        ["materials", "trivia", "--players", "2", "-o", str(files["trivia_materials"])],
    ]
    for argv in steps:
        assert main(argv) == 0, argv
    SeatMap.from_points([(20.0, 30.0), (80.0, 30.0)], 100, 60).save(files["seats"])
    _, png = cv2.imencode(".png", np.zeros((60, 100), dtype=np.uint8))
    files["image"].write_bytes(png.tobytes())
    return files


def test_the_unspoilt_files_are_accepted(made: dict[str, Path], capsys, tmp_path) -> None:
    """The control: every refusal below comes from what was spoilt, not from the files."""
    policy = str(made["policy"])
    ok(capsys, ["facilitate", "bingo", "--policy", policy, "--games", "1"])
    ok(capsys, ["rules", policy])
    ok(capsys, ["learn", str(made["bingo"]), "-o", str(tmp_path / "again.json")])
    ok(capsys, ["learn", str(made["trivia"]), "-o", str(tmp_path / "trivia.json")])
    ok(capsys, ["perceive", "bingo", "--ir", str(made["image"]), "--seats", str(made["seats"])])
    card = str(made["image"])
    ok(capsys, ["perceive", "bingo", card, "--materials", str(made["bingo_materials"])])
    ok(capsys, ["perceive", "trivia", card, "--materials", str(made["trivia_materials"])])


# --- a hand-edited policy -------------------------------------------------------------------------


def _tree(policy: dict[str, Any]) -> dict[str, Any]:
    tree: dict[str, Any] = policy["behavior_tree"]
    return tree


def _first_leaf(tree: dict[str, Any]) -> int:
    leaf: int = tree["feature"].index(-1)
    return leaf


def _target_tree(policy: dict[str, Any]) -> dict[str, Any]:
    return next(iter(policy["target_trees"].values()))


def _loop(policy: dict[str, Any]) -> None:
    _tree(policy)["left"][1] = 0  # node 1 leads back to the root


def _self_loop(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    inner = next(n for n, f in enumerate(tree["feature"]) if f != -1 and n > 0)
    tree["right"][inner] = inner


def _two_parents(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    tree["right"][0] = tree["left"][0]


def _child_out_of_range(policy: dict[str, Any]) -> None:
    _tree(policy)["left"][0] = 999


def _negative_child(policy: dict[str, Any]) -> None:
    _tree(policy)["right"][0] = -5


def _leaf_with_children(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    tree["left"][_first_leaf(tree)] = 1


def _stray_node(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    for name, value in [
        ("feature", -1),
        ("threshold", 0.0),
        ("left", -1),
        ("right", -1),
        ("missing_left", False),
        ("counts", [0] * len(tree["classes"])),
        ("ranges", None),
    ]:
        tree[name].append(value)


def _feature_out_of_range(policy: dict[str, Any]) -> None:
    _tree(policy)["feature"][0] = 999


def _negative_feature(policy: dict[str, Any]) -> None:
    _tree(policy)["feature"][0] = -7


def _unknown_behavior(policy: dict[str, Any]) -> None:
    # Renamed everywhere the policy names it, so only the activity can tell.
    tree = _tree(policy)
    old = tree["classes"][0]
    tree["classes"][0] = "dance"
    for rule in policy["rules"]:
        if rule["label"] == old:
            rule["label"] = "dance"
    policy["behavior_titles"]["dance"] = policy["behavior_titles"].pop(old)


def _nan_threshold(policy: dict[str, Any]) -> None:
    _tree(policy)["threshold"][0] = float("nan")


def _infinite_threshold(policy: dict[str, Any]) -> None:
    _tree(policy)["threshold"][0] = float("inf")


def _infinite_range(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    tree["ranges"][_first_leaf(tree)][0]["hi"] = float("-inf")


def _negative_count(policy: dict[str, Any]) -> None:
    _tree(policy)["counts"][0][0] = -3


def _huge_count(policy: dict[str, Any]) -> None:
    _tree(policy)["counts"][0][0] = 10**400


def _wrong_class_counts(policy: dict[str, Any]) -> None:
    _tree(policy)["counts"][0].append(1)


def _empty_tree(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    for name in ("feature", "threshold", "left", "right", "missing_left", "counts", "ranges"):
        tree[name] = []


def _empty_classes(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    tree["classes"] = []
    tree["counts"] = [[] for _ in tree["counts"]]


def _repeated_class(policy: dict[str, Any]) -> None:
    classes = _tree(policy)["classes"]
    classes[1] = classes[0]


def _target_classes(policy: dict[str, Any]) -> None:
    tree = _target_tree(policy)
    tree["classes"] = ["maybe", *tree["classes"][1:]]


def _target_tree_of_an_untargeted_behavior(policy: dict[str, Any]) -> None:
    policy["target_trees"]["greeting"] = _target_tree(policy)


def _target_feature_out_of_range(policy: dict[str, Any]) -> None:
    _target_tree(policy)["feature"][0] = 99


def _rule_feature_out_of_range(policy: dict[str, Any]) -> None:
    rule = next(r for r in policy["rules"] if r["conditions"])
    rule["conditions"][0]["feature"] = 99


def _short_ranges(policy: dict[str, Any]) -> None:
    tree = _tree(policy)
    leaf = _first_leaf(tree)
    tree["ranges"][leaf] = tree["ranges"][leaf][:2]


def _features_cut(policy: dict[str, Any]) -> None:
    policy["features"] = policy["features"][:3]


POLICY_CORRUPTIONS = [
    (_loop, "node 1 links to node 0, which is already in the tree"),
    (_self_loop, "which is already in the tree (a loop"),
    (_two_parents, "a node with two parents"),
    (_child_out_of_range, "links to node 999; the tree has"),
    (_negative_child, "links to node -5"),
    (_leaf_with_children, "is a leaf but has children"),
    (_stray_node, "is not reached from the root"),
    (_feature_out_of_range, "splits on feature 999, but there are"),
    (_negative_feature, "splits on feature -7"),
    (_unknown_behavior, "dance is not a behavior of bingo"),
    (_nan_threshold, "holds the number NaN"),
    (_infinite_threshold, "holds the number Infinity"),
    (_infinite_range, "holds the number -Infinity"),
    (_negative_count, "counts[0][0]: Input should be greater than or equal to 0"),
    (_huge_count, "counts[0][0]: Input should be less than or equal to"),
    (_wrong_class_counts, "class counts"),
    (_empty_tree, "the tree has no nodes"),
    (_empty_classes, "the tree has no classes"),
    (_repeated_class, "is listed more than once"),
    (_target_classes, "classes: must be yes or no"),
    (_target_tree_of_an_untargeted_behavior, "greeting is not a behavior of bingo that takes"),
    (_target_feature_out_of_range, "splits on feature 99"),
    (_rule_feature_out_of_range, "a condition on feature 99"),
    (_short_ranges, "keeps ranges of 2 features"),
    (_features_cut, "behavior_tree"),
]


@pytest.mark.parametrize(
    ("corrupt", "needle"), POLICY_CORRUPTIONS, ids=[c.__name__ for c, _ in POLICY_CORRUPTIONS]
)
def test_a_corrupted_policy_is_refused_on_load(
    made: dict[str, Path], capsys, tmp_path, corrupt: Callable[[dict[str, Any]], None], needle: str
) -> None:
    policy = json.loads(made["policy"].read_text())
    corrupt(policy)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(policy))
    line = refused(capsys, ["facilitate", "bingo", "--policy", str(bad), "--games", "1"], needle)
    assert f"{bad}: " in line
    refused(capsys, ["rules", str(bad)], str(bad), needle)


def test_a_corrupted_policy_says_what_to_do(made: dict[str, Path], capsys, tmp_path) -> None:
    policy = json.loads(made["policy"].read_text())
    _loop(policy)
    bad = tmp_path / "loop.json"
    bad.write_text(json.dumps(policy))
    refused(capsys, ["facilitate", "bingo", "--policy", str(bad)], "learn the policy again")


def test_a_policy_with_a_number_too_long_for_python_is_refused(
    made: dict[str, Path], capsys, tmp_path
) -> None:
    policy = json.loads(made["policy"].read_text())
    _tree(policy)["counts"][0][0] = SENTINEL
    bad = tmp_path / "long.json"
    bad.write_text(json.dumps(policy).replace(str(SENTINEL), "9" * 5000))
    refused(capsys, ["facilitate", "bingo", "--policy", str(bad)], str(bad), "4300 digits")


# --- FIFOs in place of files ----------------------------------------------------------------------


def _fifo(path: Path) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    os.mkfifo(path)
    return str(path)


@needs_fifo
def test_a_fifo_given_as_a_policy_is_refused(made: dict[str, Path], tmp_path) -> None:
    fifo = _fifo(tmp_path / "policy.json")
    refused_in_subprocess(["facilitate", "bingo", "--policy", fifo], fifo, "not a regular file")
    refused_in_subprocess(["rules", fifo], fifo, "not a regular file")
    refused_in_subprocess(
        ["run", "bingo", "--policy", fifo, "--robot", "local", "--room", "sim", "--mute"],
        fifo,
        "not a regular file",
    )


@needs_fifo
def test_a_fifo_given_as_a_trajectory_or_inside_a_folder_is_refused(tmp_path) -> None:
    fifo = _fifo(tmp_path / "game.jsonl")
    out = str(tmp_path / "policy.json")
    refused_in_subprocess(["learn", fifo, "-o", out], fifo, "not a regular file")
    inside = _fifo(tmp_path / "learned" / "game.jsonl")
    refused_in_subprocess(["learn", str(tmp_path / "learned"), "-o", out], inside, "not a regular")


@needs_fifo
def test_a_fifo_given_as_an_image_or_a_recording_is_refused(tmp_path) -> None:
    image = _fifo(tmp_path / "photo.png")
    refused_in_subprocess(["perceive", "bingo", image], image, "not a regular file")
    refused_in_subprocess(["perceive", "bingo", "--ir", image], image, "not a regular file")
    wav = _fifo(tmp_path / "command.wav")
    refused_in_subprocess(["listen", "bingo", "--wav", wav], wav, "not a regular file")


@needs_fifo
def test_a_fifo_given_as_a_room_file_or_seat_map_is_refused(
    made: dict[str, Path], tmp_path
) -> None:
    room = _fifo(tmp_path / "room.json")
    policy = str(made["policy"])
    refused_in_subprocess(
        ["run", "bingo", "--policy", policy, "--robot", "local", "--room", room, "--mute"],
        room,
        "not a regular file",
    )
    seats = _fifo(tmp_path / "seats.json")
    refused_in_subprocess(
        ["perceive", "bingo", "--ir", str(made["image"]), "--seats", seats],
        seats,
        "not a regular file",
    )


@needs_fifo
def test_a_fifo_among_the_printed_materials_is_refused(made: dict[str, Path], tmp_path) -> None:
    image = str(made["image"])
    card = _fifo(tmp_path / "bingo" / "card-9.json")
    refused_in_subprocess(
        ["perceive", "bingo", image, "--materials", str(tmp_path / "bingo")],
        card,
        "not a regular file",
    )
    cards = _fifo(tmp_path / "trivia" / "cards.json")
    refused_in_subprocess(
        ["perceive", "trivia", image, "--materials", str(tmp_path / "trivia")],
        cards,
        "not a regular file",
    )


@needs_fifo
def test_a_fifo_swapped_in_after_the_check_does_not_block_the_read(
    tmp_path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The check before opening passed for a regular file; a FIFO now stands in its place."""
    from facilitator import jsonio

    fifo = tmp_path / "policy.json"
    os.mkfifo(fifo)
    # Stands for the moment between the check and the open: the check saw a regular file.
    monkeypatch.setattr(jsonio, "check_regular", lambda path, what: None)
    with within(BOUND), pytest.raises(DataFileError, match="is not a regular file"):
        jsonio.read_bytes(fifo, "a policy file")


# --- JSON nested far too deep ---------------------------------------------------------------------


def test_deep_json_in_a_trajectory_is_refused(made: dict[str, Path], capsys, tmp_path) -> None:
    lines = made["bingo"].read_text().splitlines()
    out = str(tmp_path / "policy.json")
    cases = {
        "header": [deep(100_000), *lines[1:]],
        "step": [
            lines[0],
            lines[1],
            '{"kind": "step", "index": 1, "observation": ' + deep(100_000) + "}",
        ],
        "last line": [*lines[:3], "[" * 100_000],  # cut short, as a crash would leave it
    }
    for name, content in cases.items():
        path = tmp_path / f"{name.replace(' ', '-')}.jsonl"
        text = "\n".join(content) + ("" if name == "last line" else "\n")
        path.write_text(text)
        refused(capsys, ["learn", str(path), "-o", out], f"{path}:", "nested 10000")


def test_deep_json_as_a_policy_is_refused(capsys, tmp_path) -> None:
    bad = tmp_path / "deep.json"
    bad.write_text('{"format": "facilitator.policy", "rules": ' + deep(100_000) + "}")
    refused(capsys, ["facilitate", "bingo", "--policy", str(bad)], str(bad), "nested 100001 deep")
    refused(capsys, ["rules", str(bad)], str(bad), "nested 100001 deep")


def test_deep_json_as_a_room_file_seat_map_or_manifest_is_refused(
    made: dict[str, Path], capsys, tmp_path
) -> None:
    room = tmp_path / "room.json"
    room.write_text(deep(100_000))
    policy = str(made["policy"])
    refused(
        capsys,
        ["run", "bingo", "--policy", policy, "--robot", "local", "--room", str(room), "--mute"],
        str(room),
        "nested 100000 deep",
    )
    seats = tmp_path / "seats.json"
    seats.write_text(deep(100_000))
    image = str(made["image"])
    refused(capsys, ["perceive", "bingo", "--ir", image, "--seats", str(seats)], "nested 100000")
    (tmp_path / "bingo").mkdir()
    (tmp_path / "bingo" / "card-1.json").write_text(deep(100_000))
    argv = ["perceive", "bingo", image, "--materials", str(tmp_path / "bingo")]
    refused(capsys, argv, "card-1.json", "nested 100000 deep")
    (tmp_path / "trivia").mkdir()
    (tmp_path / "trivia" / "cards.json").write_text(deep(100_000))
    argv = ["perceive", "trivia", image, "--materials", str(tmp_path / "trivia")]
    refused(capsys, argv, "cards.json", "nested 100000 deep")


# --- numbers too large, or not numbers at all -----------------------------------------------------


def _calls_since_joke(step: dict[str, Any]) -> None:
    step["observation"]["calls_since_joke"] = SENTINEL


def _step_number(step: dict[str, Any]) -> None:
    step["observation"]["k"] = SENTINEL


def _request_since(step: dict[str, Any]) -> None:
    user = step["observation"]["users"][0]
    user["assistance_request"], user["request_since"] = True, SENTINEL


@pytest.mark.parametrize(
    ("change", "digits", "needle"),
    [
        (_calls_since_joke, 400, "calls_since_joke: Input should be less than or equal to 75"),
        (_calls_since_joke, 5000, "a number longer than 4300 digits"),
        (_step_number, 400, "observation.k: Input should be less than or equal to"),
        (_request_since, 400, "request_since: Input should be less than or equal to"),
    ],
)
def test_integers_too_large_in_a_trajectory_are_refused(
    made: dict[str, Path], capsys, tmp_path, change, digits: int, needle: str
) -> None:
    bad = write_step(made["bingo"], tmp_path / "big.jsonl", change, digits=digits)
    refused(capsys, ["learn", str(bad), "-o", str(tmp_path / "p.json")], f"{bad}:", needle)


def test_a_seed_too_large_in_a_header_is_refused(made: dict[str, Path], capsys, tmp_path) -> None:
    lines = made["bingo"].read_text().splitlines()
    header = json.loads(lines[0])
    header["seed"] = SENTINEL
    lines[0] = json.dumps(header).replace(str(SENTINEL), "9" * 400)
    bad = tmp_path / "seed.jsonl"
    bad.write_text("\n".join(lines) + "\n")
    refused(capsys, ["learn", str(bad), "-o", str(tmp_path / "p.json")], f"{bad}:1", "seed")


@pytest.mark.parametrize(
    ("where", "token"),
    [("users", "NaN"), ("users", "Infinity"), ("robot", "-Infinity"), ("robot", "1e999")],
)
def test_positions_that_are_not_finite_are_refused(
    made: dict[str, Path], capsys, tmp_path, where: str, token: str
) -> None:
    def place(step: dict[str, Any]) -> None:
        observation = step["observation"]
        target = observation["users"][0] if where == "users" else observation["robot"]
        target["location"]["x"] = SENTINEL

    bad = write_step(made["bingo"], tmp_path / "odd.jsonl", place)
    bad.write_text(bad.read_text().replace(str(SENTINEL), token))
    line = refused(capsys, ["learn", str(bad), "-o", str(tmp_path / "p.json")], f"{bad}:")
    assert "location.x: Input should be a finite number" in line


def test_numbers_that_are_not_finite_are_refused_in_settings_and_materials(
    made: dict[str, Path], capsys, tmp_path
) -> None:
    room = tmp_path / "room.json"
    room.write_text(made["room"].read_text().replace('"yaw": 0.0', '"yaw": NaN', 1))
    policy = str(made["policy"])
    argv = ["run", "bingo", "--policy", policy, "--robot", "local", "--room", str(room), "--mute"]
    refused(capsys, argv, str(room), "front.yaw: Input should be a finite number")
    seats = tmp_path / "seats.json"
    raw = json.loads(made["seats"].read_text())
    raw["seats"][0]["x"] = SENTINEL
    seats.write_text(json.dumps(raw).replace(str(SENTINEL), "Infinity"))
    image = str(made["image"])
    argv = ["perceive", "bingo", "--ir", image, "--seats", str(seats)]
    refused(capsys, argv, str(seats), "holds the number Infinity")
    for activity, name in (("bingo", "card-1.json"), ("trivia", "cards.json")):
        folder = tmp_path / activity
        folder.mkdir()
        manifest = json.loads((made[f"{activity}_materials"] / name).read_text())
        card = manifest if activity == "bingo" else manifest["cards"][0]
        card["fiducials"][0]["points"][0][0] = SENTINEL
        (folder / name).write_text(json.dumps(manifest).replace(str(SENTINEL), "1e999"))
        argv = ["perceive", activity, image, "--materials", str(folder)]
        refused(capsys, argv, name, "holds the number 1e999")


def test_a_feature_no_tree_can_split_on_is_one_line_from_the_learner(made: dict[str, Path]) -> None:
    """A script can build, without validation, what no file may hold; the learner still says."""
    import math

    from facilitator.errors import FacilitatorError
    from facilitator.learning import learn
    from facilitator.plugins import default_host
    from facilitator.recording import load_trajectory

    bingo = default_host().activity("bingo")
    game = load_trajectory(made["bingo"])
    last = game.steps[-1]
    for value, needle in ((10**400, "a number too large to be a feature"), (math.inf, "is inf")):
        odd = last.model_copy(
            update={"observation": last.observation.model_copy(update={"calls_since_joke": value})}
        )
        spoilt = game.model_copy(update={"steps": (*game.steps[:-1], odd)})
        with (
            within(BOUND),
            pytest.raises(FacilitatorError, match=rf"step {last.index}: .*{needle}"),
        ):
            learn([spoilt], bingo)


# --- trajectories that validate but cannot be -----------------------------------------------------


def _same_id(step: dict[str, Any]) -> None:
    users = step["observation"]["users"]
    users[1]["id"] = users[0]["id"]


def _same_seat(step: dict[str, Any]) -> None:
    users = step["observation"]["users"]
    users[1]["seat"] = users[0]["seat"]


def _negative_seat(step: dict[str, Any]) -> None:
    step["observation"]["users"][0]["seat"] = -1


def _stranger_target(step: dict[str, Any]) -> None:
    step["command"] = {"behavior": "navigate_to_user", "target": "p99"}


def _beside_a_stranger(step: dict[str, Any]) -> None:
    step["observation"]["robot"]["at_user"] = "p99"


def _unknown_card_state(step: dict[str, Any]) -> None:
    step["observation"]["users"][0]["activity_state"] = "dancing"


def _called_zero(step: dict[str, Any]) -> None:
    step["observation"]["called"][0] = 0


def _called_76(step: dict[str, Any]) -> None:
    step["observation"]["called"][-1] = 76


def _called_twice(step: dict[str, Any]) -> None:
    called = step["observation"]["called"]
    called[1] = called[0]


def _stranger_winner(step: dict[str, Any]) -> None:
    step["observation"]["winner"] = "p99"


BINGO_IMPOSSIBLE = [
    (_same_id, "user id 'p1' appears more than once"),
    (_same_seat, "seat 0 is taken by more than one user"),
    (_negative_seat, "users[0].seat: Input should be greater than or equal to 0"),
    (_stranger_target, "command.target: 'p99' is not one of the observed users"),
    (_beside_a_stranger, "robot.at_user: 'p99' is not one of the users"),
    (_unknown_card_state, "'dancing' is not a Bingo card state"),
    (_called_zero, "called[0]: Input should be greater than or equal to 1"),
    (_called_76, "Input should be less than or equal to 75"),
    (_called_twice, "is called twice"),
    (_stranger_winner, "winner: 'p99' is not one of the players"),
]


@pytest.mark.parametrize(
    ("change", "needle"), BINGO_IMPOSSIBLE, ids=[c.__name__ for c, _ in BINGO_IMPOSSIBLE]
)
def test_an_impossible_bingo_step_is_refused(
    made: dict[str, Path], capsys, tmp_path, change, needle: str
) -> None:
    bad = write_step(made["bingo"], tmp_path / "odd.jsonl", change)
    refused(capsys, ["learn", str(bad), "-o", str(tmp_path / "p.json")], f"{bad}:", needle)


def _unknown_team_state(step: dict[str, Any]) -> None:
    step["observation"]["users"][0]["activity_state"] = "bingo"


def _letter_e(step: dict[str, Any]) -> None:
    step["observation"]["answers"][0] = "E"


def _more_asked_than_rounds(step: dict[str, Any]) -> None:
    observation = step["observation"]
    observation["asked"] = observation["rounds"] + 1


def _too_much_time(step: dict[str, Any]) -> None:
    step["observation"]["time_left"] = 99


def _negative_score(step: dict[str, Any]) -> None:
    step["observation"]["scores"][0] = -1


def _stranger_reminded(step: dict[str, Any]) -> None:
    step["observation"]["reminded"] = ["t99"]


TRIVIA_IMPOSSIBLE = [
    (_unknown_team_state, "'bingo' is not a Trivia team state"),
    (_letter_e, "answers[0]"),
    (_more_asked_than_rounds, "questions asked of"),
    (_too_much_time, "time_left: Input should be less than or equal to 3"),
    (_negative_score, "scores[0]: Input should be greater than or equal to 0"),
    (_stranger_reminded, "reminded: 't99' is not one of the teams"),
]


@pytest.mark.parametrize(
    ("change", "needle"), TRIVIA_IMPOSSIBLE, ids=[c.__name__ for c, _ in TRIVIA_IMPOSSIBLE]
)
def test_an_impossible_trivia_step_is_refused(
    made: dict[str, Path], capsys, tmp_path, change, needle: str
) -> None:
    bad = write_step(made["trivia"], tmp_path / "odd.jsonl", change)
    refused(capsys, ["learn", str(bad), "-o", str(tmp_path / "p.json")], f"{bad}:", needle)


def test_a_demonstration_given_twice_is_refused(made: dict[str, Path], capsys, tmp_path) -> None:
    game, out = made["bingo"], str(tmp_path / "p.json")
    refused(capsys, ["learn", str(game), str(game), "-o", out], "given twice", str(game))
    link = tmp_path / "link.jsonl"
    link.symlink_to(game)
    refused(capsys, ["learn", str(game), str(link), "-o", out], f"{link}: given twice")
    copy = tmp_path / "copy.jsonl"
    copy.write_bytes(game.read_bytes())
    refused(capsys, ["learn", str(game), str(copy), "-o", out], f"{copy}: the same demonstration")
    folder = tmp_path / "games"
    folder.mkdir()
    inside = folder / "one.jsonl"
    inside.write_bytes(game.read_bytes())
    refused(capsys, ["learn", str(folder), str(inside), "-o", out], "given twice")
    assert not (tmp_path / "p.json").exists()


# --- cases the fuzz suite (test_fuzz.py) found ----------------------------------------------------


def test_a_trajectory_cut_short_in_its_first_step_is_one_line(
    made: dict[str, Path], capsys, tmp_path
) -> None:
    """The warning that the last line was cut short is not a second line of the refusal."""
    lines = made["bingo"].read_bytes().split(b"\n")
    bad = tmp_path / "cut.jsonl"
    bad.write_bytes(lines[0] + b"\n" + lines[1][:200])
    refused(capsys, ["learn", str(bad), "-o", str(tmp_path / "p.json")], "no demonstrated steps")
    assert not (tmp_path / "p.json").exists()


QUESTION_HEADER = "question,a,b,c,d,answer,hint\n"


@pytest.mark.parametrize(
    ("name", "text", "needle"),
    [
        ("long.csv", QUESTION_HEADER + '"' + "x" * 200_000 + '",a,b,c,d,A,h\n',
         "long.csv: row 2: not a CSV row"),
        ("deep.json", "[" * 100_000, "deep.json: JSON nested 100000 deep"),
        ("digits.json", '[{"question": ' + "9" * 5000 + "}]", "a number of more than 4300 digits"),
    ],
    ids=["cell beyond csv's limit", "nested deep", "too many digits"],
)  # fmt: skip
def test_a_question_file_python_cannot_parse_is_one_line(capsys, tmp_path, name, text, needle):
    path = tmp_path / name
    path.write_text(text)
    refused(capsys, ["trivia-questions", str(path)], needle)
    refused(capsys, ["demo", "trivia", "--scripted", "--questions", str(path), "-o",
                     str(tmp_path / "quiz.jsonl")], needle)  # fmt: skip
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def _row_problems(capsys: pytest.CaptureFixture[str], path: Path) -> list[str]:
    """The problem lines of a refused question file, after its header line."""
    capsys.readouterr()
    with within(BOUND):
        code = main(["trivia-questions", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err, err
    header, *problems = err.strip().split("\n")
    assert header == f"facilitator: error: {len(problems)} problem" + (
        "s in the question file:" if len(problems) > 1 else " in the question file:"
    ), err
    return problems


def test_a_question_that_is_not_text_is_a_bad_row(capsys, tmp_path) -> None:
    """JSON can write a lone surrogate (\\udcff), which no file or voice can hold."""
    path = tmp_path / "odd.json"
    row = {"question": "Q?", "a": "1", "b": "2", "c": "3", "d": "4", "answer": "A", "hint": "h"}
    path.write_text(json.dumps([row]).replace('"Q?"', '"Q\\udcff?"'))
    (problem,) = _row_problems(capsys, path)
    assert problem.startswith(f"{path}: row 1: field 'question' is 'Q\\udcff?'"), problem


def test_a_row_with_more_cells_than_the_header_is_a_bad_row(capsys, tmp_path) -> None:
    """An unquoted comma shifts the cells after it: the fact would get half the hint."""
    path = tmp_path / "shifted.csv"
    path.write_text(QUESTION_HEADER + "Q?,1,2,3,4,A,look up, then down,\nR?,1,2,3,4,B,h,,\n")
    (problem,) = _row_problems(capsys, path)
    assert "row 2: 2 more cells than the header has columns" in problem, problem


def test_a_bad_cell_is_shown_short(capsys, tmp_path) -> None:
    path = tmp_path / "long.csv"
    path.write_text(QUESTION_HEADER + "Q?,1,2,3,4," + "Z" * 5000 + ",h\n")
    (problem,) = _row_problems(capsys, path)
    assert len(problem) < 300 and "field 'answer' is 'ZZZ" in problem, problem


def _png(width: int, height: int) -> bytes:
    """A PNG of a few rows whose header claims ``width`` × ``height`` pixels."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        crc = zlib.crc32(kind + body) & 0xFFFFFFFF
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)

    rows = zlib.compress(b"\x00" * (min(width, 64) + 1) * 4)
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    parts = [chunk(b"IHDR", header), chunk(b"IDAT", rows), chunk(b"IEND", b"")]
    return b"\x89PNG\r\n\x1a\n" + b"".join(parts)


def _bmp(width: int, height: int) -> bytes:
    """A BMP of a few bytes whose header claims ``width`` × ``height`` pixels."""
    info = struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, 0, 2835, 2835, 0, 0)
    return b"BM" + struct.pack("<IHHI", 54 + 64, 0, 0, 54) + info + b"\x00" * 64


def _jpeg(width: int, height: int) -> bytes:
    """A JPEG of 16 × 16 pixels whose frame header claims ``width`` × ``height``."""
    import cv2
    import numpy as np

    _, encoded = cv2.imencode(".jpg", np.zeros((16, 16, 3), np.uint8))
    data = bytearray(encoded.tobytes())
    at = data.find(b"\xff\xc0")
    data[at + 5 : at + 9] = struct.pack(">HH", height, width)
    return bytes(data)


@pytest.mark.parametrize(
    ("kind", "width", "height"),
    [("png", 100_000, 100_000), ("png", 30_000, 30_000), ("png", 2**31 - 1, 8),
     ("bmp", 50_000, -50_000), ("jpeg", 65_000, 65_000)],
)  # fmt: skip
def test_an_image_whose_header_claims_too_many_pixels_is_refused_undecoded(
    capsys, tmp_path, kind: str, width: int, height: int
) -> None:
    data = {"png": _png, "bmp": _bmp, "jpeg": _jpeg}[kind](width, height)
    image = tmp_path / f"claims.{kind}"
    image.write_bytes(data)
    claim = f"claims {width}×{abs(height)} pixels, more than the 67 megapixels"
    refused(capsys, ["perceive", "bingo", str(image)], str(image), claim)
    refused(capsys, ["perceive", "bingo", "--ir", str(image)], claim)
    refused(capsys, ["perceive", "trivia", str(image)], claim)


def test_what_libjpeg_says_of_a_corrupt_file_is_not_a_line_of_its_own(tmp_path) -> None:
    """libjpeg prints "Corrupt JPEG data: …" on standard error itself, from C."""
    import cv2
    import numpy as np

    _, encoded = cv2.imencode(".jpg", np.random.default_rng(1).integers(0, 255, (64, 64, 3),
                                                                          np.uint8))  # fmt: skip
    data = bytearray(encoded.tobytes())
    end = len(data) - 2
    data[end - 200 : end] = b"\x00" * 200  # the last entropy-coded bytes lost
    image = tmp_path / "corrupt.jpg"
    image.write_bytes(bytes(data[: end - 100]) + b"\xff\xd9")
    done = subprocess.run([*CLI, "perceive", "bingo", "--ir", str(image)], capture_output=True,
                          text=True, timeout=BOUND)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stderr == "", done.stderr
    assert json.loads(done.stdout)["image"] == str(image)


def test_a_fake_robot_skips_journal_lines_it_cannot_replay(capsys, tmp_path, ros_domain) -> None:
    """A line of bytes that are not text, a command before any game, a game no activity can
    set up, a count of players no room holds: each is skipped, as it would be when it came,
    and the fake robot starts."""
    pytest.importorskip("rclpy")
    journal = tmp_path / "journal.jsonl"
    journal.write_bytes(
        b'\xff\xfe{"session": "s"}\n'
        b'{"session": "s", "seq": 1, "kind": "command", "command": {"behavior": "greeting"}}\n'
        b'{"session": "s", "seq": 1, "kind": "game", "game": {"seed": -1, "players": 2}}\n'
        b'{"session": "s", "seq": 2, "kind": "game", "game": {"seed": 1, "players": 1000000}}\n'
        b'{"session": "s", "seq": 3, "kind": "game", "game": {"seed": 1, "players": 2}}\n'
    )
    ended = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                           capture_output=True, text=True, check=True)  # fmt: skip
    argv = ["ros2", "fake", "bingo", "--players", "2", "--journal", str(journal), "--fps", "1",
            "--parent", ended.stdout.strip()]  # fmt: skip
    with within(BOUND):
        code = main(argv)
    out, err = capsys.readouterr()
    assert code == 0 and err == "", err
    assert f"skipped room event on line 2 of {journal}: no game has opened yet" in out
    assert f"skipped room event on line 3 of {journal}: expected non-negative integer" in out
    assert "replayed 1 room events" in out and "fake robot ready" in out


def test_a_whole_number_too_large_for_a_float_is_refused_where_floats_go(
    made: dict[str, Path], capsys, tmp_path
) -> None:
    """Written without a decimal point, 10**400 is no float token, yet a float field took it
    for infinity."""
    seats = tmp_path / "seats.json"
    raw = json.loads(made["seats"].read_text())
    raw["seats"][0]["x"] = SENTINEL
    seats.write_text(json.dumps(raw).replace(str(SENTINEL), "-" + "9" * 400))
    argv = ["perceive", "bingo", "--ir", str(made["image"]), "--seats", str(seats)]
    refused(capsys, argv, str(seats), "holds the number -9999", "(401 digits)")


def test_a_camera_replaying_frames_refuses_an_image_claiming_too_many_pixels(tmp_path) -> None:
    """The robot's folder camera reads frames as ``perceive`` does: one line, not OpenCV's."""
    from facilitator_hardware.cameras import load_image

    image = tmp_path / "0001.png"
    image.write_bytes(_png(100_000, 100_000))
    with pytest.raises(DataFileError, match=r"claims 100000×100000 pixels, more than the 67"):
        load_image(image)
