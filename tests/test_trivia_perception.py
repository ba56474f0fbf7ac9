"""Trivia perception on real rendered images: answer cards, their manifest, the reader, the room.

Every test draws real images with OpenCV and reads them with the real detector; loops over
synthetic frames are bounded and seeded, so a run is quick and repeatable.
"""

import importlib.util
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

# The Trivia plugin may not be installed in the venv yet: read it from the source tree then.
if importlib.util.find_spec("facilitator_trivia") is None:  # pragma: no cover
    sys.path.insert(0, str(Path(__file__).parents[1] / "plugins" / "trivia" / "src"))

from facilitator.errors import DataFileError, FacilitatorError
from facilitator.models import OCCLUDED, Observation, Point, RobotState, UserObservation
from facilitator.perception import FrameError, Perception, RoomRenderer
from facilitator_trivia.perception import TriviaPerception, layout
from facilitator_trivia.perception.manifest import (
    MANIFEST_NAME,
    CardsManifest,
    load_manifest,
    save_manifest,
)
from facilitator_trivia.perception.materials import cards_manifest, render_materials
from facilitator_trivia.perception.photos import READABLE_KINDS, UNREADABLE_KINDS, make_frame
from facilitator_trivia.perception.reader import ANSWERED, AnswerCardReader
from facilitator_trivia.perception.render import render_card
from facilitator_trivia.perception.room import TeamView, TriviaRoom, team_views


@pytest.fixture(scope="module")
def reader() -> AnswerCardReader:
    return AnswerCardReader()


def _wrong(frame, reading) -> list[str]:
    """Readings that give a letter the frame's truth does not clearly show."""
    shown = [t.team for t in frame.cards]
    bad = []
    for card in reading.materials:
        truth = frame.truth(card.material_id)
        if not card.readable:
            assert card.letter is None and card.reason
            continue
        if truth is None or shown.count(truth.team) > 1 or card.letter != truth.letter:
            bad.append(f"{frame.kind}: {card.material_id} read as {card.letter}")
    return bad


# --- materials and manifest -----------------------------------------------------------------


def test_materials_are_deterministic_and_complete(tmp_path: Path) -> None:
    # 100 dpi keeps the test quick; the hooks print at 300 (checked below on one card).
    first = render_materials(tmp_path / "a", seed=7, players=2, dpi=100)
    again = render_materials(tmp_path / "b", seed=7, players=2, dpi=100)
    names = [p.name for p in first]
    assert names == [*(f"t{t}-{x}.png" for t in (1, 2) for x in "ABCD"), MANIFEST_NAME, "cards.pdf"]
    for one, two in zip(first, again, strict=True):
        assert one.read_bytes() == two.read_bytes(), one.name
    assert first[-1].read_bytes().startswith(b"%PDF-1.4")
    assert cv2.imread(str(first[2])).shape == (1100, 850, 3)  # a Letter page at 100 dpi
    assert render_card(1, "C", seed=7).shape == (3300, 2550, 3)  # ... and at 300 dpi
    assert load_manifest(tmp_path / "a").seed == 7
    # Another session's cards differ only in their footer, which names the session.
    on_file = cv2.imread(str(first[0]))
    assert np.array_equal(render_card(1, "A", seed=7, ppi=100), on_file)
    assert not np.array_equal(render_card(1, "A", seed=8, ppi=100), on_file)


