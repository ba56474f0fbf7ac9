"""``facilitator perceive ACTIVITY IMAGE...``: read user activity states or help requests.

Prints one JSON line per image: ``{"image": …, "cards": [...]}`` from camera frames, or with
``--ir`` ``{"image": …, "requests": [{"seat": …}, …]}`` from IR frames.
"""

import argparse
import json
from pathlib import Path

from facilitator.cli.common import add_activity
from facilitator.errors import FacilitatorError


def _numbers(text: str) -> tuple[int, ...]:
    """``"5,12,33"`` → (5, 12, 33); one clear error for anything else."""
    out = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        if not part.isdigit():
            raise FacilitatorError(f"--called: {part!r} is not a whole number; write e.g. 5,12,33")
        out.append(int(part))
    return tuple(out)


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "perceive",
        help="read camera (or IR) images with the activity's perception hooks",
        description="Read each image with the activity's perception and print one JSON line "
        "per image: the cards found and the user activity state each shows, or with --ir "
        "the seats asking for assistance.",
    )
    add_activity(parser)
    parser.add_argument("images", nargs="+", type=Path, metavar="IMAGE", help="PNG or JPEG files")
    parser.add_argument(
        "--called", default="", metavar="N,N,...", help="numbers called so far, e.g. 5,12,33"
    )
    parser.add_argument(
        "--cards", type=Path, default=None, metavar="DIR",
        help="folder written by 'facilitator cards' (default: the cards dealt from --seed)",
    )  # fmt: skip
    parser.add_argument("--seed", type=int, default=0, help="session seed of the cards (default 0)")
    parser.add_argument("--ir", action="store_true", help="read the images as IR frames")
    parser.add_argument(
        "--seats", type=Path, default=None, metavar="FILE",
        help="with --ir: a seat map (JSON) or a calibration IR frame in which every player "
        "shows their signal (default: the room layout)",
    )  # fmt: skip
    parser.add_argument(
        "--players", type=int, default=None, help="with --ir: players in the room layout"
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Read the images one after the other, printing a line for each."""
    from facilitator.cli.common import activity
    from facilitator.perception import perception_of

    hooks = perception_of(activity(args.activity))
    called = _numbers(args.called)
    if args.ir:
        if called or args.cards is not None:
            raise FacilitatorError(
                "--called and --cards read camera frames; leave them out with --ir"
            )
        detector = hooks.request_detector(seats=args.seats, players=args.players)
    else:
        if args.seats is not None or args.players is not None:
            raise FacilitatorError("--seats and --players go with --ir")
        reader = hooks.state_reader(materials=args.cards, seed=args.seed)
    for path in args.images:
        frame = hooks.load_frame(path, ir=args.ir)
        if args.ir:
            requests = detector.detect(frame)
            line = {"image": str(path), **requests.model_dump(mode="json")}
        else:
            states = reader.read(frame, called=called)
            line = {"image": str(path), **states.model_dump(mode="json")}
        print(json.dumps(line), flush=True)
    return 0
