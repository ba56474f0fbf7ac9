"""``facilitator materials`` and ``facilitator perceive`` through the installed Bingo and Trivia
plugins, and the activity-agnostic perception contract: the folder a session's materials go to,
the options an activity adds to ``perceive``, the observation its reader gets, and folding
readings into the simulator's observation."""

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from pydantic import ValidationError
from test_check_activity import CountingActivity

from facilitator.cli.main import main
from facilitator.hookspecs import hookimpl
from facilitator.models import OCCLUDED
from facilitator.options import ActivityOption
from facilitator.perception import (
    AssistanceRequest,
    Perception,
    RequestReading,
    StateReading,
    perception_of,
)
from facilitator.plugins import PluginHost, default_host
from facilitator_bingo.activity import BingoActivity
from facilitator_bingo.perception import BingoPerception
from facilitator_bingo.perception.irframes import make_ir_frame
from facilitator_bingo.perception.manifest import load_manifests
from facilitator_bingo.perception.photos import photograph, random_photo
from facilitator_bingo.perception.reader import BingoCardReading
from facilitator_bingo.rules import (
    BINGO,
    CORRECTLY_MARKED,
    INCORRECTLY_MARKED,
    MISSING_NUMBERS,
    session_cards,
)
from facilitator_bingo.simulator import BingoSimulator
from facilitator_trivia.perception.photos import make_frame


@pytest.fixture
def bingo() -> Perception:
    """The perception hooks of the Bingo activity installed through its entry point."""
    return perception_of(default_host().activity("bingo"))


def test_the_installed_bingo_activity_offers_its_perception(bingo: Perception) -> None:
    assert isinstance(bingo, BingoPerception)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, list[str], list[str]]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out.splitlines(), err.splitlines()