def test_manifest_round_trip_and_errors(tmp_path: Path) -> None:
    manifest = cards_manifest(seed=3, teams=6)
    save_manifest(manifest, tmp_path / MANIFEST_NAME)
    assert load_manifest(tmp_path) == manifest
    assert load_manifest(tmp_path / MANIFEST_NAME) == manifest
    card = manifest.card("t4-C")
    assert card is not None and (card.team, card.letter, card.slot) == (4, "C", 14)
    assert [f.id for f in card.fiducials] == [208, 209, 210, 211]

    text = (tmp_path / MANIFEST_NAME).read_text().replace('"id": 208', '"id": 12')
    (tmp_path / MANIFEST_NAME).write_text(text)
    with pytest.raises(DataFileError, match="fiducial 0 must be the top_left marker with id 208"):
        load_manifest(tmp_path)
    (tmp_path / "empty").mkdir()
    with pytest.raises(DataFileError, match=r"holds no cards\.json"):
        load_manifest(tmp_path / "empty")
    with pytest.raises(DataFileError, match="not found"):
        load_manifest(tmp_path / "nowhere")
    with pytest.raises(FacilitatorError, match="2 to 6 teams"):
        cards_manifest(seed=0, teams=7)
    with pytest.raises(ValueError):
        CardsManifest(seed=0, teams=2, dpi=300, width=1, height=1, cards=manifest.cards[:8][::-1])


def test_layout_ids_round_trip() -> None:
    seen = set()
    for team in range(1, layout.MAX_TEAMS + 1):
        for letter in layout.LETTERS:
            card_slot = layout.slot(team, letter)
            assert layout.team_and_letter(card_slot) == (team, letter)
            assert layout.parse_card_id(layout.card_id(team, letter)) == (team, letter)
            for corner in range(4):
                marker = layout.marker_id(card_slot, corner)
                assert layout.slot_and_corner(marker) == (card_slot, corner)
                seen.add(marker)
    assert min(seen) == layout.ID_OFFSET and max(seen) < 250  # inside DICT_4X4_250
    assert layout.slot_and_corner(3) is None  # a Bingo card's fiducial
    assert layout.parse_card_id("card-1") is None and layout.parse_card_id("t7-A") is None


# --- the reader -----------------------------------------------------------------------------


def test_reader_reads_the_printed_card_itself(reader: AnswerCardReader) -> None:
    for team, letter in ((1, "A"), (6, "D"), (3, "B")):
        image = render_card(team, letter, seed=0, ppi=60)
        frame = cv2.copyMakeBorder(image, 40, 40, 40, 40, cv2.BORDER_CONSTANT, value=(90, 90, 90))
        reading = reader.read(frame)
        assert [
            (c.material_id, c.user_activity_state, c.letter, c.team) for c in reading.materials
        ] == [(f"t{team}-{letter}", ANSWERED, letter, team)]


def test_reader_reads_clean_frames_right(reader: AnswerCardReader) -> None:
    rng = np.random.default_rng(11)
    read = readable = 0
    for index in range(12):
        kind = ("plain", "perspective", "near", "lighting")[index % 4]
        frame = make_frame(rng, kind, teams=int(rng.integers(2, 7)))
        reading = reader.read(frame.image)
        assert _wrong(frame, reading) == []
        for truth in frame.cards:
            got = reading.material(truth.card_id)
            readable += truth.readable
            read += bool(truth.readable and got and got.readable and got.letter == truth.letter)
            if not truth.readable:
                assert got is None or not got.readable
    assert readable >= 30 and read == readable


def test_reader_never_reports_a_wrong_letter_on_hard_frames(reader: AnswerCardReader) -> None:
    rng = np.random.default_rng(12)
    wrong: list[str] = []
    kinds = [k for k in (*READABLE_KINDS, *UNREADABLE_KINDS) if k not in ("plain", "near")]
    for kind in kinds * 2:  # bounded: 28 frames
        frame = make_frame(rng, kind, teams=int(rng.integers(2, 7)))
        reading = reader.read(frame.image)
        wrong += _wrong(frame, reading)
        for truth in frame.cards:
            got = reading.material(truth.card_id)
            if truth.reason in ("two_cards", "out_of_frame", "too_small", "too_blurred"):
                assert got is None or got.user_activity_state == OCCLUDED, (kind, got)
    assert wrong == []


