"""``facilitator perceive ACTIVITY IMAGE...``: read user activity states or help requests.

Prints one JSON line per image: ``{"image": …, "materials": [...]}`` from camera frames, or with
``--ir`` ``{"image": …, "requests": [{"seat": …}, …]}`` from IR frames.

The reader is told what the game knows so far: the session's starting observation, from the
activity's simulator, with whatever the activity's own options add. Those options come from
the activities (:meth:`facilitator.perception.Perception.reader_options`), each installed
activity's in a group of its own in ``--help``; one given with another activity is refused, and
an activity whose option's name is taken already (by this command or an activity before it in
name order) is reported as a failure of its plugin when it is named.
"""

import argparse
import json

from facilitator.cli.activity_options import reader_options, values_of
from facilitator.cli.common import add_activity, file_path, seed_number, whole_number
from facilitator.errors import FacilitatorError

#: The installed activities' reader options (Bingo's ``--called``) this command offers.
ACTIVITY_OPTIONS = reader_options


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command, with the reader options of every installed activity."""
    parser = sub.add_parser(
        "perceive",
        help="read camera (or IR) images with the activity's perception hooks",
        description="Read each image with the activity's perception and print one JSON line "
        "per image: the materials found and the user activity state each shows, or with --ir "
        "the seats asking for assistance. The reader judges what it sees against the "
        "session's starting observation, with what the activity's own options add.",
    )
    add_activity(parser)
    parser.add_argument(
        "images", nargs="+", type=file_path, metavar="IMAGE", help="PNG or JPEG files"
    )
    parser.add_argument(
        "--materials", type=file_path, default=None, metavar="DIR",
        help="folder written by 'facilitator materials' (default: the materials of --seed)",
    )  # fmt: skip
    parser.add_argument("--seed", type=seed_number, default=0, help="session seed (default 0)")
    parser.add_argument("--ir", action="store_true", help="read the images as IR frames")
    parser.add_argument(
        "--seats", type=file_path, default=None, metavar="FILE",
        help="with --ir: a seat map (JSON) or a calibration IR frame in which every player "
        "shows their signal (default: the room layout)",
    )  # fmt: skip
    parser.add_argument(
        "--players", type=whole_number, default=None,
        help="players in the session (default: the activity's); with --ir, those of the room "
        "layout",
    )  # fmt: skip
    return parser


def run(args: argparse.Namespace) -> int:
    """Read the images one after the other, printing a line for each."""
    from facilitator.cli.common import activity, players
    from facilitator.perception import perception_of

    chosen = activity(args.activity)
    hooks = perception_of(chosen)
    values = values_of(args, chosen.name, purpose="read images")
    if args.ir:
        camera_only = ["--materials"] if args.materials is not None else []
        camera_only += [f"--{name}" for name in values]
        if camera_only:
            raise FacilitatorError(
                f"{' and '.join(camera_only)} {'go' if len(camera_only) > 1 else 'goes'} with "
                f"camera frames; leave {'them' if len(camera_only) > 1 else 'it'} out with --ir"
            )
        detector = hooks.request_detector(seats=args.seats, players=args.players)
    else:
        if args.seats is not None:
            raise FacilitatorError("--seats goes with --ir (it places the seats in IR frames)")
        reader = hooks.state_reader(materials=args.materials, seed=args.seed)
        count = players(args.players, chosen)
        # What the game knows at its start, as the simulator has it, plus what the options say.
        start = chosen.simulator().reset(seed=args.seed, players=count)
        observation = hooks.observation_from_options(values, start)
    for path in args.images:
        frame = hooks.load_frame(path, ir=args.ir)
        if args.ir:
            requests = detector.detect(frame)
            line = {"image": str(path), **requests.model_dump(mode="json")}
        else:
            states = reader.read(frame, observation)
            line = {"image": str(path), **states.model_dump(mode="json")}
        print(json.dumps(line), flush=True)
    return 0