def test_materials_then_perceive_reads_a_photo_of_the_printed_cards(
    bingo: Perception, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    cards = tmp_path / "cards"
    code, out, _ = run(
        capsys, "materials", "bingo", "--players", "4", "--seed", "3", "-o", str(cards)
    )
    assert code == 0 and len(out) == 9 and out[-1].endswith("cards.pdf")
    photo = random_photo(np.random.default_rng(1), "several", seed=3, players=4)
    shot = tmp_path / "table.jpg"
    cv2.imwrite(str(shot), photo.image)
    empty = tmp_path / "empty-table.png"
    cv2.imwrite(str(empty), np.full((720, 1280, 3), 90, np.uint8))
    called = ",".join(map(str, photo.called))
    code, out, err = run(
        capsys,
        "perceive",
        "bingo",
        str(shot),
        str(empty),
        "--materials",
        str(cards),
        "--called",
        called,
    )
    assert code == 0, err
    first, second = (json.loads(line) for line in out)
    assert first["image"] == str(shot)
    truth = {t.card_id: t for t in photo.cards}
    assert [c["material_id"] for c in first["materials"]] == sorted(truth)
    for card in first["materials"]:
        assert card["marked"] == list(truth[card["material_id"]].marked)
        assert card["user_activity_state"] == truth[card["material_id"]].state
    assert second == {"image": str(empty), "materials": []}
    # Without the folder, the cards dealt from the same seed are read the same.
    code, again, _ = run(capsys, "perceive", "bingo", str(shot), "--seed", "3", "--called", called)
    assert code == 0 and json.loads(again[0]) == first


def test_perceive_reports_an_occluded_card_with_its_reason(
    bingo: Perception, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    photo = random_photo(np.random.default_rng(3), "hand", states=[BINGO])
    shot = tmp_path / "hand.png"
    cv2.imwrite(str(shot), photo.image)
    code, out, _ = run(capsys, "perceive", "bingo", str(shot))
    assert code == 0
    for card in json.loads(out[0])["materials"]:
        assert card["user_activity_state"] == OCCLUDED
        assert card["marked"] is None and card["reason"]


def test_perceive_ir_names_the_seats_asking_for_help(
    bingo: Perception, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    seats = bingo.seat_map(players=4)
    rng = np.random.default_rng(7)
    calibration = tmp_path / "everyone.png"
    cv2.imwrite(str(calibration), make_ir_frame(rng, seats, set(range(4)), distractors=0).image)
    frame = make_ir_frame(rng, seats, {1, 3}, distractors=4)
    shot = tmp_path / "ir.png"
    cv2.imwrite(str(shot), frame.image)
    for extra in ([], ["--seats", str(calibration)], ["--players", "4"]):
        code, out, err = run(capsys, "perceive", "bingo", "--ir", str(shot), *extra)
        assert code == 0, err
        line = json.loads(out[0])
        assert line["image"] == str(shot)
        assert [r["seat"] for r in line["requests"]] == [1, 3]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["perceive", "bingo", "{missing}"], "missing.png: not found"),
        (["perceive", "bingo", "{empty}"], "empty.png: empty file"),
        (["perceive", "bingo", "{text}"], "notes.png: not an image OpenCV can read"),
        (["perceive", "bingo", "{photo}", "--called", "5,x"], "--called: 'x' is not a whole"),
        (["perceive", "bingo", "{photo}", "--called", "²"], "--called: '²' is not a whole"),
        (["perceive", "bingo", "{photo}", "--called", "5,-3"], "'-3' is not a whole number"),
        (["perceive", "bingo", "{photo}", "--called", "80"], "from 1 to 75, got 80"),
        (["perceive", "bingo", "{photo}", "--called", "0"], "from 1 to 75, got 0"),
        (["perceive", "bingo", "{photo}", "--called", "5,12,5"], "5 is given twice"),
        (["perceive", "bingo", "{photo}", "--seed", "-3"], "--seed must be 0 or more and at most"),
        (["perceive", "bingo", "{photo}", "--players", "0"], "--players must be at least 1"),
        (["materials", "bingo", "--seed", "-1", "-o", "{nowhere}"], "--seed must be 0 or more"),
        (["perceive", "bingo", "{photo}", "--materials", "{nowhere}"], "no such folder"),
        (["perceive", "bingo", "{photo}", "--seats", "{photo}"], "--seats goes with --ir"),
        (["perceive", "bingo", "--ir", "{photo}", "--seats", "{text}"], "not an image"),
        (["perceive", "bingo", "--ir", "{photo}", "--called", "5"], "leave it out with --ir"),
        (
            ["perceive", "bingo", "--ir", "{photo}", "--called", "5", "--materials", "{nowhere}"],
            "--materials and --called go with camera frames; leave them out with --ir",
        ),
        (["perceive", "chess", "{photo}"], "unknown activity 'chess'"),
        (["materials", "bingo", "--players", "0", "-o", "{nowhere}"], "--players must be at"),
        (["materials", "bingo", "-o", "{photo}"], "photo.png: is a file, not a folder"),
        (
            ["perceive", "trivia", "{photo}", "--called", "5,12"],
            "--called is an option of activity 'bingo', not of 'trivia' (its own options: "
            "none); leave it out",
        ),
        (
            ["perceive", "trivia", "--ir", "{photo}", "--called", "5"],
            "--called is an option of activity 'bingo', not of 'trivia'",
        ),
    ],
)
def test_bad_input_is_one_clear_line_and_exit_2(
    bingo: Perception,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    argv: list[str],
    message: str,
) -> None:
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "notes.png").write_text("not a picture")
    cv2.imwrite(str(tmp_path / "photo.png"), np.full((64, 64, 3), 200, np.uint8))
    names = {
        "missing": tmp_path / "missing.png",
        "empty": tmp_path / "empty.png",
        "text": tmp_path / "notes.png",
        "photo": tmp_path / "photo.png",
        "nowhere": tmp_path / "nowhere",
    }
    code, out, err = run(capsys, *(a.format(**names) for a in argv))
    assert code == 2 and out == []
    assert len(err) == 1 and err[0].startswith("facilitator: error: ") and message in err[0]