def test_a_team_showing_two_cards_has_not_answered(reader: AnswerCardReader) -> None:
    rng = np.random.default_rng(13)
    frame = make_frame(rng, "two_cards", teams=3, answers=["B", None, None])
    team_cards = [c for c in reader.read(frame.image).materials if c.team == 1]
    assert len(team_cards) == 2
    for card in team_cards:
        assert card.user_activity_state == OCCLUDED and card.letter is None
        assert card.reason is not None and "team 1 shows several cards" in card.reason


def test_reader_ignores_other_teams_and_stray_markers() -> None:
    rng = np.random.default_rng(14)
    frame = make_frame(rng, "clutter", teams=6, answers=[None, None, None, None, "C", "A"])
    assert {c.material_id for c in AnswerCardReader(6).read(frame.image).materials} == {
        "t5-C",
        "t6-A",
    }
    assert AnswerCardReader(4).read(frame.image).materials == ()  # teams 5 and 6 do not play


def test_bad_frames_and_files_give_one_clear_error(tmp_path: Path) -> None:
    hooks = TriviaPerception()
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "text.jpg").write_text("not a picture")
    for name, message in (
        ("empty.png", "empty file"),
        ("text.jpg", "not an image OpenCV can read"),
        ("missing.png", "not found|no such file"),
    ):
        with pytest.raises(DataFileError, match=message) as error:
            hooks.load_frame(tmp_path / name)
        assert str(tmp_path / name) in str(error.value) and "\n" not in str(error.value)
    reader = hooks.state_reader()
    for bad in (None, np.zeros((100, 100), np.uint8), np.zeros((100, 100, 3), np.float32)):
        with pytest.raises(FrameError):
            reader.read(bad)  # type: ignore[arg-type]
    good = tmp_path / "frame.png"
    cv2.imwrite(str(good), make_frame(np.random.default_rng(1), "plain", teams=2).image)
    assert hooks.load_frame(good).shape == (720, 1280, 3)


def test_materials_in_recognises_every_file_trivia_writes(tmp_path: Path) -> None:
    hooks = TriviaPerception()
    assert hooks.materials_in(tmp_path / "not-yet") == ()
    written = render_materials(tmp_path, seed=2, players=2, dpi=50)
    for name in ("t7-A.png", "t1-E.png", "t1-A.json", "card-1.png", "seats.json"):
        (tmp_path / name).write_text("not a Trivia card")
    assert hooks.materials_in(tmp_path) == tuple(sorted(written))


def test_the_reader_takes_the_observation_and_reads_cards_alike(reader: AnswerCardReader) -> None:
    frame = make_frame(np.random.default_rng(3), "plain", teams=3)
    alone = reader.read(frame.image)
    assert alone.materials and reader.read(frame.image, _observation(3)) == alone


# --- hooks and the simulated room -----------------------------------------------------------


def _observation(teams: int) -> Observation:
    users = tuple(
        UserObservation(
            id=f"t{s + 1}",
            name=f"Team {s + 1}",
            seat=s,
            location=Point(x=3.0, y=float(s)),
            activity_state="thinking",
            assistance_request=False,
        )
        for s in range(teams)
    )
    return Observation(k=4, robot=RobotState(), users=users)


def test_hooks_fold_readings_into_the_observation(tmp_path: Path) -> None:
    hooks = TriviaPerception()
    assert isinstance(hooks, Perception)
    observation = _observation(3)
    assert hooks.material_owner("t2-C", observation) == "t2"
    assert hooks.material_owner("t5-A", observation) is None
    assert hooks.material_owner("card-1", observation) is None

    room = hooks.room_renderer(players=3)
    assert isinstance(room, RoomRenderer)
    views = [
        TeamView(seat=0, letter="D", asking=True),
        TeamView(seat=1, letter=None),
        TeamView(seat=2, letter="A"),
    ]
    rng = np.random.default_rng(21)
    save_manifest(cards_manifest(seed=1, teams=3), tmp_path / MANIFEST_NAME)
    reader = hooks.state_reader(materials=tmp_path)
    states = reader.read(room.photo(views, rng).image)
    requests = hooks.request_detector(players=3).detect(room.ir_frame(views, rng))
    seen = hooks.observe(observation, states=states, requests=requests)
    # Team 2 holds up no card: with no question open it is waiting (thinking while one is).
    assert [u.activity_state for u in seen.users] == [ANSWERED, "waiting", ANSWERED]
    assert [u.assistance_request for u in seen.users] == [True, False, False]
    assert {c.material_id: c.letter for c in states.materials} == {"t1-D": "D", "t3-A": "A"}


