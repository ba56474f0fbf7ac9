"""The ros2 backend's parts: message conversions, the robot file, its commands, help buttons.

Conversions run on real ROS 2 message objects; the commands run as staff run them, against a
fake robot in a process of its own over a real middleware.
"""

import math
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="needs the ros2 extra: pip install './hardware[ros2]'")

from facilitator.cli.main import main
from facilitator.errors import DataFileError
from facilitator.perception import FrameError
from facilitator_hardware.navigation import Pose
from facilitator_hardware.ros2.link import RosLink
from facilitator_hardware.ros2.messages import (
    compressed_message,
    frame_of,
    image_message,
    pose_of,
    pose_stamped,
    pose_with_covariance,
)
from facilitator_hardware.ros2.robotfile import (
    RobotFile,
    load_robot_file,
    save_robot_file,
)


@pytest.fixture(autouse=True)
def domain(ros_domain: int) -> int:
    """The run's ROS domain, discovery limited to this computer."""
    return ros_domain


def stamp():
    from builtin_interfaces.msg import Time

    return Time(sec=1, nanosec=2)


@pytest.mark.parametrize("yaw", [0.0, 0.5, -2.0, math.pi - 1e-6])
def test_poses_go_through_messages_with_their_heading(yaw) -> None:
    pose = Pose(x=1.5, y=-2.25, yaw=yaw)
    for message in (pose_stamped(pose, frame="map", stamp=stamp()),
                    pose_with_covariance(pose, frame="map", stamp=stamp())):  # fmt: skip
        back = pose_of(message)
        assert back.x == pose.x and back.y == pose.y
        assert math.isclose(back.yaw, yaw, abs_tol=1e-9)
        assert message.header.frame_id == "map"


def test_images_come_back_as_the_frames_they_were() -> None:
    rng = np.random.default_rng(0)
    colour = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    grey = rng.integers(0, 256, (48, 64), dtype=np.uint8)
    for frame in (colour, grey):
        assert np.array_equal(frame_of(image_message(frame, frame_id="c", stamp=stamp())), frame)
        png = compressed_message(frame, frame_id="c", stamp=stamp())
        assert np.array_equal(frame_of(png), frame)


def test_rgb_and_padded_rows_are_read_as_bgr() -> None:
    from sensor_msgs.msg import Image

    frame = np.zeros((2, 3, 3), np.uint8)
    frame[:, :, 0] = 10  # red, in RGB order
    message = Image(height=2, width=3, encoding="rgb8", step=3 * 3 + 7)
    padded = np.zeros((2, 16), np.uint8)
    padded[:, :9] = frame.reshape(2, 9)
    message.data = padded.tobytes()
    bgr = frame_of(message)
    assert bgr.shape == (2, 3, 3)
    assert (bgr[:, :, 2] == 10).all() and (bgr[:, :, 0] == 0).all()


def test_images_the_readers_cannot_take_are_one_clear_error() -> None:
    from sensor_msgs.msg import CompressedImage, Image

    with pytest.raises(FrameError, match="encoding '16UC1' is not one the readers take"):
        frame_of(Image(height=2, width=2, encoding="16UC1", step=4, data=bytes(8)))
    with pytest.raises(FrameError, match="do not hold a 4x4 bgr8 image"):
        frame_of(Image(height=4, width=4, encoding="bgr8", step=12, data=bytes(10)))
    with pytest.raises(FrameError, match="OpenCV cannot decode"):
        frame_of(CompressedImage(format="jpeg", data=b"not a jpeg"))


def test_the_robot_file_round_trips_and_refuses_what_is_not_one(tmp_path) -> None:
    path = tmp_path / "robot.json"
    robot = RobotFile(topics={"speech": "/tts/say"}, arrival="pose")
    save_robot_file(path, robot)
    assert load_robot_file(path) == robot
    with pytest.raises(DataFileError, match="already exists; pass --force"):
        save_robot_file(path, RobotFile())
    path.write_text('{"format": "facilitator.ros2-robot", "version": 1, "topics": {"goal": "x y"}}')
    with pytest.raises(DataFileError, match=r"robot\.json.*topics\.goal"):
        load_robot_file(path)
    with pytest.raises(DataFileError, match="is a folder; give the path of a robot file"):
        load_robot_file(tmp_path)


def test_robot_file_command_writes_the_defaults_once(tmp_path, capsys) -> None:
    path = tmp_path / "robot.json"
    assert main(["ros2", "robot-file", "-o", str(path)]) == 0
    assert load_robot_file(path) == RobotFile()
    assert main(["ros2", "robot-file", "-o", str(path)]) == 2
    assert "already exists; pass --force" in capsys.readouterr().err
    assert main(["ros2", "robot-file", "-o", str(path), "--force"]) == 0