def test_an_activity_without_perception_hooks_is_one_clear_line(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    class Plugin:
        @hookimpl
        def facilitator_register_activities(self, register) -> None:
            register(CountingActivity())

    host = PluginHost(load_entry_points=False)
    host.register(Plugin())
    monkeypatch.setattr("facilitator.plugins._default_host", host)
    for argv in (
        ["materials", "counting", "-o", str(tmp_path)],
        ["perceive", "counting", "x.png"],
        ["perceive", "counting", "--ir", "x.png"],
    ):
        code, out, err = run(capsys, *argv)
        assert code == 2 and out == []
        assert err == [
            "facilitator: error: activity 'counting' has no perception hooks, so it cannot read "
            "cameras or print materials; its plugin must return them from Activity.perception()"
        ]


def test_help_of_the_perception_commands_loads_no_opencv() -> None:
    code = (
        "import sys\n"
        "from facilitator.cli.main import main\n"
        "for command in ('materials', 'perceive'):\n"
        "    try:\n        main([command, '--help'])\n    except SystemExit:\n        pass\n"
        "import facilitator.perception, facilitator_bingo.perception\n"
        "print('HEAVY', [m for m in ('cv2', 'sklearn', 'textual') if m in sys.modules])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout
    assert "--force" in out.stdout and "--players" in out.stdout
    # Bingo's own option, in a group of its own: the core's options do not include it.
    assert "Bingo options:\n  only with 'facilitator perceive bingo'" in out.stdout
    assert "--called N,N,..." in out.stdout


def test_readings_fold_into_the_simulators_observation(bingo: Perception) -> None:
    simulator = BingoSimulator()
    observation = simulator.reset(seed=1, players=4)
    states = StateReading(
        materials=(
            BingoCardReading(
                material_id="card-2", user_activity_state=BINGO, marked=(1, 2, 3, 4, 5)
            ),
            BingoCardReading(material_id="card-4", user_activity_state=OCCLUDED, reason="covered"),
            BingoCardReading(material_id="card-9", user_activity_state=MISSING_NUMBERS, marked=()),
        )
    )
    requests = RequestReading(requests=(AssistanceRequest(seat=1, x=390.0, y=240.0),))
    seen = bingo.observe(observation, states=states, requests=requests)
    assert type(seen) is type(observation)
    assert [u.activity_state for u in seen.users] == [OCCLUDED, BINGO, OCCLUDED, OCCLUDED]
    assert [u.assistance_request for u in seen.users] == [False, True, False, False]
    assert seen.user("p2").request_since == observation.k
    later = seen.model_copy(update={"k": seen.k + 5})
    still = bingo.observe(later, requests=requests)
    assert still.user("p2").request_since == observation.k  # a waiting request keeps its start
    assert still.user("p2").activity_state == BINGO  # no camera reading: states unchanged
    assert bingo.observe(later, requests=RequestReading()).requests == ()
    assert bingo.material_owner("card-1", observation) == "p1"
    assert bingo.material_owner("card-5", observation) is None
    assert bingo.identity_recognizer() is None


def test_the_core_contract_loads_no_image_library() -> None:
    code = "import sys, facilitator.perception; print('cv2' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --- the folder of a session's materials ----------------------------------------------------


def test_materials_refuse_a_folder_holding_another_sessions_until_forced(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    folder = tmp_path / "cards"
    code, out, _ = run(capsys, "materials", "bingo", "--players", "6", "-o", str(folder))
    assert code == 0 and len(out) == 13
    (folder / "seating.txt").write_text("Mary by the window")  # not a material: never touched
    before = {p.name: p.read_bytes() for p in folder.iterdir()}

    smaller = ["materials", "bingo", "--players", "4", "--seed", "2", "-o", str(folder)]
    code, out, err = run(capsys, *smaller)
    assert code == 2 and out == []
    assert err == [
        f"facilitator: error: {folder}: already holds bingo materials (card-1.json, "
        "card-1.png, card-2.json and 10 more); write to an empty folder, or give --force to "
        "replace them"
    ]
    # Trivia would overwrite Bingo's cards.pdf: its materials are refused there too.
    code, _, err = run(capsys, "materials", "trivia", "--players", "2", "-o", str(folder))
    assert code == 2 and len(err) == 1 and "already holds trivia materials (cards.pdf)" in err[0]
    # --force with a seed the activity refuses deletes nothing: the old session stays whole.
    code, _, err = run(capsys, *smaller[:-2], "--seed", "-1", "--force", "-o", str(folder))
    assert code == 2 and len(err) == 1 and "--seed must be 0 or more" in err[0]
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before

    code, out, err = run(capsys, *smaller, "--force")
    assert code == 0, err
    assert len(out) == 9
    cards = [f"card-{i}.{suffix}" for i in range(1, 5) for suffix in ("json", "png")]
    # The fifth and sixth cards of the larger session are gone, not left to be read as this one's.
    assert sorted(p.name for p in folder.iterdir()) == sorted([*cards, "cards.pdf", "seating.txt"])
    assert (folder / "seating.txt").read_text() == "Mary by the window"
    assert [m.seed for m in load_manifests(folder)] == [2, 2, 2, 2]
    assert (folder / "cards.pdf").read_bytes() != before["cards.pdf"]


def test_an_empty_or_unrelated_folder_takes_the_materials(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / "seats.json").write_text("{}")
    (tmp_path / "card-0.png").write_bytes(b"not one of ours: cards are numbered from 1")
    code, out, err = run(capsys, "materials", "bingo", "--players", "1", "-o", str(tmp_path))
    assert code == 0, err
    assert [Path(line).name for line in out] == ["card-1.png", "card-1.json", "cards.pdf"]
    assert (tmp_path / "seats.json").read_text() == "{}"


def test_materials_in_recognises_every_file_bingo_writes(tmp_path: Path) -> None:
    hooks = BingoPerception()
    assert hooks.materials_in(tmp_path / "not-yet") == ()
    written = hooks.render_materials(tmp_path, seed=4, players=2)
    for name in ("card-0.png", "card-x.json", "card-1.txt", "notes.pdf", "seats.json"):
        (tmp_path / name).write_text("someone else's")
    assert hooks.materials_in(tmp_path) == tuple(sorted(written))


# --- the observation the reader gets, and the options activities add ------------------------


def test_perceive_judges_markers_against_the_numbers_called(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    card = session_cards(0, 4)[1]
    marked = sorted(card.rows[0][:3])
    photo = photograph(np.random.default_rng(2), "plain", [(1, card, marked)], called=marked)
    assert photo.cards[0].readable
    shot = tmp_path / "card-2.png"
    cv2.imwrite(str(shot), photo.image)

    def state(*options: str) -> tuple[str, list[int], str]:
        code, out, err = run(capsys, "perceive", "bingo", str(shot), *options)
        assert code == 0, err
        (reading,) = json.loads(out[0])["materials"]
        return reading["material_id"], reading["marked"], reading["user_activity_state"]

    # At the start of a game nothing is called: every marker is on a number not called.
    assert state() == ("card-2", marked, INCORRECTLY_MARKED)
    assert state("--called", ",".join(map(str, marked))) == ("card-2", marked, CORRECTLY_MARKED)
    unmarked = min(card.numbers - set(marked))
    calls = ",".join(map(str, [*marked, unmarked]))
    assert state("--called", calls) == ("card-2", marked, MISSING_NUMBERS)
    assert state("--called", calls, "--players", "2") == ("card-2", marked, MISSING_NUMBERS)


def test_perceive_trivia_reads_answer_cards_without_options_of_its_own(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    frame = make_frame(np.random.default_rng(1), "plain", teams=2)
    shot = tmp_path / "teams.png"
    cv2.imwrite(str(shot), frame.image)
    code, out, err = run(capsys, "perceive", "trivia", str(shot))
    assert code == 0, err
    read = {m["material_id"]: m["letter"] for m in json.loads(out[0])["materials"]}
    assert read == {t.card_id: t.letter for t in frame.cards if t.readable}


class _SeedPerception(BingoPerception):
    """Claims ``--seed``, which the perceive command has itself."""

    def reader_options(self) -> tuple[ActivityOption, ...]:
        return (ActivityOption(name="seed", help="the seed once more"),)


class _BrokenPerception(BingoPerception):
    """Fails to say its options."""

    def reader_options(self) -> tuple[ActivityOption, ...]:
        raise RuntimeError("no options today")


def _bingo_variant(name: str, perception: type[BingoPerception]) -> BingoActivity:
    """Bingo under another name, with the given perception hooks."""
    hooks = perception()
    variant = type(f"Activity_{name}", (BingoActivity,), {"name": name})()
    variant.perception = lambda: hooks  # type: ignore[method-assign]
    return variant


@pytest.mark.parametrize(
    ("variant", "why"),
    [
        (
            _bingo_variant("copy", BingoPerception),
            "its option --called is already an option of activity 'bingo'; its plugin must "
            "give the option a name of its own",
        ),
        (
            _bingo_variant("seedy", _SeedPerception),
            "its option --seed is already an option of the perceive command itself; its "
            "plugin must give the option a name of its own",
        ),
        (
            _bingo_variant("broken", _BrokenPerception),
            "its options cannot be read (RuntimeError: no options today); its plugin must be fixed",
        ),
    ],
)
def test_an_activity_whose_options_cannot_be_added_is_a_failure_of_its_plugin(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    variant: BingoActivity,
    why: str,
) -> None:
    class Plugin:
        @hookimpl
        def facilitator_register_activities(self, register) -> None:
            register(BingoActivity())
            register(variant)

    host = PluginHost(load_entry_points=False)
    host.register(Plugin())
    monkeypatch.setattr("facilitator.plugins._default_host", host)
    shot = tmp_path / "table.png"
    cv2.imwrite(str(shot), np.full((720, 1280, 3), 90, np.uint8))
    code, out, err = run(capsys, "perceive", variant.name, str(shot))
    assert (code, out) == (2, [])
    assert err == [f"facilitator: error: activity {variant.name!r} cannot read images: {why}"]
    # The activity that owns the option, and every other command, are unaffected.
    code, out, err = run(capsys, "perceive", "bingo", str(shot), "--called", "5")
    assert code == 0 and json.loads(out[0]) == {"image": str(shot), "materials": []}, err
    with pytest.raises(SystemExit) as help_exit:
        main(["perceive", "--help"])
    assert help_exit.value.code == 0 and capsys.readouterr().out.count("--called N,N,...") == 2


@pytest.mark.parametrize(
    "fields",
    [
        {"name": "--called", "help": "dashes are added"},
        {"name": "Called", "help": "lower case"},
        {"name": "called numbers", "help": "one word"},
        {"name": "called", "help": ""},
        {"name": "called", "help": "a value", "metavar": "N [N ...]"},
    ],
)
def test_a_reader_option_is_a_plain_long_option(fields: dict[str, str]) -> None:
    with pytest.raises(ValidationError):
        ActivityOption.model_validate(fields)
    assert ActivityOption(name="called-so-far", help="numbers").flag == "--called-so-far"


def test_check_activity_reports_printed_files_the_activity_does_not_recognise() -> None:
    class Forgetful(BingoPerception):
        def materials_in(self, folder: Path) -> tuple[Path, ...]:
            return tuple(p for p in super().materials_in(folder) if p.suffix != ".pdf")

    class ForgetfulBingo(BingoActivity):
        def perception(self) -> BingoPerception:
            return Forgetful()

    from facilitator.testing import ActivityCheckError, check_activity

    with pytest.raises(ActivityCheckError, match=r"render_materials writes: cards\.pdf"):
        check_activity(ForgetfulBingo(), games=1)