def test_observe_tells_unreadable_from_no_card() -> None:
    from facilitator.models import OCCLUDED as occluded

    class QuizObservation(Observation):
        question_open: bool = True
        answers: tuple[str | None, ...] = ()

    base = _observation(3)
    observation = QuizObservation(**dict(base))
    frame = make_frame(np.random.default_rng(8), "two_cards", teams=3, answers=["A", None, "C"])
    teams = [t.team for t in frame.cards]
    double = next(team for team in teams if teams.count(team) > 1)  # the team showing two
    single = 4 - double  # team 1 or team 3, the other one holding up a card
    seen = TriviaPerception().observe(observation, states=AnswerCardReader(3).read(frame.image))
    states = {u.id: u.activity_state for u in seen.users}
    assert states == {f"t{double}": occluded, "t2": "thinking", f"t{single}": ANSWERED}
    assert seen.answers[1] is None and seen.answers[double - 1] is None
    assert seen.answers[single - 1] == "AC"[single // 3]


def test_room_draws_a_world_through_the_adapter() -> None:
    from facilitator.models import UserState, WorldState

    class ShownWorld(WorldState):
        cards: tuple[str | None, ...]
        readable: tuple[bool, ...]

    users = tuple(
        UserState(
            id=f"t{s + 1}",
            name=f"Team {s + 1}",
            seat=s,
            location=Point(x=3.0, y=float(s)),
            activity_state="thinking",
            assistance_request=s == 1,
            request_since=0 if s else None,
            visible=s != 0,
        )
        for s in range(2)
    )
    world = ShownWorld(
        k=0, robot=RobotState(), users=users, cards=("A", "B"), readable=(True, True)
    )
    assert team_views(world) == (
        TeamView(seat=0, letter="A", asking=False, visible=False),
        TeamView(seat=1, letter="B", asking=True, visible=True),
    )
    room = TriviaRoom(2)
    rng = np.random.default_rng(5)
    reading = AnswerCardReader(2).read(room.camera(world, rng))
    assert [(c.material_id, c.letter) for c in reading.materials] == [
        ("t2-B", "B")
    ]  # t1's is hidden
    assert room.ir(world, rng).shape == (480, 640)
    with pytest.raises(FacilitatorError, match="laid out for 2 teams"):
        room.photo([TeamView(seat=0, letter="A")], rng)


def test_no_letter_a_team_does_not_hold_up_even_in_ruined_frames(reader: AnswerCardReader) -> None:
    rng = np.random.default_rng(15)
    for index in range(10):  # bounded: ten frames, each ruined past what the truth models
        kind = READABLE_KINDS[index % len(READABLE_KINDS)]
        frame = make_frame(rng, kind, teams=int(rng.integers(2, 7)))
        image = cv2.GaussianBlur(frame.image.astype(np.float32), (0, 0), rng.uniform(1, 3))
        image += rng.normal(0, rng.uniform(10, 25), image.shape).astype(np.float32)
        ruined = np.clip(image * rng.uniform(0.15, 1.0), 0, 255).astype(np.uint8)
        _, encoded = cv2.imencode(".jpg", ruined, [cv2.IMWRITE_JPEG_QUALITY, 15])
        reading = reader.read(cv2.imdecode(encoded, cv2.IMREAD_COLOR))
        assert _wrong(frame, reading) == []
