"""``facilitator ros2``: set up a ROS 2 robot, and a fake one to try a robot stack against.

- ``facilitator ros2 seats ACTIVITY --players N -o room.json``: staff drive the robot to the
  front of the room and to each seat in turn and press Enter; each pose is read from the
  robot's ``/amcl_pose`` and the room file is written.
- ``facilitator ros2 robot-file -o robot.json``: the robot file with every default, to edit.
- ``facilitator ros2 fake ACTIVITY``: a fake robot on this computer's ROS domain (see
  :mod:`facilitator_hardware.ros2.fake`).
"""

import argparse
from collections.abc import Callable
from pathlib import Path

from facilitator.errors import FacilitatorError


def add_parser(
    sub: "argparse._SubParsersAction[argparse.ArgumentParser]",
) -> argparse.ArgumentParser:
    """Register ``facilitator ros2`` and its sub-commands."""
    from facilitator.cli.common import add_activity, file_path, whole_number

    parser = sub.add_parser(
        "ros2",
        help="set up a ROS 2 robot: its seat map and robot file; run a fake robot",
        description="Set up a robot that runs ROS 2 and Nav2 for 'facilitator run --robot "
        "ros2', or run a fake one to try a robot stack against.",
    )
    commands = parser.add_subparsers(dest="ros2_command", metavar="COMMAND", required=True)

    seats = commands.add_parser(
        "seats",
        help="record each seat's pose from the robot's pose, writing the room file",
        description="Drive the robot to the front of the room, then in front of each seat "
        "(facing the player), pressing Enter at each: the robot's pose on /amcl_pose is "
        "recorded, and the room file written.",
    )
    add_activity(seats)
    seats.add_argument(
        "--players",
        type=whole_number,
        default=None,
        help="seats to record (default: the activity's)",
    )
    seats.add_argument(
        "-o", "--output", type=file_path, required=True, metavar="FILE", help="room file to write"
    )
    seats.add_argument("--force", action="store_true", help="replace an existing room file")
    seats.add_argument(
        "--robot-file",
        type=file_path,
        default=None,
        metavar="FILE",
        help="the robot's topics (default: robot.json beside the room file, if any)",
    )
    seats.add_argument("--timeout", type=float, default=10.0, metavar="SECONDS",
                       help="how long to wait for the robot's pose (default 10)")  # fmt: skip
    seats.set_defaults(ros2_run=run_seats)

    robot = commands.add_parser(
        "robot-file",
        help="write a robot file with the defaults, to edit",
        description="Write the robot file (topic names, arrival, speech) with every default.",
    )
    robot.add_argument(
        "-o", "--output", type=file_path, required=True, metavar="FILE", help="file to write"
    )
    robot.add_argument("--force", action="store_true", help="replace an existing file")
    robot.set_defaults(ros2_run=run_robot_file)

    fake_robot = commands.add_parser(
        "fake",
        help="run a fake robot: Nav2's topics, cameras of a simulated room",
        description="Run a fake ROS 2 robot in this process: it takes goals on /goal_pose, "
        "drives to them, and publishes its pose, goal status and camera images of the "
        "activity's simulated room. Ctrl-C ends it.",
    )
    add_fake_arguments(fake_robot)
    fake_robot.set_defaults(ros2_run=run_fake)
    return parser


