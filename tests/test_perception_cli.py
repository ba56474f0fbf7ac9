"""``facilitator cards`` and ``facilitator perceive`` through the installed Bingo plugin, and the
activity-agnostic perception contract: folding readings into the simulator's observation."""

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from test_check_activity import CountingActivity

from facilitator.cli.main import main
from facilitator.hookspecs import hookimpl
from facilitator.models import OCCLUDED
from facilitator.perception import (
    AssistanceRequest,
    Perception,
    RequestReading,
    StateReading,
    perception_of,
)
from facilitator.plugins import PluginHost, default_host
from facilitator_bingo.perception import BingoPerception
from facilitator_bingo.perception.irframes import make_ir_frame
from facilitator_bingo.perception.photos import random_photo
from facilitator_bingo.perception.reader import BingoCardReading
from facilitator_bingo.rules import BINGO, MISSING_NUMBERS
from facilitator_bingo.simulator import BingoSimulator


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


def test_cards_then_perceive_reads_a_photo_of_the_printed_cards(
    bingo: Perception, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    cards = tmp_path / "cards"
    code, out, _ = run(capsys, "cards", "bingo", "--players", "4", "--seed", "3", "-o", str(cards))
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
        "--cards",
        str(cards),
        "--called",
        called,
    )
    assert code == 0, err
    first, second = (json.loads(line) for line in out)
    assert first["image"] == str(shot)
    truth = {t.card_id: t for t in photo.cards}
    assert [c["card_id"] for c in first["cards"]] == sorted(truth)
    for card in first["cards"]:
        assert card["marked"] == list(truth[card["card_id"]].marked)
        assert card["user_activity_state"] == truth[card["card_id"]].state
    assert second == {"image": str(empty), "cards": []}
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
    for card in json.loads(out[0])["cards"]:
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
        (["perceive", "bingo", "{photo}", "--called", "80"], "from 1 to 75, got 80"),
        (["perceive", "bingo", "{photo}", "--seed", "-3"], "--seed must be 0 or more, got -3"),
        (["cards", "bingo", "--seed", "-1", "-o", "{nowhere}"], "--seed must be 0 or more"),
        (["perceive", "bingo", "{photo}", "--cards", "{nowhere}"], "no such folder"),
        (["perceive", "bingo", "{photo}", "--seats", "{photo}"], "--seats and --players go"),
        (["perceive", "bingo", "--ir", "{photo}", "--seats", "{text}"], "not an image"),
        (["perceive", "bingo", "--ir", "{photo}", "--called", "5"], "leave them out with --ir"),
        (["perceive", "chess", "{photo}"], "unknown activity 'chess'"),
        (["cards", "bingo", "--players", "0", "-o", "{nowhere}"], "--players must be at least 1"),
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
    for argv in (["cards", "counting", "-o", str(tmp_path)], ["perceive", "counting", "x.png"]):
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
        "for command in ('cards', 'perceive'):\n"
        "    try:\n        main([command, '--help'])\n    except SystemExit:\n        pass\n"
        "import facilitator.perception, facilitator_bingo.perception\n"
        "print('HEAVY', [m for m in ('cv2', 'sklearn', 'textual') if m in sys.modules])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout
    assert "--called" in out.stdout and "--players" in out.stdout


def test_readings_fold_into_the_simulators_observation(bingo: Perception) -> None:
    simulator = BingoSimulator()
    observation = simulator.reset(seed=1, players=4)
    states = StateReading(
        cards=(
            BingoCardReading(card_id="card-2", user_activity_state=BINGO, marked=(1, 2, 3, 4, 5)),
            BingoCardReading(card_id="card-4", user_activity_state=OCCLUDED, reason="covered"),
            BingoCardReading(card_id="card-9", user_activity_state=MISSING_NUMBERS, marked=()),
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
    assert bingo.card_owner("card-1", observation) == "p1"
    assert bingo.card_owner("card-5", observation) is None
    assert bingo.identity_recognizer() is None


def test_the_core_contract_loads_no_image_library() -> None:
    code = "import sys, facilitator.perception; print('cv2' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
