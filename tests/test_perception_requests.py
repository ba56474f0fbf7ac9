"""Help requests from IR frames: reflective triangles found, distractors ignored, seats named.

The IR frames come from the synthetic IR frame maker (a dim room, the players' devices, lamps,
glints, a window, projector speckle, noise); the detector is the real one.
"""

from pathlib import Path

import cv2
import numpy as np
import pytest

from facilitator.errors import DataFileError, FacilitatorError
from facilitator.models import Point
from facilitator.perception import FrameError, RequestDetector
from facilitator_bingo.perception.irframes import make_ir_frame
from facilitator_bingo.perception.requests import TriangleDetector, calibrate, find_triangles
from facilitator_bingo.perception.seats import IRCamera, SeatMap
from facilitator_bingo.simulator import seat_location


def room(players: int) -> SeatMap:
    return SeatMap.from_room([seat_location(s, players) for s in range(players)])


@pytest.mark.parametrize("players", [1, 4, 8])
def test_pressed_buttons_are_found_at_their_seats(players: int) -> None:
    seats = room(players)
    detector = TriangleDetector(seats)
    assert isinstance(detector, RequestDetector)
    rng = np.random.default_rng(players)
    for _ in range(12):
        pressed = {s for s in range(players) if rng.random() < 0.5}
        frame = make_ir_frame(rng, seats, pressed, distractors=5)
        reading = detector.detect(frame.image)
        assert reading.seats == frame.pressed
        assert [r.seat for r in reading.requests] == sorted(frame.pressed)


def test_lamps_glints_and_windows_are_not_requests() -> None:
    seats = room(4)
    rng = np.random.default_rng(3)
    for _ in range(10):
        frame = make_ir_frame(rng, seats, set(), distractors=8)
        assert find_triangles(frame.image) == []
        assert TriangleDetector(seats).detect(frame.image).requests == ()


def test_shapes_that_shine_are_told_apart() -> None:
    frame = np.full((480, 640), 30, np.uint8)
    cv2.fillConvexPoly(frame, np.array([[100, 100], [130, 100], [115, 75]]), 250)  # triangle
    cv2.circle(frame, (300, 100), 15, 250, -1)  # a lamp
    cv2.rectangle(frame, (450, 80), (490, 120), 250, -1)  # a window
    cv2.fillConvexPoly(frame, np.array([[100, 300], [200, 300], [150, 296]]), 250)  # a sliver
    (triangle,) = find_triangles(frame)
    assert abs(triangle.x - 115) < 2 and abs(triangle.y - 92) < 3


def test_a_triangle_far_from_every_seat_is_nobodys_request() -> None:
    seats = SeatMap.from_points([(100.0, 200.0), (300.0, 200.0)], 640, 480)
    frame = np.full((480, 640), 30, np.uint8)
    cv2.fillConvexPoly(frame, np.array([[500, 420], [530, 420], [515, 394]]), 250)
    cv2.fillConvexPoly(frame, np.array([[290, 210], [320, 210], [305, 184]]), 250)
    reading = TriangleDetector(seats).detect(frame)
    assert [r.seat for r in reading.requests] == [1]


def test_seats_calibrated_from_a_frame_keep_the_room_numbering(tmp_path: Path) -> None:
    layout = room(4)
    rng = np.random.default_rng(9)
    everyone = make_ir_frame(rng, layout, set(range(4)), distractors=0)
    calibrated = calibrate(everyone.image, layout)
    for seat, expected in zip(calibrated.seats, layout.seats, strict=True):
        assert seat.seat == expected.seat
        assert abs(seat.x - expected.x) < 0.5 * layout.radius
    path = tmp_path / "seats.json"
    calibrated.save(path)
    assert SeatMap.load(path) == calibrated
    frame = make_ir_frame(rng, layout, {2}, distractors=3)
    assert TriangleDetector(SeatMap.load(path)).detect(frame.image).seats == {2}


def test_a_calibration_frame_must_show_every_seat() -> None:
    layout = room(4)
    frame = make_ir_frame(np.random.default_rng(2), layout, {0, 1}, distractors=0)
    with pytest.raises(DataFileError, match="shows 2 triangles for 4 seats"):
        calibrate(frame.image, layout)


def test_the_room_layout_keeps_every_seat_in_view() -> None:
    for players in (1, 4, 8, 12):
        seats = room(players)
        assert len(seats.seats) == players
        assert all(0 <= s.x < seats.width and 0 <= s.y < seats.height for s in seats.seats)
    narrow = IRCamera(focal=2000)
    with pytest.raises(FacilitatorError, match="outside the IR camera's view"):
        SeatMap.from_room([Point(x=3.0, y=-3.0)], narrow)


def test_a_bad_seat_map_file_is_one_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "seats.json"
    path.write_text('{"format": "facilitator-bingo.seats", "version": 1, "width": 640}')
    with pytest.raises(DataFileError, match=r"seats\.json: height: Field required"):
        SeatMap.load(path)


def test_ir_frames_may_be_grey_or_colour_but_must_be_images() -> None:
    seats = room(4)
    frame = make_ir_frame(np.random.default_rng(1), seats, {3}, distractors=0)
    colour = cv2.cvtColor(frame.image, cv2.COLOR_GRAY2BGR)
    assert TriangleDetector(seats).detect(colour).seats == {3}
    half = cv2.resize(frame.image, (320, 240), interpolation=cv2.INTER_AREA)
    assert TriangleDetector(seats).detect(half).seats == {3}  # seat map scales to the frame
    with pytest.raises(FrameError, match="IR frame must hold uint8"):
        TriangleDetector(seats).detect(frame.image.astype(np.float64))