def test_without_rclpy_the_backend_says_what_to_install(tmp_path) -> None:
    # rclpy hidden from a fresh interpreter, as on a computer without the extra.
    code = (
        "import sys\n"
        "class Hide:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] == 'rclpy':\n"
        "            raise ModuleNotFoundError(\"No module named 'rclpy'\", name='rclpy')\n"
        "sys.meta_path.insert(0, Hide())\n"
        "from facilitator.cli.main import main\n"
        "sys.exit(main(sys.argv[1:]))\n"
    )
    from facilitator.experiments import scenario2_policies
    from facilitator.plugins import default_host

    bingo = default_host().activity("bingo")
    policy = tmp_path / "policy.json"
    scenario2_policies(bingo, seed=0, players=4)[0][3].save(policy)
    done = subprocess.run(
        [sys.executable, "-c", code, "run", "bingo", "--policy", str(policy), "--robot",
         "ros2", "--room", "sim"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert "rclpy is missing" in lines[0]
    assert "pip install 'facilitator-hardware[ros2]'" in lines[0]


class FakeRobot:
    """``facilitator ros2 fake`` in a process of its own."""

    def __init__(self, tmp_path, *arguments: str) -> None:
        from facilitator_hardware.ros2.process import FakeRobotProcess

        self.process = FakeRobotProcess(["bingo", *arguments], log=tmp_path / "fake.log")
        self.process.start()

    def __enter__(self) -> "FakeRobot":
        return self

    def __exit__(self, *exc: object) -> None:
        self.process.stop()


def test_seats_are_recorded_from_the_robot_pose(tmp_path, capsys) -> None:
    from facilitator_hardware.room import load_room
    from facilitator_hardware.ros2.cli import add_parser, run_seats
    from facilitator_hardware.ros2.drivers import RosNavigator

    places = [Pose(x=0.2, y=0.1, yaw=0.0), Pose(x=2.0, y=-1.0, yaw=0.3),
              Pose(x=2.0, y=1.0, yaw=-0.3)]  # fmt: skip
    output = tmp_path / "room.json"
    with FakeRobot(tmp_path, "--speedup", "50"):
        link = RosLink("staff_joystick")  # staff drive the robot: goals to the fake base
        try:
            joystick = RosNavigator(link, RobotFile(), frame="map")

            def drive_then_enter(prompt: str) -> str:
                joystick.go(places.pop(0))
                deadline = time.monotonic() + 30
                while joystick.status() == "moving" and time.monotonic() < deadline:
                    time.sleep(0.02)
                assert joystick.status() == "arrived"
                time.sleep(0.2)  # the pose message of the arrival goes out
                return ""

            import argparse

            parser = argparse.ArgumentParser()
            add_parser(parser.add_subparsers())
            args = parser.parse_args(["ros2", "seats", "bingo", "--players", "2", "-o",
                                      str(output), "--timeout", "30"])  # fmt: skip
            assert run_seats(args, ask=drive_then_enter) == 0
        finally:
            link.close()
    room = load_room(output)
    assert room.frame == "map" and room.seat_numbers == (0, 1)
    assert room.front.distance(Pose(x=0.2, y=0.1)) < 0.01
    assert room.seat_pose(1).distance(Pose(x=2.0, y=1.0)) < 0.01
    assert math.isclose(room.seat_pose(0).yaw, 0.3, abs_tol=0.01)
    assert "2 seats and the front" in capsys.readouterr().out


def test_seats_without_a_robot_write_nothing(tmp_path) -> None:
    output = tmp_path / "room.json"
    done = subprocess.run(
        [sys.executable, "-m", "facilitator.cli.main", "ros2", "seats", "bingo", "--players",
         "2", "-o", str(output), "--timeout", "0.5"],
        input="\n\n\n", capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2
    assert "no pose on /amcl_pose within 0.5 s" in done.stderr
    assert "Nothing written" in done.stderr and not output.exists()


def test_seats_refuse_to_replace_a_room_file_before_staff_drive_round(tmp_path) -> None:
    output = tmp_path / "room.json"
    output.write_text("keep me")
    assert main(["ros2", "seats", "bingo", "-o", str(output)]) == 2
    assert output.read_text() == "keep me"


def test_help_buttons_latch_until_the_robot_has_come(tmp_path) -> None:
    from std_msgs.msg import Int32

    from facilitator_hardware.ros2 import qos
    from facilitator_hardware.ros2.drivers import HelpButtons

    robot_side, button_side = RosLink("robot"), RosLink("buttons")
    try:
        buttons = HelpButtons(robot_side, "/help_button")
        publisher = button_side.node.create_publisher(Int32, "/help_button", qos.commands())
        deadline = time.monotonic() + 15
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        publisher.publish(Int32(data=2))
        while buttons.pressed() != {2} and time.monotonic() < deadline:
            time.sleep(0.02)
        assert buttons.pressed() == {2}
        time.sleep(0.2)
        assert buttons.pressed() == {2}  # still pressed: nobody has come
        buttons.attended(2)
        assert buttons.pressed() == frozenset()
    finally:
        robot_side.close()
        button_side.close()
