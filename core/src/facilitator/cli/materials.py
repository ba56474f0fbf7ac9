"""``facilitator materials ACTIVITY --players N [--seed S] -o DIR``: print a session's materials.

A folder holds one session's materials. One that already holds some of the activity's (as
:meth:`facilitator.perception.Perception.materials_in` recognises them) is refused, since an
earlier session's cards left beside this one's could be handed out or read as this
session's; ``--force`` replaces them, deleting those the new session does not overwrite.
"""

import argparse
from pathlib import Path

from facilitator.cli.common import add_activity, file_path, seed_number, whole_number
from facilitator.errors import FacilitatorError

#: Files named in the refusal; a folder of a large session lists the rest as a count.
_SHOWN = 3


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    parser = sub.add_parser(
        "materials",
        help="write the printable materials (cards, sheets) of a session",
        description="Write the printable materials players use in a session, as the "
        "activity's perception prints them (Bingo: one card per player as a PNG with its JSON "
        "manifest, and a PDF of them all). The same seed gives the same materials the "
        "simulator deals. A folder that already holds the activity's materials is refused "
        "unless --force is given.",
    )
    add_activity(parser)
    parser.add_argument(
        "--players", type=whole_number, default=None, help="players (default: the activity's)"
    )
    parser.add_argument("--seed", type=seed_number, default=0, help="session seed (default 0)")
    parser.add_argument(
        "-o", "--output", type=file_path, required=True, metavar="DIR", help="folder to write"
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="replace the materials already in DIR, deleting those this session does not write",
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Render and list what was written."""
    from facilitator.cli.common import activity, players
    from facilitator.perception import perception_of

    chosen = activity(args.activity)
    hooks = perception_of(chosen)
    count = players(args.players, chosen)
    folder: Path = args.output
    if folder.exists() and not folder.is_dir():
        raise FacilitatorError(f"{folder}: is a file, not a folder; give -o a folder")
    before = hooks.materials_in(folder)
    if before and not args.force:
        raise FacilitatorError(_occupied(folder, before, chosen.name))
    written = hooks.render_materials(folder, seed=args.seed, players=count)
    # Deleted only once the new session is written: a bad --players or --seed, refused by the
    # activity before it writes anything, must not cost the folder its old materials.
    kept = {Path(p).resolve() for p in written}
    _delete({p for p in before if p.resolve() not in kept})
    for path in written:
        print(path)
    return 0


def _occupied(folder: Path, found: tuple[Path, ...], activity: str) -> str:
    """The refusal: which materials are there and what to do."""
    names = ", ".join(p.name for p in found[:_SHOWN])
    more = f" and {len(found) - _SHOWN} more" if len(found) > _SHOWN else ""
    return (
        f"{folder}: already holds {activity} materials ({names}{more}); write to an empty "
        "folder, or give --force to replace them"
    )


def _delete(stale: set[Path]) -> None:
    """Remove materials of an earlier session that the new one did not overwrite."""
    for path in sorted(stale):
        try:
            path.unlink(missing_ok=True)
        except OSError as exc:
            raise FacilitatorError(
                f"{path}: cannot delete this material of an earlier session "
                f"({exc.strerror or exc}); delete it by hand, it is not part of the new one"
            ) from None
