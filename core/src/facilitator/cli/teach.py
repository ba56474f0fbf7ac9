"""``facilitator teach [ACTIVITY]``: the teaching app, where staff demonstrate, teach and watch.

``--voice NAME`` listens with a staff member's voice profile (``facilitator enroll``); the app
offers the others kept in ``--voices`` in its command palette.
"""

import argparse
import sys
from pathlib import Path

from facilitator.cli.activity_options import OfferedOptions, own_options
from facilitator.cli.common import (
    add_pronounce,
    add_voice,
    file_path,
    plain_text,
    pronunciations,
    seed_number,
    voice_profile,
    whole_number,
)

#: The installed activities' own options (Trivia's ``--questions``) this command offers.
ACTIVITY_OPTIONS = own_options


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "teach",
        help="demonstrate, teach and watch an activity in the teaching app",
        description="Open the teaching app. Without ACTIVITY, choose one of the installed "
        "activities. The options fill in the game set-up, which can still be changed on screen.",
    )
    parser.add_argument("activity", nargs="?", metavar="ACTIVITY", help="e.g. bingo")
    parser.add_argument(
        "--data",
        type=file_path,
        metavar="DIR",
        help="data folder for demonstrations and policies (default: $XDG_DATA_HOME/facilitator "
        "or ~/.local/share/facilitator)",
    )
    parser.add_argument("--players", type=whole_number, help="number of players")
    parser.add_argument(
        "--names",
        type=plain_text,
        help="player names, comma-separated, e.g. 'Mary,John,Ruth,George'",
    )
    parser.add_argument(
        "--seed", type=seed_number, help="the game's seed (the same seed replays a game)"
    )
    parser.add_argument(
        "--coverage", action="store_true", help="a coverage game: every situation occurs"
    )
    parser.add_argument(
        "--demonstrator", type=plain_text, default="staff", help="your name, kept with each game"
    )
    parser.add_argument(
        "--no-guidance",
        action="store_true",
        help="do not propose commands from what the robot learned so far",
    )
    parser.add_argument(
        "--wav",
        type=file_path,
        nargs="+",
        metavar="FILE",
        help="take spoken commands from these recordings (one per press of Space) instead of "
        "the microphone",
    )
    parser.add_argument(
        "--device", metavar="MICROPHONE", help="the microphone to listen to (a name or a number)"
    )
    add_pronounce(parser)
    add_voice(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Check the options, then run the app until staff quit."""
    from facilitator.cli.common import activity, check_players, players
    from facilitator.errors import FacilitatorError
    from facilitator.plugins import default_host
    from facilitator.tui.datafolder import default_data_root
    from facilitator.tui.session import StartOptions

    host = default_host()
    if args.activity is not None:
        # An unknown activity or a bad option is one line, before any screen; the app then
        # opens the activity set up with its options.
        chosen = activity(args.activity, args)
    elif not host.activities():
        raise FacilitatorError("no activity is installed; install an activity plugin first")
    elif given := getattr(args, "activity_options", OfferedOptions()).given(args):
        raise FacilitatorError(
            f"{given[0].option.flag} is an option of activity {given[0].activity!r}; name the "
            f"activity too: facilitator teach {given[0].activity} {given[0].option.flag} ..."
        )
    if args.players is not None:
        # Without ACTIVITY the activity is chosen on screen: only the ceiling is known here.
        check_players(args.players)
        if args.activity is not None:
            players(args.players, chosen)
    names = tuple(n.strip() for n in args.names.split(",") if n.strip()) if args.names else None
    if names and args.players is not None and len(names) != args.players:
        raise FacilitatorError(
            f"--names gives {len(names)} names for --players {args.players}; give one per player"
        )
    given = pronunciations(args.pronounce)
    profile = voice_profile(args)
    for wav in args.wav or ():
        if not wav.is_file():
            raise FacilitatorError(f"{wav}: no such recording; give the path of a WAV file")
    root = args.data if args.data is not None else default_data_root()
    # Checked before the terminal, made after it: a command that fails makes no folder.
    _check_data_folder(root)
    if not (sys.stdin.isatty() and sys.stdout.isatty()):
        raise FacilitatorError("the teaching app needs a terminal; run it in one")
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _unusable(root, exc.strerror or str(exc)) from None
    options = StartOptions(
        demonstrator=args.demonstrator,
        players=args.players,
        names=names,
        coverage=args.coverage,
        seed=args.seed,
        guided=not args.no_guidance,
    )
    from facilitator.tui.app import TeachingApp
    from facilitator.tui.voice import voice_input

    device = int(args.device) if args.device and args.device.isdigit() else args.device
    app = TeachingApp(
        args.activity,
        data_root=root,
        options=options,
        voice=voice_input(
            args.wav, device=device, pronunciations=given, profile=profile, voices=args.voices
        ),
        host=host,
    )
    app.run()
    return 0


def _unusable(root: Path, why: str) -> Exception:
    """The error of a data folder that cannot be used, saying why."""
    from facilitator.errors import FacilitatorError

    return FacilitatorError(
        f"{root}: cannot create the data folder ({why}); choose another with --data DIR"
    )


def _check_data_folder(root: Path) -> None:
    """One line unless ``root`` is a folder, or one that can be made: its nearest existing
    parent is a folder this user may write in. Nothing is made."""
    import errno
    import os

    for folder in (root, *root.parents):
        try:
            is_folder = folder.is_dir()
            exists = is_folder or folder.exists() or folder.is_symlink()
        except OSError as exc:
            raise _unusable(root, exc.strerror or str(exc)) from None
        if not exists:
            continue
        if not is_folder:
            raise _unusable(root, os.strerror(errno.ENOTDIR if folder != root else errno.EEXIST))
        if folder != root and not os.access(folder, os.W_OK | os.X_OK):
            raise _unusable(root, os.strerror(errno.EACCES))
        return