def add_fake_arguments(parser: argparse.ArgumentParser) -> None:
    """The fake robot's options. Kept here, apart from the fake robot, so that building the
    command line does not load the simulated room."""
    from facilitator.cli.common import add_activity, file_path, whole_number

    add_activity(parser)
    parser.add_argument(
        "--players", type=whole_number, default=None, help="players (default: the activity's)"
    )
    parser.add_argument(
        "--speedup", type=float, default=10.0, metavar="X",
        help="drive X times faster than real time (default 10)",
    )  # fmt: skip
    parser.add_argument(
        "--fps", type=float, default=15.0, help="camera frames a second (default 15)"
    )
    parser.add_argument(
        "--journal", type=file_path, default=None, metavar="FILE",
        help="write the room's events here, and replay them when started again",
    )  # fmt: skip
    parser.add_argument("--robot-file", type=file_path, default=None, metavar="FILE",
                        help="topic names (default: the defaults of a Nav2 robot)")  # fmt: skip
    parser.add_argument("--compressed", action="store_true", help="publish compressed images")
    parser.add_argument(
        "--distractors", type=whole_number, default=0, metavar="N",
        help="other bright spots in every IR frame (reflections, a lamp)",
    )  # fmt: skip
    parser.add_argument("--parent", type=int, default=None, help=argparse.SUPPRESS)


def run_fake(args: argparse.Namespace) -> int:
    """Run the fake robot (:func:`facilitator_hardware.ros2.fake.run`)."""
    from facilitator_hardware.ros2 import fake

    return fake.run(args)


def run(args: argparse.Namespace) -> int:
    """Run the chosen sub-command."""
    command: Callable[[argparse.Namespace], int] = args.ros2_run
    return command(args)


def run_robot_file(args: argparse.Namespace) -> int:
    """Write the default robot file."""
    from facilitator.jsonio import check_output
    from facilitator_hardware.ros2.robotfile import RobotFile, save_robot_file

    check_output(args.output, overwrite=True)  # a link or a device, in the words of every writer
    save_robot_file(args.output, RobotFile(), force=args.force)
    print(f"{args.output}: the robot file with its defaults; edit the topics your robot uses")
    return 0


def run_seats(args: argparse.Namespace, ask: Callable[[str], str] = input) -> int:
    """Record the front and each seat from the robot's pose, then write the room file."""
    from facilitator.cli.common import activity, players
    from facilitator_hardware.room import RoomFile, SeatPose, save_room
    from facilitator_hardware.ros2 import require_rclpy
    from facilitator_hardware.ros2.drivers import RosNavigator
    from facilitator_hardware.ros2.link import RosLink
    from facilitator_hardware.ros2.robotfile import RobotFile, beside, load_robot_file

    require_rclpy()
    if not (0 < args.timeout <= 600):
        raise FacilitatorError(
            f"--timeout must be more than 0 and at most 600 s, got {args.timeout}"
        )
    count = players(args.players, activity(args.activity))
    path = args.robot_file
    if path is None and beside(args.output).exists():
        path = beside(args.output)
    robot = RobotFile() if path is None else load_robot_file(path)
    _check_writable(args.output, args.force)
    link = RosLink("facilitator_seats")
    try:
        base = RosNavigator(link, robot, frame="map")
        poses = []
        for place in ["the front of the room", *(f"seat {s}" for s in range(count))]:
            try:
                ask(f"Drive the robot to {place}, facing the players, then press Enter: ")
            except EOFError:
                raise FacilitatorError(
                    f"no answer for {place}: the input ended; nothing written"
                ) from None
            pose = base.wait_pose(args.timeout)
            if pose is None:
                raise FacilitatorError(
                    f"no pose on {robot.topics.pose} within {args.timeout:g} s; is the robot's "
                    "localisation (AMCL) running on this ROS domain? Nothing written"
                )
            print(f"  {place}: {pose}")
            poses.append(pose)
        frame = base.pose_frame or "map"
    finally:
        link.close()
    room = RoomFile(
        frame=frame, front=poses[0],
        seats=tuple(SeatPose(seat=s, pose=p) for s, p in enumerate(poses[1:])),
        note=f"recorded from {robot.topics.pose} for {count} players",
    )  # fmt: skip
    save_room(args.output, room, force=args.force)
    print(f"{args.output}: {count} seats and the front, on frame {frame!r}")
    return 0


def _check_writable(path: Path, force: bool) -> None:
    # Say so before staff drive round the room, not after.
    from facilitator.cli.common import check_output

    check_output(path, force=force)
